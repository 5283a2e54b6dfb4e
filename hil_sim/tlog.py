"""The .tlog writer, re-exported: it lives in firmware_iface/tlog.py because both processes write .tlogs
(the simulator its HIL traffic; the autopilot, which may not import hil_sim, its HIL and GCS traffic)."""
from firmware_iface.tlog import TlogWriter

__all__ = ["TlogWriter"]
