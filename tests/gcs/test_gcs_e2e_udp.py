"""End to end over real loopback UDP: a pymavlink ground station (MAVProxy's way: mavwp, mavparm) against
the GcsService on the autopilot's `--gcs udpout:` link. One bad input per bullet of issue 7's Missions and
Parameters lists, each followed by a download proving the mission in force is whole."""
import math

import pytest

from autopilot.app.cli import parse_mission_text
from autopilot.mission_file import format_qgc_wpl
from autopilot.params import PARAM_TABLE, ParamSet
from firmware_iface.gcs_mission import MissionConfig
from firmware_iface.gcs_param_file import format_param_file
from gcs_helpers import HOME, OTHER, OTHER_POINTS, PAPER_POINTS
from mav_client import (ServiceRunner, as_int_item, bound_port, default_answer, download, fetch_params,
                        gcs_connection, mavlink, mavwp, read_param, upload, wait_for)

QUICK = MissionConfig(item_timeout_us=150_000, max_retries=3, download_timeout_us=2_000_000, ack_memory_us=2_000_000)


@pytest.fixture
def link():
    """(ground station connection, running service) over udpout -> the station's udpin, as with
    `mavproxy.py --master=udpin:0.0.0.0:14550` and `auv-autopilot --gcs udpout:127.0.0.1:14550`."""
    conn = gcs_connection("udpin:127.0.0.1:0")
    try:
        with ServiceRunner(f"udpout:127.0.0.1:{bound_port(conn)}", mission_config=QUICK) as runner:
            assert conn.wait_heartbeat(timeout=5) is not None
            yield conn, runner
    finally:
        conn.close()


def loader_from_file(tmp_path, mission, name="m.waypoints"):
    path = tmp_path / name
    path.write_text(format_qgc_wpl(mission, HOME))
    loader = mavwp.MAVWPLoader(target_system=1, target_component=1)
    loader.load(str(path))
    return loader


def assert_mission(loader, tmp_path, points, tol_m):
    """The downloaded items, saved by mavwp as MAVProxy's `wp save` would (item 0 is waypoint A, no home line),
    read back as the points by auv-autopilot's --mission reader."""
    path = tmp_path / "down.waypoints"
    loader.save(str(path))
    got = parse_mission_text(path.read_text(), HOME).mission.waypoints
    assert len(got) == len(points)
    for wp, p in zip(got, points):
        assert max(abs(a - b) for a, b in zip(wp.as_tuple(), p)) < tol_m


def statustexts(conn, timeout_s=1.0):
    """The STATUSTEXTs arriving now, MAVLink 2 chunks joined by their id (as QGC and MAVProxy show them);
    returns once a whole text is in and nothing more follows for 0.1 s."""
    texts, chunked = [], {}
    while True:
        msg = wait_for(conn, "STATUSTEXT", timeout_s)
        if msg is None:
            return " | ".join(texts + ["".join(parts) for parts in chunked.values()])
        if msg.id:
            chunked.setdefault(msg.id, []).append(msg.text)
            complete = len(msg.text) < 50
        else:
            texts.append(msg.text)
            complete = True
        timeout_s = 0.1 if complete else 1.0


# ---- missions ------------------------------------------------------------------------------------
def test_a_qgc_wpl_file_uploads_and_downloads_as_mavproxy_does(link, tmp_path):
    conn, runner = link
    ack, requests = upload(conn, loader_from_file(tmp_path, OTHER))
    assert ack == mavlink.MAV_MISSION_ACCEPTED
    assert requests == [("MISSION_REQUEST_INT", i) for i in range(4)]
    assert_mission(download(conn), tmp_path, OTHER_POINTS, tol_m=0.2)          # mavwp saves %f degrees
    assert_mission(download(conn, use_int=False), tmp_path, OTHER_POINTS, tol_m=1.0)
    missions = runner.wait_taken("missions")
    assert len(missions) == 1
    for wp, p in zip(missions[0].mission.waypoints, OTHER_POINTS):
        assert max(abs(a - b) for a, b in zip(wp.as_tuple(), p)) < 0.02


def test_a_legacy_client_answering_with_mission_item_is_served(link, tmp_path):
    conn, _ = link
    ack, requests = upload(conn, loader_from_file(tmp_path, OTHER), answer=lambda c, r, item: [item])
    assert ack == mavlink.MAV_MISSION_ACCEPTED
    assert {kind for kind, _ in requests[1:]} == {"MISSION_REQUEST"}
    assert_mission(download(conn), tmp_path, OTHER_POINTS, tol_m=1.0)


def _nan_latitude(conn, request, item):
    if item.seq == 2:
        item.x = math.nan
        return [item]                                   # legacy MISSION_ITEM: float degrees can be NaN
    return default_answer(conn, request, item)


def _command_17(conn, request, item):
    if item.seq == 2:
        item.command = mavlink.MAV_CMD_NAV_LOITER_UNLIM
    return default_answer(conn, request, item)


def _terrain_frame(conn, request, item):
    if item.seq == 3:
        item.frame = mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT
    return default_answer(conn, request, item)


