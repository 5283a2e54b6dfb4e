"""Serial links through pyserial: a device (`/dev/ttyUSB0,115200`, `/dev/pts/5,115200`) or any
pyserial URL (`loop://`, `spy://...`), which pymavlink itself does not accept.

Reads never block (timeout 0). Writes block at most WRITE_TIMEOUT_S: a UART drains at baud/10
bytes per second, so a full kernel buffer means the far end is not reading; the frame is then
counted as a send error rather than stalling the caller's control frame.
"""
from __future__ import annotations

import select
import time

import serial

from firmware_iface.links import Link, LinkOpenError, LinkSpec

WRITE_TIMEOUT_S = 0.5
READ_CHUNK_BYTES = 4096
MAX_READ_CHUNKS = 64
# Polling step for pyserial URL handlers without an OS handle (loop://): coarse but bounded.
POLL_STEP_S = 0.001


class SerialLink(Link):
    """A pyserial port in raw 8N1 mode at `baud`."""

    def __init__(self, spec: LinkSpec) -> None:
        super().__init__(spec.url)
        self.baud = spec.baud
        self.device = spec.device
        try:
            if spec.kind == "serial":
                port = serial.Serial(port=spec.device, baudrate=spec.baud, bytesize=8, parity="N",
                                     stopbits=1, timeout=0, write_timeout=WRITE_TIMEOUT_S)
            else:
                port = serial.serial_for_url(spec.device, baudrate=spec.baud, timeout=0,
                                             write_timeout=WRITE_TIMEOUT_S)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise LinkOpenError(f"{spec.url}: cannot open serial port: {exc}") from exc
        self._port = port
        self._fd = self._find_fd(port)
        # Set when a read failed (device gone): a vanished pty stays "readable" forever, so the
        # next wait sleeps instead of letting the caller spin on errors.
        self._read_failed = False

    @staticmethod
    def _find_fd(port) -> int | None:
        try:
            fd = port.fileno()
        except (AttributeError, NotImplementedError, OSError, ValueError, serial.SerialException):
            return None
        return fd if isinstance(fd, int) and fd >= 0 else None

    def fileno(self) -> int | None:
        return None if self._closed else self._fd

    def send_bytes(self, data: bytes) -> None:
        self._check_open()
        try:
            written = self._port.write(data)
        except serial.SerialTimeoutException:
            self._count_send_error(f"write timeout after {WRITE_TIMEOUT_S} s (far end not reading)")
            return
        except (serial.SerialException, OSError) as exc:
            self._count_send_error(str(exc))
            return
        if written is not None and written != len(data):
            self._count_send_error(f"short write {written}/{len(data)} bytes")
            return
        self._count_out(len(data))

    def recv_bytes(self) -> bytes:
        self._check_open()
        chunks = []
        for _ in range(MAX_READ_CHUNKS):
            try:
                chunk = self._port.read(READ_CHUNK_BYTES)
            except (serial.SerialException, OSError) as exc:
                # A pty whose other end went away reports "readiness but no data": count, carry on.
                self._count_recv_error(str(exc))
                self._read_failed = True
                break
            if not chunk:
                break
            chunks.append(chunk)
            if len(chunk) < READ_CHUNK_BYTES:
                break
        data = b"".join(chunks)
        if data:
            self._count_in(len(data))
        return data

    def wait_readable(self, timeout_s: float) -> bool:
        self._check_open()
        timeout_s = max(0.0, timeout_s)
        if self._read_failed:
            self._read_failed = False
            time.sleep(timeout_s)
            return False
        if self._fd is not None:
            try:
                readable, _, _ = select.select([self._fd], [], [], timeout_s)
            except OSError as exc:
                self._count_recv_error(f"select: {exc}")
                return False
            return bool(readable)
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                if self._port.in_waiting > 0:
                    return True
            except (serial.SerialException, OSError) as exc:
                self._count_recv_error(str(exc))
                return False
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return False
            time.sleep(min(POLL_STEP_S, remaining))

    def close(self) -> None:
        if not self._closed:
            try:
                self._port.close()
            except (serial.SerialException, OSError):
                pass  # closing a port whose device vanished: nothing left to release
        super().close()


def open_serial(spec: LinkSpec) -> Link:
    """Open a serial device or pyserial URL from a parsed spec."""
    return SerialLink(spec)
