"""`auv-autopilot`: the firmware process of the HIL bench (docs/hil-interface.md, docs/hil-bench.md).

    auv-autopilot --link udpin:127.0.0.1:14560 [--mission hil_sim/scenarios/paper.waypoints] [--home LAT,LON[,ALT]]
                  [--store DIR|none] [--arm-at-start] [--lockstep | --realtime] [--gains NAME] [--arith float|fixed]
                  [--param NAME=VALUE ...]
                  [--params FILE] [--params-out FILE] [--gcs URL|none]
                  [--out DIR] [--duration-s S] [--exit-on-complete]
                  [--fault SPEC] [--signing-key FILE] [--gcs-signing-key FILE] [--gcs-sysids LIST]

Safe boot: the vehicle boots disarmed and not started (planes neutral, propeller stopped) until a ground
station arms it and starts the mission; `--arm-at-start` boots armed and started (the bench's way: it flies
without a ground station). The mission may come from --mission, else from the store, else from a ground
station later (no mission: arming is refused). The store (--store DIR, default
$XDG_STATE_HOME/auv-autopilot or ~/.local/state/auv-autopilot; `none` disables it;
firmware_iface/persistent_store.py) keeps the last accepted mission, its home and the parameters across
restarts; a corrupt store is refused (exit 2, one line) and never half-loaded. Home: --home, else the
mission file's item 0, else the store's, else 36.80 N 121.90 W at 0 m (docs/ground-station.md §1.1).
A mission file whose item 0 is in a relative frame (a download saved by MAVProxy's `wp save` from this
vehicle, which has no home item) is read as waypoints about that home.

The composition root: parse the command line, load the mission (QGC WPL), parameters (defaults, then the
store's, then --params FILE, then each --param) and gains, open the HIL link and the ground-station link (--gcs,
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
DEFAULT_HOME = (36.80, -121.90, 0.0)        # docs/hil-bench.md: the reference scenarios' home
# The FrameConfig needs a mission to exist; booted without one, the vehicle holds this unflown placeholder:
# no law runs until a mission is taken (arming is refused without a mission).
NO_MISSION_PLACEHOLDER = ((0.0, 0.0, 1.0), (100.0, 0.0, 1.0))


class UsageError(CommandLineError):
    """A bad command-line value or file: printed as one line, exit status 2."""


def build_parser() -> argparse.ArgumentParser:
    p = OneLineArgumentParser(prog=PROG, description="The AUV autopilot firmware as a HIL process.")
    add_link_option(p, "HIL link: udpin:HOST:PORT, udpout:HOST:PORT, tcp:/tcpin:HOST:PORT, DEVICE,BAUD")
    p.add_argument("--mission", type=Path, metavar="FILE",
                   help="mission, QGC WPL 110 file (default: the store's, else none until a ground station "
                        "uploads one)")
    p.add_argument("--home", metavar="LAT,LON[,ALT]",
                   help="home (NED origin) in degrees and metres when no mission file gives it (default: the "
                        "store's, else 36.80,-121.90,0)")
    p.add_argument("--store", metavar="DIR|none",
                   help="keep the last accepted mission and parameters here across restarts (default "
                        "$XDG_STATE_HOME/auv-autopilot or ~/.local/state/auv-autopilot; 'none' disables)")
    p.add_argument("--arm-at-start", action="store_true",
                   help="boot armed with the mission started (the bench); default: boot disarmed, a ground "
                        "station arms and starts")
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


def parse_home(text: str):
    """LAT,LON[,ALT] -> GeoOrigin; UsageError naming the value."""
    from autopilot.geo import make_origin
    parts = [t.strip() for t in text.split(",")]
    try:
        if len(parts) not in (2, 3):
            raise ValueError("expected LAT,LON or LAT,LON,ALT")
        values = [float(t) for t in parts] + ([0.0] if len(parts) == 2 else [])
        return make_origin(*values)
    except ValueError as exc:
        raise UsageError(f"--home {text!r}: {exc}") from None


def parse_mission_text(text: str, home):
    """MissionFile of QGC WPL text. Item 0 in an absolute frame is home (the file's convention); item 0 in
    a relative frame (3, 6: a home-less download saved from this vehicle) makes every item a waypoint about
    `home` (GeoOrigin, required then)."""
    from autopilot.mission import MissionError
    from autopilot.mission_file import parse_qgc_wpl
    lines = [ln for ln in text.splitlines() if ln.strip()]
    fields = lines[1].split() if len(lines) > 1 else []
    if len(fields) == 12 and fields[2] in ("3", "6"):
        if home is None:
            raise MissionError("item 0 is in a relative frame (a file without a home line): give --home")
        rows = [lines[0], "\t".join(["0", "1", "0", "16", "0", "0", "0", "0", f"{home.lat_deg:.10f}",
                                      f"{home.lon_deg:.10f}", f"{home.alt_m:.6f}", "1"])]
        for i, line in enumerate(lines[1:], start=1):
            rows.append("\t".join([str(i)] + line.split()[1:]))
        text = "\n".join(rows) + "\n"
    return parse_qgc_wpl(text)


def open_store(args):
    """PersistentStore for --store (None for 'none')."""
    from firmware_iface.persistent_store import PersistentStore, default_store_dir
    value = getattr(args, "store", None)
    if value is not None and value.strip().lower() == "none":
        return None
    return PersistentStore(Path(value) if value is not None else default_store_dir())


def load_setup(args):
    """(FrameConfig, home GeoOrigin, has_mission, store or None) for the command line; UsageError naming the
    bad option, file, line or store."""
    from autopilot.frame import build_frame_config
    from autopilot.gains import GainsError, load_gains
    from autopilot.mission import Mission, MissionError
    from autopilot.params import ParamError, ParamSet
    from firmware_iface.gcs_param_file import ParamFileError, load_param_file
    from firmware_iface.persistent_store import StoreError

    store = open_store(args)
    try:
        saved = store.load() if store is not None else None
    except StoreError as exc:
        raise UsageError(f"--store: {exc}; move it away (or pass --store none) to boot without it") from exc
    home = parse_home(args.home) if getattr(args, "home", None) else None
    text = None
    if args.mission is not None:
        try:
            text = args.mission.read_text()
        except OSError as exc:
            raise UsageError(f"--mission {args.mission}: {exc.strerror or exc}") from exc
    try:   # the gains file's [params] (the vehicle's limits and propeller) come first; the store, files and options win
        params = ParamSet.default().with_values(dict(load_gains(args.gains).params))
    except (GainsError, ParamError) as exc:
        raise UsageError(str(exc)) from exc
    if saved is not None:
        params = saved.params
    params_file = getattr(args, "params", None)
    if params_file is not None:
        try:
            params = load_param_file(params_file, params)
        except ParamFileError as exc:
            raise UsageError(f"--params {exc}") from exc
    try:
        if text is not None:
            fallback = home or (saved.home if saved is not None else None)
            parsed = parse_mission_text(text, fallback if fallback is not None else _default_home())
            mission, home = parsed.mission, home or parsed.home
        elif saved is not None and saved.mission is not None:
            mission, home = saved.mission, home or saved.home
        else:
            mission = None
            home = home or (saved.home if saved is not None else _default_home())
        for name, value in parse_params(args.param).items():
            params = params.with_value(name, value)
        flown = mission if mission is not None else Mission.from_points(NO_MISSION_PLACEHOLDER)
        return build_frame_config(flown, params, args.gains, arith=args.arith), home, mission is not None, store
    except (MissionError, ParamError, GainsError, ValueError) as exc:
        raise UsageError(str(exc)) from exc


def _default_home():
    from autopilot.geo import make_origin
    return make_origin(*DEFAULT_HOME)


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
        cfg, home, has_mission, store = load_setup(args)
        check_link_options(args)
        if not has_mission and args.gcs.strip().lower() == "none":
            raise UsageError("no mission (--mission, or one in the store) and --gcs none: nothing could ever "
                             "give the vehicle one")
        if not args.arm_at_start and args.gcs.strip().lower() == "none":
            raise UsageError("--gcs none without --arm-at-start: the vehicle boots disarmed and nothing could "
                             "ever arm it")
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
    return _serve(args, cfg, home, link, gcs_link, stop, has_mission, store)


def _open_tlog(out: Path | None, name: str):
    if out is None:
        return None
    from firmware_iface.tlog import TlogWriter
    out.mkdir(parents=True, exist_ok=True)
    return TlogWriter(out / name)


def _gcs_bridge(args, cfg, home, gcs_link, tlog, has_mission=True, store=None):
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
    service = GcsService(endpoint, cfg.params, cfg.mission if has_mission else None, home,
                         armed=args.arm_at_start, mission_started=args.arm_at_start)
    return GcsBridge(service, params_path=args.params_out or args.params, store=store), allow, signing


def _serve(args, cfg, home, link, gcs_link, stop, has_mission=True, store=None) -> int:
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
            gcs, gcs_allow, gcs_signing = _gcs_bridge(args, cfg, home, gcs_link, gcs_tlog, has_mission, store)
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
        logging.getLogger(PROG).info("serving %s in %s (%s), ground station %s, %s, store %s", link.url,
                                     "lockstep" if args.lockstep else "real time",
                                     f"mission of {len(cfg.mission.waypoints)} waypoints" if has_mission
                                     else "no mission yet", gcs_link.url if gcs_link is not None else "none",
                                     "armed at start" if args.arm_at_start else "disarmed until armed",
                                     store.path if store is not None else "none")
        from autopilot.frame import describe_short_legs, legs_within_capture_radius
        short = legs_within_capture_radius(cfg.mission, cfg.params) if has_mission else []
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
