"""The real MAVProxy (pip package `MAVProxy`, its `mavproxy.py` with commands piped in) against the real two-process
vehicle in real time: the README's scripted example verbatim (only the port differs), then a session of the
other operations (wp load of a QGC WPL file with its home line, integer and refused parameters, arm, modes by
MAVProxy's ArduSub names, disarm), checked in MAVProxy's output and in the autopilot's own records."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from pymavlink import mavutil
from vehicle import MISSION, Vehicle, free_udp_port

from autopilot.app.cli import parse_mission_text
from autopilot.geo import make_origin
from autopilot.mission_file import parse_qgc_wpl
from autopilot.params import PARAM_TABLE

pytest.importorskip("MAVProxy", reason="MAVProxy is not installed (pip install -e '.[gcs-clients]')")
pytestmark = pytest.mark.slow

HOME = make_origin(36.80, -121.90, 0.0)
# The README's line, but 8 s before the first command instead of 5: on this shared 2-core machine mavproxy.py
# itself takes up to ~4 s to start (its first HEARTBEAT is that late), and the parameters follow its start by
# about 1.3 s (FTP refused at once, then PARAM_REQUEST_LIST on MAVProxy's next 1 s tick; checked below).
README_EXAMPLE = ('( sleep 8; echo "wp list"; echo "param show GUID*"; echo "param set SPD_CRUISE_M_S 1.6"; \\\n'
                  '  echo "wp save down.waypoints"; sleep 3; echo "exit" ) | mavproxy.py --master=udpin:0.0.0.0:14550')


def mavproxy(script: str, port: int, cwd: Path) -> str:
    """Run a shell line that pipes commands into mavproxy.py (on `port` instead of 14550); its output."""
    tool = shutil.which("mavproxy.py", path=os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"])
    assert tool is not None, "mavproxy.py not on PATH"
    line = script.replace("mavproxy.py", tool).replace("0.0.0.0:14550", f"127.0.0.1:{port}")
    done = subprocess.run(["bash", "-c", line], cwd=cwd, capture_output=True, text=True, timeout=60)
    return done.stdout + done.stderr


def first_times(tlog: Path) -> tuple:
    """(MAVProxy's first HEARTBEAT, its first FTP request, its first PARAM_REQUEST_LIST) in the tlog, in s."""
    conn = mavutil.mavlink_connection(str(tlog), dialect="common")
    beat = ftp = listed = None
    while (msg := conn.recv_match(type=["HEARTBEAT", "FILE_TRANSFER_PROTOCOL", "PARAM_REQUEST_LIST"])) is not None:
        if msg.get_srcSystem() != 255:
            continue
        kind = msg.get_type()
        if kind == "HEARTBEAT" and beat is None:
            beat = msg._timestamp
        elif kind == "FILE_TRANSFER_PROTOCOL" and ftp is None:
            ftp = msg._timestamp
        elif kind == "PARAM_REQUEST_LIST" and listed is None:
            listed = msg._timestamp
    return beat, ftp, listed


def statustexts(tlog: Path) -> list:
    """Every STATUSTEXT the vehicle sent, MAVLink 2 chunks joined by their id."""
    conn = mavutil.mavlink_connection(str(tlog), dialect="common")
    out, parts = [], {}
    while (msg := conn.recv_match(type="STATUSTEXT")) is not None:
        if msg.get_srcSystem() != 1:
            continue
        if not msg.id:
            out.append(msg.text)
            continue
        parts.setdefault(msg.id, []).append(msg.text)
        if len(msg.text) < 50:
            out.append("".join(parts.pop(msg.id)))
    return out


def test_mavproxy_readme_example_verbatim_then_missions_parameters_and_modes(tmp_path):
    port = free_udp_port()
    work = tmp_path / "station"
    work.mkdir()
    shutil.copy(MISSION, work / "paper.waypoints")
    with Vehicle(tmp_path / "vehicle", port, ("--mission", str(MISSION), "--store", str(tmp_path / "store"))) as v:
        out = mavproxy(README_EXAMPLE, port, work)
        assert "Unable to find parameter" not in out, out
        assert f"Received {len(PARAM_TABLE)} parameters" in out
        assert out.index(f"Received {len(PARAM_TABLE)} parameters") < out.index("GUID_H_KP ")
        assert "Saved 4 waypoints to down.waypoints" in out
        tlog = tmp_path / "vehicle" / "run1" / "gcs.tlog"
        first_beat, ftp, listed = first_times(tlog)
        assert ftp is not None and listed - first_beat < 2.5       # was 11 s of FTP retries before the NAK
        saved = parse_mission_text((work / "down.waypoints").read_text(), HOME).mission.waypoints
        flown = parse_qgc_wpl(MISSION.read_text()).mission.waypoints
        assert len(saved) == len(flown)
        for a, b in zip(saved, flown):
            assert max(abs(x - y) for x, y in zip(a.as_tuple(), b.as_tuple())) < 0.2      # MAVProxy saves %f

        session = ('( sleep 8; echo "wp load down.waypoints"; sleep 1; echo "wp load paper.waypoints"; sleep 1; '
                   'echo "wp list"; echo "param set FS_TIMEOUT_MS 2500"; echo "param set GUID_H_KP 7"; '
                   'echo "arm throttle"; sleep 0.5; echo "mode AUTO"; sleep 0.5; echo "mode POSHOLD"; sleep 0.5; '
                   'echo "mode SURFACE"; sleep 0.5; echo "disarm"; sleep 2; echo "param show FS_TIMEOUT_MS"; '
                   'echo "param show GUID_H_KP"; sleep 0.5; echo "exit" ) | mavproxy.py --master=udpin:0.0.0.0:14550')
        out = mavproxy(session, port, work)
        assert "FS_TIMEOUT_MS    2500.0" in out, out
        assert "GUID_H_KP        0.11999999731779099" in out                           # 7 refused, 0.12 kept
        assert "Failed to set FS_TIMEOUT_MS" not in out
        v.stop_autopilot()
        stats = v.stats()
    service = stats["gcs"]["service"]
    assert stats["params"]["SPD_CRUISE_M_S"] == 1.6 and stats["params"]["FS_TIMEOUT_MS"] == 2500
    assert service["mission"]["uploads_without_home"] == 1 and service["mission"]["uploads_with_home"] == 1
    assert service["refused"]["params"] == {"out_of_range": 3}      # MAVProxy tries a set 3 times, then gives up
    assert service["refused"]["commands"] == {} and service["commands"]["MAV_CMD_DO_SET_MODE"] == 3
    assert service["mode_request"] == "SURFACE" and not service["armed"]
    texts = statustexts(tmp_path / "vehicle" / "run1" / "gcs.tlog")
    for text in ("mode MISSION selected", "mode HOLD selected", "mode SURFACE selected", "armed", "disarmed",
                 "mission accepted: 4 waypoints (items 0..3)",
                 "mission accepted: 4 waypoints (item 0 taken as home, items 1..4)"):
        assert text in texts, (text, texts)
    assert service["ftp"]["naks_sent"] >= 1                # MAVProxy's parameter FTP, refused at once
