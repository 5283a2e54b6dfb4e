"""The closed loop as two OS processes that talk only MAVLink 2: `run_two_process(...) -> RunRecord`.

    record = run_two_process(load_scenario("paper-current"), AutopilotSetup(), link="udp", out_dir=Path("runs/x"))
    write_run_folder(record, out_dir)        # metrics.json from the truth the simulator logged

1. link="udp": `auv-autopilot` binds udpin:127.0.0.1:0 and reports the port it got in a ready file (no
   free-port race); `auv-sim` connects to it with udpout (the bench convention of docs/hil-interface.md).
   link="pty": a NullModem (two pty pairs and a relay thread in this process) gives each side a
   /dev/pts device, which both open through pyserial at 115200 baud (the pty does not emulate the rate).
2. Both children are started as `sys.executable -m ...` (so they run from this interpreter's venv), with
   --parent-pid (they die with us), logs in the run folder (autopilot.log, sim.log), and
   hil_processes.json naming their pids as soon as they run.
3. End of a run: the autopilot reports COMPLETE in a HEARTBEAT before the answer of the frame that
   captured D; the simulator (--stop-on-complete) stops at that boundary and says so in its last
   HEARTBEAT; the autopilot (--exit-on-complete) then exits. Without completion the simulator stops at the
   scenario's time limit (or --duration-s) and the autopilot is told to stop (SIGTERM). Both write their
   files on the way out; a child that fails makes the other one stop at once and raises HilRunError with
   the failing side's log.
4. Whatever happens (completion, error, timeout, Ctrl-C), both children are stopped and waited for, and the
   null modem is closed, in a `finally`.
The truth (truth.csv), the frames (frames.csv) and both processes' statistics are read back into the same
RunRecord the in-process loop produces, so write_run_folder and the metrics work unchanged.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path

from firmware_iface.platform.frame_log import FrameLog
from hil_sim.processes import HilRunError, start_child, wait_ready_file
from autopilot.frame import mission_turn_plans
from hil_sim.run_inproc import AutopilotSetup, RunRecord, load_mission
from hil_sim.scenario import KNOT_M_S, Scenario, ScenarioError, load_scenario
from hil_sim.truth_log import TruthLog
from hil_sim.sensor_presets import nav_param_overrides
from hil_sim.vehicle import load_vehicle

LINKS = ("udp", "pty")
FAULT_SIDES = ("sim", "autopilot", "both")
PTY_BAUD = 115200
STARTUP_TIMEOUT_S = 30.0
# After the simulator stopped, the autopilot gets this long to exit by itself before it is told to.
AUTOPILOT_EXIT_GRACE_S = 3.0
# After the autopilot exited first, the simulator gets this long (it sees the end of the stream, then writes
# truth.csv: tens of thousands of rows, seconds on a loaded machine; a SIGTERM then would lose the run).
SIM_EXIT_GRACE_S = 20.0
POLL_S = 0.01
_DEFAULT_SETUP = AutopilotSetup()    # run_two_process's default (one shared frozen instance)
RESULT_FILES = ("truth.csv", "frames.csv", "sim_stats.json", "autopilot_stats.json", "hil_sim.tlog",
                "hil_processes.json", "hil_run.json", "autopilot_ready.json", "gcs.tlog", "autopilot_hil.tlog")


def _noise_args(noise) -> list[str]:
    if noise is None or noise.is_off:
        return []
    from hil_sim.commands.serve import NOISE_OPTIONS

    args = ["--noise-seed", str(noise.seed)]
    for option, name, scale, _help in NOISE_OPTIONS:
        value = getattr(noise, name)
        if value:
            args += [option, repr(value / scale)]
    return args


def _sensor_args(setup) -> list[str]:
    """--sensors FILE-or-PRESET, --sensor-seed and --withhold-fixes for the simulator (sensor mode)."""
    spec = getattr(setup, "sensors", None)
    if spec is None:
        return []
    from hil_sim.sensor_presets import PRESETS

    if PRESETS.get(spec.name) is spec:
        name = spec.name
    else:
        raise ValueError(f"sensor suite {spec.name!r}: only the presets cross to the simulator process here")
    args = ["--sensors", name, "--sensor-seed", str(setup.sensor_seed)]
    if setup.withhold_fixes_s is not None:
        args += ["--withhold-fixes", f"{setup.withhold_fixes_s[0]!r},{setup.withhold_fixes_s[1]!r}"]
    return args


def _scenario_args(scenario: Scenario, scenario_ref: str) -> list[str]:
    """--scenario REF (+ current overrides) that make the simulator build `scenario` (time limit aside)."""
    try:
        named = load_scenario(scenario_ref)
    except ScenarioError as exc:
        raise ValueError(f"the simulator cannot load scenario {scenario_ref!r}: {exc}") from exc
    args = ["--scenario", scenario_ref]
    if named.vehicle != scenario.vehicle:
        args += ["--vehicle", scenario.vehicle]
    if named.current_speed_m_s != scenario.current_speed_m_s:
        args += ["--current-kn", repr(scenario.current_speed_m_s / KNOT_M_S)]
    if named.current_toward_rad != scenario.current_toward_rad:
        args += ["--current-toward-deg", repr(math.degrees(scenario.current_toward_rad))]
    same = dataclasses.replace(named, time_limit_s=scenario.time_limit_s, current_speed_m_s=scenario.current_speed_m_s,
                               current_toward_rad=scenario.current_toward_rad, vehicle=scenario.vehicle)
    if same != scenario:
        raise ValueError(f"scenario {scenario.name!r} differs from what {scenario_ref!r} loads in more than its "
                         "time limit, current and vehicle: pass scenario_ref, "
                         "the name or .toml path the simulator should load")
    return args


def _clear_results(out_dir: Path) -> None:
    """A run never reads a previous run's files: remove them before starting."""
    for name in RESULT_FILES:
        try:
            (out_dir / name).unlink()
        except FileNotFoundError:
            pass


