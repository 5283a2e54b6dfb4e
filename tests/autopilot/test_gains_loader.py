"""The gains file: the paper preset as transcribed, lookup by name or path, every refusal names its key."""
import pytest

from autopilot.gains import GAINS_DIR, GainsError, available_gains, load_gains, parse_gains

GOOD = """
[meta]
vehicle = "nps_auv"
u0_m_s = 1.5
source = "test"
[heading]
h = [0.5847, 0.0297, 1.0]
k = [0.0, 0.312, 0.781]
hb_inv = -4.22
eta = 0.48
boundary_layer = 0.1
poles = [0.0, -0.46, -0.46]
[pitch]
h = [0.0898, 0.557, -0.0145, 1.0]
k = [0.0, -1.09, -1.51, 32.37]
hb_inv = -46.4
eta = 0.15
boundary_layer = 0.1
"""


def test_paper_preset_holds_the_papers_equations_9_10_14_15():
    g = load_gains("paper_bian_wang")
    assert "paper" in g.meta.vehicle
    assert g.heading.h == (0.5847, 0.0297, 1.0) and g.heading.k == (0.0, 0.312, 0.781)
    assert (g.heading.hb_inv, g.heading.eta) == (-4.22, 0.48)
    assert g.pitch.h == (0.0898, 0.557, -0.0145, 1.0) and g.pitch.k == (0.0, -1.09, -1.51, 32.37)
    assert (g.pitch.hb_inv, g.pitch.eta) == (-46.4, 0.15)


def test_paper_preset_file_explains_its_sign_mapping():
    text = (GAINS_DIR / "paper_bian_wang.toml").read_text()
    assert "Sign mapping" in text and "own vehicle" in text


def test_gains_are_found_by_name_and_by_path(tmp_path):
    assert "paper_bian_wang" in available_gains()
    path = tmp_path / "mine.toml"
    path.write_text(GOOD)
    g = load_gains(path)
    assert g.heading.poles == (0.0, -0.46, -0.46) and g.pitch.poles is None
    assert load_gains(str(path)).meta.vehicle == "nps_auv"


def test_unknown_name_lists_the_shipped_files():
    with pytest.raises(GainsError, match="paper_bian_wang"):
        load_gains("no_such_gains")


def test_complex_poles_may_be_written_as_pairs():
    g = parse_gains(GOOD.replace("poles = [0.0, -0.46, -0.46]", "poles = [0.0, [-0.5, 0.2], [-0.5, -0.2]]"))
    assert g.heading.poles == (0.0, complex(-0.5, 0.2), complex(-0.5, -0.2))


@pytest.mark.parametrize("edit, key", [
    (lambda t: t.replace("eta = 0.48", "eta = 0.48\netaa = 1.0"), "heading.etaa"),
    (lambda t: t.replace("eta = 0.15\n", ""), "pitch.eta"),
    (lambda t: t.replace('source = "test"\n', ""), "meta.source"),
    (lambda t: t.replace('source = "test"', 'source = "test"\nauthor = "x"'), "meta.author"),
    (lambda t: t + "\n[speed]\nkp = 1\n", "speed"),
    (lambda t: t.replace("h = [0.5847, 0.0297, 1.0]", "h = [0.5847, 0.0297]"), "heading.h"),
    (lambda t: t.replace("k = [0.0, -1.09, -1.51, 32.37]", "k = [0.0, -1.09, -1.51, nan]"), "pitch.k[3]"),
    (lambda t: t.replace("hb_inv = -4.22", "hb_inv = 0.0"), "heading.hb_inv"),
    (lambda t: t.replace("hb_inv = -4.22", 'hb_inv = "-4.22"'), "heading.hb_inv"),
    (lambda t: t.replace("eta = 0.48", "eta = -0.48"), "heading.eta"),
    (lambda t: t.replace("boundary_layer = 0.1\npoles", "boundary_layer = 0.0\npoles"), "heading.boundary_layer"),
    (lambda t: t.replace("u0_m_s = 1.5", "u0_m_s = 0"), "meta.u0_m_s"),
    (lambda t: t.replace("u0_m_s = 1.5", "u0_m_s = true"), "meta.u0_m_s"),
    (lambda t: t.replace("poles = [0.0, -0.46, -0.46]", "poles = [0.0, inf]"), "heading.poles[1]"),
])
def test_bad_gains_are_refused_naming_the_key(edit, key):
    with pytest.raises(GainsError) as exc:
        parse_gains(edit(GOOD), origin="bad.toml")
    assert f"'{key}'" in str(exc.value) and "bad.toml" in str(exc.value)


def test_invalid_toml_is_refused_naming_the_file():
    with pytest.raises(GainsError, match="x.toml: not valid TOML"):
        parse_gains("[meta\n", origin="x.toml")
