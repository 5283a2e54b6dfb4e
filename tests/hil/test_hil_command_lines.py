"""The two processes' command lines: sub-commands kept, bad values refused in one line, the serial
budget enforced; and the logs the processes leave read back exactly."""
import dataclasses
import json
import math

import pytest

from autopilot.app import cli as autopilot_cli
from hil_sim import cli_sim
from hil_sim.commands.serve import build_config, build_parser, check_serial_budget
from firmware_iface.platform.frame_log import FrameLog, FrameLogFileError
from hil_sim.run_inproc import AutopilotSetup, run_inproc
from hil_sim.scenario import load_scenario
from hil_sim.truth_log import TruthLog

MISSION = "hil_sim/scenarios/paper.waypoints"


def test_auv_sim_still_runs_the_maneuver_sub_command(capsys):
    assert cli_sim.main(["maneuver", "steady", "--rpm", "1000", "--duration-s", "20", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["maneuver"] == "steady"


def test_auv_sim_refuses_an_over_budget_serial_configuration_and_says_what_to_lower(capsys):
    assert cli_sim.main(["--link", "loop://,57600", "--realtime"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "serial bandwidth budget exceeded" in err and "lower the ODOMETRY rate" in err


@pytest.mark.parametrize("argv, fits", [
    (["--link", "/dev/ttyUSB0,115200", "--realtime"], True),            # 56 % of the line
    (["--link", "/dev/ttyUSB0,9600", "--lockstep"], True),              # one sample per frame fits
    (["--link", "/dev/ttyUSB0,9600", "--realtime", "--state-rate-hz", "10"], False),
])
def test_the_serial_budget_is_checked_for_the_configured_mode_and_rates(argv, fits):
    args = build_parser().parse_args(argv)
    config = build_config(args)
    if fits:
        assert "of the line" in check_serial_budget(args.link, config)
    else:
        with pytest.raises(Exception, match="serial bandwidth budget exceeded"):
            check_serial_budget(args.link, config)


def test_a_network_link_has_no_serial_budget():
    args = build_parser().parse_args(["--link", "udpout:127.0.0.1:14560"])
    assert check_serial_budget(args.link, build_config(args)) is None


@pytest.mark.parametrize("argv, names", [
    (["--state-rate-hz", "30"], "state_rate_hz"),
    (["--scenario", "nowhere"], "no scenario 'nowhere'"),
    (["--noise-depth-m", "-1"], "depth_sigma_m"),
    (["--mute-at-s", "nan"], "--mute-at-s"),
])
def test_auv_sim_names_a_bad_value(capsys, argv, names):
    assert cli_sim.main(["--link", "udpout:127.0.0.1:14560", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and names in err


@pytest.mark.parametrize("argv, names", [
    (["--param", "NO_SUCH_PARAM=1"], "NO_SUCH_PARAM"),
    (["--param", "FS_TIMEOUT_MS=fast"], "FS_TIMEOUT_MS"),
    (["--param", "FS_TIMEOUT_MS=10"], "FS_TIMEOUT_MS"),
    (["--gains", "no_such_gains"], "no_such_gains"),
    (["--link", "udpin:nowhere"], "bad link URL"),
    (["--duration-s", "-3"], "--duration-s"),
])
def test_auv_autopilot_names_a_bad_value_in_one_line(capsys, argv, names):
    base = {"--link": "udpin:127.0.0.1:0", "--mission": MISSION}
    for i in range(0, len(argv), 2):
        base[argv[i]] = argv[i + 1]
    flat = [item for pair in base.items() for item in pair]
    assert autopilot_cli.main(flat) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and names in err


def test_auv_autopilot_names_a_missing_mission_file(capsys, tmp_path):
    assert autopilot_cli.main(["--link", "udpin:127.0.0.1:0", "--mission", str(tmp_path / "none.waypoints")]) == 2
    assert "none.waypoints" in capsys.readouterr().err


def test_truth_and_frame_logs_read_back_what_was_written(tmp_path):
    scenario = load_scenario("paper")
    record = run_inproc(dataclasses.replace(scenario, time_limit_s=20.0), AutopilotSetup())
    record.truth.write_csv(tmp_path / "truth.csv")
    record.frames.write_csv(tmp_path / "frames.csv")
    truth = TruthLog.from_csv(tmp_path / "truth.csv")
    frames = FrameLog.from_csv(tmp_path / "frames.csv")
    assert len(truth) == len(record.truth) == 2001
    for name, column in record.truth.as_dict().items():
        assert truth.column(name) == pytest.approx(column, rel=1e-6, abs=1e-9), name
    assert frames.as_dict() == record.frames.as_dict()
    assert isinstance(frames.column("leg_index")[0], int) and frames.column("guid_h_mode")[0] in ("P", "PID", "LOS")
    assert all(math.isfinite(v) for v in frames.column("compute_us"))


def test_a_frame_log_with_a_wrong_header_names_the_file(tmp_path):
    path = tmp_path / "frames.csv"
    path.write_text("t_s,other\n0,1\n")
    with pytest.raises(FrameLogFileError, match="frames.csv"):
        FrameLog.from_csv(path)


@pytest.mark.parametrize("main, argv, names", [
    (cli_sim.main, ["--link", "udpout:127.0.0.1:14560", "--state-rate-hz", "fast"], "--state-rate-hz"),
    (cli_sim.main, ["--lockstep"], "--link"),
    (autopilot_cli.main, ["--link", "udpin:127.0.0.1:0", "--store"], "--store"),
    (autopilot_cli.main, ["--link", "udpin:127.0.0.1:0", "--mission", MISSION, "--arith", "double"], "--arith"),
])
def test_usage_errors_are_one_line_naming_the_argument(capsys, main, argv, names):
    with pytest.raises(SystemExit) as stopped:
        main(argv)
    assert stopped.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and names in err


@pytest.mark.slow
def test_auv_hil_run_with_gcs_puts_the_autopilot_on_a_ground_station_link(tmp_path):
    # a station listening on UDP hears the autopilot's submarine heartbeat during a short lockstep bench run
    import socket
    import subprocess
    import sys

    from pymavlink.dialects.v20 import common as mavlink

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as station:
        station.bind(("127.0.0.1", 0))
        station.settimeout(0.2)
        port = station.getsockname()[1]
        run = subprocess.Popen([sys.executable, "-m", "hil_sim.cli_hil", "run", "--scenario", "paper", "--link", "udp",
                                "--duration-s", "30", "--gcs", f"udpout:127.0.0.1:{port}",
                                "--out", str(tmp_path / "r")],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        parser = mavlink.MAVLink(None)
        parser.robust_parsing = True
        heard = []
        while run.poll() is None or not heard:
            try:
                data = station.recv(65536)
            except TimeoutError:
                if run.poll() is not None:
                    break
                continue
            heard += [m for m in (parser.parse_buffer(data) or []) if m.get_type() == "HEARTBEAT"]
        out, err = run.communicate(timeout=60)
    assert run.returncode == 1, err          # 30 s is too short to reach B: exit 1, a finished run
    assert heard and heard[0].type == mavlink.MAV_TYPE_SUBMARINE and heard[0].get_srcSystem() == 1
    assert "run folder" in out
