"""The AUV autopilot firmware: pure control laws plus the executive that runs them.

Nothing in this package (outside `autopilot.app`, the process composition root) imports sockets,
serial ports, pymavlink, time or logging.
"""
