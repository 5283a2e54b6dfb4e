"""A "null-modem cable" made of two pseudo-terminal pairs, for tests and `auv-hil run --link pty`.

    with NullModem() as cable:
        sim_url = f"{cable.path_a},115200"       # the simulator opens this /dev/pts/N
        autopilot_url = f"{cable.path_b},115200"  # the autopilot opens that one

Each side opens an ordinary tty device through pyserial, exactly as it would open a USB-serial
adapter. A relay thread copies bytes between the two master ends. It keeps its own handle on both
slave ends so that a side may close and reopen its device (a restarted process) without the
master reporting EIO, and it never blocks on a full tty: bytes that do not fit are dropped and
counted, as a UART without flow control would lose them.

Fault seam (issue 7): `fault(direction, data) -> data` sees every chunk ("a->b" or "b->a") and may
corrupt, drop or insert bytes before they reach the other side.
"""
from __future__ import annotations

import errno
import os
import pty
import select
import threading
import tty
from collections.abc import Callable
from dataclasses import dataclass

ByteFault = Callable[[str, bytes], bytes]
READ_CHUNK_BYTES = 4096
MAX_PENDING_BYTES = 64 * 1024


@dataclass
class NullModemCounters:
    bytes_a_to_b: int = 0
    bytes_b_to_a: int = 0
    bytes_dropped: int = 0
    read_errors: int = 0


class _Pty:
    def __init__(self) -> None:
        self.master, self.slave = pty.openpty()
        # Raw from birth: no echo, no CR/LF translation, no line buffering, before anyone opens it.
        tty.setraw(self.slave)
        os.set_blocking(self.master, False)
        self.path = os.ttyname(self.slave)

    def close(self) -> None:
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass


class NullModem:
    """Two ptys joined by a relay thread; `path_a` and `path_b` are the device paths to open."""

    def __init__(self, fault: ByteFault | None = None) -> None:
        self.fault = fault
        self.counters = NullModemCounters()
        self._ptys: tuple[_Pty, _Pty] | None = None
        self._thread: threading.Thread | None = None
        self._wake_r = self._wake_w = -1
        self._stopping = threading.Event()
        self.error: BaseException | None = None

    @property
    def path_a(self) -> str:
        return self._require_started()[0].path

    @property
    def path_b(self) -> str:
        return self._require_started()[1].path

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _require_started(self) -> tuple[_Pty, _Pty]:
        if self._ptys is None:
            raise RuntimeError("NullModem is not started")
        return self._ptys

    def start(self) -> NullModem:
        """Create the ptys and start the relay; returns self."""
        if self._ptys is not None:
            raise RuntimeError("NullModem already started")
        self._ptys = (_Pty(), _Pty())
        self._wake_r, self._wake_w = os.pipe()
        self._thread = threading.Thread(target=self._relay, name="null-modem", daemon=True)
        self._thread.start()
        return self

    def stop(self, timeout_s: float = 2.0) -> None:
        """Stop the relay and close every descriptor. Idempotent."""
        if self._ptys is None:
            return
        self._stopping.set()
        try:
            os.write(self._wake_w, b"x")
        except OSError:
            pass
        if self._thread is not None:
            self._thread.join(timeout_s)
            if self._thread.is_alive():
                raise RuntimeError(f"null-modem relay did not stop within {timeout_s} s")
        for p in self._ptys:
            p.close()
        for fd in (self._wake_r, self._wake_w):
            os.close(fd)
        self._ptys = None
        self._thread = None

    def __enter__(self) -> NullModem:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    # --- the relay thread ------------------------------------------------------------------------
    def _relay(self) -> None:
        a, b = self._ptys
        pending = {a.master: bytearray(), b.master: bytearray()}   # bytes waiting to go INTO fd
        route = {a.master: (b.master, "a->b"), b.master: (a.master, "b->a")}
        try:
            while not self._stopping.is_set():
                writers = [fd for fd, data in pending.items() if data]
                readable, writable, _ = select.select([a.master, b.master, self._wake_r], writers, [])
                if self._wake_r in readable:
                    return
                for fd in readable:
                    self._carry(fd, route[fd], pending)
                for fd in writable:
                    self._flush(fd, pending[fd])
        except BaseException as exc:  # surfaced to the owner through .error; a thread cannot raise
            self.error = exc

    def _carry(self, source: int, route: tuple[int, str], pending: dict[int, bytearray]) -> None:
        target, direction = route
        try:
            data = os.read(source, READ_CHUNK_BYTES)
        except BlockingIOError:
            return
        except OSError as exc:
            if exc.errno != errno.EIO:
                raise
            self.counters.read_errors += 1
            return
        if not data:
            return
        if direction == "a->b":
            self.counters.bytes_a_to_b += len(data)
        else:
            self.counters.bytes_b_to_a += len(data)
        if self.fault is not None:
            data = self.fault(direction, data)
        queue = pending[target]
        room = MAX_PENDING_BYTES - len(queue)
        if len(data) > room:
            self.counters.bytes_dropped += len(data) - max(room, 0)
            data = data[:max(room, 0)]
        queue += data
        self._flush(target, queue)

    def _flush(self, target: int, queue: bytearray) -> None:
        if not queue:
            return
        try:
            written = os.write(target, queue)
        except BlockingIOError:
            return
        del queue[:written]


def main() -> int:
    """`python -m hil_sim.null_modem`: print the two device paths and relay until Ctrl-C."""
    with NullModem() as cable:
        print(f"{cable.path_a} <-> {cable.path_b}   (Ctrl-C to stop)", flush=True)
        try:
            threading.Event().wait()
        except KeyboardInterrupt:
            pass
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