def run_two_process(scenario: Scenario, setup: AutopilotSetup = _DEFAULT_SETUP, link: str = "udp",
                    out_dir: Path | None = None, realtime: bool = False, *, duration_s: float | None = None,
                    scenario_ref: str | None = None, sim_args: tuple[str, ...] = (),
                    autopilot_args: tuple[str, ...] = (), run_timeout_s: float | None = None,
                    python: str | None = None, gcs: str = "none", fault: str | None = None,
                    fault_side: str = "sim") -> RunRecord:
    """Fly `scenario` with auv-sim and auv-autopilot as child processes over `link` ("udp" | "pty").

    realtime: both sides on the wall clock (the run lasts the simulated time); default lockstep.
    duration_s: simulated time limit (default the scenario's time_limit_s).
    scenario_ref: the name or .toml path the simulator loads (default scenario.name).
    sim_args / autopilot_args: extra command-line options for each child (tests: --mute-at-s ...).
    run_timeout_s: wall-clock limit of the whole run (default: generous, from the mode and duration).
    gcs: the autopilot's --gcs URL; default "none", so a bench run talks to no ground station unless asked
    (a --gcs in autopilot_args wins: it comes later on the command line).
    fault: a --fault spec (docs/faults.md). udp: `--fault` of the process(es) named by fault_side ("sim",
    "autopilot", "both"; each wraps its HIL link both ways, so "both" applies the spec twice per way).
    pty: the spec's byte faults go to the null modem, once per direction whatever fault_side says (one
    cable); delay, jitter and reordering are refused there (ValueError).
    Returns the RunRecord (link_stats filled from both sides); HilRunError if a side failed or timed out.
    """
    if link not in LINKS:
        raise ValueError(f"link must be one of {LINKS}, got {link!r}")
    if fault_side not in FAULT_SIDES:
        raise ValueError(f"fault_side must be one of {FAULT_SIDES}, got {fault_side!r}")
    cable_fault = None
    if fault and link == "pty":
        from firmware_iface.fault_injection import byte_fault
        cable_fault = byte_fault(fault)      # ValueError naming a bad key or a packet-only fault
    elif fault:
        from firmware_iface.fault_injection import FaultSpec
        FaultSpec.parse(fault)               # ValueError naming the bad key before anything starts
    fault_args = ("--fault", fault) if fault and link == "udp" else ()
    duration = scenario.time_limit_s if duration_s is None else float(duration_s)
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration_s must be a positive number of seconds, got {duration_s!r}")
    scenario = dataclasses.replace(scenario, time_limit_s=duration)
    scenario_args = _scenario_args(scenario, scenario_ref or scenario.name)
    from autopilot.gains import GainsError
    try:
        params = setup.params(scenario)   # loads the gains file: a bad one fails here, before either child starts
    except GainsError as exc:
        raise HilRunError(str(exc)) from None
    mission_file = load_mission(scenario)
    out_dir = Path(out_dir) if out_dir is not None else Path(tempfile.mkdtemp(prefix="auv-hil-"))
    out_dir.mkdir(parents=True, exist_ok=True)
    _clear_results(out_dir)
    if run_timeout_s is None:
        run_timeout_s = duration * 1.2 + 60.0 if realtime else duration / 5.0 + 60.0
    python = python or sys.executable
    mode = "--realtime" if realtime else "--lockstep"
    ready_path = out_dir / "autopilot_ready.json"
    children = []
    cable = None
    wall_start = time.perf_counter()
    try:
        if link == "pty":
            from hil_sim.null_modem import NullModem
            cable = NullModem(fault=cable_fault).start()
            autopilot_url = f"{cable.path_b},{PTY_BAUD}"
        else:
            autopilot_url = "udpin:127.0.0.1:0"
        ap_argv = [python, "-m", "autopilot.app.cli", "--link", autopilot_url, "--mission",
                   str(scenario.mission_path), "--gains", setup.gains, "--arith", setup.arith, mode,
                   "--out", str(out_dir), "--ready-file", str(ready_path),
                   "--exit-on-complete", "--exit-when-sim-stops", "--arm-at-start", "--store", "none",
                   "--parent-pid", str(os.getpid()), "--param", f"SPD_CRUISE_M_S={scenario.speed_command_m_s!r}",
                   "--gcs", gcs]
        for name, value in (*nav_param_overrides(getattr(setup, "sensors", None)), *setup.param_overrides):
            ap_argv += ["--param", f"{name}={value!r}"]
        if fault_side in ("autopilot", "both"):
            ap_argv += list(fault_args)
        ap_argv += list(autopilot_args)
        autopilot = start_child("autopilot", ap_argv, out_dir / "autopilot.log")
        children.append(autopilot)
        ready = wait_ready_file(autopilot, ready_path, STARTUP_TIMEOUT_S)
        if link == "pty":
            sim_url = f"{cable.path_a},{PTY_BAUD}"
        else:
            if "local_address" not in ready:
                raise HilRunError(f"the autopilot's ready file {ready_path} names no bound address for its "
                                  f"udpin link: {ready}")
            sim_url = f"udpout:127.0.0.1:{ready['local_address'][1]}"
        sim_argv = [python, "-m", "hil_sim.cli_sim", "--link", sim_url, *scenario_args, mode,
                    "--out", str(out_dir), "--duration-s", repr(duration), "--stop-on-complete",
                    "--parent-pid", str(os.getpid()), *_noise_args(setup.noise), *_sensor_args(setup),
                    *(fault_args if fault_side in ("sim", "both") else ()), *sim_args]
        sim = start_child("simulator", sim_argv, out_dir / "sim.log")
        children.append(sim)
        _write_json(out_dir / "hil_processes.json", {
            "parent_pid": os.getpid(), "link": link, "autopilot": {"pid": autopilot.pid, "argv": ap_argv},
            "simulator": {"pid": sim.pid, "argv": sim_argv}})
        _supervise(autopilot, sim, run_timeout_s)
    finally:
        for child in reversed(children):
            child.stop()
        cable_counters = None
        if cable is not None:
            cable_counters = dataclasses.asdict(cable.counters)
            if cable_fault is not None:
                cable_counters["byte_faults"] = {d: c.as_dict() for d, c in cable_fault.counters.items()}
            cable.stop()
    end_to_end_s = time.perf_counter() - wall_start
    codes = {child.name: child.returncode for child in children}
    _check_exit(autopilot, sim)
    record = _load_record(out_dir, scenario, setup, link, params, mission_file, realtime, cable_counters)
    _write_json(out_dir / "hil_run.json", {
        "link": link, "mode": "realtime" if realtime else "lockstep", "end_to_end_wall_s": round(end_to_end_s, 3),
        "loop_wall_s": record.wall_time_s, "exit_codes": codes,
        "pids": {child.name: child.pid for child in children}})
    return record


