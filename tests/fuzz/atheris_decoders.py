"""Coverage-guided fuzzing of the wire decoders with atheris (optional; NOT a project dependency).

    python tests/fuzz/atheris_decoders.py -atheris_runs=200000      # in an environment with atheris

One input = bytes fed to a MavEndpoint in chunks; every message it yields goes through the HIL
decoders. A broken property raises, which atheris reports as a crash with the input saved. The
same properties as the hypothesis fuzz (tests/fuzz/test_fuzz_framer.py), which is the gate.
"""
import sys

import atheris

with atheris.instrument_imports():
    from firmware_iface.codec import CRC_EXTRAS, MavEndpoint
    from firmware_iface.mav_framing import crc16_mcrf4xx
    from firmware_iface.hil_messages import ActuatorDecoder, StateDecoder, decode_heartbeat, decode_hil_state_quaternion
    from firmware_iface.links_memory import memory_pair
    from firmware_iface.signing import SignatureVerifier, SigningKey, UnsignedPolicy

RUNS = {"count": 0}
_KEY = SigningKey(bytes(range(1, 33)))


def repair_crcs(buf: bytearray) -> bytearray:
    """Give every complete candidate frame of a known id its correct CRC, so that mutated payloads
    get past the CRC (random bytes almost never do) and reach pymavlink and the HIL decoders."""
    i = buf.find(0xFD)
    while 0 <= i and i + 12 <= len(buf):
        plen, msg_id = buf[i + 1], buf[i + 7] | (buf[i + 8] << 8) | (buf[i + 9] << 16)
        end = i + 10 + plen
        if msg_id in CRC_EXTRAS and end + 2 <= len(buf):
            crc = crc16_mcrf4xx(bytes([CRC_EXTRAS[msg_id]]), crc16_mcrf4xx(bytes(buf[i + 1:end])))
            buf[end:end + 2] = crc.to_bytes(2, "little")
        i = buf.find(0xFD, i + 1)
    return buf


def one_input(data: bytes) -> None:
    RUNS["count"] += 1
    fdp = atheris.FuzzedDataProvider(data)
    signed = fdp.ConsumeBool()
    repair = fdp.ConsumeBool()
    ep = MavEndpoint(memory_pair()[0], 1, 1)
    if signed:
        ep.frame_filter = SignatureVerifier(_KEY, UnsignedPolicy.gcs(), new_stream_max_age_s=None)
    state, actuators = StateDecoder(), ActuatorDecoder()
    messages = []
    while fdp.remaining_bytes():
        chunk = bytearray(fdp.ConsumeBytes(fdp.ConsumeIntInRange(1, 300)))
        messages += ep.feed(bytes(repair_crcs(chunk) if repair else chunk))
    for msg in messages:
        state.decode(msg)
        actuators.decode(msg)
        decode_heartbeat(msg)
        decode_hil_state_quaternion(msg)
    framer, c = ep.framer.counters, ep.counters
    if c.parser_exceptions:
        raise AssertionError(f"an exception was caught inside the endpoint: {c.last_error}")
    if framer.bytes_in != framer.bytes_in_frames + framer.bytes_discarded + ep.framer.pending_bytes:
        raise AssertionError("bytes not accounted for")
    if framer.frames_ok != sum(c.msgs_in.values()) + sum(c.refused.values()) + c.decode_errors:
        raise AssertionError("frames not accounted for")
    if state.counters.accepted + state.counters.rejected_total != len(messages):
        raise AssertionError("state decoder outcomes not accounted for")


def main(argv) -> None:
    atheris.Setup(argv, one_input)
    try:
        atheris.Fuzz()
    finally:
        print(f"atheris cases run: {RUNS['count']}", flush=True)


if __name__ == "__main__":
    main(sys.argv)
