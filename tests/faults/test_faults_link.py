"""FaultyLink: each fault does what the spec says, is counted, and is the same for the same seed."""
import pytest

from firmware_iface.codec import MavEndpoint
from firmware_iface.fault_injection import (
    REORDER_HOLD_MAX_NS,
    FaultSpec,
    FaultyLink,
    split_frames,
    wrap_link,
)
from faults_helpers import FakeClock, heartbeat, mem_links, packets


def faulty_pair(text: str, direction: str = "tx", clock=None):
    """(faulty sender end, plain receiver end) over memory; the fault is on the sender's `direction`."""
    a, b = mem_links()
    return FaultyLink(a, FaultSpec.parse(text), direction, clock_ns=clock or FakeClock()), b


def send_all(link, items):
    for item in items:
        link.send_bytes(item)


def received_chunks(link) -> list[bytes]:
    """What the memory end got, cut back into the 24-byte packets of `packets()`."""
    data = link.recv_bytes()
    return [data[i:i + 24] for i in range(0, len(data), 24)]


def accounting_holds(counters, pending: int) -> bool:
    # Every packet offered is dropped, released or still queued; a duplicate adds one release.
    return counters.packets + counters.duplicated == counters.dropped + counters.released + pending


def pending_of(link: FaultyLink, direction: str) -> int:
    lane = link._tx if direction == "tx" else link._rx
    return lane.pending


# --- loss ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("loss", [0.0, 0.1, 0.5, 1.0])
def test_loss_drops_about_the_asked_fraction_and_counts_each_drop(loss):
    tx, rx = faulty_pair(f"loss={loss},seed=3")
    sent = packets(4000)
    send_all(tx, sent)
    got = received_chunks(rx)
    c = tx.faults["tx"]
    assert c.dropped == len(sent) - len(got)
    assert c.bytes_dropped == 24 * c.dropped
    assert abs(c.dropped / len(sent) - loss) < 0.03
    assert got == [p for p in sent if p in set(got)]  # survivors keep their order
    assert accounting_holds(c, pending_of(tx, "tx"))


def test_the_same_seed_gives_the_same_pattern_and_another_seed_another():
    def pattern(seed):
        tx, rx = faulty_pair(f"loss=0.3,corrupt=0.2,dup=0.1,seed={seed}")
        send_all(tx, packets(500))
        return rx.recv_bytes()

    assert pattern(7) == pattern(7)
    assert pattern(7) != pattern(8)


def test_directions_draw_from_independent_streams():
    a, b = mem_links()
    link = FaultyLink(a, FaultSpec.parse("loss=0.5,seed=1"), "both", clock_ns=FakeClock())
    send_all(link, packets(200))
    b.send_bytes(b"".join(packets(200)))  # not MAVLink: one chunk, one rx packet
    link.recv_bytes()
    assert link.faults["tx"].packets == 200 and link.faults["rx"].packets == 1


# --- corruption ------------------------------------------------------------------------------------
def test_corruption_flips_exactly_one_bit_of_a_packet():
    tx, rx = faulty_pair("corrupt=1,seed=5")
    sent = packets(300)
    send_all(tx, sent)
    got = received_chunks(rx)
    assert len(got) == len(sent) and tx.faults["tx"].corrupted == len(sent)
    for before, after in zip(sent, got):
        diff = int.from_bytes(before, "big") ^ int.from_bytes(after, "big")
        assert bin(diff).count("1") == 1


def test_a_corrupted_frame_is_refused_by_the_crc_and_counted_by_the_receiver():
    a, b = mem_links()
    sender = MavEndpoint(FaultyLink(a, FaultSpec.parse("corrupt=0.3,seed=11"), "tx", clock_ns=FakeClock()), 1, 1)
    receiver = MavEndpoint(b, 255, 190)
    for _ in range(400):
        sender.send(heartbeat())
    got = receiver.poll()
    corrupted = sender.link.faults["tx"].corrupted
    assert 80 < corrupted < 160
    assert len(got) == 400 - corrupted
    stats = receiver.stats()
    # A flipped bit lands in a header (length, flags, msgid), the payload or the CRC: every
    # case is a counted refusal and never an accepted message.
    framer = stats["framer"]
    assert framer["bad_crc"] + framer["unknown_msg_id"] + framer["bad_incompat_flags"] + framer["abandoned_partial"] > 0
    assert framer["bytes_in"] == framer["bytes_in_frames"] + framer["bytes_discarded"] + receiver.framer.pending_bytes


