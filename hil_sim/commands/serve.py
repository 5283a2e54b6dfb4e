"""`auv-sim --link URL ...`: the simulator process of the HIL bench (docs/hil-bench.md).

    auv-sim --link udpout:127.0.0.1:14560 [--lockstep | --realtime] [--scenario paper-current]
            [--current-kn KN --current-toward-deg DEG] [--out DIR] [--duration-s S] [--noise-seed N ...]
            [--fault SPEC] [--signing-key FILE] [--session N]

Exit status: 0 stopped normally (mission complete, duration), 2 a bad command line, file or an
over-budget serial configuration (one line says what to lower), 3 the autopilot was silent in lockstep
(LOCKSTEP_TIMEOUT) or another runtime error, 128+N stopped by signal N. The run folder's files
(truth.csv, sim_stats.json, hil_sim.tlog) are written in every case once the link was open.
"""
from __future__ import annotations

import argparse
import dataclasses
import logging
import math
import sys

from firmware_iface.platform.cli_options import (CommandLineError, OneLineArgumentParser, add_clock_mode_options,
                                                 add_link_option, add_process_options, add_run_folder_options,
                                                 check_link_guards)

PROG = "auv-sim"

# (option, SensorNoise field, scale from the option's unit to SI)
NOISE_OPTIONS = (
    ("--noise-heading-deg", "heading_sigma_rad", math.pi / 180.0, "heading noise, 1 sigma (deg)"),
    ("--noise-attitude-deg", "attitude_sigma_rad", math.pi / 180.0, "roll and pitch noise, 1 sigma (deg)"),
    ("--noise-depth-m", "depth_sigma_m", 1.0, "depth noise, 1 sigma (m)"),
    ("--noise-velocity-m-s", "velocity_sigma_m_s", 1.0, "water-velocity noise, 1 sigma (m/s)"),
    ("--noise-position-m", "position_sigma_m", 1.0, "north/east noise, 1 sigma (m)"),
    ("--noise-rate-deg-s", "rate_sigma_rad_s", math.pi / 180.0, "body-rate noise, 1 sigma (deg/s)"),
    ("--quant-heading-deg", "heading_step_rad", math.pi / 180.0, "heading quantisation step (deg)"),
    ("--quant-depth-m", "depth_step_m", 1.0, "depth quantisation step (m)"),
    ("--quant-velocity-m-s", "velocity_step_m_s", 1.0, "water-velocity quantisation step (m/s)"),
    ("--quant-position-m", "position_step_m", 1.0, "north/east quantisation step (m)"),
)


def build_parser() -> argparse.ArgumentParser:
    p = OneLineArgumentParser(
        prog=PROG, description="The AUV simulator as a HIL process (also: auv-sim maneuver steady|turn|zigzag).")
    add_link_option(p, "HIL link: udpout:HOST:PORT (bench convention), udpin:, tcp:, tcpin:, DEVICE,BAUD")
    add_clock_mode_options(p, lockstep_help="wait for the autopilot's answer at every control frame (default)",
                           realtime_help="step at 100 Hz of wall time, stream state at --state-rate-hz")
    p.add_argument("--scenario", default="paper", help="scenario name (paper, paper-current) or .toml path")
    p.add_argument("--vehicle", metavar="NAME", help="fly this vehicle file instead of the scenario's (name or .toml)")
    p.add_argument("--current-kn", type=float, metavar="KN", help="override the scenario's current speed (knots)")
    p.add_argument("--current-toward-deg", type=float, metavar="DEG",
                   help="override the direction the current flows toward (degrees from north)")
    add_run_folder_options(p, out_help="write truth.csv, sim_stats.json, hil_sim.tlog here",
                           duration_help="simulated seconds to run at most (default: the scenario's time limit)")
    p.add_argument("--state-rate-hz", type=float, default=20.0, help="real time: state stream rate (default 20)")
    p.add_argument("--no-hil-state", action="store_true", help="send ODOMETRY only, no HIL_STATE_QUATERNION")
    p.add_argument("--stop-on-complete", action="store_true",
                   help="stop when the autopilot reports the mission complete (HEARTBEAT custom_mode 3)")
    p.add_argument("--lockstep-resend-ms", type=float, default=200.0, help="re-send after this silence (ms)")
    p.add_argument("--lockstep-timeout-s", type=float, default=10.0, help="give up after this silence (s)")
    p.add_argument("--command-hold-ms", type=float, default=1500.0,
                   help="real time: hold the last command this long without answers (ms)")
    p.add_argument("--noise-seed", type=int, default=0, help="seed of the sensor noise (default 0)")
    for option, _field, _scale, help_text in NOISE_OPTIONS:
        unit = help_text.rsplit("(", 1)[1].rstrip(")").replace("/", "_").upper()
        p.add_argument(option, type=float, default=0.0, metavar=unit, help=help_text + " (default 0: off)")
    p.add_argument("--sensors", metavar="PRESET|FILE",
                   help="send sensor samples (survey, mems, a .toml file; docs/sensors.md) instead of the "
                        "navigation solution (ideal, the default unless the scenario has [sensors])")
    p.add_argument("--sensor-seed", type=int, metavar="N", help="seed of the sensor models (default: the scenario's)")
    p.add_argument("--withhold-fixes", metavar="START_S,DURATION_S",
                   help="USBL fixes measured in this window are not delivered")
    p.add_argument("--mute-at-s", type=float, metavar="S",
                   help="test option: fall silent (send nothing) at this simulated time")
    p.add_argument("--mute-for-s", type=float, default=0.0, metavar="S",
                   help="... for this long: simulated s in real time, wall s in lockstep")
    p.add_argument("--session", type=int, metavar="N", help="session number 0..255 (default random)")
    add_process_options(p)
    return p


