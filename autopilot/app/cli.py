"""`auv-autopilot`: the firmware process of the HIL bench (docs/hil-interface.md, docs/hil-bench.md).

    auv-autopilot --link udpin:127.0.0.1:14560 --mission hil_sim/scenarios/paper.waypoints
                  [--lockstep | --realtime] [--gains NAME] [--arith float|fixed] [--param NAME=VALUE ...]
                  [--params FILE] [--params-out FILE] [--gcs URL|none]
                  [--out DIR] [--duration-s S] [--exit-on-complete]
                  [--fault SPEC] [--signing-key FILE] [--gcs-signing-key FILE] [--gcs-sysids LIST]

The composition root: parse the command line, load the mission (QGC WPL), parameters (defaults, then
--params FILE, then each --param) and gains, open the HIL link and the ground-station link (--gcs,
default udpout:127.0.0.1:14550; a GcsService with the mission file's home, autopilot/app/gcs_link.py),
wire the Firmware into the HIL edge of the chosen mode, run, and write frames.csv, autopilot_stats.json,
gcs.tlog and autopilot_hil.tlog into --out. Parameters a ground station changes are saved to --params-out,
else to --params FILE (every applied change, at once).
Exit status: 0 stopped normally (mission complete, duration, simulator gone after completion), 2 a bad
command line or file (one line names it), 3 an internal error, 128+N stopped by signal N (the files are
written all the same).
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import sys
import time
from pathlib import Path

from firmware_iface.platform.cli_options import (CommandLineError, OneLineArgumentParser, add_clock_mode_options,
                                                 add_link_option, add_process_options, add_run_folder_options,
                                                 check_link_guards)

PROG = "auv-autopilot"
DEFAULT_GCS_URL = "udpout:127.0.0.1:14550"


class UsageError(CommandLineError):
    """A bad command-line value or file: printed as one line, exit status 2."""


def build_parser() -> argparse.ArgumentParser:
    p = OneLineArgumentParser(prog=PROG, description="The AUV autopilot firmware as a HIL process.")
    add_link_option(p, "HIL link: udpin:HOST:PORT, udpout:HOST:PORT, tcp:/tcpin:HOST:PORT, DEVICE,BAUD")
    p.add_argument("--mission", required=True, type=Path, metavar="FILE", help="mission, QGC WPL 110 file")
    p.add_argument("--gains", default="nps_auv_u1p5", help="gains file name or path (default nps_auv_u1p5)")
    p.add_argument("--arith", choices=("float", "fixed"), default="float", help="arithmetic of the laws")
    add_clock_mode_options(p, lockstep_help="frames on the samples' time stamps (default)",
                           realtime_help="2 Hz frames on the wall clock")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="set a parameter (repeatable), e.g. FS_TIMEOUT_MS=1500")
    p.add_argument("--params", type=Path, metavar="FILE",
                   help="parameter file (NAME VALUE lines, MAVProxy's format) loaded at start; ground-station "
                        "changes are saved back to it unless --params-out is given")
    p.add_argument("--params-out", type=Path, metavar="FILE",
                   help="save the parameters here whenever a ground station changes them")
    p.add_argument("--gcs", default=DEFAULT_GCS_URL, metavar="URL",
                   help=f"ground-station link (default {DEFAULT_GCS_URL}, where QGroundControl and MAVProxy "
                        "listen); 'none' disables it")
    add_run_folder_options(p, out_help="write frames.csv, autopilot_stats.json, gcs.tlog, autopilot_hil.tlog here",
                           duration_help="stop after S s: of sample time in lockstep, of wall time after the first "
                                         "frame in real time")
    p.add_argument("--exit-on-complete", action="store_true",
                   help="exit once the last waypoint is captured (the bench's way to end a run)")
    p.add_argument("--exit-when-sim-stops", action="store_true",
                   help="exit once the simulator's HEARTBEAT says it stopped stepping (MAV_STATE_STANDBY)")
    p.add_argument("--ready-file", type=Path, metavar="FILE",
                   help="write {pid, link, local_address} as JSON here once the link is open")
    add_process_options(p)
    p.add_argument("--gcs-signing-key", type=Path, metavar="FILE",
                   help="sign the ground-station link; mission, parameter and command traffic accepted only "
                        "signed (policy gcs, docs/security.md)")
    p.add_argument("--gcs-sysids", metavar="LIST",
                   help="ground-station system ids accepted, e.g. 255,250-254 (others refused and counted)")
    return p


def parse_params(items: list[str]) -> dict:
    """NAME=VALUE strings -> {NAME: number}; UsageError naming the item that is not NAME=NUMBER."""
    out = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise UsageError(f"--param {item!r}: expected NAME=VALUE")
        try:
            value = float(text)
        except ValueError:
            raise UsageError(f"--param {item!r}: {text!r} is not a number") from None
        out[name] = value   # ParamSet makes it an int where the parameter is one, or refuses it
    return out


def load_setup(args):
    """(FrameConfig, home GeoOrigin of the mission file) for the command line; UsageError naming the bad
    option, file or line."""
    from autopilot.frame import build_frame_config
    from autopilot.gains import GainsError, load_gains
    from autopilot.mission import MissionError
    from autopilot.mission_file import parse_qgc_wpl
    from autopilot.params import ParamError, ParamSet
    from firmware_iface.gcs_param_file import ParamFileError, load_param_file

    try:
        text = args.mission.read_text()
    except OSError as exc:
        raise UsageError(f"--mission {args.mission}: {exc.strerror or exc}") from exc
    try:   # the gains file's [params] (the vehicle's limits and propeller) come first; the files and options win
        params = ParamSet.default().with_values(dict(load_gains(args.gains).params))
    except (GainsError, ParamError) as exc:
        raise UsageError(str(exc)) from exc
    params_file = getattr(args, "params", None)
    if params_file is not None:
        try:
            params = load_param_file(params_file, params)
        except ParamFileError as exc:
            raise UsageError(f"--params {exc}") from exc
    try:
        parsed = parse_qgc_wpl(text)
        for name, value in parse_params(args.param).items():
            params = params.with_value(name, value)
        return build_frame_config(parsed.mission, params, args.gains, arith=args.arith), parsed.home
    except (MissionError, ParamError, GainsError, ValueError) as exc:
        raise UsageError(str(exc)) from exc


def check_link_options(args) -> None:
    """UsageError naming a bad --fault spec, key file or --gcs-sysids list before any link is opened."""
    from firmware_iface.frame_filters import SysidAllowList
    from firmware_iface.signing import SigningKeyError, load_key_file

    check_link_guards(args)
    if args.gcs_signing_key is not None:
        try:
            load_key_file(args.gcs_signing_key)
        except (SigningKeyError, OSError) as exc:
            raise UsageError(f"--gcs-signing-key: {exc}") from exc
    if args.gcs_sysids is not None:
        try:
            SysidAllowList.parse(args.gcs_sysids)
        except ValueError as exc:
            raise UsageError(f"--gcs-sysids: {exc}") from exc


def _link_guards(extra: dict, link, hil_signing, gcs_allow, gcs_signing) -> None:
    """The fault, signing and allow-list counters into autopilot_stats.json (read at the end of the run)."""
    if hasattr(link, "fault_stats"):
        extra["link_faults"] = link.fault_stats()
    if hil_signing is not None:
        extra["hil_signing"] = hil_signing.stats()
    if gcs_allow is not None:
        extra["gcs_sysids"] = gcs_allow.stats()
    if gcs_signing is not None:
        extra["gcs_signing"] = gcs_signing.stats()


def _link_scaling(cfg):
    """The HIL link's full scales: the gains file's [limits] (the vehicle's, docs/vehicle-file.md), else the
    contract's defaults (a gains file without [limits])."""
    from firmware_iface.hil_contract import DEFAULT_SCALING, scaling_from_limits

    lim = cfg.gains.limits
    if lim is None:
        return DEFAULT_SCALING
    return scaling_from_limits(lim.rudder_max_deg, lim.stern_max_deg, lim.rpm_max)


def _write_ready_file(path: Path, link) -> None:
    info = {"pid": os.getpid(), "link": link.url}
    address = getattr(link, "local_address", None)
    if address is not None:
        info["local_address"] = list(address)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(info))
    os.replace(tmp, path)   # the reader never sees a half-written file


