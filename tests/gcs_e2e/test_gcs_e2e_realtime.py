"""Real time: the ground station is served while the executive sleeps, so an upload is not paced at one
item per 2 Hz frame, and a new mission restarts the sequencer between frames (a real two-process run of
a few seconds)."""
from __future__ import annotations

import csv
import json
import math
import time

import pytest

from gcs_session import GcsSession
from mav_client import download, mavlink, mavwp, upload

from autopilot.geo import make_origin
from autopilot.mission import Mission
from autopilot.app.cli import parse_mission_text
from autopilot.mission_file import format_qgc_wpl

pytestmark = pytest.mark.slow

HOME = make_origin(36.80, -121.90, 0.0)
EAST_POINTS = ((0.0, 0.0, 5.0), (0.0, 300.0, 10.0), (300.0, 300.0, 10.0))   # first leg toward 090°
RUN_S = 6.0


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    out = tmp_path_factory.mktemp("gcs_realtime")
    path = out / "east.waypoints"
    path.write_text(format_qgc_wpl(Mission.from_points(EAST_POINTS), HOME))
    loader = mavwp.MAVWPLoader(target_system=1, target_component=1)
    loader.load(str(path))
    facts = {"out": out}
    with GcsSession(out, realtime=True, duration_s=RUN_S) as s:
        s.conn.target_system, s.conn.target_component = 1, 1
        facts["first_nav"] = s.wait_recorded("NAV_CONTROLLER_OUTPUT", timeout_s=20)
        t0 = time.monotonic()
        facts["ack"], facts["requests"] = upload(s.conn, loader)
        facts["upload_s"] = time.monotonic() - t0
        down = download(s.conn)
        down.save(str(out / "down.waypoints"))
        mission = parse_mission_text((out / "down.waypoints").read_text(), HOME).mission
        facts["downloaded"] = [wp.as_tuple() for wp in mission.waypoints]
    facts["session"] = s
    with open(out / "frames.csv", newline="") as fh:
        facts["frames"] = list(csv.DictReader(fh))
    facts["stats"] = json.loads((out / "autopilot_stats.json").read_text())
    return facts


def test_an_upload_is_answered_between_frames_not_one_item_per_frame(session):
    assert session["first_nav"] is not None
    assert session["ack"] == mavlink.MAV_MISSION_ACCEPTED
    assert [seq for _kind, seq in session["requests"]] == [0, 1, 2, 3]
    assert session["upload_s"] < 1.2          # paced at one item per 0.5 s frame it would take >= 1.5 s


def test_the_uploaded_mission_downloads_back(session):
    got = session["downloaded"]
    assert len(got) == len(EAST_POINTS)
    for a, b in zip(got, EAST_POINTS):
        assert max(abs(x - y) for x, y in zip(a, b)) < 0.2


def test_a_new_mission_restarts_the_sequencer_on_its_first_leg(session):
    events = [e["event"] for e in session["stats"]["events"]]
    assert "new_mission" in events
    psi0 = [float(r["psi0_rad"]) for r in session["frames"]]
    legs = [int(r["leg_index"]) for r in session["frames"]]
    assert psi0[0] == pytest.approx(0.0, abs=1e-6)                  # the paper's AB runs north
    assert psi0[-1] == pytest.approx(math.pi / 2, abs=1e-4)         # the new first leg runs east
    switch = next(i for i, p in enumerate(psi0) if abs(p) > 1e-3)
    assert all(abs(p - math.pi / 2) < 1e-4 for p in psi0[switch:]) and set(legs[switch:]) == {0}
    assert any(t.startswith("new mission of 3 waypoints") for t in session["session"].statustexts())


def test_telemetry_streams_at_the_services_wall_clock_rates(session):
    s = session["session"]
    nav = s.messages("NAV_CONTROLLER_OUTPUT")
    beats = [m for m in s.messages("HEARTBEAT") if m.get_srcSystem() == 1]
    assert 0.5 * 2 * RUN_S <= len(nav) <= 2 * 2 * RUN_S + 4          # 2 Hz, generous bounds
    assert len(beats) >= RUN_S / 2 and beats[0].type == mavlink.MAV_TYPE_SUBMARINE
    timing = {m.name for m in s.messages("NAMED_VALUE_FLOAT")}
    assert timing, "the executive's timing is in the telemetry"
    assert session["stats"]["executive"]["tasks"]["gcs"]["runs"] >= 2 * RUN_S - 2
