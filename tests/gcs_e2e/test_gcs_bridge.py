"""GcsBridge on a LockstepEdge, in memory and in sample time: what each ground-station change does to the
frames (the same paths the two-process tests drive over UDP, here frame by frame)."""
from __future__ import annotations

import time

import pytest
from gcs_helpers import GCS_ID, HOME, OTHER_POINTS, PAPER, PAPER_POINTS, count_msg, mission_items, nav_sample
from pymavlink.dialects.v20 import common as mavlink

from autopilot.app.gcs_link import GcsBridge
from autopilot.app.hil_lockstep import LockstepEdge
from autopilot.frame import build_frame_config
from autopilot.params import ParamSet
from autopilot.records import NEUTRAL_STOP
from firmware_iface.codec import MavEndpoint
from firmware_iface.gcs_service import GcsService
from firmware_iface.links_memory import memory_pair

FRAME_US = 500_000


class Rig:
    """Edge + bridge + a ground-station endpoint; `frame()` feeds one lockstep sample."""

    def __init__(self, tmp_path=None) -> None:
        hil_ap, self.hil_sim = memory_pair("hil")
        gcs_ap, gcs_station = memory_pair("gcs")
        cfg = build_frame_config(PAPER, ParamSet.default(), "nps_auv_u1p5")
        self.service = GcsService(MavEndpoint(gcs_ap, 1, 1), cfg.params, cfg.mission, HOME)
        self.params_path = None if tmp_path is None else tmp_path / "saved.parm"
        self.bridge = GcsBridge(self.service, params_path=self.params_path)
        self.edge = LockstepEdge(MavEndpoint(hil_ap, 1, 1), cfg, now_ns=time.monotonic_ns,
                                 perf_ns=time.perf_counter_ns, gcs=self.bridge)
        self.gcs = MavEndpoint(gcs_station, *GCS_ID)
        self.t_us = 0
        self.seen: list = []           # every message the station received through send()

    def frame(self, **nav_changes):
        nav = nav_sample(t_us=self.t_us, **nav_changes)
        self.edge.handle_sample(nav, time.monotonic_ns())
        self.t_us += FRAME_US
        return self.edge.firmware.output

    def send(self, msg) -> list:
        self.gcs.send(msg)
        self.frame()
        replies = self.gcs.poll()
        self.seen += replies
        return replies

    def command(self, command: int, p1: float) -> list:
        return self.send(mavlink.MAVLink_command_long_message(1, 1, command, 0, p1, 0, 0, 0, 0, 0, 0))

    def param_set(self, name: str, value: float) -> list:
        return self.send(mavlink.MAVLink_param_set_message(1, 1, name.encode(), value,
                                                           mavlink.MAV_PARAM_TYPE_REAL32))

    def upload(self, items) -> int | None:
        """The mission protocol from the station's side; the MISSION_ACK type."""
        replies = self.send(count_msg(len(items)))
        for _ in range(3 * len(items)):
            for msg in replies:
                if msg.get_type() == "MISSION_ACK":
                    return msg.type
            requests = [m for m in replies if m.get_type() in ("MISSION_REQUEST_INT", "MISSION_REQUEST")]
            replies = self.send(items[requests[-1].seq]) if requests else self.gcs.poll()
        return None


def values(replies, name):
    return [m.param_value for m in replies if m.get_type() == "PARAM_VALUE" and m.param_id == name]


def test_disarmed_frames_command_neutral_and_stop_keep_the_laws_state_and_arming_resumes():
    rig = Rig()
    rig.frame()
    assert rig.frame() != NEUTRAL_STOP
    ran = rig.edge.firmware.frames_run
    rig.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0.0)
    state = rig.edge.firmware.state
    outputs = [rig.frame() for _ in range(3)]
    assert outputs == [NEUTRAL_STOP] * 3
    # +1: the frame of the sample that carried the command ran armed (the link is polled after its answer)
    assert rig.edge.firmware.state == state and rig.edge.firmware.frames_run == ran + 1
    assert rig.edge.mode().name == "STANDBY"
    rig.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1.0)
    assert rig.frame() != NEUTRAL_STOP
    assert rig.edge.firmware.frames_run > ran + 1