def _write_outputs(out: Path | None, edge, extra: dict) -> None:
    if out is None or edge is None:
        return
    out.mkdir(parents=True, exist_ok=True)
    edge.frame_log.write_csv(out / "frames.csv")
    stats = edge.stats()
    stats.update(extra)
    (out / "autopilot_stats.json").write_text(json.dumps(stats, indent=2) + "\n")


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO, stream=sys.stderr, format=f"{PROG} %(levelname)s: %(message)s")
    try:
        if args.duration_s is not None and not (args.duration_s > 0 and args.duration_s < 1e7):
            raise UsageError(f"--duration-s {args.duration_s}: must be a positive number of seconds")
        cfg, home = load_setup(args)
        check_link_options(args)
        from firmware_iface.fault_injection import wrap_link
        from firmware_iface.links import LinkOpenError, open_link
        try:
            link = wrap_link(open_link(args.link), args.fault)
        except (ValueError, LinkOpenError) as exc:
            raise UsageError(str(exc)) from exc
        gcs_link = None
        if args.gcs.strip().lower() != "none":
            try:
                gcs_link = open_link(args.gcs)
            except (ValueError, LinkOpenError) as exc:
                link.close()
                raise UsageError(f"--gcs {exc}") from exc
    except CommandLineError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    from firmware_iface.platform.process_control import StopFlag, die_with_parent

    # Only now: a command-line error must not have touched the signal handlers of the caller's process.
    stop = StopFlag().install()
    if args.parent_pid is not None:
        die_with_parent(args.parent_pid)
    return _serve(args, cfg, home, link, gcs_link, stop)


def _open_tlog(out: Path | None, name: str):
    if out is None:
        return None
    from firmware_iface.tlog import TlogWriter
    out.mkdir(parents=True, exist_ok=True)
    return TlogWriter(out / name)


