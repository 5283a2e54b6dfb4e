"""A pymavlink ground station on `auv-autopilot --gcs udpout:` during a real two-process lockstep run of
the paper mission: what it receives, what it changes, and what the run's own records say happened.

One scripted session (module fixture), then one test per behaviour over its records:
  download -> refused upload -> download -> (waypoint B reached) -> PARAM_SET SPD_CRUISE_M_S 1.8 ->
  PARAM_SET FRAME_PERIOD_MS 400 (refused by the autopilot) -> disarm for 10 frames -> arm -> run to D.
"""
from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from gcs_session import MAV_MODE_FLAG_SAFETY_ARMED, GcsSession, read_tlog
from mav_client import download, mavlink, mavwp, read_param, upload

from autopilot.app.cli import parse_mission_text
from autopilot.mission_file import parse_qgc_wpl
from autopilot.geo import make_origin
from firmware_iface.hil_messages import autopilot_mode_of

HOME = make_origin(36.80, -121.90, 0.0)

pytestmark = pytest.mark.slow

MISSION_FILE = Path(__file__).resolve().parents[2] / "hil_sim" / "scenarios" / "paper.waypoints"
DISARMED_FRAMES = 10
NEW_CRUISE_M_S = 1.8
ARMED_FLAG = 128            # HIL_ACTUATOR_CONTROLS.mode: MAV_MODE_FLAG_SAFETY_ARMED


def _points(loader, tmp: Path):
    path = tmp / "down.waypoints"
    loader.save(str(path))
    return [wp.as_tuple() for wp in parse_mission_text(path.read_text(), HOME).mission.waypoints]


def _terrain_loader(tmp: Path):
    """The paper mission with item 2 in MAV_FRAME_GLOBAL_TERRAIN_ALT: refused as a whole."""
    loader = mavwp.MAVWPLoader(target_system=1, target_component=1)
    loader.load(str(MISSION_FILE))
    loader.wp(2).frame = mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT
    return loader


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    out = tmp_path_factory.mktemp("gcs_lockstep")
    params_file = out / "start.parm"
    params_file.write_text("# test\nGUID_H_KP 0.1\n")     # not the default: the file must be what is flown
    facts: dict = {"out": out, "params_file": params_file}
    # the run's declared setup says the same, so the bench's check of what was flown agrees with the file
    with GcsSession(out, autopilot_args=("--params", str(params_file)),
                    param_overrides=(("GUID_H_KP", 0.1),)) as s:
        facts["heartbeat"] = s.wait_recorded("HEARTBEAT", lambda m: m.get_srcSystem() == 1)
        s.conn.target_system, s.conn.target_component = 1, 1
        facts["download_before"] = _points(download(s.conn), out)
        facts["refused_ack"], _ = upload(s.conn, _terrain_loader(out))
        facts["download_after"] = _points(download(s.conn), out)
        facts["reached_b"] = s.wait_recorded("MISSION_ITEM_REACHED", lambda m: m.seq == 2)
        start = s.mark()
        s.conn.param_set_send("SPD_CRUISE_M_S", NEW_CRUISE_M_S)
        facts["set_answer"] = s.wait_recorded("PARAM_VALUE", lambda m: m.param_id == "SPD_CRUISE_M_S",
                                              timeout_s=5, after=start)
        facts["read_back"] = read_param(s.conn, "SPD_CRUISE_M_S")
        start = s.mark()
        s.conn.param_set_send("FRAME_PERIOD_MS", 400.0)
        facts["period_restored"] = s.wait_recorded(
            "PARAM_VALUE", lambda m: m.param_id == "FRAME_PERIOD_MS" and m.param_value == 500.0, after=start)
        facts["disarm_ack"] = s.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0.0)
        start = s.mark()
        for _ in range(DISARMED_FRAMES):          # one ATTITUDE per lockstep frame
            s.wait_recorded("ATTITUDE", timeout_s=5, after=start)
            start = s.mark()
        facts["arm_ack"] = s.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1.0)
        facts["reached_d"] = s.wait_recorded("MISSION_ITEM_REACHED", lambda m: m.seq == 3, timeout_s=30)
    facts["session"] = s
    facts["texts"] = s.statustexts()
    with open(out / "frames.csv", newline="") as fh:
        facts["frames"] = list(csv.DictReader(fh))
    facts["stats"] = json.loads((out / "autopilot_stats.json").read_text())
    return facts


def test_the_autopilot_appears_as_a_submarine(session):
    beat = session["heartbeat"]
    assert beat is not None
    assert beat.type == mavlink.MAV_TYPE_SUBMARINE


def test_nav_controller_output_carries_each_frames_cross_track_error_d1(session):
    d1 = [float(row["d1_m"]) for row in session["frames"]]
    d2 = [float(row["d2_m"]) for row in session["frames"]]
    received = session["session"].messages("NAV_CONTROLLER_OUTPUT")
    assert len(received) >= 0.9 * len(d1)
    i = 0
    for msg in received:                  # in order, each message one frame's (float32) d1 and d2
        while i < len(d1) and not (abs(msg.xtrack_error - d1[i]) <= 1e-4 * max(1.0, abs(d1[i]))
                                   and abs(msg.alt_error - d2[i]) <= 1e-4 * max(1.0, abs(d2[i]))):
            i += 1
        assert i < len(d1), f"xtrack_error {msg.xtrack_error} / alt_error {msg.alt_error} is no frame's d1 / d2"
        i += 1
    assert max(abs(m.xtrack_error) for m in received) > 20.0     # the start, 30 m off AB, is in it


