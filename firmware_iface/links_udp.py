"""UDP links: `udpin` (bind, reply to the last sender) and `udpout` (send to a fixed peer)."""
from __future__ import annotations

import errno
import select
import socket

from firmware_iface.links import Link, LinkOpenError, LinkSpec

MAX_DATAGRAM_BYTES = 65535
# Bounded drain per recv_bytes call so one flooded socket cannot starve the caller's frame.
MAX_DATAGRAMS_PER_RECV = 256


def _resolve(spec: LinkSpec) -> tuple[int, tuple]:
    """Resolve HOST:PORT, preferring IPv4 so that "localhost" meets a peer bound on 127.0.0.1."""
    for family in (socket.AF_INET, socket.AF_INET6):
        try:
            infos = socket.getaddrinfo(spec.host, spec.port, family, socket.SOCK_DGRAM)
        except socket.gaierror:
            continue
        if infos:
            return infos[0][0], infos[0][4]
    raise LinkOpenError(errno.EADDRNOTAVAIL, f"{spec.url}: cannot resolve host {spec.host!r}")


class _UdpLink(Link):
    def __init__(self, url: str, sock: socket.socket) -> None:
        super().__init__(url)
        self._sock = sock
        self._sock.setblocking(False)

    @property
    def local_address(self) -> tuple[str, int]:
        """(host, port) this socket is bound to (the ephemeral port when PORT was 0)."""
        address = self._sock.getsockname()
        return address[0], address[1]

    def fileno(self) -> int | None:
        return None if self._closed else self._sock.fileno()

    def wait_readable(self, timeout_s: float) -> bool:
        self._check_open()
        readable, _, _ = select.select([self._sock], [], [], max(0.0, timeout_s))
        return bool(readable)

    def close(self) -> None:
        if not self._closed:
            self._sock.close()
        super().close()

    def _receive(self) -> list[tuple[bytes, tuple]]:
        datagrams = []
        for _ in range(MAX_DATAGRAMS_PER_RECV):
            try:
                data, address = self._sock.recvfrom(MAX_DATAGRAM_BYTES)
            except (BlockingIOError, InterruptedError):
                break
            except OSError as exc:
                # ECONNREFUSED here is the ICMP answer to an earlier send: the peer is not up yet.
                self._count_recv_error(exc.strerror or str(exc))
                break
            self._count_in(len(data))
            datagrams.append((data, address))
        return datagrams

    def _transmit(self, data: bytes, address: tuple | None) -> None:
        try:
            if address is None:
                sent = self._sock.send(data)
            else:
                sent = self._sock.sendto(data, address)
        except OSError as exc:
            self._count_send_error(exc.strerror or str(exc))
            return
        if sent != len(data):
            self._count_send_error(f"short datagram {sent}/{len(data)} bytes")
            return
        self._count_out(sent)


class UdpInLink(_UdpLink):
    """Bound UDP socket. Replies go to whoever sent the newest datagram; before anyone has sent,
    a send is counted as an error ("no peer yet") and dropped."""

    def __init__(self, spec: LinkSpec) -> None:
        family, address = _resolve(spec)
        sock = socket.socket(family, socket.SOCK_DGRAM)
        try:
            sock.bind(address)
        except OSError as exc:
            sock.close()
            raise LinkOpenError(exc.errno, f"{spec.url}: cannot bind: {exc.strerror}") from exc
        super().__init__(spec.url, sock)
        self.peer: tuple | None = None

    def send_bytes(self, data: bytes) -> None:
        self._check_open()
        if self.peer is None:
            self._count_send_error("no peer yet (nothing received)")
            return
        self._transmit(data, self.peer)

    def recv_bytes(self) -> bytes:
        self._check_open()
        datagrams = self._receive()
        if not datagrams:
            return b""
        self.peer = datagrams[-1][1]
        return b"".join(data for data, _ in datagrams)


class UdpOutLink(_UdpLink):
    """UDP socket connected to HOST:PORT: the kernel drops datagrams from anyone else and reports
    ECONNREFUSED while the peer is not up (counted, not raised)."""

    def __init__(self, spec: LinkSpec) -> None:
        family, address = _resolve(spec)
        sock = socket.socket(family, socket.SOCK_DGRAM)
        try:
            sock.connect(address)
        except OSError as exc:
            sock.close()
            raise LinkOpenError(exc.errno, f"{spec.url}: cannot connect: {exc.strerror}") from exc
        super().__init__(spec.url, sock)
        self.peer = address

    def send_bytes(self, data: bytes) -> None:
        self._check_open()
        self._transmit(data, None)

    def recv_bytes(self) -> bytes:
        self._check_open()
        return b"".join(data for data, _ in self._receive())


def open_udp(spec: LinkSpec) -> Link:
    """Open a udpin or udpout link from a parsed spec."""
    return UdpInLink(spec) if spec.kind == "udpin" else UdpOutLink(spec)
