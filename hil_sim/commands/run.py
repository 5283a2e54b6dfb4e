"""`auv-hil run`: fly a reference scenario end to end and keep the run folder."""
from __future__ import annotations

import argparse
from pathlib import Path

from hil_sim.cli_dispatch import CommandLineError

LINKS = ("inproc", "udp", "pty")


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="paper", help="scenario name (paper, paper-current) or .toml path")
    parser.add_argument("--link", choices=LINKS, default="inproc",
                        help="inproc: one process; udp / pty: two processes over MAVLink (default inproc)")
    parser.add_argument("--out", type=Path, help="run folder (default runs/SCENARIO-LINK)")
    parser.add_argument("--vehicle", metavar="NAME",
                        help="fly this vehicle (name in hil_sim/vehicles or .toml path) instead of the scenario's; "
                             "the default gains become the shipped design for it (docs/vehicle-file.md)")
    parser.add_argument("--gains", default=None,
                        help="gains file name or path (default: the shipped design for the vehicle, nps_auv_u1p5 for "
                             "the NPS AUV)")
    parser.add_argument("--arith", choices=("float", "fixed"), default="float", help="autopilot arithmetic")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="override an autopilot parameter (repeatable)")
    parser.add_argument("--realtime", action="store_true",
                        help="udp / pty: both processes on the wall clock (default lockstep, as fast as it computes)")
    parser.add_argument("--duration-s", type=float, metavar="S",
                        help="simulated time limit (default: the scenario's time_limit_s)")
    parser.add_argument("--fault", metavar="SPEC",
                        help="udp / pty: inject faults on the HIL link, e.g. loss=0.05,delay-ms=50,jitter-ms=20,"
                             "corrupt=0.01,seed=7 (pty: loss, dup, corrupt per byte on the cable; docs/faults.md)")
    parser.add_argument("--fault-side", choices=("sim", "autopilot", "both"), default="sim",
                        help="udp: which process wraps its link with --fault (default sim; both = twice per way)")
    parser.add_argument("--gcs", default="none", metavar="URL",
                        help="udp / pty: the autopilot's ground-station link, e.g. udpout:127.0.0.1:14550 for "
                             "QGroundControl or MAVProxy (default none)")
    parser.add_argument("--current-kn", type=float, metavar="KN", help="override the scenario's current speed (knots)")
    parser.add_argument("--current-toward-deg", type=float, metavar="DEG",
                        help="override the direction the scenario's current flows toward (degrees)")
    parser.add_argument("--sensors", metavar="PRESET|FILE",
                        help="sensor suite: ideal (the navigation solution, no filter), survey, mems, or a .toml "
                             "file (docs/sensors.md); default: the scenario's [sensors], else ideal")
    parser.add_argument("--sensor-seed", type=int, metavar="N", help="seed of the sensor models (default: the "
                                                                        "scenario's, else 1)")
    parser.add_argument("--withhold-fixes", metavar="START_S,DURATION_S",
                        help="USBL fixes measured in this window are not delivered (dead-reckoning test)")
    parser.add_argument("--json", action="store_true", help="print metrics.json instead of the summary")


def parse_param_overrides(items) -> tuple[tuple[str, float], ...]:
    out = []
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise CommandLineError(f"--param {item!r}: expected NAME=VALUE")
        try:
            number = float(value)
        except ValueError:
            number = value
        out.append((name.strip(), number))
    return tuple(out)


def _with_current(scenario, current_kn, toward_deg):
    """The scenario with --current-kn / --current-toward-deg applied (CommandLineError naming a bad value)."""
    import dataclasses
    import math

    from hil_sim.scenario import KNOT_M_S

    if current_kn is not None:
        if not (math.isfinite(current_kn) and 0 <= current_kn <= 10):
            raise CommandLineError(f"--current-kn {current_kn}: must be from 0 to 10 knots")
        scenario = dataclasses.replace(scenario, current_speed_m_s=current_kn * KNOT_M_S)
    if toward_deg is not None:
        if not math.isfinite(toward_deg):
            raise CommandLineError(f"--current-toward-deg {toward_deg}: must be a finite number of degrees")
        scenario = dataclasses.replace(scenario, current_toward_rad=math.radians(toward_deg))
    return scenario


