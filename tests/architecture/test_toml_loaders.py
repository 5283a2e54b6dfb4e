"""The five TOML loaders (scenario, campaign spec, sensor file, vehicle, gains) read through one helper per layer
(hil_sim/toml_file.py, autopilot/toml_file.py): the two copies say the same, and each loader names its file and
the failing step (cannot read, not UTF-8, not valid TOML) in one line."""
import inspect

import pytest

import autopilot.toml_file as core_toml
import hil_sim.toml_file as bench_toml
from autopilot.gains import GainsError, load_gains
from hil_sim.campaign.spec import SpecError, load_spec
from hil_sim.scenario import ScenarioError, load_scenario
from hil_sim.sensor_presets import SensorSpecError, load_sensor_spec
from hil_sim.vehicle import VehicleFileError, load_vehicle

LOADERS = {
    "scenario": (load_scenario, ScenarioError, "{path}: "),
    "campaign spec": (load_spec, SpecError, "{path}: "),
    "sensor file": (load_sensor_spec, SensorSpecError, "sensor file {path}: "),
    "vehicle": (load_vehicle, VehicleFileError, "{path}: "),
    "gains": (load_gains, GainsError, "gains {path}: "),
}


def test_the_two_copies_of_the_helper_are_the_same_code():
    for name in ("read_text", "parse_toml", "read_toml"):
        assert inspect.getsource(getattr(core_toml, name)) == inspect.getsource(getattr(bench_toml, name)), name


@pytest.mark.parametrize("kind", sorted(LOADERS))
@pytest.mark.parametrize("content, message", [
    (b"\xff\xfe\x00name", "not UTF-8 text (invalid start byte at byte 0)"),
    (b"name = = x\n", "not valid TOML: Invalid value (at line 1, column 8)"),
    (b"x = " + b"7" * 5000 + b"\n", "not valid TOML: Exceeds the limit (4300 digits)"),
])
def test_each_loader_names_the_file_and_the_step_that_failed(tmp_path, kind, content, message):
    load, error, label = LOADERS[kind]
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    with pytest.raises(error) as err:
        load(str(path))
    text = str(err.value)
    assert text.startswith(label.format(path=path) + message) and "\n" not in text


@pytest.mark.parametrize("kind, what", [("scenario", "the scenario file"), ("campaign spec", "the campaign spec"),
                                        ("sensor file", "it"), ("vehicle", "the vehicle file")])
def test_a_file_that_cannot_be_read_says_so(tmp_path, kind, what):
    load, error, label = LOADERS[kind]
    path = tmp_path / "a_directory.toml"
    path.mkdir()
    with pytest.raises(error, match="cannot read") as err:
        load(str(path))
    assert str(err.value).startswith(label.format(path=path) + f"cannot read {what} (Is a directory)")
