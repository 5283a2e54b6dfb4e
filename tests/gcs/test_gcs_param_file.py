"""Parameter files (MAVProxy's NAME VALUE lines): round trip, foreign formats, and errors naming the line."""
import pytest
from pymavlink import mavparm

from autopilot.params import PARAM_TABLE, ParamSet
from firmware_iface.gcs_param_file import (ParamFileError, format_param_file, load_param_file, parse_param_file,
                                           save_param_file)


def test_a_saved_set_loads_back_identical(tmp_path):
    params = ParamSet.default().with_values({"GUID_H_KP": 0.123456789, "FS_TIMEOUT_MS": 2500, "SMC_FUNC": 2})
    path = tmp_path / "auv.parm"
    save_param_file(path, params)
    assert load_param_file(path).values == params.values


def test_the_file_lists_every_parameter_once_integers_without_a_fraction():
    text = format_param_file(ParamSet.default())
    lines = [ln for ln in text.splitlines() if not ln.startswith("#")]
    assert [ln.split()[0] for ln in lines] == [d.name for d in PARAM_TABLE]
    assert "FRAME_PERIOD_MS  500" in lines


def test_a_file_saved_by_pymavlink_mavparm_loads(tmp_path, capsys):
    saved = mavparm.MAVParmDict()
    for d in PARAM_TABLE:
        saved[d.name] = float(d.default)
    saved["WP_RADIUS_M"] = 25.0
    path = tmp_path / "mavproxy.parm"
    saved.save(str(path))                          # "%-16.16s %f" lines, as MAVProxy's `param save` writes
    params = load_param_file(path)
    assert params["WP_RADIUS_M"] == 25.0 and params["FRAME_PERIOD_MS"] == 500


def test_comments_commas_and_partial_files_are_read():
    text = "# tuned\nGUID_H_KP,0.2   # heading\n\n  WP_RADIUS_M\t20\n"
    params = parse_param_file(text)
    assert params["GUID_H_KP"] == 0.2 and params["WP_RADIUS_M"] == 20.0
    assert params["SPD_KP"] == ParamSet.default()["SPD_KP"]          # not in the file: the base value


def test_the_base_set_is_kept_for_what_the_file_does_not_name():
    base = ParamSet.default().with_value("SPD_KP", 600.0)
    assert parse_param_file("GUID_H_KP 0.2\n", base)["SPD_KP"] == 600.0


BAD_FILES = [
    # (case, text, the error must start with)
    ("unknown name", "GUID_H_KP 0.2\nNO_SUCH 1\n", "line 2: unknown parameter 'NO_SUCH'"),
    ("given twice", "WP_RADIUS_M 20\n# x\nWP_RADIUS_M 25\n", "line 3: parameter WP_RADIUS_M already set on line 1"),
    ("not a number", "SPD_KP fast\n", "line 1: SPD_KP value 'fast' is not a number"),
    ("out of range", "\nGUID_H_KP 3\n", "line 2: parameter GUID_H_KP: value 3.0"),
    ("NaN", "GUID_H_KP nan\n", "line 1: parameter GUID_H_KP: value nan is not finite"),
    ("fraction for an integer", "SMC_FUNC 1.5\n", "line 1: parameter SMC_FUNC: value 1.5 must be an integer"),
    ("three fields", "GUID_H_KP 0.1 0.2\n", "line 1: expected NAME VALUE"),
    ("name only", "GUID_H_KP\n", "line 1: expected NAME VALUE"),
]


@pytest.mark.parametrize("case, text, message", BAD_FILES, ids=[c[0] for c in BAD_FILES])
def test_a_bad_file_is_refused_naming_the_line(case, text, message):
    with pytest.raises(ParamFileError) as err:
        parse_param_file(text)
    assert str(err.value).startswith(message), str(err.value)


def test_a_missing_file_is_a_param_file_error_naming_it(tmp_path):
    with pytest.raises(ParamFileError, match="nope.parm"):
        load_param_file(tmp_path / "nope.parm")


def test_a_load_error_names_file_and_line(tmp_path):
    path = tmp_path / "bad.parm"
    path.write_text("WP_RADIUS_M 500\n")
    with pytest.raises(ParamFileError, match=r"bad.parm: line 1: parameter WP_RADIUS_M"):
        load_param_file(path)
