"""Sensor models: schedules, latency, seeding, bottom-track range, preset files, scenario keys."""
import dataclasses

import pytest

from autopilot.nav.samples import (
    FIX_GPS,
    FIX_USBL,
    AhrsSample,
    DepthSample,
    DvlSample,
    FixSample,
)
from hil_sim.plant import PlantSnapshot
from hil_sim.scenario import ScenarioError, load_scenario
from hil_sim.sensor_models import SensorSuite
from hil_sim.sensor_presets import (
    MEMS,
    SURVEY,
    SensorSpecError,
    load_sensor_spec,
    nav_param_overrides,
)


def snapshot(t_us, depth_m=10.0):
    names = [f.name for f in dataclasses.fields(PlantSnapshot)]
    values = {n: 0.0 for n in names}
    values.update(t_us=t_us, depth_m=depth_m, u_m_s=1.5, u_water_m_s=1.2, north_m=1e-6 * t_us)
    return PlantSnapshot(**values)


def collect(suite, seconds, depth_m=10.0):
    out = []
    for k in range(int(seconds * 100) + 1):
        out.extend(suite.samples_at(snapshot(k * 10_000, depth_m)))
    return out


def test_mems_schedule_rates_over_ten_seconds():
    samples = collect(SensorSuite(MEMS, seed=1), 10.0)
    count = {kind: sum(1 for s in samples if type(s) is kind) for kind in (AhrsSample, DvlSample, DepthSample)}
    assert count == {AhrsSample: 201, DvlSample: 51, DepthSample: 101}
    usbl = [s for s in samples if type(s) is FixSample and s.source == FIX_USBL]
    assert [f.t_us for f in usbl] == [5_000_000]   # the 10 s fix is still in flight (1 s latency)


def test_a_usbl_fix_arrives_late_with_its_measurement_time():
    suite = SensorSuite(MEMS, seed=1)
    arrival = {}
    for k in range(701):
        for s in suite.samples_at(snapshot(k * 10_000)):
            if type(s) is FixSample and s.source == FIX_USBL:
                arrival[s.t_us] = k * 10_000
    assert arrival == {5_000_000: 6_000_000}


def test_launch_fix_at_t0_and_gps_only_near_the_surface():
    deep = collect(SensorSuite(MEMS, seed=1), 3.0, depth_m=10.0)
    gps = [s for s in deep if type(s) is FixSample and s.source == FIX_GPS]
    assert [f.t_us for f in gps] == [0]
    shallow = collect(SensorSuite(MEMS, seed=1), 3.0, depth_m=0.3)
    assert len([s for s in shallow if type(s) is FixSample and s.source == FIX_GPS]) == 4


def test_bottom_track_valid_only_within_range_of_the_seabed():
    near = [s for s in collect(SensorSuite(MEMS, seed=1, seabed_depth_m=40.0), 1.0) if type(s) is DvlSample]
    far = [s for s in collect(SensorSuite(MEMS, seed=1, seabed_depth_m=100.0), 1.0) if type(s) is DvlSample]
    assert all(s.bottom_valid for s in near) and not any(s.bottom_valid for s in far)
    assert all(s.water_valid for s in near + far)
    assert near[0].bt_u_m_s == pytest.approx(1.5, abs=0.1) and near[0].wt_u_m_s == pytest.approx(1.2, abs=0.1)


def test_a_seed_repeats_its_samples_and_another_seed_does_not():
    a = collect(SensorSuite(SURVEY, seed=3), 2.0)
    b = collect(SensorSuite(SURVEY, seed=3), 2.0)
    c = collect(SensorSuite(SURVEY, seed=4), 2.0)
    assert a == b and a != c


def test_withheld_fixes_are_not_delivered_and_are_counted():
    suite = SensorSuite(MEMS, seed=1)
    suite.withhold_fixes(4.0, 10.0)
    samples = collect(suite, 20.0)
    usbl = [s.t_us for s in samples if type(s) is FixSample and s.source == FIX_USBL]
    assert usbl == [15_000_000] and suite.fixes_withheld == 2


def test_presets_and_files(tmp_path):
    assert load_sensor_spec("ideal") is None and nav_param_overrides(None) == ()
    assert load_sensor_spec("mems") is MEMS
    data = "\n".join(f"{f.name} = {getattr(MEMS, f.name)!r}" for f in dataclasses.fields(MEMS) if f.name != "name")
    good = tmp_path / "mine.toml"
    good.write_text(data)
    assert load_sensor_spec(str(good)).usbl_sigma_m == MEMS.usbl_sigma_m
    typo = tmp_path / "typo.toml"
    typo.write_text(data + "\nusbl_sigmaa_m = 2.0\n")
    with pytest.raises(SensorSpecError, match="unknown key 'usbl_sigmaa_m'"):
        load_sensor_spec(str(typo))
    bad = tmp_path / "bad.toml"
    bad.write_text(data.replace("dvl_rate_hz = 5.0", "dvl_rate_hz = 3.0"))
    with pytest.raises(SensorSpecError, match="dvl_rate_hz"):
        load_sensor_spec(str(bad))
    with pytest.raises(SensorSpecError, match="not a preset"):
        load_sensor_spec("fog")


def test_existing_scenarios_load_with_the_documented_defaults():
    sc = load_scenario("paper-current")
    assert (sc.seabed_depth_m, sc.sensors, sc.sensor_seed) == (100.0, None, 1)


def test_scenario_sensors_table(tmp_path):
    base = (load_scenario("paper").mission_path.parent / "paper.toml").read_text()
    text = base.replace('mission = "paper.waypoints"', f'mission = "{load_scenario("paper").mission_path}"')
    ok = tmp_path / "s.toml"
    ok.write_text(text.replace("time_limit_s", "seabed_depth_m = 60.0\ntime_limit_s")
                  + '\n[sensors]\npreset = "mems"\nseed = 7\n')
    sc = load_scenario(str(ok))
    assert (sc.seabed_depth_m, sc.sensors, sc.sensor_seed) == (60.0, "mems", 7)
    both = tmp_path / "both.toml"
    both.write_text(text + '\n[sensors]\npreset = "mems"\nfile = "x.toml"\n')
    with pytest.raises(ScenarioError, match="one of 'preset' or 'file'"):
        load_scenario(str(both))
    typo = tmp_path / "typo.toml"
    typo.write_text(text + '\n[sensors]\npreset = "mems"\nsead = 7\n')
    with pytest.raises(ScenarioError, match="unknown key 'sead'"):
        load_scenario(str(typo))