def _skip_ahead(conn, request, item):
    if item.seq == 1:
        return [as_int_item(conn._loader.wp(2))]
    return default_answer(conn, request, item)


def _zero_length(conn, request, item):
    if item.seq == 3:                                   # item 3 placed on item 2: a leg of length 0
        same = as_int_item(conn._loader.wp(2))
        same.seq = 3
        return [same]
    return default_answer(conn, request, item)


BAD_MISSIONS = [
    # (issue 7 bullet, how the station misbehaves, expected MISSION_ACK, text in the STATUSTEXT)
    ("non-finite coordinates", _nan_latitude, mavlink.MAV_MISSION_INVALID_PARAM5_X, "latitude nan"),
    ("zero-length legs", _zero_length, mavlink.MAV_MISSION_INVALID, "length 0.000 m"),
    ("unsupported commands", _command_17, mavlink.MAV_MISSION_UNSUPPORTED, "command 17"),
    ("unsupported frames", _terrain_frame, mavlink.MAV_MISSION_UNSUPPORTED_FRAME, "frame 10"),
    ("items out of order", _skip_ahead, mavlink.MAV_MISSION_INVALID_SEQUENCE, "out of sequence"),
]


@pytest.mark.parametrize("bullet, answer, code, text", BAD_MISSIONS, ids=[b[0] for b in BAD_MISSIONS])
def test_a_bad_mission_upload_is_refused_and_the_mission_in_force_survives(link, tmp_path, bullet, answer, code,
                                                                           text):
    conn, runner = link
    conn._loader = loader_from_file(tmp_path, OTHER)
    ack, _ = upload(conn, conn._loader, answer=answer)
    assert ack == code
    assert text in statustexts(conn)
    assert_mission(download(conn), tmp_path, PAPER_POINTS, tol_m=0.2)
    assert runner.taken["missions"] == []


def test_more_items_than_the_limit_get_no_space(link, tmp_path):
    conn, runner = link
    ack, requests = upload(conn, loader_from_file(tmp_path, OTHER), count=200)
    assert ack == mavlink.MAV_MISSION_NO_SPACE and requests == []
    assert_mission(download(conn), tmp_path, PAPER_POINTS, tol_m=0.2)


def test_an_upload_abandoned_half_way_is_re_requested_then_cancelled(link, tmp_path):
    conn, runner = link
    loader = loader_from_file(tmp_path, OTHER)

    def go_silent_after_item_1(c, request, item):
        return default_answer(c, request, item) if item.seq <= 1 else []

    ack, requests = upload(conn, loader, answer=go_silent_after_item_1)
    assert ack == mavlink.MAV_MISSION_OPERATION_CANCELLED
    assert requests.count(("MISSION_REQUEST_INT", 2)) == 1 + QUICK.max_retries     # the request, then re-requests
    assert "timed out" in statustexts(conn)
    assert_mission(download(conn), tmp_path, PAPER_POINTS, tol_m=0.2)
    assert runner.stats()["mission"]["upload_timeouts"] == 1


def test_duplicate_items_are_absorbed_and_the_upload_completes(link, tmp_path):
    conn, runner = link
    ack, requests = upload(conn, loader_from_file(tmp_path, OTHER),
                           answer=lambda c, r, item: default_answer(c, r, item) * 2)
    assert ack == mavlink.MAV_MISSION_ACCEPTED
    assert_mission(download(conn), tmp_path, OTHER_POINTS, tol_m=0.2)
    assert runner.stats()["mission"]["duplicate_items"] >= 3


def test_mission_current_and_set_current_over_the_wire(link):
    conn, runner = link
    current = wait_for(conn, "MISSION_CURRENT")
    assert (current.seq, current.total, current.mission_state) == (1, 4, mavlink.MISSION_STATE_ACTIVE)
    conn.waypoint_set_current_send(3)
    assert wait_for(conn, "MISSION_CURRENT", condition=lambda m: m.seq == 3) is not None
    assert runner.wait_taken("legs") == [2]


# ---- parameters ----------------------------------------------------------------------------------
def test_every_parameter_is_listed_with_index_and_count(link):
    conn, _ = link
    params, by_index = fetch_params(conn)
    assert sorted(by_index) == list(range(len(PARAM_TABLE)))
    for d in PARAM_TABLE:
        assert params[d.name] == pytest.approx(d.default, rel=1e-6)


def test_mavparm_sets_a_value_and_the_autopilot_takes_it(link, capsys):
    conn, runner = link
    params, _ = fetch_params(conn)
    assert params.mavset(conn, "GUID_H_KP", 0.2, retries=3)
    assert read_param(conn, "GUID_H_KP").param_value == pytest.approx(0.2)
    assert params.mavset(conn, "FS_TIMEOUT_MS", 2500, retries=3)       # an integer parameter, sent by value
    msg = read_param(conn, "FS_TIMEOUT_MS")
    assert (msg.param_value, msg.param_type) == (2500.0, mavlink.MAV_PARAM_TYPE_REAL32)
    taken = runner.wait_taken("params", lambda t: bool(t) and t[-1]["FS_TIMEOUT_MS"] == 2500)
    assert taken[-1]["GUID_H_KP"] == 0.2 and taken[-1]["FS_TIMEOUT_MS"] == 2500


