"""Real-time settings: applied when allowed, one log line per fallback, undone on close; GC guard."""
import gc
import json
import logging
import os
import subprocess
import sys

import pytest

from firmware_iface.platform.realtime import GcGuard, apply_realtime


class RefusingOs:
    """An os module stand-in whose scheduler calls are refused, as for an unprivileged user."""

    SCHED_FIFO = os.SCHED_FIFO
    SCHED_RESET_ON_FORK = os.SCHED_RESET_ON_FORK
    sched_param = os.sched_param

    def sched_getscheduler(self, pid):
        return os.SCHED_OTHER

    def sched_getparam(self, pid):
        return os.sched_param(0)

    def sched_setscheduler(self, pid, policy, param):
        raise PermissionError(1, "Operation not permitted")

    def sched_getaffinity(self, pid):
        return {0, 1}

    def sched_setaffinity(self, pid, cpus):
        raise PermissionError(1, "Operation not permitted")

    def open(self, path, flags):
        raise FileNotFoundError(2, "No such file or directory")


class RecordingOs(RefusingOs):
    """An os stand-in that accepts everything and records the calls."""

    def __init__(self):
        self.calls = []

    def sched_setscheduler(self, pid, policy, param):
        self.calls.append(("sched", policy, param.sched_priority))

    def sched_setaffinity(self, pid, cpus):
        self.calls.append(("affinity", tuple(sorted(cpus))))

    def open(self, path, flags):
        self.calls.append(("open", path))
        return 99

    def write(self, fd, data):
        self.calls.append(("write", fd, data))

    def close(self, fd):
        self.calls.append(("close", fd))


class FakeLibc:
    def __init__(self, result):
        self.result = result
        self.calls = []

    def mlockall(self, flags):
        self.calls.append(("mlockall", flags))
        return self.result

    def munlockall(self):
        self.calls.append(("munlockall",))
        return 0

    def prctl(self, option, value, *rest):
        self.calls.append(("prctl", option, value.value))
        return self.result


def test_each_setting_the_process_may_not_use_falls_back_with_one_log_line(caplog):
    caplog.set_level(logging.WARNING, logger="firmware_iface.platform.realtime")
    record = apply_realtime(priority=80, cpus=[1], lock_memory=True, timer_slack_ns=1,
                            cpu_latency_us=0, switch_interval_s=None, os_api=RefusingOs(),
                            libc_loader=lambda: FakeLibc(-1))
    lines = [r.getMessage() for r in caplog.records]
    words = ["SCHED_FIFO", "CPU affinity", "mlockall", "timer slack", "wake-up latency"]
    assert len(lines) == len(words)
    for word, line in zip(words, lines):
        assert word in line
    assert record.fallbacks == tuple(line.removeprefix("realtime: ") for line in lines)
    assert (record.sched_fifo_priority, record.cpu_affinity, record.memory_locked,
            record.timer_slack_ns, record.cpu_latency_us) == (None, None, False, None, None)
    json.dumps(record.as_dict())


def test_settings_the_process_may_use_are_applied_recorded_and_undone_on_close():
    fake_os, libc = RecordingOs(), FakeLibc(0)
    before = sys.getswitchinterval()
    record = apply_realtime(priority=70, cpus=[1], lock_memory=True, timer_slack_ns=1,
                            cpu_latency_us=0, switch_interval_s=0.001, os_api=fake_os,
                            libc_loader=lambda: libc)
    try:
        assert fake_os.calls[:4] == [
            ("sched", os.SCHED_FIFO | os.SCHED_RESET_ON_FORK, 70), ("affinity", (1,)),
            ("open", "/dev/cpu_dma_latency"), ("write", 99, b"\x00\x00\x00\x00")]
        assert libc.calls == [("mlockall", 3), ("prctl", 29, 1)]
        assert sys.getswitchinterval() == pytest.approx(0.001)
        assert record.fallbacks == ()
        assert record.as_dict()["sched_fifo_priority"] == 70
    finally:
        record.close()
    assert fake_os.calls[4:] == [("close", 99), ("affinity", (0, 1)), ("sched", os.SCHED_OTHER, 0)]
    assert ("munlockall",) in libc.calls
    assert sys.getswitchinterval() == pytest.approx(before)


@pytest.mark.parametrize("kwargs", [{"priority": 0}, {"priority": 100}, {"timer_slack_ns": 0},
                                    {"cpu_latency_us": -1}, {"switch_interval_s": 0.0}, {"cpus": []}])
def test_out_of_range_settings_are_refused(kwargs):
    settings = {"priority": None, "lock_memory": False, "timer_slack_ns": None,
                "switch_interval_s": None, "os_api": RefusingOs(), **kwargs}
    with pytest.raises(ValueError):
        apply_realtime(**settings)


_CHILD = r"""
import json, os
from firmware_iface.platform.realtime import apply_realtime
rec = apply_realtime(priority=10, cpus=[sorted(os.sched_getaffinity(0))[-1]], lock_memory=True)
out = {"record": rec.as_dict(), "policy": os.sched_getscheduler(0) & ~os.SCHED_RESET_ON_FORK,
       "affinity": sorted(os.sched_getaffinity(0))}
rec.close()
out["policy_after"] = os.sched_getscheduler(0)
print(json.dumps(out))
"""


def test_in_a_real_process_fifo_is_applied_or_a_fallback_says_why():
    done = subprocess.run([sys.executable, "-c", _CHILD], capture_output=True, text=True, timeout=30)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    record = out["record"]
    if record["sched_fifo_priority"] is not None:
        assert out["policy"] == os.SCHED_FIFO
        assert out["policy_after"] == os.SCHED_OTHER
    else:
        assert any("SCHED_FIFO" in line for line in record["fallbacks"])
        assert "SCHED_FIFO" in done.stderr
    assert record["cpu_affinity"] is None or out["affinity"] == record["cpu_affinity"]


def test_the_gc_guard_freezes_start_up_objects_and_collects_only_when_asked():
    ticks = iter(range(0, 10_000_000, 1_000))
    guard = GcGuard(perf_ns=lambda: next(ticks))
    was_enabled = gc.isenabled()
    try:
        assert guard.freeze() > 0
        with guard:
            assert not gc.isenabled()
            garbage = []
            garbage.append(garbage)  # a cycle only a collection frees
            del garbage
            assert guard.collect(0, 0) == 1_000
            assert guard.collected_objects >= 1
        assert gc.isenabled() == was_enabled
        stats = guard.stats()
        assert (stats["collections"], stats["max_pause_us"]) == (1, 1.0)
    finally:
        gc.unfreeze()
        if was_enabled:
            gc.enable()
