"""The firmware's edge: transports, MAVLink codec, HIL and ground-station protocols.

The only package that imports pymavlink or pyserial.
"""
