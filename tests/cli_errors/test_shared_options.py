"""auv-autopilot and auv-sim share their HIL-process options (firmware_iface/platform/cli_options.py):
the same option means the same in both, and a bad one is refused with the same one-line error."""
from pathlib import Path

import pytest

from autopilot.app import cli as autopilot_cli
from firmware_iface.platform.cli_options import OneLineArgumentParser
from hil_sim.commands import serve

SHARED = ["--link", "--lockstep", "--realtime", "--out", "--duration-s", "--fault", "--signing-key",
          "--parent-pid", "--no-rt"]


def action(parser, option):
    (found,) = [a for a in parser._actions if option in a.option_strings]
    return found.dest, found.type, found.metavar, found.default, found.required, found.nargs, type(found).__name__


@pytest.mark.parametrize("option", SHARED)
def test_a_shared_option_is_the_same_option_in_both_processes(option):
    assert action(autopilot_cli.build_parser(), option) == action(serve.build_parser(), option)


def test_both_processes_report_usage_errors_on_one_line():
    assert isinstance(autopilot_cli.build_parser(), OneLineArgumentParser)
    assert isinstance(serve.build_parser(), OneLineArgumentParser)


@pytest.mark.parametrize("argv, named", [
    (["--fault", "loss=2"], "--fault: bad fault spec 'loss=2'"),
    (["--signing-key", "/nonexistent/key"], "--signing-key: "),
])
def test_a_bad_link_guard_is_refused_alike_by_both(tmp_path, capsys, argv, named):
    from hil_sim.cli_sim import main as sim_main
    mission = tmp_path / "m.waypoints"
    mission.write_text((Path(__file__).resolve().parents[2] / "hil_sim" / "scenarios"
                        / "paper.waypoints").read_text())
    assert autopilot_cli.main(["--link", "udpin:127.0.0.1:0", "--mission", str(mission), "--gcs", "none"] + argv) == 2
    autopilot_line = capsys.readouterr().err.strip()
    assert sim_main(["--link", "udpout:127.0.0.1:9"] + argv) == 2
    sim_line = capsys.readouterr().err.strip()
    assert autopilot_line.startswith("auv-autopilot: error: ") and named in autopilot_line
    assert sim_line.startswith("auv-sim: error: ") and named in sim_line
    assert autopilot_line.split(": error: ")[1] == sim_line.split(": error: ")[1]