# --- duplication -----------------------------------------------------------------------------------
def test_duplication_delivers_the_copy_right_after_the_original():
    tx, rx = faulty_pair("dup=1,seed=2")
    sent = packets(50)
    send_all(tx, sent)
    got = received_chunks(rx)
    assert got == [p for p in sent for _ in (0, 1)]
    assert tx.faults["tx"].duplicated == 50 and tx.faults["tx"].released == 100


def test_duplicates_reach_the_endpoint_as_sequence_steps_backwards():
    a, b = mem_links()
    sender = MavEndpoint(FaultyLink(a, FaultSpec.parse("dup=0.2,seed=4"), "tx", clock_ns=FakeClock()), 1, 1)
    receiver = MavEndpoint(b, 255, 190)
    for _ in range(300):
        sender.send(heartbeat())
    got = receiver.poll()
    dups = sender.link.faults["tx"].duplicated
    assert len(got) == 300 + dups
    assert receiver.counters.seq_out_of_order == dups


# --- reordering ------------------------------------------------------------------------------------
def test_a_reordered_packet_arrives_right_behind_the_next_one():
    clock = FakeClock()
    tx, rx = faulty_pair("reorder=0.2,seed=9", clock=clock)
    sent = packets(400)
    send_all(tx, sent)
    clock.advance_ms(1000)
    tx.send_bytes(b"")                       # any call releases what is due
    got = received_chunks(rx)
    assert sorted(got) == sorted(sent)       # nothing lost, nothing added
    moved = sum(1 for i, p in enumerate(got) if p != sent[i])
    assert tx.faults["tx"].reordered > 40 and moved > 0
    index = {p: i for i, p in enumerate(sent)}
    # A packet is only ever overtaken by packets sent after it, by at most a few places.
    assert all(abs(index[p] - i) <= 8 for i, p in enumerate(got))


def test_a_reordered_packet_on_a_silent_link_leaves_after_the_hold_limit():
    clock = FakeClock()
    tx, rx = faulty_pair("reorder=1,seed=1", clock=clock)
    tx.send_bytes(packets(1)[0])
    assert rx.recv_bytes() == b""
    clock.now_ns += REORDER_HOLD_MAX_NS - 1
    tx.recv_bytes()
    assert rx.recv_bytes() == b""
    clock.now_ns += 1
    tx.recv_bytes()
    assert rx.recv_bytes() == packets(1)[0]


# --- delay and jitter ------------------------------------------------------------------------------
def test_delay_holds_every_packet_until_its_release_time():
    clock = FakeClock()
    tx, rx = faulty_pair("delay-ms=50", clock=clock)
    tx.send_bytes(b"first")
    clock.advance_ms(49.999)
    tx.recv_bytes()
    assert rx.recv_bytes() == b""
    clock.advance_ms(0.001)
    tx.recv_bytes()
    assert rx.recv_bytes() == b"first"
    assert tx.faults["tx"].delayed == 1


@pytest.mark.parametrize("delay_ms, jitter_ms", [(50, 20), (0, 20), (10, 10)])
def test_jitter_keeps_every_delay_within_delay_plus_or_minus_jitter(delay_ms, jitter_ms):
    clock = FakeClock()
    tx, rx = faulty_pair(f"delay-ms={delay_ms},jitter-ms={jitter_ms},seed=6", clock=clock)
    arrival_ms = {}
    sent = packets(200)
    for p in sent:
        tx.send_bytes(p)
    for step in range(0, 200):      # scan the clock in 0.5 ms steps
        for chunk in received_chunks(rx):
            arrival_ms[chunk] = step * 0.5
        clock.advance_ms(0.5)
        tx.recv_bytes()
    for chunk in received_chunks(rx):
        arrival_ms[chunk] = 100.0
    assert set(arrival_ms) == set(sent)
    low, high = max(0, delay_ms - jitter_ms), delay_ms + jitter_ms
    assert all(low - 0.5 <= t <= high + 0.5 for t in arrival_ms.values())
    assert max(arrival_ms.values()) - min(arrival_ms.values()) > 0.8 * (high - low)  # it really jitters


