"""In-process links for unit tests: `memory_pair()` or two opens of `mem:NAME`.

Each end has an inbox of byte chunks guarded by one condition variable shared by the pair, so
`wait_readable` really blocks (thread-safe: one end may live in a test's helper thread).
"""
from __future__ import annotations

import threading
from collections import deque

from firmware_iface.links import Link, LinkSpec

DEFAULT_CAPACITY_BYTES = 1 << 20


class MemoryLink(Link):
    """One end of an in-memory pair. Sends to a closed peer, or beyond the peer's inbox capacity,
    are counted as send errors and dropped (as a full socket buffer would drop them)."""

    def __init__(self, url: str, condition: threading.Condition, capacity_bytes: int) -> None:
        super().__init__(url)
        self._condition = condition
        self._inbox: deque[bytes] = deque()
        self._inbox_bytes = 0
        self._capacity_bytes = capacity_bytes
        self.peer: MemoryLink | None = None

    def send_bytes(self, data: bytes) -> None:
        self._check_open()
        peer = self.peer
        with self._condition:
            if peer is None or peer.closed:
                self._count_send_error("peer closed")
                return
            if peer._inbox_bytes + len(data) > peer._capacity_bytes:
                self._count_send_error(f"peer inbox full ({peer._capacity_bytes} bytes)")
                return
            peer._inbox.append(bytes(data))
            peer._inbox_bytes += len(data)
            self._count_out(len(data))
            self._condition.notify_all()

    def recv_bytes(self) -> bytes:
        self._check_open()
        with self._condition:
            if not self._inbox:
                return b""
            chunks = list(self._inbox)
            self._inbox.clear()
            self._inbox_bytes = 0
        for chunk in chunks:
            self._count_in(len(chunk))
        return b"".join(chunks)

    def wait_readable(self, timeout_s: float) -> bool:
        self._check_open()
        with self._condition:
            return self._condition.wait_for(lambda: bool(self._inbox), timeout=max(0.0, timeout_s))

    def close(self) -> None:
        with self._condition:
            super().close()
            self._condition.notify_all()


def memory_pair(name: str = "pair", capacity_bytes: int = DEFAULT_CAPACITY_BYTES) -> tuple[MemoryLink, MemoryLink]:
    """Two joined in-memory links; what one sends the other receives, chunk boundaries kept."""
    condition = threading.Condition()
    end_a = MemoryLink(f"mem:{name}#a", condition, capacity_bytes)
    end_b = MemoryLink(f"mem:{name}#b", condition, capacity_bytes)
    end_a.peer, end_b.peer = end_b, end_a
    return end_a, end_b


class _MemoryRegistry:
    """Names whose first end has been opened and whose second end waits for its opener."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._waiting: dict[str, MemoryLink] = {}

    def open(self, spec: LinkSpec) -> MemoryLink:
        with self._lock:
            waiting = self._waiting.pop(spec.name, None)
            if waiting is not None:
                return waiting
            first, second = memory_pair(spec.name)
            first.url, second.url = spec.url, spec.url
            self._waiting[spec.name] = second
            return first


# Test-only rendezvous for `mem:NAME` URLs; a process-wide table is what lets two parts of one
# test open the same URL string without passing objects around.
_REGISTRY = _MemoryRegistry()


def open_named_memory(spec: LinkSpec) -> MemoryLink:
    """First open of mem:NAME creates a pair and returns one end; the second open returns the other."""
    return _REGISTRY.open(spec)
