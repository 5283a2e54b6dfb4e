"""The command lines with bad values, and the broken files they may name, run as real processes.

Every case is (id, program, argv, text that must appear in the error). The broken files are
written when this module is imported (the table needs their paths); all cases then run at once (a
thread pool of subprocesses) the first time a test asks, so the folder stays fast.
"""
from __future__ import annotations

import atexit
import os
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "hil_sim" / "scenarios"
GAINS = ROOT / "autopilot" / "gains" / "nps_auv_u1p5.toml"
VEHICLE = ROOT / "hil_sim" / "vehicles" / "nps_auv.toml"
PROGRAMS = {"auv-hil": "hil_sim.cli_hil", "auv-sim": "hil_sim.cli_sim"}
TIMEOUT_S = 120          # generous: a case that is wrongly accepted would run a whole mission


@dataclass(frozen=True)
class Outcome:
    returncode: int
    stdout: str
    stderr: str


class Files:
    """Broken copies of the shipped files in a temporary folder."""

    def __init__(self) -> None:
        self.dir = Path(tempfile.mkdtemp(prefix="cli-errors-"))
        self.scenario_text = (SCENARIOS / "paper.toml").read_text()
        self.mission_text = (SCENARIOS / "paper.waypoints").read_text()
        self.gains_text = GAINS.read_text()
        self.vehicle_text = VEHICLE.read_text()
        shutil.copy(SCENARIOS / "paper.waypoints", self.dir / "paper.waypoints")

    def write(self, name: str, content) -> str:
        path = self.dir / name
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)
        return str(path)

    def scenario(self, name: str, old: str, new: str) -> str:
        assert old in self.scenario_text, old
        return self.write(name, self.scenario_text.replace(old, new, 1))

    def scenario_with_mission(self, name: str, mission_lines: list[str] | None = None, *, text=None) -> str:
        body = text if text is not None else "\n".join(mission_lines) + "\n"
        self.write(f"{name}.waypoints", body)
        return self.scenario(f"{name}.toml", 'mission = "paper.waypoints"', f'mission = "{name}.waypoints"')

    def mission_lines(self) -> list[str]:
        return self.mission_text.strip().split("\n")

    def gains(self, name: str, old: str, new: str) -> str:
        assert old in self.gains_text, old
        return self.write(name, self.gains_text.replace(old, new, 1))

    def vehicle(self, name: str, old: str, new: str) -> str:
        assert old in self.vehicle_text, old
        return self.write(name, self.vehicle_text.replace(old, new, 1))


def _item(line: str, **changes) -> str:
    names = ["index", "current", "frame", "command", "p1", "p2", "p3", "p4", "lat", "lon", "alt", "autocontinue"]
    fields = line.split("\t")
    for key, value in changes.items():
        fields[names.index(key)] = str(value)
    return "\t".join(fields)


