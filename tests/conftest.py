"""Session-wide test setup.

pymavlink's mavutil picks its wire version (and dialect module) from MAVLINK20 when it is first imported, for the
whole process; every link in this project is MAVLink 2, so the pymavlink ground-station clients used by the tests
must be too, whichever test folder happens to import pymavlink first.
"""
import os

os.environ["MAVLINK20"] = "1"