def test_received_packets_can_be_delayed_too_and_wait_readable_releases_them():
    clock = FakeClock()
    a, b = mem_links()
    rx = FaultyLink(a, FaultSpec.parse("delay-ms=30"), "rx", clock_ns=clock)
    sender, receiver = MavEndpoint(b, 1, 1), MavEndpoint(rx, 255, 190)
    sender.send(heartbeat())
    assert receiver.poll() == []                   # read off the wire, held in the queue
    assert rx.fileno() is None                     # select() could not see the queue
    clock.advance_ms(30)
    assert rx.wait_readable(0.0)
    assert [m.get_type() for m in receiver.poll()] == ["HEARTBEAT"]


def test_wait_readable_with_a_real_clock_returns_when_a_delayed_packet_falls_due():
    a, b = mem_links()
    rx = FaultyLink(a, FaultSpec.parse("delay-ms=40"), "rx")
    b.send_bytes(b"late")
    rx.recv_bytes()                                # taken off the wire, now queued
    assert rx.wait_readable(2.0)                   # generous: returns when due, not at 2 s
    assert rx.recv_bytes() == b"late"


# --- the link stays a link -------------------------------------------------------------------------
def test_an_all_zero_spec_is_transparent():
    tx, rx = faulty_pair("loss=0,seed=1")
    sent = packets(100)
    send_all(tx, sent)
    assert received_chunks(rx) == sent
    assert tx.faults["tx"].faults_injected == 0


def test_counters_of_the_wire_stay_the_inner_links():
    tx, rx = faulty_pair("loss=0.5,seed=2")
    send_all(tx, packets(100))
    assert tx.counters is tx.inner.counters
    assert tx.counters.packets_out == 100 - tx.faults["tx"].dropped


def test_closing_discards_the_queue_and_counts_it():
    clock = FakeClock()
    tx, rx = faulty_pair("delay-ms=100", clock=clock)
    send_all(tx, packets(5))
    tx.close()
    assert tx.faults["tx"].discarded_on_close == 5 and tx.closed and tx.inner.closed


def test_wrap_link_is_the_identity_without_a_spec_and_a_faulty_link_with_one():
    a, _ = mem_links()
    assert wrap_link(a, None) is a and wrap_link(a, "  ") is a
    wrapped = wrap_link(a, "loss=0.1", direction="rx")
    assert isinstance(wrapped, FaultyLink) and wrapped.direction == "rx" and "tx" not in wrapped.faults
    stats = wrapped.fault_stats()
    assert stats["spec"].startswith("loss=0.1,") and stats["rx"]["packets"] == 0


def test_a_bad_direction_is_refused_by_name():
    a, _ = mem_links()
    with pytest.raises(ValueError, match="'sideways'"):
        FaultyLink(a, FaultSpec(), "sideways")


def test_received_chunks_are_cut_into_frames_so_each_datagram_meets_its_own_fault():
    a, b = mem_links()
    endpoint = MavEndpoint(b, 1, 1)
    frames = [endpoint.encode(heartbeat()) for _ in range(3)]
    assert split_frames(b"".join(frames)) == frames
    assert split_frames(b"".join(frames)[:-3]) == frames[:2] + [frames[2][:-3]]
    assert split_frames(b"xyz" + frames[0]) == [b"xyz" + frames[0]]


def test_changing_one_probability_leaves_the_other_faults_decisions_where_they_were():
    def dropped_indices(text):
        tx, _ = faulty_pair(text)
        dropped = []
        for i, p in enumerate(packets(600)):
            before = tx.faults["tx"].dropped
            tx.send_bytes(p)
            if tx.faults["tx"].dropped > before:
                dropped.append(i)
        return dropped

    baseline = dropped_indices("loss=0.2,seed=3")
    assert 80 < len(baseline) < 160
    assert dropped_indices("loss=0.2,corrupt=0.5,dup=0.3,jitter-ms=5,seed=3") == baseline
    assert dropped_indices("loss=0.2,seed=4") != baseline