def sensor_options(args, scenario):
    """(SensorSpec or None, seed, withheld-fix window or None) from the command line and the scenario."""
    from hil_sim.sensor_presets import SensorSpecError, load_sensor_spec

    name = args.sensors if args.sensors is not None else (scenario.sensors or "ideal")
    spec = load_sensor_spec(name)
    seed = args.sensor_seed if args.sensor_seed is not None else scenario.sensor_seed
    withhold = None
    if args.withhold_fixes is not None:
        try:
            start, duration = (float(x) for x in args.withhold_fixes.split(","))
        except ValueError:
            raise SensorSpecError(f"--withhold-fixes {args.withhold_fixes!r}: expected START_S,DURATION_S") from None
        if not (start >= 0 and duration > 0):
            raise SensorSpecError(f"--withhold-fixes {args.withhold_fixes!r}: start >= 0 and duration > 0")
        if spec is None:
            raise SensorSpecError("--withhold-fixes needs a sensor suite (--sensors survey|mems|FILE)")
        withhold = (start, duration)
    return spec, seed, withhold


def check_run_inputs(scenario, gains: str, out: Path) -> None:
    """Load every file the run names (vehicle, mission, gains) and make the run folder before
    anything starts, so that a bad one is a one-line CommandLineError naming it, not a traceback
    half-way through a run or a run whose results cannot be written."""
    from autopilot.gains import GainsError, load_gains
    from autopilot.mission import MissionError
    from autopilot.mission_file import parse_qgc_wpl
    from hil_sim.vehicle import VehicleFileError, load_vehicle

    try:
        load_vehicle(scenario.vehicle)
    except VehicleFileError as exc:
        raise CommandLineError(f"scenario {scenario.name!r}: vehicle {scenario.vehicle!r}: {exc}") from None
    path = scenario.mission_path
    try:
        text = path.read_bytes().decode("utf-8")
        parse_qgc_wpl(text)
    except OSError as exc:
        raise CommandLineError(f"mission file {path}: cannot read it ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise CommandLineError(f"mission file {path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except MissionError as exc:
        raise CommandLineError(f"mission file {path}: {exc}") from None
    try:
        loaded = load_gains(gains)
    except GainsError as exc:
        raise CommandLineError(str(exc)) from None
    check_limits_agree(scenario.vehicle, loaded)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CommandLineError(f"--out {out}: cannot create the run folder ({exc.strerror})") from None


def default_gains_for(vehicle_ref: str) -> str:
    """The shipped gains file designed for this vehicle (autopilot/gains/<vehicle>_u*.toml, meta.vehicle)."""
    from autopilot.gains import available_gains, load_gains
    from hil_sim.vehicle import VehicleFileError, load_vehicle

    try:
        name = load_vehicle(vehicle_ref).name
    except VehicleFileError as exc:
        raise CommandLineError(f"vehicle {vehicle_ref!r}: {exc}") from None
    shipped = [g for g in available_gains() if g.startswith(name + "_u") and load_gains(g).meta.vehicle == name]
    if not shipped:
        raise CommandLineError(f"--vehicle {vehicle_ref}: no shipped gains for {name!r}: design them with "
                               f"`auv-hil design --vehicle {vehicle_ref} --out FILE` and pass --gains FILE")
    return sorted(shipped)[0]


def check_limits_agree(vehicle_ref: str, gains) -> None:
    """One source of actuator limits: the gains file's [limits] must be the vehicle file's (they set the
    autopilot's and the simulator's full scales of the HIL link); CommandLineError naming both otherwise."""
    import math

    from hil_sim.vehicle import load_vehicle

    if gains.limits is None:
        return
    v = load_vehicle(vehicle_ref)
    pairs = (("rudder", gains.limits.rudder_max_deg, math.degrees(v.rudder_max_rad), "deg"),
             ("stern plane", gains.limits.stern_max_deg, math.degrees(v.stern_max_rad), "deg"),
             ("propeller", gains.limits.rpm_max, v.rpm_max, "rpm"))
    for what, g, veh, unit in pairs:
        if abs(g - veh) > 1e-6 * max(1.0, abs(veh)):
            raise CommandLineError(f"gains {gains.origin}: {what} full scale {g:g} {unit} differs from vehicle "
                                   f"{v.name}'s {veh:g} {unit} ({v.source_path}): fly the gains designed for it")


def run(args: argparse.Namespace) -> int:
    import dataclasses
    import json
    import math

    from autopilot.gains import GainsError
    from autopilot.mission import MissionError
    from autopilot.params import ParamError
    from hil_sim.processes import HilRunError
    from hil_sim.run_folder import summary_table, write_run_folder
    from hil_sim.run_inproc import AutopilotSetup
    from hil_sim.scenario import ScenarioError, load_scenario
    from hil_sim.sensor_presets import SensorSpecError

    if args.realtime and args.link == "inproc":
        raise CommandLineError("--realtime needs --link udp or pty (the in-process loop runs in simulated time)")
    if args.fault and args.link == "inproc":
        raise CommandLineError("--fault needs --link udp or pty (the in-process loop has no link)")
    if args.fault:
        from firmware_iface.fault_injection import FaultSpec, byte_fault
        try:
            if args.link == "pty":
                byte_fault(args.fault)        # the cable takes byte faults only
            else:
                FaultSpec.parse(args.fault)
        except ValueError as exc:
            raise CommandLineError(f"--fault: {exc}") from exc
    if args.gcs != "none":
        if args.link == "inproc":
            raise CommandLineError("--gcs needs --link udp or pty (the in-process loop has no ground-station link)")
        from firmware_iface.links import parse_link_url
        try:
            parse_link_url(args.gcs)
        except ValueError as exc:
            raise CommandLineError(f"--gcs: {exc}") from exc
    if args.duration_s is not None and not (math.isfinite(args.duration_s) and args.duration_s > 0):
        raise CommandLineError(f"--duration-s {args.duration_s}: must be a positive number of seconds")
    try:
        scenario = load_scenario(args.scenario)
        if args.vehicle is not None:
            scenario = dataclasses.replace(scenario, vehicle=args.vehicle)
        if args.gains is None:
            args.gains = default_gains_for(scenario.vehicle)
        if args.duration_s is not None:
            scenario = dataclasses.replace(scenario, time_limit_s=args.duration_s)
        scenario = _with_current(scenario, args.current_kn, args.current_toward_deg)
        spec, seed, withhold = sensor_options(args, scenario)
        setup = AutopilotSetup(gains=args.gains, arith=args.arith, param_overrides=parse_param_overrides(args.param),
                               sensors=spec, sensor_seed=seed, withhold_fixes_s=withhold)
        setup.params(scenario)
    except (ScenarioError, ParamError, GainsError, SensorSpecError) as exc:
        raise CommandLineError(str(exc)) from exc
    out = args.out or Path("runs") / (f"{scenario.name}-{args.link}" if args.vehicle is None
                                      else f"{scenario.name}-{scenario.vehicle}-{args.link}")
    check_run_inputs(scenario, args.gains, out)
    try:
        if args.link == "inproc":
            from hil_sim.run_inproc import run_inproc
            record = run_inproc(scenario, setup)
        else:
            from hil_sim.run_hil import run_two_process
            record = run_two_process(scenario, setup, link=args.link, out_dir=out, realtime=args.realtime,
                                     scenario_ref=args.scenario, fault=args.fault, fault_side=args.fault_side,
                                     gcs=args.gcs)
    except (GainsError, MissionError, FileNotFoundError, HilRunError) as exc:
        raise CommandLineError(str(exc)) from exc
    metrics = write_run_folder(record, out)
    if args.json:
        print(json.dumps(metrics, indent=2))
    else:
        print(summary_table(metrics))
        print(f"run folder: {out}")
    return 0 if metrics["all_reached"] else 1
