"""Fault injection on any Link: loss, duplication, reordering, delay, jitter and corruption, seeded.

    link = wrap_link(open_link("udpin:127.0.0.1:14560"), "loss=0.1,delay-ms=50,jitter-ms=20,seed=7")

The spec text (`FaultSpec.parse`) is a comma-separated list of KEY=VALUE:

    loss=P        probability that a packet is dropped                      0..1
    dup=P         probability that a packet is delivered twice              0..1
    reorder=P     probability that a packet is held back behind the next    0..1
    delay-ms=MS   fixed one-way delay added to every packet                 0..60000
    jitter-ms=MS  uniform extra delay in [-MS, +MS] (total clipped at 0)    0..60000
    corrupt=P     probability that one random bit of a packet is flipped    0..1
    seed=N        seed of the fault pattern (default 0)                     0..2**63-1

A packet is one `send_bytes` call on transmit (one datagram on UDP, one frame from the codec), and
on receive each MAVLink frame the received chunk cuts into by its length fields (which recovers the
datagrams on UDP), or the whole chunk when it does not cut cleanly (a partial read on a stream).
Per packet, in this order: loss (a lost packet meets no other fault), corruption, duplication (the
copy is the corrupted packet, with its own jitter), reordering, delay. Every draw comes from a
`random.Random` per direction seeded from the spec; the four fault decisions are drawn for every
packet whatever the outcome (bit positions and jitter only where used), so a seed and a call
sequence give one fault pattern, bit for bit, and changing one probability does not reshuffle
the others' decisions.

Delayed packets wait in a time-ordered queue and leave on the first call into the link (send,
recv, wait) at or after their release time: the link is polled, so the actual delay is the drawn
one plus up to one polling interval. The clock is injected (`clock_ns`, default time.monotonic_ns).

`ByteStreamFault` is the byte-level counterpart for `hil_sim.null_modem.NullModem(fault=...)`:
per byte loss, corruption and duplication on a pty cable (no timing faults there).
"""
from __future__ import annotations

import heapq
import math
import random
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

from firmware_iface.links import ForwardingLink, Link

ClockNs = Callable[[], int]

MAX_DELAY_MS = 60_000.0
MAX_SEED = (1 << 63) - 1
# A reordered packet waits for the next one; if none comes (a silent link) it leaves after this.
REORDER_HOLD_MAX_NS = 250_000_000
DIRECTIONS = ("both", "tx", "rx")

_PROBABILITY_KEYS = {"loss": "loss", "dup": "dup", "reorder": "reorder", "corrupt": "corrupt"}
_DELAY_KEYS = {"delay-ms": "delay_ms", "jitter-ms": "jitter_ms"}
SPEC_KEYS = ("loss", "dup", "reorder", "delay-ms", "jitter-ms", "corrupt", "seed")


def _spec_error(text: str, why: str) -> ValueError:
    return ValueError(f"bad fault spec {text!r}: {why} (keys: {', '.join(SPEC_KEYS)})")


