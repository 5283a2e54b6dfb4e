"""MAVLink 2 signing between the processes: a lockstep run with both HIL sides signed completes; a side
without the key has every frame refused and counted, and the run ends in a clear lockstep timeout (no
hang); on the ground-station link with --gcs-signing-key an unsigned PARAM_SET is refused and counted
while the same request signed with the key is applied."""
import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from firmware_iface.signing import create_key_file
from hil_sim.processes import HilRunError
from hil_sim.run_hil import run_two_process
from hil_sim.run_inproc import AutopilotSetup
from hil_sim.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "gcs"))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "gcs_e2e"))
from gcs_session import GcsSession  # noqa: E402

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]


def _read(path: Path) -> dict:
    return json.loads(path.read_text())


@pytest.fixture
def key(tmp_path):
    path = tmp_path / "hil.key"
    create_key_file(path)
    return str(path)


def test_a_lockstep_run_with_both_sides_signed_completes_with_nothing_refused(tmp_path, key):
    record = run_two_process(load_scenario("paper"), AutopilotSetup(), link="udp", out_dir=tmp_path, duration_s=60.0,
                             sim_args=("--signing-key", key), autopilot_args=("--signing-key", key))
    sim, autopilot = _read(tmp_path / "sim_stats.json"), _read(tmp_path / "autopilot_stats.json")
    assert record.sim_time_s == 60.0
    for side in (sim, autopilot):
        assert side["hil_signing"]["refused"] == {} or sum(side["hil_signing"]["refused"].values()) == 0
        assert side["hil_signing"]["accepted_signed"] > 100
    assert record.link_stats["signing"]["sim"]["key_file"] == key


@pytest.mark.parametrize("signed_side", ["sim", "autopilot"])
def test_one_side_signed_refuses_the_others_frames_and_ends_in_a_lockstep_timeout_not_a_hang(tmp_path, key,
                                                                                           signed_side):
    sim_args = ("--lockstep-timeout-s", "2") + (("--signing-key", key) if signed_side == "sim" else ())
    ap_args = ("--signing-key", key) if signed_side == "autopilot" else ()
    t0 = time.monotonic()
    with pytest.raises(HilRunError, match="autopilot silent in lockstep: no answer to t_k = 0 µs after 2 s"):
        run_two_process(load_scenario("paper"), AutopilotSetup(), link="udp", out_dir=tmp_path,
                        sim_args=sim_args, autopilot_args=ap_args)
    assert time.monotonic() - t0 < 30.0
    stats = _read(tmp_path / ("sim_stats.json" if signed_side == "sim" else "autopilot_stats.json"))
    refused = stats["hil_signing"]["refused"]
    assert refused.get("signing.unsigned", 0) > 0
    print(f"\n{signed_side} signed, the other not: {refused} refused")


def _param_answer(session, value: float, start: int):
    return session.wait_recorded("PARAM_VALUE", lambda m: m.param_id == "SPD_CRUISE_M_S"
                                 and abs(m.param_value - value) < 1e-6, timeout_s=3.0, after=start)


def test_an_unsigned_ground_station_cannot_set_a_parameter_when_the_gcs_key_is_set(tmp_path):
    key_path = tmp_path / "gcs.key"
    secret = create_key_file(key_path).secret_bytes()
    out = tmp_path / "run"
    with GcsSession(out, autopilot_args=("--gcs-signing-key", str(key_path), "--gcs-sysids", "255")) as s:
        assert s.wait_recorded("HEARTBEAT", lambda m: m.get_srcSystem() == 1) is not None
        start = s.mark()
        s.conn.mav.param_set_send(1, 1, b"SPD_CRUISE_M_S", 1.7, 9)
        unsigned_answer = _param_answer(s, 1.7, start)
        s.conn.setup_signing(secret, sign_outgoing=True)
        start = s.mark()
        s.conn.mav.param_set_send(1, 1, b"SPD_CRUISE_M_S", 1.8, 9)
        signed_answer = _param_answer(s, 1.8, start)
    stats = _read(out / "autopilot_stats.json")
    assert unsigned_answer is None
    assert signed_answer is not None                     # the same request, signed, is applied
    assert stats["params"]["SPD_CRUISE_M_S"] == 1.8
    assert stats["gcs_signing"]["refused"].get("signing.unsigned", 0) >= 1
    assert stats["gcs_signing"]["accepted_signed"] >= 1
    assert stats["gcs_sysids"]["allowed"] == "255"


@pytest.mark.parametrize("argv, message", [
    (("--fault", "los=0.1"), "--fault: bad fault spec 'los=0.1': unknown key 'los'"),
    (("--signing-key", "/nonexistent/k"), "--signing-key: signing key file /nonexistent/k: cannot open"),
    (("--gcs-signing-key", "/nonexistent/k"), "--gcs-signing-key: signing key file /nonexistent/k: cannot open"),
    (("--gcs-sysids", "300"), "--gcs-sysids:"),
])
def test_a_bad_fault_key_or_sysid_option_of_the_autopilot_is_a_one_line_error(argv, message):
    done = subprocess.run([sys.executable, "-m", "autopilot.app.cli", "--link", "udpin:127.0.0.1:0", "--mission",
                           "hil_sim/scenarios/paper.waypoints", "--gcs", "none", *argv],
                          capture_output=True, text=True, timeout=30, cwd=ROOT)
    assert done.returncode == 2
    assert message in done.stderr and len(done.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("argv, message", [
    (("--link", "inproc", "--fault", "loss=0.1"), "--fault needs --link udp or pty"),
    (("--link", "pty", "--fault", "delay-ms=5"), "delay-ms is not supported on a byte stream"),
    (("--link", "udp", "--fault", "loss=2"), "--fault: bad fault spec 'loss=2'"),
])
def test_a_bad_fault_option_of_auv_hil_run_is_a_one_line_error(tmp_path, argv, message):
    done = subprocess.run([sys.executable, "-m", "hil_sim.cli_hil", "run", "--out", str(tmp_path), *argv],
                          capture_output=True, text=True, timeout=30, cwd=ROOT)
    assert done.returncode == 2, done.stderr
    assert message in done.stderr and len(done.stderr.strip().splitlines()) == 1
