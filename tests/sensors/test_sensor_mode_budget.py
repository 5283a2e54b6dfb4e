"""Sensor mode on a serial line: the budget is checked on the streams sensor mode sends (the same in real
time and lockstep), and real time is accepted with --sensors (it used to be refused)."""
import pytest

from hil_sim.commands.serve import build_config, build_parser, check_serial_budget


@pytest.mark.parametrize("mode", ["--realtime", "--lockstep"])
@pytest.mark.parametrize("suite", ["survey", "mems"])
def test_sensor_mode_fits_115200_baud_in_either_mode(mode, suite):
    args = build_parser().parse_args(["--link", "/dev/ttyUSB0,115200", mode, "--sensors", suite])
    config = build_config(args)
    assert config.sensors.name == suite and config.lockstep == (mode == "--lockstep")
    # docs/hil-interface.md §17.3: 36.5 % (survey) and 37.0 % (mems) of the line, simulator to autopilot
    assert "busiest direction 37% of the line" in check_serial_budget(args.link, config)


def test_sensor_mode_over_a_slow_line_is_refused_naming_the_budget():
    args = build_parser().parse_args(["--link", "/dev/ttyUSB0,38400", "--realtime", "--sensors", "mems"])
    with pytest.raises(Exception, match="serial bandwidth budget exceeded"):
        check_serial_budget(args.link, build_config(args))
