"""Safe boot: auv-autopilot refuses a start that could never be armed or that reads a damaged store, boots from
the store without --mission, and keeps --mission first."""
import json
import subprocess
import sys
from pathlib import Path

import pytest
from gcs_helpers import HOME, OTHER, OTHER_POINTS

from autopilot.app import cli
from autopilot.params import ParamSet
from firmware_iface.persistent_store import PersistentStore, StoredState

ROOT = Path(__file__).resolve().parents[2]
MISSION = str(ROOT / "hil_sim" / "scenarios" / "paper.waypoints")


def run_cli(*argv):
    done = subprocess.run([sys.executable, "-m", "autopilot.app.cli", "--link", "udpin:127.0.0.1:0", *argv],
                          capture_output=True, text=True, timeout=60, cwd=ROOT)
    return done.returncode, done.stderr.strip().splitlines()


@pytest.mark.parametrize("argv, text", [
    (("--mission", MISSION, "--gcs", "none", "--store", "none"), "--gcs none without --arm-at-start"),
    (("--gcs", "none", "--arm-at-start", "--store", "none"), "no mission"),
    (("--home", "95,0", "--store", "none"), "--home '95,0'"),
])
def test_a_start_that_could_never_fly_safely_is_one_line_exit_2(argv, text):
    status, err = run_cli(*argv)
    assert status == 2 and len(err) == 1 and text in err[0], err


def test_a_damaged_store_stops_the_boot_with_one_line(tmp_path):
    store = PersistentStore(tmp_path)
    store.save(StoredState(HOME, OTHER, ParamSet.default()))
    doc = json.loads(store.path.read_text())
    doc["body"]["params"]["WP_RADIUS_M"] += 1.0                    # one value changed behind the checksum
    store.path.write_text(json.dumps(doc))
    status, err = run_cli("--store", str(tmp_path), "--gcs", "none", "--arm-at-start")
    assert status == 2 and len(err) == 1 and "checksum" in err[0] and "--store none" in err[0], err


def _setup(*argv):
    return cli.load_setup(cli.build_parser().parse_args(["--link", "x", *argv]))


def test_without_mission_the_store_gives_mission_home_and_parameters(tmp_path):
    PersistentStore(tmp_path).save(StoredState(HOME, OTHER, ParamSet.default().with_values({"WP_RADIUS_M": 12.0})))
    cfg, home, has_mission, store = _setup("--store", str(tmp_path))
    assert has_mission and store.path == tmp_path / "store.json"
    for wp, p in zip(cfg.mission.waypoints, OTHER_POINTS, strict=True):
        assert wp.as_tuple() == pytest.approx(p, abs=0.01)
    assert cfg.params["WP_RADIUS_M"] == 12.0 and home.lat_deg == HOME.lat_deg
    cfg, _, _, _ = _setup("--store", str(tmp_path), "--mission", MISSION, "--param", "WP_RADIUS_M=9")
    assert len(cfg.mission.waypoints) == 4 and cfg.params["WP_RADIUS_M"] == 9.0     # --mission, --param win


def test_without_mission_or_store_the_vehicle_has_no_mission_and_the_default_home(tmp_path):
    _cfg, home, has_mission, store = _setup("--store", "none")
    assert not has_mission and store is None
    assert (home.lat_deg, home.lon_deg, home.alt_m) == cli.DEFAULT_HOME
    _, home, _, _ = _setup("--store", "none", "--home", "10.5,20.25,3")
    assert (home.lat_deg, home.lon_deg, home.alt_m) == (10.5, 20.25, 3.0)


def test_the_store_default_follows_xdg_state_home(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path))
    _, _, has_mission, store = _setup()
    assert store.path == tmp_path / "auv-autopilot" / "store.json" and not has_mission
