"""The real MAVSDK (pip package `mavsdk`, its C++ core loaded in process) against the real two-process vehicle in
real time, booted as off the bench: no --mission, disarmed, a store. One session walks the operations a MAVSDK
application uses, in order; a restart at the end shows the store: the mission is still there, disarmed."""
import json
import math
import time

import pytest
from vehicle import Vehicle, free_udp_port

from autopilot.params import PARAM_TABLE

mavsdk = pytest.importorskip("mavsdk", reason="MAVSDK is not installed (pip install -e '.[gcs-clients]')")
from mavsdk import ComponentType, Configuration, Mavsdk
from mavsdk.plugins.action import Action
from mavsdk.plugins.mission import Mission, MissionItem, MissionPlan
from mavsdk.plugins.mission_raw import MissionRaw
from mavsdk.plugins.param import Param, ParamResult
from mavsdk.plugins.telemetry import FlightMode, Telemetry

pytestmark = pytest.mark.slow

# A, B, C of the paper's mission (hil_sim/scenarios/paper.waypoints): lat, lon, altitude relative to home.
PLAN = ((36.8, -121.9, -5.0), (36.8027033, -121.9, -30.0), (36.8027033, -121.8966384, -40.0))
# The paper's mission as QGroundControl's Plan file holds it for a generic vehicle: home apart (plannedHome),
# items from seq 0 in frame 3 with depth as negative altitude.
QGC_PLAN = {"fileType": "Plan", "version": 1, "groundStation": "QGroundControl",
            "geoFence": {"circles": [], "polygons": [], "version": 2}, "rallyPoints": {"points": [], "version": 2},
            "mission": {"version": 2, "firmwareType": 0, "vehicleType": 12, "cruiseSpeed": 1.5, "hoverSpeed": 1.5,
                        "plannedHomePosition": [36.8, -121.9, 0.0],
                        "items": [{"type": "SimpleItem", "autoContinue": True, "command": 16, "doJumpId": i + 1,
                                   "frame": 3, "params": [0, 0, 0, None, lat, lon, alt]}
                                  for i, (lat, lon, alt) in enumerate(
                                      ((36.8, -121.9, -5.0), (36.8027033, -121.9, -30.0),
                                       (36.8027033, -121.8966384, -40.0), (36.8054067, -121.8966384, -40.0)))]}}
SETTLE_S = 5.0          # a telemetry change must show within this (a 1 Hz heartbeat on a loaded machine)


def wait_until(read, want, timeout_s=SETTLE_S):
    """Poll `read()` until it returns `want`; the last value read."""
    deadline = time.monotonic() + timeout_s
    value = read()
    while value != want and time.monotonic() < deadline:
        time.sleep(0.1)
        value = read()
    return value


def refused(call) -> tuple:
    """(ParamResult, seconds) of a call that must raise a ParamError."""
    t0 = time.monotonic()
    with pytest.raises(mavsdk.MavsdkError) as err:
        call()
    return err.value.result, time.monotonic() - t0


def connect(port: int):
    sdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    sdk.add_any_connection(f"udpin://127.0.0.1:{port}")
    system = sdk.first_autopilot(15.0)
    assert system is not None, "MAVSDK saw no autopilot"
    return sdk, system