def _gcs_bridge(args, cfg, home, gcs_link, tlog):
    """(GcsBridge, allow-list or None, LinkSigning or None): the GcsService on the --gcs link, with the
    process's parameters, mission and home, behind --gcs-sysids and --gcs-signing-key."""
    from autopilot.app.gcs_link import GcsBridge
    from firmware_iface.codec import MavEndpoint
    from firmware_iface.frame_filters import attach_sysid_allowlist
    from firmware_iface.gcs_service import GcsService
    from firmware_iface.signing import attach_signing
    from firmware_iface.hil_contract import AUTOPILOT_COMPONENT_ID, AUTOPILOT_SYSTEM_ID

    endpoint = MavEndpoint(gcs_link, AUTOPILOT_SYSTEM_ID, AUTOPILOT_COMPONENT_ID,
                           frame_tap=tlog.tap if tlog is not None else None)
    # The allow-list first: a frame from a foreign system id is refused before its signature is checked.
    allow = attach_sysid_allowlist(endpoint, args.gcs_sysids)
    signing = attach_signing(endpoint, args.gcs_signing_key, policy="gcs")
    service = GcsService(endpoint, cfg.params, cfg.mission, home)
    return GcsBridge(service, params_path=args.params_out or args.params), allow, signing


def _serve(args, cfg, home, link, gcs_link, stop) -> int:
    from firmware_iface.codec import MavEndpoint
    from firmware_iface.hil_contract import AUTOPILOT_COMPONENT_ID, AUTOPILOT_SYSTEM_ID
    from firmware_iface.signing import attach_signing

    edge = None
    hil_signing = gcs_allow = gcs_signing = None
    rt_record = None
    tlogs = []
    extra: dict = {"argv": sys.argv[1:], "pid": os.getpid()}
    status = 0
    try:
        hil_tlog = _open_tlog(args.out, "autopilot_hil.tlog")
        tlogs.append(hil_tlog)
        endpoint = MavEndpoint(link, AUTOPILOT_SYSTEM_ID, AUTOPILOT_COMPONENT_ID,
                               frame_tap=hil_tlog.tap if hil_tlog is not None else None)
        hil_signing = attach_signing(endpoint, args.signing_key, policy="strict")
        gcs = None
        if gcs_link is not None:
            gcs_tlog = _open_tlog(args.out, "gcs.tlog")
            tlogs.append(gcs_tlog)
            gcs, gcs_allow, gcs_signing = _gcs_bridge(args, cfg, home, gcs_link, gcs_tlog)
        if args.lockstep:
            from autopilot.app.hil_lockstep import LockstepEdge
            edge = LockstepEdge(endpoint, cfg, now_ns=time.monotonic_ns, perf_ns=time.perf_counter_ns, gcs=gcs,
                                scaling=_link_scaling(cfg))
        else:
            from firmware_iface.platform.clocks import WallClock
            from autopilot.app.hil_realtime import RealtimeEdge
            from firmware_iface.platform.realtime import GcGuard, apply_realtime
            gc_guard = None
            if not args.no_rt:
                rt_record = apply_realtime()
                extra["realtime_settings"] = rt_record.as_dict()
                gc_guard = GcGuard()
            edge = RealtimeEdge(endpoint, cfg, wall=WallClock(), gc_guard=gc_guard, gcs=gcs, scaling=_link_scaling(cfg))
            if gc_guard is not None:
                gc_guard.freeze()
        if args.ready_file is not None:
            _write_ready_file(args.ready_file, link)
        logging.getLogger(PROG).info("serving %s in %s (mission of %d waypoints), ground station %s", link.url,
                                     "lockstep" if args.lockstep else "real time", len(cfg.mission.waypoints),
                                     gcs_link.url if gcs_link is not None else "none")
        from autopilot.frame import describe_short_legs, legs_within_capture_radius
        short = legs_within_capture_radius(cfg.mission, cfg.params)
        if short:
            logging.getLogger(PROG).warning(describe_short_legs(short, cfg.params["WP_RADIUS_M"]))
        from autopilot.frame import mission_warnings
        for text in mission_warnings(cfg.mission, cfg.params):
            logging.getLogger(PROG).warning("mission: %s", text)
        reason = edge.run(stop, duration_s=args.duration_s, exit_on_complete=args.exit_on_complete,
                          exit_when_sim_stops=args.exit_when_sim_stops)
        extra["stop_reason"] = reason
        status = stop.exit_status if reason == "stop_requested" else 0
    except KeyboardInterrupt:
        extra["stop_reason"] = "interrupted"
        status = 130
    except Exception as exc:  # the composition root reports any internal fault, then still writes its files
        logging.getLogger(PROG).exception("internal error: %s", exc)
        extra["stop_reason"] = f"error: {exc!r}"
        status = 3
    finally:
        try:
            _link_guards(extra, link, hil_signing, gcs_allow, gcs_signing)
            _write_outputs(args.out, edge, extra)
        finally:
            if rt_record is not None:
                rt_record.close()
            for tlog in tlogs:
                if tlog is not None:
                    tlog.close()
            link.close()
            if gcs_link is not None:
                gcs_link.close()
    return status


if __name__ == "__main__":
    sys.exit(main())
