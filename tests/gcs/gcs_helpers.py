"""Shared doubles for the ground-station tests: the reference mission, wire items, real decoded messages,
and an in-memory bench (service + a ground-station endpoint + a fake clock)."""
from __future__ import annotations

from dataclasses import dataclass, replace

from pymavlink.dialects.v20 import common as mavlink

from autopilot.frame import FrameInfo
from autopilot.geo import make_origin, ned_to_geodetic
from autopilot.mission import Mission
from autopilot.params import ParamSet
from autopilot.records import ActuatorCommand, NavInput
from firmware_iface.codec import MavEndpoint
from firmware_iface.gcs_common import TextNote
from firmware_iface.gcs_mission import MissionConfig
from firmware_iface.gcs_service import GcsService
from firmware_iface.links_memory import memory_pair

HOME = make_origin(36.80, -121.90, 0.0)
PAPER_POINTS = ((0.0, 0.0, 5.0), (300.0, 0.0, 30.0), (300.0, 300.0, 40.0), (600.0, 300.0, 40.0))
PAPER = Mission.from_points(PAPER_POINTS)
OTHER_POINTS = ((0.0, 0.0, 10.0), (200.0, 0.0, 10.0), (200.0, 200.0, 20.0))
OTHER = Mission.from_points(OTHER_POINTS)
GCS_ID = (255, 190)
ME = (1, 1)
FAST = MissionConfig(item_timeout_us=100_000, max_retries=3, download_timeout_us=500_000, ack_memory_us=500_000)


class _NullFile:
    def write(self, data: bytes) -> None:
        pass


_PACKERS: dict = {}


def decoded(msg, src: tuple = GCS_ID):
    """`msg` packed by `src` and decoded again: a message exactly as a receiver gets it."""
    mav = _PACKERS.get(src)
    if mav is None:
        mav = _PACKERS[src] = mavlink.MAVLink(_NullFile(), srcSystem=src[0], srcComponent=src[1])
    return mavlink.MAVLink(_NullFile()).decode(bytearray(msg.pack(mav)))


def waypoint_item(seq: int, point: tuple, *, frame: int = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                  command: int = mavlink.MAV_CMD_NAV_WAYPOINT, param1: float = 0.0, autocontinue: int = 1,
                  target: tuple = ME, mission_type: int = 0, legacy: bool = False, **overrides):
    """MISSION_ITEM_INT (or legacy MISSION_ITEM) for an NED point about HOME, frame relative unless told."""
    lat, lon, alt = ned_to_geodetic(HOME, *point)
    z = alt - HOME.alt_m if frame in (3, 6) else alt
    fields = dict(target_system=target[0], target_component=target[1], seq=seq, frame=frame, command=command,
                  current=0, autocontinue=autocontinue, param1=param1, param2=0.0, param3=0.0, param4=float("nan"),
                  x=lat if legacy else round(lat * 1e7), y=lon if legacy else round(lon * 1e7), z=z,
                  mission_type=mission_type)
    fields.update(overrides)
    cls = mavlink.MAVLink_mission_item_message if legacy else mavlink.MAVLink_mission_item_int_message
    return cls(**fields)


def home_item(legacy: bool = False, **overrides):
    """Item 0 as QGC and MAVProxy send it: home in frame 0, altitude on the datum."""
    return waypoint_item(0, (0.0, 0.0, 0.0), frame=mavlink.MAV_FRAME_GLOBAL, legacy=legacy, **overrides)


def mission_items(points, legacy: bool = False) -> list:
    """Home + one item per point, as a ground station uploads them."""
    return [home_item(legacy)] + [waypoint_item(i, p, legacy=legacy) for i, p in enumerate(points, start=1)]


def count_msg(count: int, mission_type: int = 0, target: tuple = ME):
    return mavlink.MAVLink_mission_count_message(target_system=target[0], target_component=target[1], count=count,
                                                 mission_type=mission_type)


def ack_msg(code: int, target: tuple = ME):
    return mavlink.MAVLink_mission_ack_message(target_system=target[0], target_component=target[1], type=code,
                                               mission_type=0)


def messages(out: list) -> list:
    return [x for x in out if not isinstance(x, TextNote)]


def notes(out: list) -> list:
    return [x for x in out if isinstance(x, TextNote)]


def types(out: list) -> list:
    return [x.get_type() for x in messages(out)]


def nav_sample(t_us: int = 1_000_000, **changes) -> NavInput:
    base = NavInput(t_us=t_us, north_m=100.0, east_m=20.0, depth_m=12.0, roll_rad=0.02, pitch_rad=-0.05,
                    heading_rad=0.3, u_m_s=1.5, v_m_s=0.1, w_m_s=0.05, p_rad_s=0.001, q_rad_s=-0.002, r_rad_s=0.01)
    return replace(base, **changes)


def frame_info(t_us: int = 1_000_000, **changes) -> FrameInfo:
    base = FrameInfo(t_us=t_us, frame_index=2, arith="float", leg_index=0, d1_m=20.0, d2_m=-1.5, along_m=100.0,
                     psi0_rad=0.0, theta0_rad=-0.08, psi_corr_rad=0.5, theta_corr_rad=0.02, psi_com_rad=-0.5,
                     theta_com_rad=-0.1, psi_crab_rad=0.0, current_n_m_s=0.0, current_e_m_s=0.0,
                     sigma_heading=0.0, sigma_pitch=0.0, theta_i_rad_s=0.0, u_com_m_s=1.5,
                     guid_h_mode="P", guid_v_mode="PID", psi_corr_saturated=False, theta_corr_saturated=False,
                     rudder_saturated=False, stern_saturated=False, rpm_saturated=False, reached_index=-1,
                     mission_complete=False, sat_events=0, sat_events_total=0)
    return replace(base, **changes)


COMMAND = ActuatorCommand(rudder_rad=0.05, stern_plane_rad=-0.02, propeller_rpm=750.0)
TIMING = {"frames": 40, "overruns": 1, "skips": 0, "period_us": 500_000.0,
          "jitter_us": {"p50": 12.0, "p99": 80.0, "max": 150.0}, "frame_us": {"p50": 200.0, "p99": 400.0, "max": 900.0}}


@dataclass
class Bench:
    """A GcsService on one end of an in-memory link, a ground-station endpoint on the other, a fake clock."""

    service: GcsService
    gcs: MavEndpoint
    now_us: int = 0

    @classmethod
    def make(cls, mission: Mission | None = PAPER, params: ParamSet | None = None, **kwargs) -> Bench:
        a, b = memory_pair("gcs")
        service = GcsService(MavEndpoint(a, *ME), ParamSet.default() if params is None else params, mission, HOME,
                             **kwargs)
        bench = cls(service=service, gcs=MavEndpoint(b, *GCS_ID))
        bench.step()
        bench.gcs.poll()            # drop the first housekeeping burst
        return bench

    def step(self, dt_us: int = 1_000) -> list:
        """Advance the clock, poll the service, return what the ground station received."""
        self.now_us += dt_us
        self.service.poll(self.now_us)
        return self.gcs.poll()

    def exchange(self, msg, dt_us: int = 1_000) -> list:
        """Send one message from the ground station, poll, return the replies (housekeeping removed)."""
        self.gcs.send(msg)
        return [m for m in self.step(dt_us) if m.get_type() not in HOUSEKEEPING]


HOUSEKEEPING = frozenset(("HEARTBEAT", "SYS_STATUS", "HOME_POSITION", "EXTENDED_SYS_STATE"))