def test_waypoints_reached_are_announced_once_each_with_mission_current_following(session):
    s = session["session"]
    assert session["reached_d"] is not None, "D (item 3) was never announced within 30 s of the arm"
    assert [m.seq for m in s.messages("MISSION_ITEM_REACHED")] == [1, 2, 3]
    current = [m.seq for m in s.messages("MISSION_CURRENT")]
    assert current == sorted(current)
    assert {1, 2, 3} <= set(current)
    texts = session["texts"]
    for wp in (1, 2, 3):
        assert sum(t.startswith(f"reached waypoint {wp} ") for t in texts) == 1


def test_the_mission_downloads_as_the_mission_file(session):
    expected = [wp.as_tuple() for wp in parse_qgc_wpl(MISSION_FILE.read_text()).mission.waypoints]
    for got in (session["download_before"], session["download_after"]):
        assert len(got) == len(expected)
        for a, b in zip(got, expected):
            assert max(abs(x - y) for x, y in zip(a, b)) < 0.2        # mavwp saves %f degrees


def test_a_refused_upload_leaves_the_mission_in_force(session):
    assert session["refused_ack"] == mavlink.MAV_MISSION_UNSUPPORTED_FRAME
    assert any("mission upload refused" in t for t in session["texts"])
    # flown to the end: B, C and D of the old mission were captured after the refusal
    reached = sorted({int(r["reached_index"]) for r in session["frames"]} - {-1})
    assert reached == [1, 2, 3]
    assert session["stats"]["mission_complete"] is True


def test_a_parameter_set_is_answered_applied_read_back_and_saved(session):
    answer, read = session["set_answer"], session["read_back"]
    assert answer is not None and abs(answer.param_value - NEW_CRUISE_M_S) < 1e-6
    assert read is not None and abs(read.param_value - NEW_CRUISE_M_S) < 1e-6
    assert session["stats"]["params"]["SPD_CRUISE_M_S"] == NEW_CRUISE_M_S
    assert session["stats"]["params_initial"]["SPD_CRUISE_M_S"] == 1.5
    saved = session["params_file"].read_text()
    assert "SPD_CRUISE_M_S   1.8" in saved and "GUID_H_KP        0.1" in saved


def test_the_new_cruise_speed_shows_in_the_frames_propeller_command(session):
    events = session["stats"]["events"]
    t_set_s = [e["sample_t_us"] for e in events if e["event"] == "params_applied"][0] / 1e6
    frames = [(float(r["t_s"]), float(r["rpm_cmd"])) for r in session["frames"]]
    before = sorted(rpm for t, rpm in frames if t_set_s - 60.0 <= t < t_set_s)
    after = sorted(rpm for t, rpm in frames if t > t_set_s + 60.0)
    assert len(before) > 20 and len(after) > 20
    # feedforward 795.8 rpm per m/s: +0.3 m/s is about +240 rpm in steady running
    assert after[len(after) // 2] - before[len(before) // 2] > 150.0


def test_a_frame_period_change_is_refused_while_running_and_the_old_value_restored(session):
    assert session["period_restored"] is not None
    assert any("FRAME_PERIOD_MS cannot change while running" in t for t in session["texts"])
    assert session["stats"]["params"]["FRAME_PERIOD_MS"] == 500


def test_disarm_commands_neutral_planes_and_a_stopped_propeller_until_armed_again(session):
    assert session["disarm_ack"].result == mavlink.MAV_RESULT_ACCEPTED
    assert session["arm_ack"].result == mavlink.MAV_RESULT_ACCEPTED
    answers = [m for m in read_tlog(session["out"] / "autopilot_hil.tlog") if m.get_type() == "HIL_ACTUATOR_CONTROLS"]
    armed = [bool(m.mode & ARMED_FLAG) for m in answers]
    first_off = armed.index(False)
    back_on = armed.index(True, first_off)
    assert back_on - first_off >= DISARMED_FRAMES
    for m in answers[first_off:back_on]:
        assert list(m.controls[:3]) == [0.0, 0.0, 0.0]
    assert answers[first_off - 1].controls[2] > 0.3 and answers[back_on].controls[2] > 0.3
    assert session["stats"]["disarmed_frames"] >= DISARMED_FRAMES
    beats = [m for m in session["session"].messages("HEARTBEAT") if m.get_srcSystem() == 1]
    assert any(not m.base_mode & MAV_MODE_FLAG_SAFETY_ARMED for m in beats)
    assert autopilot_mode_of(beats[-1].custom_mode) == 3          # COMPLETE at the end
    texts = session["texts"]
    assert "disarmed" in texts and "armed" in texts


def test_the_gcs_tlog_reads_back_with_pymavlink_both_directions(session):
    messages = read_tlog(session["out"] / "gcs.tlog")
    kinds = {m.get_type() for m in messages}
    assert {"HEARTBEAT", "NAV_CONTROLLER_OUTPUT", "MISSION_ITEM_REACHED", "STATUSTEXT", "PARAM_VALUE",
            "MISSION_ACK", "COMMAND_ACK"} <= kinds
    assert {"PARAM_SET", "MISSION_COUNT", "COMMAND_LONG"} <= kinds                # what the station sent
    assert len([m for m in messages if m.get_type() == "NAV_CONTROLLER_OUTPUT"]) >= \
        len(session["session"].messages("NAV_CONTROLLER_OUTPUT"))
    dump = subprocess.run([sys.executable, str(Path(sys.executable).parent / "mavlogdump.py"),
                           str(session["out"] / "gcs.tlog")], capture_output=True, text=True, timeout=60)
    assert dump.returncode == 0
    assert "NAV_CONTROLLER_OUTPUT" in dump.stdout and "xtrack_error" in dump.stdout
