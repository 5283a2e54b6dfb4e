"""Faults over real loopback UDP: what the fault layer says it dropped is exactly what is missing."""
import pytest

from firmware_iface.codec import MavEndpoint
from firmware_iface.fault_injection import FaultSpec, FaultyLink, wrap_link
from faults_helpers import heartbeat, settle, udp_links

BATCH = 50   # drain between batches so the loopback socket buffer never overflows


@pytest.mark.slow
def test_ten_percent_loss_each_way_drops_what_the_counters_say_and_the_rest_arrives():
    with udp_links() as (bound, connected):
        # The bound side learns its peer from one datagram before the faults go on.
        connected.send_bytes(b"hello")
        assert bound.wait_readable(5.0) and bound.recv_bytes() == b"hello"
        sim = MavEndpoint(wrap_link(connected, "loss=0.1,seed=21"), 1, 25)
        autopilot = MavEndpoint(wrap_link(bound, "loss=0.1,seed=22"), 1, 1)
        got_by_autopilot, got_by_sim = 0, 0
        for _ in range(1000 // BATCH):
            for _ in range(BATCH):
                sim.send(heartbeat())
                autopilot.send(heartbeat())
            got_by_autopilot += len(settle(autopilot, 0.05))
            got_by_sim += len(settle(sim, 0.05))
        for sender, receiver, got in ((sim, autopilot, got_by_autopilot), (autopilot, sim, got_by_sim)):
            tx, rx = sender.link.faults["tx"], receiver.link.faults["rx"]
            lost = tx.dropped + rx.dropped
            assert tx.packets == 1000 and rx.packets == 1000 - tx.dropped   # the wire lost nothing
            assert got == 1000 - lost
            assert 0.13 < lost / 1000 < 0.25          # 1 - 0.9 ** 2 = 0.19 each way
            # The receiver's own sequence-gap counter sees the same losses independently
            # (losses before the first or after the last frame received leave no gap to see).
            assert lost - 2 <= receiver.counters.seq_lost <= lost


def test_delay_on_a_real_socket_holds_frames_back_and_then_delivers_them_all():
    with udp_links() as (bound, connected):
        sender = MavEndpoint(FaultyLink(connected, FaultSpec.parse("delay-ms=30,jitter-ms=10,seed=2"), "tx"), 1, 25)
        receiver = MavEndpoint(bound, 1, 1)
        for _ in range(20):
            sender.send(heartbeat())
        assert receiver.poll() == []        # nothing can be there yet: the earliest is due at 20 ms
        got = []
        for _ in range(100):
            sender.link.wait_readable(0.01)   # a polled sender releases its queue
            got += receiver.poll()
            if len(got) == 20:
                break
        assert len(got) == 20 and sender.link.faults["tx"].delayed == 20


def test_a_wrapped_bound_link_still_tells_its_ephemeral_address():
    # udpin:...:0 binds a port the peer must be told (the bench's ready file); a fault wrapper must not hide it
    with udp_links() as (bound, _connected):
        wrapped = wrap_link(bound, "loss=0.1,seed=1")
        assert bound.local_address[1] > 0
        assert wrapped.local_address == bound.local_address
        assert wrap_link(wrapped, "dup=0.1,seed=2").local_address == bound.local_address