@dataclass(frozen=True, slots=True)
class FaultSpec:
    """What to inject; probabilities per packet, delays in ms. All zero = a transparent link."""

    loss: float = 0.0
    dup: float = 0.0
    reorder: float = 0.0
    delay_ms: float = 0.0
    jitter_ms: float = 0.0
    corrupt: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for key, name in _PROBABILITY_KEYS.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
                raise ValueError(f"fault {key}={value!r}: must be a probability in 0..1")
        for key, name in _DELAY_KEYS.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= MAX_DELAY_MS:
                raise ValueError(f"fault {key}={value!r}: must be a number of ms in 0..{MAX_DELAY_MS:g}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or not 0 <= self.seed <= MAX_SEED:
            raise ValueError(f"fault seed={self.seed!r}: must be an integer in 0..2**63-1")

    @classmethod
    def parse(cls, text: str) -> FaultSpec:
        """`"loss=0.1,dup=0.02,delay-ms=50,seed=7"` -> FaultSpec; ValueError naming the bad key or value."""
        if not isinstance(text, str) or not text.strip():
            raise _spec_error(str(text), "empty")
        values: dict = {}
        for item in text.split(","):
            key, sep, raw = (part.strip() for part in item.partition("="))
            if not sep or not key:
                raise _spec_error(text, f"{item.strip()!r} is not KEY=VALUE")
            if key not in SPEC_KEYS:
                raise _spec_error(text, f"unknown key {key!r}")
            name = _PROBABILITY_KEYS.get(key) or _DELAY_KEYS.get(key) or key
            if name in values:
                raise _spec_error(text, f"key {key!r} given twice")
            values[name] = _parse_value(text, key, raw)
        try:
            return cls(**values)
        except ValueError as exc:
            raise _spec_error(text, str(exc)) from None

    def to_text(self) -> str:
        """The spec in `parse` syntax, every key present (for logs and run folders)."""
        return (f"loss={self.loss:g},dup={self.dup:g},reorder={self.reorder:g},delay-ms={self.delay_ms:g},"
                f"jitter-ms={self.jitter_ms:g},corrupt={self.corrupt:g},seed={self.seed}")

    @property
    def timed(self) -> bool:
        """True when packets can be held back (delay, jitter or reordering)."""
        return self.delay_ms > 0 or self.jitter_ms > 0 or self.reorder > 0


def _parse_value(text: str, key: str, raw: str):
    if key == "seed":
        if not raw.isdigit():
            raise _spec_error(text, f"seed={raw!r} is not a non-negative integer")
        return int(raw)
    try:
        value = float(raw)
    except ValueError:
        raise _spec_error(text, f"{key}={raw!r} is not a number") from None
    if not math.isfinite(value):
        raise _spec_error(text, f"{key}={raw!r} is not finite")
    return value


@dataclass(slots=True)
class FaultCounters:
    """Everything one direction of a FaultyLink did. `packets` = packets offered by the caller (tx)
    or cut from what the wire delivered (rx); `released` = packets handed on (copies included)."""

    packets: int = 0
    bytes: int = 0
    dropped: int = 0
    bytes_dropped: int = 0
    corrupted: int = 0
    duplicated: int = 0
    reordered: int = 0
    delayed: int = 0
    released: int = 0
    discarded_on_close: int = 0

    def as_dict(self) -> dict:
        return asdict(self)

    @property
    def faults_injected(self) -> int:
        """Losses + corruptions + duplications + reorderings (delays are not counted as faults)."""
        return self.dropped + self.corrupted + self.duplicated + self.reordered


def flip_bit(data: bytes, rng: random.Random) -> bytes:
    """`data` with one bit flipped, at a position drawn from `rng` (byte, then bit)."""
    index = rng.randrange(len(data))
    bit = rng.randrange(8)
    out = bytearray(data)
    out[index] ^= 1 << bit
    return bytes(out)


def split_frames(data: bytes) -> list[bytes]:
    """Cut received bytes into MAVLink frames by their length fields (v2 0xFD, v1 0xFE); the rest,
    from the first place that does not cut cleanly, stays one piece. No CRC check: this only finds
    the packet boundaries of a datagram link."""
    pieces: list[bytes] = []
    i, n = 0, len(data)
    while i < n:
        magic = data[i]
        total = 0
        if magic == 0xFD and i + 3 <= n:
            total = 12 + data[i + 1] + (13 if data[i + 2] & 1 else 0)
        elif magic == 0xFE and i + 2 <= n:
            total = 8 + data[i + 1]
        if total == 0 or i + total > n:
            pieces.append(bytes(data[i:]))
            break
        pieces.append(bytes(data[i:i + total]))
        i += total
    return pieces


class _FaultLane:
    """One direction: draws the faults for each packet and holds the delayed ones."""

    def __init__(self, spec: FaultSpec, name: str) -> None:
        self.spec = spec
        # String seeds are hashed with SHA-512 by random.Random: stable across runs and platforms.
        self.rng = random.Random(f"auv-fault:{spec.seed}:{name}")
        # Bit positions and jitter come from a second stream, so that the four decisions per
        # packet are the same sequence whatever the outcomes and the other probabilities.
        self.detail_rng = random.Random(f"auv-fault-detail:{spec.seed}:{name}")
        self.counters = FaultCounters()
        self._queue: list[tuple[int, int, bytes]] = []      # (release_ns, order, packet)
        self._held: list[tuple[int, int, bytes]] = []       # reordered: (release_ns, held_since_ns, packet)
        self._order = 0
        self._delay_ns = int(round(spec.delay_ms * 1e6))
        self._jitter_ns = int(round(spec.jitter_ms * 1e6))

    @property
    def pending(self) -> int:
        return len(self._queue) + len(self._held)

    def _push(self, release_ns: int, packet: bytes) -> None:
        heapq.heappush(self._queue, (release_ns, self._order, packet))
        self._order += 1

    def _release_time(self, now_ns: int) -> int:
        delay = self._delay_ns
        if self._jitter_ns:
            delay += int(round((2.0 * self.detail_rng.random() - 1.0) * self._jitter_ns))
        return now_ns + max(0, delay)

    def admit(self, packet: bytes, now_ns: int) -> None:
        """Apply the spec to one packet and queue what survives."""
        spec, rng, c = self.spec, self.rng, self.counters
        c.packets += 1
        c.bytes += len(packet)
        lost = rng.random() < spec.loss
        corrupt = rng.random() < spec.corrupt
        duplicate = rng.random() < spec.dup
        reorder = rng.random() < spec.reorder
        if lost:
            c.dropped += 1
            c.bytes_dropped += len(packet)
            return
        if corrupt:
            packet = flip_bit(packet, self.detail_rng)
            c.corrupted += 1
        copies = [packet, packet] if duplicate else [packet]
        if duplicate:
            c.duplicated += 1
        timed = [(self._release_time(now_ns), copy) for copy in copies]
        if any(release > now_ns for release, _ in timed):
            c.delayed += 1
        if reorder:
            c.reordered += 1
            self._held.extend((release, now_ns, copy) for release, copy in timed)
            return
        for release, copy in timed:
            self._push(release, copy)
        # Whatever was held back goes out right behind this packet: that is the reordering.
        behind = max(release for release, _ in timed)
        for release, _, held in self._held:
            self._push(max(release, behind), held)
        self._held.clear()

    def release(self, now_ns: int) -> list[bytes]:
        """The packets due at `now_ns`, in release order (ties in arrival order)."""
        if self._held and now_ns - self._held[0][1] >= REORDER_HOLD_MAX_NS:
            for release, _, held in self._held:
                self._push(max(release, now_ns), held)
            self._held.clear()
        out = []
        queue = self._queue
        while queue and queue[0][0] <= now_ns:
            out.append(heapq.heappop(queue)[2])
        self.counters.released += len(out)
        return out

    def next_release_ns(self) -> int | None:
        """When the next queued or held packet falls due (None when nothing waits)."""
        times = []
        if self._queue:
            times.append(self._queue[0][0])
        if self._held:
            times.append(self._held[0][1] + REORDER_HOLD_MAX_NS)
        return min(times) if times else None

    def discard(self) -> None:
        self.counters.discarded_on_close += self.pending
        self._queue.clear()
        self._held.clear()


class FaultyLink(ForwardingLink):
    """A Link that injects the faults of `spec` on the way out ("tx"), in ("rx") or both.

    Counters: `faults[direction]` (FaultCounters) for what was injected; `counters` stays the inner
    link's, i.e. what really crossed the wire. Thread-safe (one lock around the lanes).
    """

    def __init__(self, inner: Link, spec: FaultSpec, direction: str = "both", *,
                 clock_ns: ClockNs = time.monotonic_ns) -> None:
        if direction not in DIRECTIONS:
            raise ValueError(f"fault direction {direction!r}: expected one of {', '.join(DIRECTIONS)}")
        if not isinstance(spec, FaultSpec):
            raise TypeError(f"spec must be a FaultSpec, got {type(spec).__name__}")
        super().__init__(inner)
        self.spec = spec
        self.direction = direction
        self._clock_ns = clock_ns
        self._lock = threading.Lock()
        self._tx = _FaultLane(spec, "tx") if direction in ("both", "tx") else None
        self._rx = _FaultLane(spec, "rx") if direction in ("both", "rx") else None
        self.faults = {name: lane.counters for name, lane in (("tx", self._tx), ("rx", self._rx)) if lane}

    # --- transmit ------------------------------------------------------------------------------
    def send_bytes(self, data: bytes) -> None:
        self._check_open()
        if self._tx is None:
            self.inner.send_bytes(data)
            return
        if not data:            # nothing to fault; never put an empty datagram on the wire
            self._pump_tx()
            return
        with self._lock:
            now = self._clock_ns()
            self._tx.admit(bytes(data), now)
            due = self._tx.release(now)
        for packet in due:
            self.inner.send_bytes(packet)

    def _pump_tx(self) -> None:
        if self._tx is None or not self._tx.pending:
            return
        with self._lock:
            due = self._tx.release(self._clock_ns())
        for packet in due:
            self.inner.send_bytes(packet)

    # --- receive -------------------------------------------------------------------------------
    def recv_bytes(self) -> bytes:
        self._check_open()
        self._pump_tx()
        data = self.inner.recv_bytes()
        if self._rx is None:
            return data
        with self._lock:
            now = self._clock_ns()
            for packet in split_frames(data) if data else ():
                self._rx.admit(packet, now)
            return b"".join(self._rx.release(now))

    def wait_readable(self, timeout_s: float) -> bool:
        """Wait up to `timeout_s` for data, releasing delayed packets of both directions as they
        fall due. True when a received packet is due, or the wire has bytes (which a delay may
        still hold back: callers poll in a loop anyway)."""
        self._check_open()
        deadline = self._clock_ns() + int(max(0.0, timeout_s) * 1e9)
        rounds = 2 + sum(lane.pending for lane in (self._tx, self._rx) if lane is not None)
        # Bounded: each round ends at the deadline or at one queued packet's release time.
        for _ in range(rounds):
            self._pump_tx()
            now = self._clock_ns()
            if self._rx_due(now):
                return True
            next_ns = deadline
            with self._lock:
                for lane in (self._tx, self._rx):
                    due = lane.next_release_ns() if lane is not None else None
                    if due is not None:
                        next_ns = min(next_ns, due)
            if self.inner.wait_readable(max(0, next_ns - now) / 1e9):
                return True
            if self._clock_ns() >= deadline:
                break
        self._pump_tx()
        return self._rx_due(self._clock_ns())

    def _rx_due(self, now_ns: int) -> bool:
        if self._rx is None:
            return False
        with self._lock:
            due = self._rx.next_release_ns()
        return due is not None and due <= now_ns

    def fileno(self) -> int | None:
        # Received packets held in our queue are invisible to select(): make callers use wait_readable.
        if self._rx is not None and self.spec.timed:
            return None
        return self.inner.fileno()

    def close(self) -> None:
        with self._lock:
            for lane in (self._tx, self._rx):
                if lane is not None:
                    lane.discard()
        super().close()

    # --- reporting -----------------------------------------------------------------------------
    def fault_stats(self) -> dict:
        """The spec, the direction and the counters of each faulted direction, JSON-able."""
        return {"spec": self.spec.to_text(), "direction": self.direction,
                **{name: counters.as_dict() for name, counters in self.faults.items()}}

    def __repr__(self) -> str:
        return f"<FaultyLink {self.direction} {self.spec.to_text()} over {self.inner!r}>"


def wrap_link(link: Link, fault_text: str | None, *, direction: str = "both",
              clock_ns: ClockNs = time.monotonic_ns) -> Link:
    """The `--fault` factory: `link` itself when `fault_text` is None or empty, else a FaultyLink.
    ValueError (naming the bad key or value) for a bad spec."""
    if fault_text is None or not fault_text.strip():
        return link
    return FaultyLink(link, FaultSpec.parse(fault_text), direction, clock_ns=clock_ns)


# --- byte streams (the pty null modem) ---------------------------------------------------------------
@dataclass(slots=True)
class ByteFaultCounters:
    """Per direction of a cable: bytes seen, and bytes dropped / corrupted / duplicated."""

    bytes_seen: int = 0
    bytes_dropped: int = 0
    bytes_corrupted: int = 0
    bytes_duplicated: int = 0

    def as_dict(self) -> dict:
        return asdict(self)


def _fault_positions(rng: random.Random, p: float, n: int) -> set[int]:
    """Indices in range(n) each chosen with probability p, drawn by geometric gaps (cost ~ p*n)."""
    if p <= 0.0 or n == 0:
        return set()
    if p >= 1.0:
        return set(range(n))
    log_q = math.log1p(-p)
    chosen, index = set(), -1
    for _ in range(n):
        index += 1 + int(math.log(1.0 - rng.random()) / log_q)
        if index >= n:
            break
        chosen.add(index)
    return chosen


@dataclass
class ByteStreamFault:
    """`fault(direction, data) -> data` for NullModem: each byte is dropped with probability
    `loss`, else has one random bit flipped with probability `corrupt`, and is then doubled with
    probability `dup`. Delay, jitter and reordering are refused (a UART has no packets to hold)."""

    spec: FaultSpec
    directions: tuple = ("a->b", "b->a")
    counters: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for key, name in (("delay-ms", "delay_ms"), ("jitter-ms", "jitter_ms"), ("reorder", "reorder")):
            if getattr(self.spec, name):
                raise ValueError(f"fault {key} is not supported on a byte stream (use loss, dup, corrupt, seed)")
        self._rngs = {d: random.Random(f"auv-byte-fault:{self.spec.seed}:{d}") for d in self.directions}
        self.counters = {d: ByteFaultCounters() for d in self.directions}

    def __call__(self, direction: str, data: bytes) -> bytes:
        rng = self._rngs.get(direction)
        if rng is None or not data:
            return data
        c = self.counters[direction]
        n = len(data)
        c.bytes_seen += n
        dropped = _fault_positions(rng, self.spec.loss, n)
        corrupted = _fault_positions(rng, self.spec.corrupt, n) - dropped
        doubled = _fault_positions(rng, self.spec.dup, n) - dropped
        if not (dropped or corrupted or doubled):
            return data
        out = bytearray()
        for i, byte in enumerate(data):
            if i in dropped:
                continue
            if i in corrupted:
                byte ^= 1 << rng.randrange(8)
            out.append(byte)
            if i in doubled:
                out.append(byte)
        c.bytes_dropped += len(dropped)
        c.bytes_corrupted += len(corrupted)
        c.bytes_duplicated += len(doubled)
        return bytes(out)


def byte_fault(fault_text: str | None, directions: tuple = ("a->b", "b->a")) -> ByteStreamFault | None:
    """The `--fault` factory for `--link pty`: None when `fault_text` is None or empty."""
    if fault_text is None or not fault_text.strip():
        return None
    return ByteStreamFault(FaultSpec.parse(fault_text), directions)


__all__ = ["FaultSpec", "FaultCounters", "FaultyLink", "wrap_link", "ByteStreamFault", "ByteFaultCounters",
           "byte_fault", "split_frames", "flip_bit", "SPEC_KEYS", "REORDER_HOLD_MAX_NS"]
