"""The persistent store: what is saved loads back whole; a damaged store is refused whole, naming the fault."""
import json

import pytest
from gcs_helpers import HOME, OTHER, OTHER_POINTS

from autopilot.params import ParamSet
from firmware_iface.persistent_store import PersistentStore, StoredState, StoreError


def saved(tmp_path, mission=OTHER):
    store = PersistentStore(tmp_path / "store")
    store.save(StoredState(HOME, mission, ParamSet.default().with_values({"WP_RADIUS_M": 12.0, "SMC_FUNC": 0})))
    return store


def test_a_saved_state_loads_back_and_nothing_stored_is_none(tmp_path):
    assert PersistentStore(tmp_path / "empty").load() is None
    state = saved(tmp_path).load()
    assert (state.home.lat_deg, state.home.lon_deg, state.home.alt_m) == (HOME.lat_deg, HOME.lon_deg, HOME.alt_m)
    for wp, p in zip(state.mission.waypoints, OTHER_POINTS, strict=True):
        assert max(abs(a - b) for a, b in zip(wp.as_tuple(), p)) < 0.01
    assert state.params["WP_RADIUS_M"] == 12.0 and state.params["SMC_FUNC"] == 0
    assert saved(tmp_path, mission=None).load().mission is None


def test_a_save_replaces_the_file_whole_and_leaves_no_temporary(tmp_path):
    store = saved(tmp_path)
    store.save(StoredState(HOME, None, ParamSet.default()))
    assert sorted(p.name for p in store.directory.iterdir()) == ["store.json"]
    assert store.load().mission is None and store.saves == 2


def _damage(path, how):
    doc = json.loads(path.read_text())
    if how == "truncated":
        path.write_text(path.read_text()[:200])
    elif how == "bit flip":
        doc["body"]["params"]["WP_RADIUS_M"] = 13.0
        path.write_text(json.dumps(doc))
    elif how == "foreign file":
        path.write_text(json.dumps({"hello": 1}))
    elif how == "future version":
        doc["version"] = 9
        path.write_text(json.dumps(doc))
    elif how == "out-of-range parameter, checksum redone":
        from firmware_iface.persistent_store import _digest
        doc["body"]["params"]["GUID_H_KP"] = 99.0
        doc["sha256"] = _digest(doc["body"])
        path.write_text(json.dumps(doc))
    elif how == "bad mission, checksum redone":
        from firmware_iface.persistent_store import _digest
        doc["body"]["mission_wpl"] = "QGC WPL 110\nnonsense\n"
        doc["sha256"] = _digest(doc["body"])
        path.write_text(json.dumps(doc))


@pytest.mark.parametrize("how, text", [("truncated", "not JSON"), ("bit flip", "checksum"),
                                       ("foreign file", "not an auv-autopilot-store"), ("future version", "version 9"),
                                       ("out-of-range parameter, checksum redone", "GUID_H_KP"),
                                       ("bad mission, checksum redone", "invalid content")])
def test_a_damaged_store_is_refused_whole_with_the_reason(tmp_path, how, text):
    store = saved(tmp_path)
    _damage(store.path, how)
    with pytest.raises(StoreError, match=text) as err:
        store.load()
    assert str(store.path) in str(err.value)


def test_an_unwritable_directory_is_a_store_error(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(StoreError, match="cannot write"):
        PersistentStore(tmp_path / "file" / "store").save(StoredState(HOME, None, ParamSet.default()))
