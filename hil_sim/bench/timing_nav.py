"""The navigation task with the frame, timed (`auv-hil bench timing`: frame_compute_us["with_navigation"]).

Records `frames` frames of a closed-loop in-process flight of paper-current with the mems suite (20 Hz
AHRS, 5 Hz DVL, 10 Hz depth, a USBL fix every 5 s: about 18 samples per 500 ms frame), keeping each frame's
sample batch; then replays the batches through a fresh Firmware(navigation=True) per arithmetic and times,
per frame, what the autopilot's critical tasks run: navigation (the filter over the batch and its output at
the release) -> latch -> guidance -> control -> write. Offering the samples (the driver's side, as they
arrive) is outside the timing. The replay is open loop: the batches are the recorded ones, the same for both
arithmetics, so each frame does the work of a real flight's frame.
"""
from __future__ import annotations

from autopilot.firmware import Firmware
from autopilot.frame import build_frame_config
from hil_sim.percentiles import summary

SCENARIO = "paper-current"
STEP_US = 10_000


def _frame(fw: Firmware, k: int, release_ns: int) -> None:
    fw.navigation_task(k, release_ns)
    fw.latch_inputs(k, release_ns)
    fw.guidance(k, release_ns)
    fw.control(k, release_ns)
    fw.write_outputs(k, release_ns)


def record_batches(frames: int, seed: int = 1):
    """(batches, build) of a closed-loop float flight: batches[k] = the samples offered before frame k;
    build(arith) -> the FrameConfig the flight used, in that arithmetic."""
    from hil_sim.run_inproc import AutopilotSetup, build_plant, load_mission
    from hil_sim.scenario import load_scenario
    from hil_sim.sensor_models import SensorSuite
    from hil_sim.sensor_presets import MEMS

    scenario = load_scenario(SCENARIO)
    setup = AutopilotSetup(sensors=MEMS, sensor_seed=seed)
    _vehicle, plant = build_plant(scenario)
    mission = load_mission(scenario).mission
    params = setup.params(scenario)

    def build(arith: str):
        return build_frame_config(mission, params, setup.gains, arith=arith)

    cfg = build("float")
    fw = Firmware(cfg, navigation=True)
    suite = SensorSuite(MEMS, seed=seed, seabed_depth_m=scenario.seabed_depth_m)
    steps_per_frame = cfg.frame_period_us // STEP_US
    batches: list[list] = []
    batch: list = []
    for step in range(frames * steps_per_frame):
        batch.extend(suite.samples_at(plant.snapshot()))
        if step % steps_per_frame == 0:
            batches.append(batch)
            fw.offer_samples(batch)
            batch = []
            _frame(fw, step // steps_per_frame, plant.t_us * 1000)
            cmd = fw.output
            plant.command(cmd.rudder_rad, cmd.stern_plane_rad, cmd.propeller_rpm)
        plant.step()
    return batches, build


def time_with_navigation(batches, build, arith: str, perf_ns) -> dict:
    """p50/p99/max (µs) per frame of navigation + frame, and of the navigation task alone, in `arith`."""
    cfg = build(arith)
    fw = Firmware(cfg, navigation=True)
    period_ns = cfg.frame_period_us * 1000
    total, nav_only = [], []
    for k, batch in enumerate(batches):
        fw.offer_samples(batch)
        release_ns = k * period_ns
        t0 = perf_ns()
        fw.navigation_task(k, release_ns)
        t1 = perf_ns()
        fw.latch_inputs(k, release_ns)
        fw.guidance(k, release_ns)
        fw.control(k, release_ns)
        fw.write_outputs(k, release_ns)
        t2 = perf_ns()
        total.append(t2 - t0)
        nav_only.append(t1 - t0)
    t = summary(total, per_unit=1000)
    n = summary(nav_only, per_unit=1000)
    return {"p50": t["p50"], "p99": t["p99"], "max": t["max"], "frames": len(batches),
            "samples_per_frame": round(sum(len(b) for b in batches) / max(1, len(batches)), 2),
            "navigation_only": {"p50": n["p50"], "p99": n["p99"], "max": n["max"]},
            "laws_ran": fw.frames_run, "nav_failsafe_frames": fw.nav_failsafe_frames}
