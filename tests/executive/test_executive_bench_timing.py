"""`auv-hil bench timing`: the JSON it prints, the cyclictest parser, and its absence handled."""
import json
import subprocess
import sys

import pytest

from hil_sim.bench import timing_cyclictest

# Only the bench command, so this test does not depend on the other sub-commands being built.
_CLI = ("import sys; from hil_sim.cli_dispatch import dispatch; "
        "sys.exit(dispatch('auv-hil', '', {'bench': ('hil_sim.commands.bench', '')}, sys.argv[1:]))")


def _bench(*args):
    done = subprocess.run([sys.executable, "-c", _CLI, "bench", "timing", *args],
                          capture_output=True, text=True, timeout=60)
    return done


@pytest.mark.slow
def test_the_json_output_has_every_figure_the_bench_promises():
    done = _bench("--seconds", "1", "--rate-hz", "20", "--json", "--no-cyclictest",
                  "--compute-calls", "20", "--nav-frames", "20")
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["frames"] >= 15
    assert result["frames"] + result["skips"] >= 20
    assert set(result["jitter_us"]) == {"p50", "p99", "max"}
    assert 0 <= result["jitter_us"]["p50"] <= result["jitter_us"]["p99"] <= result["jitter_us"]["max"]
    for arith in ("float", "fixed"):
        compute = result["frame_compute_us"][arith]
        # either measured on the real control frame, or saying plainly why not: never a made-up number
        if "unavailable" in compute:
            assert isinstance(compute["unavailable"], str) and compute["unavailable"]
        else:
            assert compute["calls"] == 20 and 0 < compute["p50"] <= compute["max"]
    assert result["cyclictest"] == {"available": False, "reason": "skipped (--no-cyclictest)"}
    assert set(result["executive"]["tasks"]) == {"latch", "frame", "write", "telemetry", "housekeeping"}
    assert result["bars"]["jitter_p99_us_limit"] == 200.0
    for arith in ("float", "fixed"):
        nav = result["frame_compute_with_nav_us"][arith]
        assert nav["frames"] == 20 and nav["laws_ran"] == 20 and 0 < nav["p50"] <= nav["p99"] <= nav["max"]
        assert 0 < nav["navigation_only"]["p50"] <= nav["p50"]
    for arith in ("float", "fixed"):
        assert result["bars"][f"frame_compute_nav_{arith}_p99_ok"] == \
            (result["frame_compute_with_nav_us"][arith]["p99"] <= 1000.0)


@pytest.mark.slow
def test_the_text_output_names_each_figure():
    done = _bench("--seconds", "0.5", "--rate-hz", "10", "--no-cyclictest", "--compute-calls", "5",
                  "--no-realtime", "--nav-frames", "5")
    assert done.returncode == 0, done.stderr
    for words in ("release jitter", "overruns", "skips", "frame compute (float)",
                  "frame compute (fixed)", "frame + navigation (float)", "frame + navigation (fixed)",
                  "cyclictest", "bars:", "frame + navigation (fixed) p99 <= 1000"):
        assert words in done.stdout


@pytest.mark.slow
@pytest.mark.parametrize("args, message", [
    (["--seconds", "0"], "--seconds"),
    (["--rate-hz", "-2"], "--rate-hz"),
    (["--rate-hz", "abc"], "--rate-hz"),
    (["--cpu", "999"], "--cpu 999"),
    (["--nav-frames", "-1"], "--nav-frames"),
])
def test_bad_options_are_refused_with_a_message_naming_them(args, message):
    done = _bench(*args)
    assert done.returncode == 2
    assert message in done.stderr


_SAMPLE = """# /dev/cpu_dma_latency set to 0us
# Histogram
000000 000000
000017 000006
000018 000003
000025 000001
# Total: 000000011
# Min Latencies: 00017
# Avg Latencies: 00019
# Max Latencies: 12000
# Histogram Overflows: 00001
# Histogram Overflow at cycle number:
# Thread 0: 00007
"""


def test_cyclictest_output_is_read_into_percentiles():
    assert timing_cyclictest.parse_output(_SAMPLE) == {
        "samples": 11, "overflows": 1,
        "latency_us": {"min": 17, "avg": 19, "p50": 17, "p99": 12000, "max": 12000},
    }


def test_cyclictest_output_without_a_summary_is_an_error():
    with pytest.raises(ValueError, match="Total"):
        timing_cyclictest.parse_output("000017 000006\n")


def test_without_cyclictest_the_bench_says_so(monkeypatch):
    monkeypatch.setattr(timing_cyclictest.shutil, "which", lambda name: None)
    result = timing_cyclictest.run_cyclictest(1, priority=None, cpu=None)
    assert result == {"available": False, "reason": "cyclictest is not installed (Debian package rt-tests)"}


def test_late_frames_and_overruns_are_attributed_to_stalls_only_where_the_witness_saw_one():
    from firmware_iface.platform.clocks import FakeClock
    from autopilot.executive import Executive, Task
    from hil_sim.bench.timing_witness import attribute_to_stalls

    ms = 1_000_000
    # sleeps 0..4 lead to frames 1..5: frame 2 wakes 30 ms late, frame 4 5 ms, frame 5 50 ms;
    # frame 5 then works 60 ms (within its budget) and ends 10 ms after release 6: an overrun
    lat = {1: 30 * ms, 3: 5 * ms, 4: 50 * ms}
    clock = FakeClock(wake_latency_ns=lambda n: lat.get(n, 10_000))
    ex = Executive([Task("work", 1, 90_000, clock.task(lambda k: 60 * ms if k == 5 else ms))],
                   clock, clock, 100 * ms, t0_ns=0, trace_size=16)
    ex.run(6)
    assert ex.overruns == 1
    gaps = [(195 * ms, 229 * ms),  # covers frame 2's late wake: a machine stall
            (540 * ms, 590 * ms)]  # covers frame 5's late wake and its overrun
    result = attribute_to_stalls(ex, {"gaps": gaps}, bar_us=200.0)
    assert [(f["frame"], f["machine_stall_ms"]) for f in result["late_frames"]] == \
        [(2, 34.0), (4, None), (5, 50.0)]
    assert result["late_frames_in_machine_stalls"] == 2
    assert result["jitter_us_outside_machine_stalls"]["max"] == 5_000.0  # frame 4 is kept
    assert [(o["frame"], o["machine_stall_ms"], o["longest_task_over_budget"])
            for o in result["overruns"]] == [(5, 50.0, False)]
    assert result["unexplained_overruns"] == 0
    assert attribute_to_stalls(ex, {"gaps": []}, bar_us=200.0)["unexplained_overruns"] == 1


def test_an_overrun_whose_longest_task_broke_its_budget_is_explained_by_that_task():
    from firmware_iface.platform.clocks import FakeClock
    from autopilot.executive import Executive, Task
    from hil_sim.bench.timing_witness import attribute_to_stalls

    ms = 1_000_000
    clock = FakeClock()
    ex = Executive([Task("control", 1, 50_000, clock.task(lambda k: 130 * ms if k == 1 else ms))],
                   clock, clock, 100 * ms, t0_ns=0, trace_size=8)
    ex.run(3)
    (overrun,) = attribute_to_stalls(ex, {"gaps": []}, bar_us=200.0)["overruns"]
    assert (overrun["longest_task"], overrun["longest_task_over_budget"]) == ("control", True)
    assert attribute_to_stalls(ex, {"gaps": []}, bar_us=200.0)["unexplained_overruns"] == 0