def _supervise(autopilot, sim, timeout_s: float) -> None:
    """Wait until both children ended (see the module docstring for who stops whom)."""
    deadline = time.monotonic() + timeout_s
    while True:
        if sim.returncode is not None:
            _wait_or_stop(autopilot, AUTOPILOT_EXIT_GRACE_S)
            return
        if autopilot.returncode is not None:
            if autopilot.returncode != 0:
                sim.stop()       # no point waiting for the lockstep timeout: the autopilot is gone
            else:
                _wait_or_stop(sim, SIM_EXIT_GRACE_S)
            return
        if time.monotonic() > deadline:
            sim.stop()
            autopilot.stop()
            raise HilRunError(f"the two-process run did not end within {timeout_s:g} s of wall time:\n"
                              f"simulator:\n{sim.log_tail()}\nautopilot:\n{autopilot.log_tail()}")
        time.sleep(POLL_S)


def _wait_or_stop(child, grace_s: float) -> None:
    deadline = time.monotonic() + grace_s
    while child.returncode is None and time.monotonic() < deadline:
        time.sleep(POLL_S)
    child.stop()


def _check_exit(autopilot, sim) -> None:
    """HilRunError unless both ended well (an autopilot we stopped after the simulator is fine)."""
    problems = []
    if sim.returncode != 0:
        problems.append(f"the simulator exited with status {sim.returncode}:\n{sim.log_tail()}")
    ap_ok = autopilot.returncode == 0 or (autopilot.terminated_by_us and sim.returncode == 0)
    if not ap_ok:
        problems.append(f"the autopilot exited with status {autopilot.returncode}:\n{autopilot.log_tail()}")
    if problems:
        raise HilRunError("\n".join(problems))


