"""The two processes under injected link faults: real time over UDP with loss, delay, jitter and corruption
(the run lasts its duration, the faults and bad CRCs are counted, the scores are printed beside a clean
run's), and lockstep over a pty whose bytes are dropped, doubled and flipped (resynchronised, CRC failures
counted, every waypoint captured thanks to the re-sends)."""
import json
from concurrent.futures import ThreadPoolExecutor

import pytest

from hil_sim.run_folder import write_run_folder
from hil_sim.run_hil import run_two_process
from hil_sim.run_inproc import AutopilotSetup
from hil_sim.scenario import load_scenario

pytestmark = pytest.mark.slow

REALTIME_FAULT = "loss=0.05,delay-ms=50,jitter-ms=20,corrupt=0.01,seed=3"
PTY_FAULT = "loss=0.00025,dup=0.00025,corrupt=0.0005,seed=5"
DURATION_S = 10.0


def _read(path):
    return json.loads(path.read_text())


def _realtime(out, fault):
    record = run_two_process(load_scenario("paper-current"), AutopilotSetup(), link="udp", out_dir=out,
                             realtime=True, duration_s=DURATION_S, fault=fault,
                             sim_args=("--no-rt",), autopilot_args=("--no-rt",))
    return write_run_folder(record, out)


@pytest.fixture(scope="module")
def realtime_pair(tmp_path_factory):
    clean_dir, faulty_dir = tmp_path_factory.mktemp("rt_clean"), tmp_path_factory.mktemp("rt_faulty")
    with ThreadPoolExecutor(2) as pool:   # two independent runs of wall-clock length: side by side
        clean = pool.submit(_realtime, clean_dir, None)
        faulty = pool.submit(_realtime, faulty_dir, REALTIME_FAULT)
        clean, faulty = clean.result(), faulty.result()
    print(f"\nreal time {DURATION_S:g} s paper-current, clean vs --fault {REALTIME_FAULT}:")
    for key in ("xtrack_rms_m", "vtrack_rms_m", "xtrack_max_abs_m", "vtrack_max_abs_m"):
        print(f"  {key:18s} {clean['legs'][0][key]:9.3f} {faulty['legs'][0][key]:9.3f}")
    print(f"  frames {clean['frames']} / {faulty['frames']}, bad_crc {clean['link_stats']['bad_crc']} / "
          f"{faulty['link_stats']['bad_crc']}")
    return clean, faulty, _read(faulty_dir / "sim_stats.json"), _read(faulty_dir / "autopilot_stats.json")


def test_a_real_time_run_under_loss_delay_and_corruption_lasts_its_whole_duration(realtime_pair):
    clean, faulty, sim, _ = realtime_pair
    assert faulty["sim_time_s"] == clean["sim_time_s"] == DURATION_S
    assert sim["stop_reason"] == "duration"
    assert faulty["frames"] >= 0.9 * DURATION_S * 2       # 2 Hz frames kept running


def test_the_injected_faults_are_counted_in_both_directions(realtime_pair):
    _, faulty, sim, _ = realtime_pair
    faults = sim["link_faults"]
    for direction in ("tx", "rx"):
        assert faults[direction]["dropped"] > 0
        assert faults[direction]["delayed"] > 0
    assert faults["tx"]["corrupted"] > 0
    assert faulty["link_stats"]["faults_injected"]["sim"] == faults


def test_corrupted_packets_are_refused_by_their_crc_and_counted(realtime_pair):
    clean, faulty, sim, _ = realtime_pair
    assert clean["link_stats"]["bad_crc"] == 0
    assert faulty["link_stats"]["bad_crc"] > 0
    # a flipped bit is caught by the CRC or by a header check, never accepted as a message
    assert faulty["link_stats"]["bad_crc"] <= sim["link_faults"]["tx"]["corrupted"] + sim["link_faults"]["rx"][
        "corrupted"]


def test_the_autopilot_does_not_fail_safe_while_the_lossy_stream_runs(realtime_pair):
    _, _, _, autopilot = realtime_pair
    entries = [e for e in autopilot["events"] if e["event"] == "failsafe_enter"]
    # after the simulator stopped, its STANDBY heartbeat may be lost: the autopilot then fails safe on
    # the silence before it is told to stop; during the stream (5 % loss) it never does
    assert all(e["sample_t_us"] >= (DURATION_S - 1.0) * 1e6 for e in entries), entries


def test_a_pty_lockstep_run_resynchronises_after_byte_faults_and_captures_every_waypoint(tmp_path):
    record = run_two_process(load_scenario("paper-current"), AutopilotSetup(), link="pty", out_dir=tmp_path,
                             fault=PTY_FAULT, sim_args=("--lockstep-resend-ms", "20"))
    metrics = write_run_folder(record, tmp_path)
    stats = metrics["link_stats"]
    cable = stats["null_modem"]["byte_faults"]
    print(f"\npty lockstep --fault {PTY_FAULT}: bytes dropped/flipped/doubled "
          f"{sum(c['bytes_dropped'] for c in cable.values())}/{sum(c['bytes_corrupted'] for c in cable.values())}/"
          f"{sum(c['bytes_duplicated'] for c in cable.values())}, bad_crc {stats['bad_crc']}, "
          f"resends {stats['resends']}")
    assert metrics["all_reached"]
    for direction in ("a->b", "b->a"):
        assert cable[direction]["bytes_dropped"] > 0 and cable[direction]["bytes_corrupted"] > 0
    assert stats["bad_crc"] > 0 and stats["resends"] > 0
    autopilot = _read(tmp_path / "autopilot_stats.json")["endpoint"]
    framer = autopilot["framer"]
    assert framer["bytes_discarded"] > 0 and autopilot["parser_exceptions"] == 0
    assert framer["bytes_in"] >= framer["bytes_in_frames"] + framer["bytes_discarded"]


def test_a_pty_fault_spec_with_delay_is_refused_before_anything_starts(tmp_path):
    with pytest.raises(ValueError, match="delay-ms"):
        run_two_process(load_scenario("paper"), AutopilotSetup(), link="pty", out_dir=tmp_path, fault="delay-ms=5")
    assert not (tmp_path / "hil_processes.json").exists()
