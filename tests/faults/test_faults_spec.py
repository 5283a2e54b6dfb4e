"""FaultSpec.parse: the --fault syntax, and a bad spec names its bad key or value."""
import pytest

from firmware_iface.fault_injection import FaultSpec


def test_the_full_spec_of_the_issue_parses_to_its_values():
    spec = FaultSpec.parse("loss=0.1,dup=0.02,reorder=0.02,delay-ms=50,jitter-ms=20,corrupt=0.01,seed=7")
    assert spec == FaultSpec(loss=0.1, dup=0.02, reorder=0.02, delay_ms=50.0, jitter_ms=20.0, corrupt=0.01, seed=7)


@pytest.mark.parametrize("text, expected", [
    ("loss=0.1", FaultSpec(loss=0.1)),
    (" loss = 0.1 , seed = 3 ", FaultSpec(loss=0.1, seed=3)),
    ("delay-ms=0.5", FaultSpec(delay_ms=0.5)),
    ("loss=1", FaultSpec(loss=1.0)),
    ("seed=0", FaultSpec()),
])
def test_accepted_specs(text, expected):
    assert FaultSpec.parse(text) == expected


def test_to_text_parses_back_to_the_same_spec():
    spec = FaultSpec(loss=0.125, dup=0.5, reorder=0.25, delay_ms=12.5, jitter_ms=3.0, corrupt=0.001, seed=99)
    assert FaultSpec.parse(spec.to_text()) == spec


@pytest.mark.parametrize("text, named", [
    ("", "empty"),
    ("los=0.1", "'los'"),
    ("loss", "'loss'"),
    ("loss=", "loss=''"),
    ("loss=abc", "loss='abc'"),
    ("loss=1.5", "loss=1.5"),
    ("loss=-0.1", "loss=-0.1"),
    ("loss=nan", "loss='nan'"),
    ("dup=inf", "dup='inf'"),
    ("delay-ms=-5", "delay-ms=-5"),
    ("jitter-ms=1e9", "jitter-ms=1000000000"),
    ("seed=-1", "seed='-1'"),
    ("seed=1.5", "seed='1.5'"),
    ("loss=0.1,loss=0.2", "'loss' given twice"),
    ("loss=0.1,,dup=0.1", "'' is not KEY=VALUE"),
    ("delay_ms=5", "'delay_ms'"),
])
def test_a_bad_spec_is_a_value_error_that_names_the_bad_part(text, named):
    with pytest.raises(ValueError) as info:
        FaultSpec.parse(text)
    message = str(info.value)
    assert named in message and "\n" not in message


def test_constructing_a_spec_directly_is_validated_too():
    with pytest.raises(ValueError, match="corrupt"):
        FaultSpec(corrupt=2.0)
    with pytest.raises(ValueError, match="seed"):
        FaultSpec(seed=True)