def _read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise HilRunError(f"cannot read {path}: {exc}") from exc


def _write_json(path: Path, data: dict) -> None:
    path.write_text(json.dumps(data, indent=2) + "\n")


def _load_record(out_dir: Path, scenario, setup, link, params, mission_file, realtime, cable_counters) -> RunRecord:
    sim = _read_json(out_dir / "sim_stats.json")
    ap = _read_json(out_dir / "autopilot_stats.json")
    # The parameters the autopilot started with (a ground station may have changed them during the run:
    # autopilot_stats.json's "params" holds the set in force at the end).
    if ap["params_initial"] != params.as_dict():
        changed = sorted(k for k, v in params.as_dict().items() if ap["params_initial"].get(k) != v)
        raise HilRunError(f"the autopilot flew other parameters than this run's: {changed}")
    try:
        truth = TruthLog.from_csv(out_dir / "truth.csv")
        frames = FrameLog.from_csv(out_dir / "frames.csv")
    except (OSError, ValueError) as exc:
        raise HilRunError(f"cannot read the run's logs: {exc}") from exc
    return RunRecord(
        scenario=scenario, setup=setup, link=link,
        waypoints_ned=[wp.as_tuple() for wp in mission_file.mission.waypoints],
        truth=truth, frames=frames, executive_stats=ap["executive"],
        firmware_counts={"failsafe_entries": ap["failsafe"]["entries"], "frames_run": ap["frames_run"],
                         **(ap.get("navigation") or {})},
        plant_clamps=sim["plant_clamps"], sim_time_s=sim["sim_time_s"], wall_time_s=sim["loop_wall_s"],
        mission_complete=bool(ap["mission_complete"]), params=params,
        turn_plans=mission_turn_plans(mission_file.mission, params), vehicle=load_vehicle(scenario.vehicle),
        link_stats=link_stats(sim, ap, realtime, cable_counters),
    )


def link_stats(sim: dict, ap: dict, realtime: bool, cable_counters: dict | None = None) -> dict:
    """metrics.json's link_stats from both processes' statistics: messages each way, bad CRC, dropped
    (sequence gaps seen by the receivers), re-sends and the lockstep / refusal counters."""
    sim_out, ap_out = sim["messages_out"], ap["endpoint"]["msgs_out"]
    sim_in, ap_in = sim["messages_in"], ap["endpoint"]["msgs_in"]
    out = {
        "mode": "realtime" if realtime else "lockstep",
        "messages_to_autopilot": sum(sim_out.values()),
        "messages_to_sim": sum(ap_out.values()),
        "received_by_autopilot": sum(ap_in.values()),
        "received_by_sim": sum(sim_in.values()),
        "bad_crc": sim["bad_crc"] + ap["endpoint"]["bad_crc"],
        "dropped": sim["seq_lost"] + ap["endpoint"]["seq_lost"],
        "resends": sim["counters"]["resends"],
        "stale_answers": sim["counters"]["stale_answers"],
        "duplicates_answered": ap["counters"]["duplicates_answered"],
        "state_refused": ap["state_refused_total"],
        "actuator_refused": sum(sim["actuator_refused"].values()),
        "send_errors": sim["endpoint"]["link"]["send_errors"] + ap["endpoint"]["link"]["send_errors"],
        "sim_to_autopilot": sim_out,
        "autopilot_to_sim": ap_out,
        "round_trip_us": sim["round_trip_us"],
    }
    if cable_counters is not None:
        out["null_modem"] = cable_counters
    faults = {side: stats["link_faults"] for side, stats in (("sim", sim), ("autopilot", ap)) if "link_faults" in stats}
    if faults:
        out["faults_injected"] = faults
    signing = {side: stats["hil_signing"] for side, stats in (("sim", sim), ("autopilot", ap))
               if "hil_signing" in stats}
    if signing:
        out["signing"] = signing
    return out