def test_a_parameter_file_loads_through_mavproxys_param_load(link, tmp_path, capsys):
    conn, runner = link
    params, _ = fetch_params(conn)
    path = tmp_path / "tuned.parm"
    path.write_text(format_param_file(ParamSet.default().with_values({"WP_RADIUS_M": 22.5, "SPD_KP": 650.0})))
    params.load(str(path), mav=conn)                                 # MAVProxy's `param load FILE`
    assert read_param(conn, "WP_RADIUS_M").param_value == 22.5
    assert read_param(conn, "SPD_KP").param_value == 650.0


BAD_PARAMS = [
    # (issue 7 bullet, name, value, param_type)
    ("wrong types", "GUID_H_KP", 0.2, mavlink.MAV_PARAM_TYPE_UINT8),
    ("out-of-range values", "GUID_H_KP", 5.0, mavlink.MAV_PARAM_TYPE_REAL32),
    ("NaN", "GUID_H_KP", math.nan, mavlink.MAV_PARAM_TYPE_REAL32),
]


@pytest.mark.parametrize("bullet, name, value, ptype", BAD_PARAMS, ids=[b[0] for b in BAD_PARAMS])
def test_a_refused_parameter_set_echoes_the_old_value(link, bullet, name, value, ptype):
    conn, runner = link
    conn.param_set_send(name, value, parm_type=ptype)
    echo = wait_for(conn, "PARAM_VALUE", condition=lambda m: m.param_id == name)
    old = ParamSet.default()[name]
    assert echo.param_value == pytest.approx(old)
    assert "param set refused" in statustexts(conn)
    assert read_param(conn, name).param_value == pytest.approx(old)
    assert runner.taken["params"] == []


def test_an_unknown_parameter_name_gets_a_statustext_and_no_phantom_value(link, capsys):
    conn, runner = link
    params, _ = fetch_params(conn)
    conn.param_set_send("NO_SUCH_PARAM", 1.0)
    assert "unknown parameter 'NO_SUCH_PARAM'" in statustexts(conn)
    assert wait_for(conn, "PARAM_VALUE", 0.5, lambda m: m.param_id == "NO_SUCH_PARAM") is None
    assert runner.stats()["refused"]["params"] == {"unknown_name": 1}


# ---- commands and telemetry ------------------------------------------------------------------------
def test_arm_disarm_and_mission_start_are_acked(link):
    conn, runner = link

    def command(cmd, p1=0.0, p2=0.0):
        conn.mav.command_long_send(conn.target_system, conn.target_component, cmd, 0, p1, p2, 0, 0, 0, 0, 0)
        return wait_for(conn, "COMMAND_ACK", condition=lambda m: m.command == cmd).result

    assert command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0.0) == mavlink.MAV_RESULT_ACCEPTED
    beat = wait_for(conn, "HEARTBEAT", condition=lambda m: not m.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)
    assert beat is not None
    assert command(mavlink.MAV_CMD_MISSION_START) == mavlink.MAV_RESULT_TEMPORARILY_REJECTED
    assert command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1.0) == mavlink.MAV_RESULT_ACCEPTED
    assert command(mavlink.MAV_CMD_MISSION_START) == mavlink.MAV_RESULT_ACCEPTED
    assert command(mavlink.MAV_CMD_DO_SET_SERVO, 1.0) == mavlink.MAV_RESULT_UNSUPPORTED
    assert command(mavlink.MAV_CMD_REQUEST_MESSAGE, float(mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION)) == 0
    version = wait_for(conn, "AUTOPILOT_VERSION")
    assert version.capabilities & mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE


def test_telemetry_reaches_the_ground_station(link):
    conn, _ = link
    seen = {}
    wanted = {"ATTITUDE", "GLOBAL_POSITION_INT", "LOCAL_POSITION_NED", "VFR_HUD", "NAV_CONTROLLER_OUTPUT",
              "SYS_STATUS", "NAMED_VALUE_FLOAT", "HOME_POSITION", "MISSION_CURRENT"}
    while set(seen) != wanted:
        msg = wait_for(conn, sorted(wanted - set(seen)))
        assert msg is not None, f"never received {wanted - set(seen)}"
        seen[msg.get_type()] = msg
    assert seen["GLOBAL_POSITION_INT"].relative_alt == -12000
    assert seen["NAV_CONTROLLER_OUTPUT"].xtrack_error == pytest.approx(20.0)
    assert seen["HOME_POSITION"].latitude == 368_000_000


def test_the_service_also_serves_on_udpin_once_the_station_speaks():
    with ServiceRunner("udpin:127.0.0.1:0", mission_config=QUICK) as runner:
        conn = gcs_connection(f"udpout:127.0.0.1:{runner.link.local_address[1]}")
        try:
            conn.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            assert conn.wait_heartbeat(timeout=5) is not None
            assert read_param(conn, "WP_RADIUS_M").param_value == ParamSet.default()["WP_RADIUS_M"]
        finally:
            conn.close()
    assert runner.service.stats()["gcs_heartbeats"] == {"255/190": 1}
