"""One numbering for a generic autopilot: uploads with or without a home item 0 give the same mission, and a
download serves it from item 0 (what QGroundControl and MAVSDK expect; MAVProxy saves it verbatim)."""
import pytest
from gcs_helpers import (
    FAST,
    HOME,
    OTHER,
    OTHER_POINTS,
    PAPER,
    count_msg,
    decoded,
    home_item,
    messages,
    notes,
    waypoint_item,
)
from pymavlink.dialects.v20 import common as mavlink

from autopilot.app.cli import parse_mission_text
from autopilot.mission_file import format_qgc_wpl
from firmware_iface.gcs_mission import MissionProtocol

A = mavlink


def machine():
    return MissionProtocol(HOME, PAPER, system_id=1, component_id=1, config=FAST)


def upload(proto, items):
    out = proto.handle(decoded(count_msg(len(items))), 0)
    log = list(out)
    for item in items:
        out = proto.handle(decoded(item), 0)
        log += out
    return log


def points_close(mission, points, tol_m=0.02):
    return len(mission.waypoints) == len(points) and all(
        max(abs(a - b) for a, b in zip(wp.as_tuple(), p)) < tol_m for wp, p in zip(mission.waypoints, points))


@pytest.mark.parametrize("case, items, text", [
    ("generic: the first waypoint at item 0 (QGC, MAVSDK)",
     [waypoint_item(i, p) for i, p in enumerate(OTHER_POINTS)], "items 0..2"),
    ("generic, legacy frame 3",
     [waypoint_item(i, p, frame=A.MAV_FRAME_GLOBAL_RELATIVE_ALT) for i, p in enumerate(OTHER_POINTS)], "items 0..2"),
    ("ArduPilot style: home at item 0 in frame 0 (a QGC WPL file through MAVProxy)",
     [home_item()] + [waypoint_item(i, p) for i, p in enumerate(OTHER_POINTS, start=1)], "item 0 taken as home"),
    ("home in frame 5", [waypoint_item(0, (0.0, 0.0, 0.0), frame=A.MAV_FRAME_GLOBAL_INT)]
     + [waypoint_item(i, p) for i, p in enumerate(OTHER_POINTS, start=1)], "item 0 taken as home"),
])
def test_both_numberings_upload_the_same_mission(case, items, text):
    proto = machine()
    out = upload(proto, items)
    assert [m.type for m in messages(out) if m.get_type() == "MISSION_ACK"] == [A.MAV_MISSION_ACCEPTED]
    assert points_close(proto.take_update().mission, OTHER_POINTS)
    assert any(text in n.text for n in notes(out))


def test_a_fault_names_the_item_in_the_uploads_own_numbering():
    for items, bad in (([waypoint_item(0, (0, 0, 10)), waypoint_item(1, (0, 0, 10))], "item 0 -> 1"),
                       ([home_item(), waypoint_item(1, (0, 0, 10)), waypoint_item(2, (0, 0, 10))], "item 1 -> 2")):
        out = upload(machine(), items)
        assert [m.type for m in messages(out) if m.get_type() == "MISSION_ACK"] == [A.MAV_MISSION_INVALID]
        assert any(bad in n.text for n in notes(out)), [n.text for n in notes(out)]


def test_the_download_mavproxy_saves_reads_back_as_the_same_mission_at_start_up():
    text = format_qgc_wpl(OTHER, HOME)                   # the file with its home line
    lines = text.splitlines()
    homeless = "\n".join([lines[0]] + ["\t".join([str(i)] + ln.split("\t")[1:]) for i, ln in enumerate(lines[2:])])
    assert points_close(parse_mission_text(text, None).mission, OTHER_POINTS)
    assert points_close(parse_mission_text(homeless, HOME).mission, OTHER_POINTS)
    with pytest.raises(ValueError, match="relative frame"):
        parse_mission_text(homeless, None)