def test_mavsdk_session_parameters_mission_modes_in_air_and_a_restart(tmp_path):
    port = free_udp_port()
    with Vehicle(tmp_path, port, ("--store", str(tmp_path / "store"))) as vehicle:
        sdk, system = connect(port)
        param, telemetry, action = Param(system), Telemetry(system), Action(system)
        mission, raw = Mission(system), MissionRaw(system)

        # boots safe: disarmed, standing by (PX4's AUTO/READY), at rest
        assert wait_until(telemetry.flight_mode, FlightMode.READY) == FlightMode.READY
        assert not telemetry.armed() and not telemetry.in_air()

        # parameters: every one listed; integers read and set right through the float API (REAL32 on the wire)
        everything = param.get_all_params()
        assert len(everything.float_params) == len(PARAM_TABLE) and not everything.int_params
        assert param.get_param_float("FRAME_PERIOD_MS") == 500.0
        param.set_param_float("FS_TIMEOUT_MS", 2500.0)
        assert param.get_param_float("FS_TIMEOUT_MS") == 2500.0
        assert refused(lambda: param.get_param_int("FRAME_PERIOD_MS"))[0] == ParamResult.WRONG_TYPE
        result, took_s = refused(lambda: param.set_param_float("GUID_H_KP", 7.0))     # outside [0, 2]
        assert result == ParamResult.VALUE_OUT_OF_RANGE and took_s < 3.0             # an answer, not a timeout
        assert refused(lambda: param.set_param_float("SMC_FUNC", 1.5))[0] == ParamResult.VALUE_OUT_OF_RANGE
        assert refused(lambda: param.set_param_float("NO_SUCH", 1.0))[0] == ParamResult.DOES_NOT_EXIST
        assert param.get_param_float("GUID_H_KP") == pytest.approx(0.12)

        # arming without a mission is refused; clearing no mission is fine; the mission plugins round-trip
        with pytest.raises(mavsdk.MavsdkError):
            action.arm()
        mission.clear_mission()
        mission.upload_mission(MissionPlan([MissionItem(latitude_deg=la, longitude_deg=lo, relative_altitude_m=alt,
                                                        is_fly_through=True) for la, lo, alt in PLAN]))
        got = mission.download_mission().mission_items
        assert [(i.latitude_deg, i.longitude_deg, i.relative_altitude_m) for i in got] == \
            [pytest.approx(p, abs=1e-6) for p in PLAN]
        mission.set_current_mission_item(1)
        progress = mission.mission_progress()
        assert (progress.current, progress.total) == (1, 3)
        items = raw.download_mission()
        assert [(i.seq, i.frame, i.command) for i in items] == [(0, 6, 16), (1, 6, 16), (2, 6, 16)]
        plan = raw.import_qgroundcontrol_mission_from_string(json.dumps(QGC_PLAN))
        raw.upload_mission(plan.mission_items)
        got = mission.download_mission().mission_items
        assert [(i.latitude_deg, i.longitude_deg, i.relative_altitude_m) for i in got] == \
            [pytest.approx(tuple(it["params"][4:]), abs=1e-6) for it in QGC_PLAN["mission"]["items"]]
        home = telemetry.home()
        assert (home.latitude_deg, home.longitude_deg) == pytest.approx((36.8, -121.9))

        # arm, start, pause (HOLD), resume, return (SURFACE), disarm
        action.arm()
        mission.start_mission()
        assert wait_until(telemetry.flight_mode, FlightMode.MISSION) == FlightMode.MISSION
        assert wait_until(telemetry.in_air, True) and telemetry.armed()
        mission.pause_mission()
        assert wait_until(telemetry.flight_mode, FlightMode.HOLD) == FlightMode.HOLD
        assert telemetry.in_air()
        mission.start_mission()
        assert wait_until(telemetry.flight_mode, FlightMode.MISSION) == FlightMode.MISSION
        action.return_to_launch()
        assert wait_until(telemetry.flight_mode, FlightMode.RETURN_TO_LAUNCH) == FlightMode.RETURN_TO_LAUNCH
        assert wait_until(telemetry.in_air, False) is False
        action.disarm()
        assert wait_until(telemetry.armed, False) is False
        sdk.destroy()

        # restart from the store: no --mission, the mission and the parameter are still there, disarmed
        assert vehicle.stop_autopilot() in (0, 143)
        modes = vehicle.stats()["gcs"]["service"]
        assert modes["mode_request"] == "SURFACE"
        vehicle.restart_autopilot()
        sdk, system = connect(port)
        telemetry, mission, param = Telemetry(system), Mission(system), Param(system)
        assert wait_until(telemetry.flight_mode, FlightMode.READY) == FlightMode.READY
        assert not telemetry.armed()
        got = mission.download_mission().mission_items
        assert len(got) == 4 and got[3].latitude_deg == pytest.approx(36.8054067, abs=1e-6)    # the QGC plan
        assert param.get_param_float("FS_TIMEOUT_MS") == 2500.0
        latitude = wait_until(lambda: not math.isnan(telemetry.position().latitude_deg), True)
        assert latitude and telemetry.position().latitude_deg == pytest.approx(36.8, abs=0.01)   # the new stream
        sdk.destroy()