def test_a_parameter_set_is_swapped_in_at_the_next_frame_keeping_the_laws_state_and_saved(tmp_path):
    rig = Rig(tmp_path)
    for _ in range(4):
        rig.frame()
    index = rig.edge.firmware.state.frame_index
    rig.param_set("GUID_APP_SPD", 0.0)      # the sample is 20 m off the track: no approach speed, the cruise speed
    replies = rig.param_set("SPD_CRUISE_M_S", 1.25)
    assert values(replies, "SPD_CRUISE_M_S") == [1.25]
    rig.frame()
    assert rig.edge.cfg.params["SPD_CRUISE_M_S"] == 1.25
    assert rig.edge.firmware.last_info.u_com_m_s == 1.25
    assert rig.edge.firmware.state.frame_index > index                 # not restarted
    assert "SPD_CRUISE_M_S   1.25" in rig.params_path.read_text()


def test_a_frame_period_change_is_given_back_with_the_old_value_and_nothing_changes():
    rig = Rig()
    rig.frame()
    cfg = rig.edge.cfg
    replies = rig.param_set("FRAME_PERIOD_MS", 400.0)
    replies += rig.gcs.poll()
    assert values(replies, "FRAME_PERIOD_MS") == [400.0, 500.0]        # accepted by the service, given back
    rig.frame()
    assert rig.edge.cfg is cfg and rig.service.params["FRAME_PERIOD_MS"] == 500


def test_a_new_mission_restarts_the_sequencer_and_the_laws_on_its_first_leg():
    rig = Rig()
    for _ in range(5):
        rig.frame()
    assert rig.upload(mission_items(OTHER_POINTS)) == mavlink.MAV_MISSION_ACCEPTED
    rig.frame()
    info = rig.edge.firmware.last_info
    assert rig.edge.cfg.mission.waypoints[1].as_tuple() == pytest.approx(OTHER_POINTS[1], abs=0.02)
    assert info.leg_index == 0 and info.frame_index == 0              # the laws start from their initial state


def test_a_refused_upload_leaves_the_flown_mission_and_the_laws_untouched():
    rig = Rig()
    for _ in range(3):
        rig.frame()
    cfg = rig.edge.cfg
    bad = mission_items(PAPER_POINTS)
    bad[2].frame = mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT
    assert rig.upload(bad) == mavlink.MAV_MISSION_UNSUPPORTED_FRAME
    rig.frame()
    fw = rig.edge.firmware
    assert rig.edge.cfg is cfg
    assert fw.last_info.frame_index == fw.frames_run - 1 and fw.frames_run > 4    # never restarted


def test_set_current_steers_the_sequencer_and_announces_only_what_is_captured_after():
    rig = Rig()
    rig.frame()
    replies = rig.send(mavlink.MAVLink_mission_set_current_message(1, 1, 2))   # item 2 = end of leg 1
    rig.frame()
    assert rig.edge.firmware.last_info.leg_index == 1
    replies += rig.gcs.poll()
    assert not [m for m in replies if m.get_type() == "MISSION_ITEM_REACHED"]
    # at waypoint C (index 2): captured, announced as item 2
    c = PAPER_POINTS[2]
    rig.frame(north_m=c[0], east_m=c[1], depth_m=c[2])
    reached = [m.seq for m in rig.gcs.poll() if m.get_type() == "MISSION_ITEM_REACHED"]
    assert reached == [2]


def test_a_mission_with_a_leg_inside_the_acceptance_sphere_is_flown_but_the_station_is_warned():
    rig = Rig()
    rig.frame()
    short = [PAPER_POINTS[0], PAPER_POINTS[1], (PAPER_POINTS[1][0] + 30.0, PAPER_POINTS[1][1], PAPER_POINTS[1][2])]
    assert rig.upload(mission_items(short)) == mavlink.MAV_MISSION_ACCEPTED
    rig.send(mavlink.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3))
    texts = [m for m in rig.seen if m.get_type() == "STATUSTEXT"]
    warned = [m for m in texts if m.severity == mavlink.MAV_SEVERITY_WARNING]
    assert warned and "WP_RADIUS_M" in "".join(m.text for m in warned)
    assert rig.bridge.counters["short_leg_warnings"] == 1
    rig.frame()
    assert rig.edge.cfg.mission is not None and len(rig.edge.cfg.mission.waypoints) == 3   # accepted, flown


def test_the_long_legs_of_the_paper_mission_raise_no_warning():
    from autopilot.frame import legs_within_capture_radius
    assert legs_within_capture_radius(PAPER, ParamSet.default()) == []
    assert legs_within_capture_radius(PAPER, ParamSet.default().with_value("WP_RADIUS_M", 100.0)) == []