def _finite(option: str, value: float | None) -> float | None:
    if value is not None and not math.isfinite(value):
        raise CommandLineError(f"{option} {value}: must be a finite number")
    return value


def build_config(args):
    """The ServerConfig of the command line; CommandLineError naming a bad value."""
    from hil_sim.scenario import KNOT_M_S, ScenarioError, load_scenario
    from hil_sim.sensors import SensorNoise
    from hil_sim.server_config import ServerConfig

    try:
        scenario = load_scenario(args.scenario)
    except ScenarioError as exc:
        raise CommandLineError(str(exc)) from exc
    if args.vehicle is not None:
        scenario = dataclasses.replace(scenario, vehicle=args.vehicle)
    scaling = vehicle_scaling(scenario.vehicle)
    if _finite("--current-kn", args.current_kn) is not None:
        if args.current_kn < 0:
            raise CommandLineError(f"--current-kn {args.current_kn}: must not be negative")
        scenario = dataclasses.replace(scenario, current_speed_m_s=args.current_kn * KNOT_M_S)
    if _finite("--current-toward-deg", args.current_toward_deg) is not None:
        scenario = dataclasses.replace(scenario, current_toward_rad=math.radians(args.current_toward_deg))
    noise_values = {}
    for option, name, scale, _help in NOISE_OPTIONS:
        value = _finite(option, getattr(args, option.lstrip("-").replace("-", "_")))
        noise_values[name] = value * scale
    from hil_sim.commands.run import sensor_options
    from hil_sim.sensor_presets import SensorSpecError

    try:
        spec, sensor_seed, withhold = sensor_options(args, scenario)
    except SensorSpecError as exc:
        raise CommandLineError(str(exc)) from exc
    try:
        noise = SensorNoise(seed=args.noise_seed, **noise_values)
        for option, value in (("--lockstep-resend-ms", args.lockstep_resend_ms),
                              ("--lockstep-timeout-s", args.lockstep_timeout_s),
                              ("--command-hold-ms", args.command_hold_ms)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{option} {value}: must be a positive number")
        return ServerConfig(
            scenario=scenario, lockstep=args.lockstep, duration_s=_finite("--duration-s", args.duration_s),
            state_rate_hz=args.state_rate_hz, send_hil_state=not args.no_hil_state,
            noise=None if noise.is_off else noise,
            resend_us=int(round(args.lockstep_resend_ms * 1000)),
            lockstep_timeout_us=int(round(args.lockstep_timeout_s * 1e6)),
            command_hold_us=int(round(args.command_hold_ms * 1000)),
            stop_on_complete=args.stop_on_complete, mute_at_s=_finite("--mute-at-s", args.mute_at_s),
            mute_for_s=_finite("--mute-for-s", args.mute_for_s), session=args.session, scaling=scaling,
            sensors=spec, sensor_seed=sensor_seed, withhold_fixes_s=withhold)
    except ValueError as exc:
        raise CommandLineError(str(exc)) from exc


def vehicle_scaling(vehicle_ref: str):
    """The HIL link's full scales from the vehicle file's actuator limits; CommandLineError for a bad file."""
    from firmware_iface.hil_contract import scaling_from_limits
    from hil_sim.vehicle import VehicleFileError, load_vehicle

    try:
        v = load_vehicle(vehicle_ref)
    except VehicleFileError as exc:
        raise CommandLineError(f"vehicle {vehicle_ref!r}: {exc}") from None
    return scaling_from_limits(math.degrees(v.rudder_max_rad), math.degrees(v.stern_max_rad), v.rpm_max)


def sensor_mode_streams(spec, frame_rate_hz: float, send_hil_state: bool) -> tuple:
    """The streams of sensor mode (the same in lockstep and real time, docs/hil-interface.md §17.3): the
    suite's samples at its rates (fixes: USBL plus GPS, as at the surface), the boundary marker and
    HIL_STATE_QUATERNION per frame, answers and heartbeats."""
    from firmware_iface.bandwidth import hil_streams
    from firmware_iface.hil_sensors import sensor_streams

    fix_hz = sum(1.0 / period for period in (spec.usbl_period_s, spec.gps_period_s) if period > 0)
    samples = sensor_streams(ahrs_hz=spec.ahrs_rate_hz, dvl_hz=spec.dvl_rate_hz, depth_hz=spec.depth_rate_hz,
                             fix_hz=fix_hz, frame_hz=frame_rate_hz)
    return samples + hil_streams(state_rate_hz=0.0, global_rate_hz=frame_rate_hz if send_hil_state else 0.0,
                                 control_rate_hz=frame_rate_hz)


def check_serial_budget(url: str, config) -> str | None:
    """On a serial URL, refuse (CommandLineError) a stream configuration over the line's budget.
    Returns a one-line note of the budget, or None for a non-serial link."""
    from firmware_iface.bandwidth import BandwidthError, check_budget, hil_streams, lockstep_speed_limit
    from firmware_iface.hil_contract import CONTROL_PERIOD_US
    from firmware_iface.links import parse_link_url

    try:
        spec = parse_link_url(url)
    except ValueError as exc:
        raise CommandLineError(str(exc)) from exc
    if spec.kind not in ("serial", "pyserial_url"):
        return None
    frame_rate = 1e6 / CONTROL_PERIOD_US
    state_rate = frame_rate if config.lockstep else config.state_rate_hz
    if config.sensors is not None:
        streams = sensor_mode_streams(config.sensors, frame_rate, config.send_hil_state)
    else:
        streams = hil_streams(state_rate_hz=state_rate, global_rate_hz=state_rate if config.send_hil_state else 0.0)
    try:
        report = check_budget(streams, spec.baud)
    except BandwidthError as exc:
        raise CommandLineError(str(exc)) from exc
    note = f"serial budget at {spec.baud} baud: busiest direction {report.worst_fraction:.0%} of the line"
    if config.lockstep and config.sensors is None:
        limit = lockstep_speed_limit(spec.baud, with_global_state=config.send_hil_state)
        note += f"; lockstep on a real line of this rate runs at most {limit:.1f}x real time"
    return note


def run(args: argparse.Namespace) -> int:
    logging.basicConfig(level=logging.INFO, stream=sys.stderr, format=f"{PROG} %(levelname)s: %(message)s")
    log = logging.getLogger(PROG)
    config = build_config(args)
    note = check_serial_budget(args.link, config)
    if note:
        log.info(note)
    from firmware_iface.platform.process_control import StopFlag, die_with_parent
    from firmware_iface.codec import MavEndpoint
    from firmware_iface.hil_contract import SIMULATOR_COMPONENT_ID, SIMULATOR_SYSTEM_ID
    from firmware_iface.fault_injection import wrap_link
    from firmware_iface.links import LinkOpenError, open_link
    from hil_sim.server import SimServer
    from hil_sim.server_config import LockstepTimeout
    from firmware_iface.tlog import TlogWriter
    from firmware_iface.signing import attach_signing

    check_link_guards(args)
    try:
        link = wrap_link(open_link(args.link), args.fault)
    except (ValueError, LinkOpenError) as exc:
        raise CommandLineError(str(exc)) from exc
    # Only now: a command-line error must not have touched the signal handlers of the caller's process.
    stop = StopFlag().install()
    if args.parent_pid is not None:
        die_with_parent(args.parent_pid)
    tlog = None
    rt_record = None
    status = 0
    server = None
    signing = None
    try:
        if args.out is not None:
            args.out.mkdir(parents=True, exist_ok=True)
            tlog = TlogWriter(args.out / "hil_sim.tlog")
        endpoint = MavEndpoint(link, SIMULATOR_SYSTEM_ID, SIMULATOR_COMPONENT_ID,
                               frame_tap=tlog.tap if tlog is not None else None)
        signing = attach_signing(endpoint, args.signing_key, policy="strict")
        server = SimServer(config, endpoint, stop=stop)
        if not config.lockstep and not args.no_rt:
            from firmware_iface.platform.realtime import GcGuard, apply_realtime
            rt_record = apply_realtime(priority=70)
            server.extra["realtime_settings"] = rt_record.as_dict()
            GcGuard().freeze()
        log.info("simulating %s on %s in %s (session %d)", config.scenario.name, link.url,
                 "lockstep" if config.lockstep else "real time", server.session)
        reason = server.run()
        log.info("stopped: %s at t = %.2f s (%d steps)", reason, server.plant.t_us / 1e6, server.plant.step_index)
        status = stop.exit_status if reason == "stop_requested" else 0
    except LockstepTimeout as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        status = 3
    except KeyboardInterrupt:
        status = 130
    except Exception as exc:  # the composition root reports any runtime fault, then still writes its files
        log.exception("runtime error: %s", exc)
        status = 3
    finally:
        try:
            if server is not None and args.out is not None:
                if hasattr(link, "fault_stats"):
                    server.extra["link_faults"] = link.fault_stats()
                if signing is not None:
                    server.extra["hil_signing"] = signing.stats()
                server.write_outputs(args.out)
        finally:
            if tlog is not None:
                tlog.close()
            if rt_record is not None:
                rt_record.close()
            link.close()
    return status