def build_cases(f: Files) -> list[tuple[str, str, list[str], str]]:
    m = f.mission_lines()   # header, home, A, B, C, D
    huge = "1" + "0" * 400
    cases = [
        # --- auv-hil run: options -----------------------------------------------------------------
        ("run-unknown-scenario", "auv-hil", ["run", "--scenario", "nope"], "'nope'"),
        ("run-unknown-param", "auv-hil", ["run", "--param", "FOO=1"], "'FOO'"),
        ("run-param-not-a-number", "auv-hil", ["run", "--param", "WP_RADIUS_M=abc"], "'abc'"),
        ("run-param-out-of-range", "auv-hil", ["run", "--param", "WP_RADIUS_M=1000"], "1000"),
        ("run-param-nan", "auv-hil", ["run", "--param", "WP_RADIUS_M=nan"], "nan"),
        ("run-param-fraction-for-integer", "auv-hil", ["run", "--param", "FS_TIMEOUT_MS=1500.5"], "1500.5"),
        ("run-param-without-value", "auv-hil", ["run", "--param", "WP_RADIUS_M"], "'WP_RADIUS_M'"),
        ("run-duration-not-a-number", "auv-hil", ["run", "--duration-s", "abc"], "'abc'"),
        ("run-duration-negative", "auv-hil", ["run", "--duration-s", "-1"], "-1"),
        ("run-duration-nan", "auv-hil", ["run", "--duration-s", "nan"], "nan"),
        ("run-gcs-bad-url", "auv-hil", ["run", "--link", "udp", "--gcs", "udpout:nowhere"], "--gcs"),
        ("run-gcs-inproc", "auv-hil", ["run", "--gcs", "udpout:127.0.0.1:14550"], "--gcs"),
        ("run-duration-inf", "auv-hil", ["run", "--duration-s", "inf"], "inf"),
        ("run-link-unknown", "auv-hil", ["run", "--link", "tcp"], "'tcp'"),
        ("run-arith-unknown", "auv-hil", ["run", "--arith", "double"], "'double'"),
        ("run-realtime-inproc", "auv-hil", ["run", "--realtime"], "--realtime"),
        ("run-unknown-option", "auv-hil", ["run", "--nope"], "--nope"),
        ("run-out-not-creatable", "auv-hil", ["run", "--out", "/dev/null/run"], "/dev/null/run"),
        ("run-unknown-gains", "auv-hil", ["run", "--gains", "nope"], "'nope'"),
        # --- auv-hil run: broken scenario files -----------------------------------------------------
        ("scenario-missing-key", "auv-hil", ["run", "--scenario", f.scenario("s1.toml", 'name = "paper"\n', "")], "'name'"),
        ("scenario-unknown-key", "auv-hil", ["run", "--scenario", f.scenario("s2.toml", "[home]", "speeed = 1\n[home]")],
         "'speeed'"),
        ("scenario-wrong-type", "auv-hil", ["run", "--scenario", f.scenario("s3.toml", "speed_kn = 0.0", 'speed_kn = "fast"')],
         "'fast'"),
        ("scenario-nan", "auv-hil", ["run", "--scenario", f.scenario("s4.toml", "heading_deg = 0.0", "heading_deg = nan")],
         "nan"),
        ("scenario-huge-int", "auv-hil", ["run", "--scenario", f.scenario("s5.toml", "u_m_s = 1.5", f"u_m_s = {huge}")],
         "'u_m_s'"),
        ("scenario-int-beyond-4300-digits", "auv-hil",
         ["run", "--scenario", f.scenario("s6.toml", "u_m_s = 1.5", "u_m_s = " + "7" * 5000)], "s6.toml"),
        ("scenario-negative-speed", "auv-hil",
         ["run", "--scenario", f.scenario("s7.toml", "speed_command_m_s = 1.5", "speed_command_m_s = -1.5")],
         "'speed_command_m_s' must be positive, got -1.5"),
        ("scenario-not-toml", "auv-hil", ["run", "--scenario", f.write("s8.toml", "name = = paper\n")], "s8.toml"),
        ("scenario-not-utf8", "auv-hil", ["run", "--scenario", f.write("s9.toml", b"\xff\xfe\x00name")], "s9.toml"),
        ("scenario-is-a-directory", "auv-hil", ["run", "--scenario", str(_mkdir(f.dir / "s10.toml"))], "s10.toml"),
        ("scenario-unknown-vehicle", "auv-hil",
         ["run", "--scenario", f.scenario("s11.toml", 'vehicle = "nps_auv"', 'vehicle = "nope"')], "'nope'"),
        ("scenario-missing-mission", "auv-hil",
         ["run", "--scenario", f.scenario("s12.toml", 'mission = "paper.waypoints"', 'mission = "gone.waypoints"')],
         "gone.waypoints"),
        # --- broken mission files (named by a scenario) ----------------------------------------------
        ("mission-nan-altitude", "auv-hil",
         ["run", "--scenario", f.scenario_with_mission("m1", m[:3] + [_item(m[3], alt="nan")] + m[4:])], "'nan'"),
        ("mission-inf-latitude", "auv-hil",
         ["run", "--scenario", f.scenario_with_mission("m2", m[:3] + [_item(m[3], lat="inf")] + m[4:])], "'inf'"),
        ("mission-unsupported-command", "auv-hil",
         ["run", "--scenario", f.scenario_with_mission("m3", m[:3] + [_item(m[3], command=22)] + m[4:])], "command 22"),
        ("mission-terrain-frame", "auv-hil",
         ["run", "--scenario", f.scenario_with_mission("m4", m[:3] + [_item(m[3], frame=10)] + m[4:])], "frame 10"),
        ("mission-duplicate-item", "auv-hil",
         ["run", "--scenario", f.scenario_with_mission("m5", m[:4] + [m[3]] + m[4:])], "item index"),
        ("mission-items-out-of-order", "auv-hil",
         ["run", "--scenario", f.scenario_with_mission("m6", m[:3] + [m[4], m[3]] + m[5:])], "item index"),
        ("mission-zero-length-leg", "auv-hil",
         ["run", "--scenario", f.scenario_with_mission("m7", m[:4] + [_item(m[3], index=3)] + [_item(m[5], index=4)])],
         "length 0.000 m"),
        ("mission-hold-time", "auv-hil",
         ["run", "--scenario", f.scenario_with_mission("m8", m[:3] + [_item(m[3], p1=-5)] + m[4:])],
         "param1 (hold time)"),
        ("mission-latitude-out-of-range", "auv-hil",
         ["run", "--scenario", f.scenario_with_mission("m9", m[:3] + [_item(m[3], lat=95)] + m[4:])], "lat 95"),
        ("mission-wrong-header", "auv-hil",
         ["run", "--scenario", f.scenario_with_mission("m10", ["QGC WPL 100"] + m[1:])], "'QGC WPL 100'"),
        ("mission-empty", "auv-hil", ["run", "--scenario", f.scenario_with_mission("m11", text="")], "empty"),
        ("mission-short-line", "auv-hil",
         ["run", "--scenario", f.scenario_with_mission("m12", m[:3] + ["2\t0\t3\t16"] + m[4:])], "12 fields"),
        ("mission-not-utf8", "auv-hil",
         ["run", "--scenario", f.scenario_with_mission("m13", text=b"QGC WPL 110\n\xff\n")], "m13.waypoints"),
        # --- broken gains files -------------------------------------------------------------------------
        ("gains-missing-key", "auv-hil", ["run", "--gains", f.gains("g1.toml", "eta = 0.48\n", "")], "'heading.eta'"),
        ("gains-nan", "auv-hil", ["run", "--gains", f.gains("g2.toml", "eta = 0.48", "eta = nan")], "'heading.eta'"),
        ("gains-zero-hb-inv", "auv-hil",
         ["run", "--gains", f.gains("g3.toml", "hb_inv = -11.413417752578543", "hb_inv = 0")], "'heading.hb_inv'"),
        ("gains-short-vector", "auv-hil",
         ["run", "--gains", f.gains("g4.toml", "h = [0.7126285890207448, ", "h = [")], "'heading.h'"),
        ("gains-huge-int", "auv-hil", ["run", "--gains", f.gains("g5.toml", "eta = 0.48", f"eta = {huge}")],
         "'heading.eta'"),
        ("gains-not-toml", "auv-hil", ["run", "--gains", f.write("g6.toml", "[meta\n")], "g6.toml"),
        ("gains-not-utf8", "auv-hil", ["run", "--gains", f.write("g7.toml", b"\xff\xfe")], "g7.toml"),
        # --- broken vehicle files (named by a scenario) ----------------------------------------------------
        ("vehicle-huge-inertia", "auv-hil",
         ["run", "--scenario", f.scenario("v1s.toml", 'vehicle = "nps_auv"',
                                          f'vehicle = "{f.vehicle("v1.toml", "Ix = 2038.0", "Ix = 1e308")}"')], "'Ix'"),
        ("vehicle-negative-length", "auv-hil",
         ["run", "--scenario", f.scenario("v2s.toml", 'vehicle = "nps_auv"',
                                          f'vehicle = "{f.vehicle("v2.toml", "length_m = 5.3", "length_m = -5.3")}"')],
         "'length_m'"),
        # --- auv-hil design ---------------------------------------------------------------------------
        ("design-u0-not-a-number", "auv-hil", ["design", "--u0", "abc"], "'abc'"),
        ("design-u0-out-of-range", "auv-hil", ["design", "--u0", "9"], "9"),
        ("design-u0-nan", "auv-hil", ["design", "--u0", "nan"], "nan"),
        ("design-unknown-vehicle", "auv-hil", ["design", "--vehicle", "nope"], "nope"),
        ("design-vehicle-huge-int", "auv-hil",
         ["design", "--vehicle", f.vehicle("v3.toml", "rho_kg_m3 = 1025.0", f"rho_kg_m3 = {huge}")], "'rho_kg_m3'"),
        ("design-vehicle-nan-coefficient", "auv-hil",
         ["design", "--vehicle", f.vehicle("v4.toml", "weight_n = 53400.0", "weight_n = nan")], "'weight_n'"),
        ("design-vehicle-not-toml", "auv-hil", ["design", "--vehicle", f.write("v5.toml", "x = [1,\n")], "v5.toml"),
        ("design-out-not-writable", "auv-hil", ["design", "--out", "/dev/null/gains.toml"], "/dev/null/gains.toml"),
        ("design-out-is-a-directory", "auv-hil", ["design", "--out", str(f.dir)], str(f.dir)),
        # --- auv-sim maneuver --------------------------------------------------------------------------
        ("maneuver-unknown", "auv-sim", ["maneuver", "spin"], "'spin'"),
        ("maneuver-turns-zero", "auv-sim", ["maneuver", "turn", "--rudder-deg", "20", "--turns", "0"], "turns 0.0"),
        ("maneuver-steady-without-rpm", "auv-sim", ["maneuver", "steady"], "--rpm"),
        ("maneuver-rpm-not-a-number", "auv-sim", ["maneuver", "steady", "--rpm", "abc"], "'abc'"),
        ("maneuver-rpm-nan", "auv-sim", ["maneuver", "steady", "--rpm", "nan"], "nan"),
        ("maneuver-negative-current", "auv-sim", ["maneuver", "steady", "--rpm", "1000", "--current-kn", "-1"], "-1"),
        ("maneuver-duration-inf", "auv-sim", ["maneuver", "steady", "--rpm", "1000", "--duration-s", "inf"], "inf"),
        ("maneuver-rudder-beyond-limit", "auv-sim", ["maneuver", "turn", "--rudder-deg", "90"], "90"),
        ("maneuver-zero-speed", "auv-sim", ["maneuver", "turn", "--rudder-deg", "10", "--speed", "0"], "0.0"),
        ("maneuver-too-few-reversals", "auv-sim", ["maneuver", "zigzag", "--reversals", "1"], "1"),
        ("maneuver-reversals-not-an-int", "auv-sim", ["maneuver", "zigzag", "--reversals", "2.5"], "'2.5'"),
        ("maneuver-unknown-vehicle", "auv-sim", ["maneuver", "steady", "--rpm", "1000", "--vehicle", "nope"], "nope"),
        ("maneuver-broken-vehicle", "auv-sim",
         ["maneuver", "steady", "--rpm", "1000", "--vehicle",
          f.vehicle("v6.toml", "[crossflow]", "[crossflow]\nbogus = 1")], "'bogus'"),
    ]
    return cases


def _mkdir(path: Path) -> Path:
    path.mkdir(exist_ok=True)
    return path


def _run(program: str, argv: list[str]) -> Outcome:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-m", PROGRAMS[program], *argv], cwd=ROOT, env=env, capture_output=True,
                          text=True, errors="replace", timeout=TIMEOUT_S, stdin=subprocess.DEVNULL)
    return Outcome(done.returncode, done.stdout, done.stderr)


FILES = Files()
CASES = build_cases(FILES)
atexit.register(lambda: shutil.rmtree(FILES.dir, ignore_errors=True))   # also after a --collect-only


@lru_cache(maxsize=1)
def all_outcomes() -> dict[str, Outcome]:
    """Run every case once, in parallel; {case id: Outcome}."""
    with ThreadPoolExecutor(max_workers=max(2, min(8, (os.cpu_count() or 2) * 2))) as pool:
        futures = {case_id: pool.submit(_run, program, argv) for case_id, program, argv, _ in CASES}
        return {case_id: future.result() for case_id, future in futures.items()}


def remove_files() -> None:
    shutil.rmtree(FILES.dir, ignore_errors=True)
