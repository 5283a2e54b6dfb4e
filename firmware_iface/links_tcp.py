"""TCP links: `tcp` (client) and `tcpin` (server whose newest client is the peer).

TCP is a byte stream: the codec reframes, so a send split or merged by the kernel is harmless.
Nagle is off (TCP_NODELAY): lockstep HIL is a ping-pong of small frames and 40 ms of delayed ACK
per exchange would cap it far below the required speed.
"""
from __future__ import annotations

import errno
import select
import socket
import time

from firmware_iface.links import Link, LinkOpenError, LinkSpec

CONNECT_TIMEOUT_S = 5.0
SEND_TIMEOUT_S = 1.0
MAX_RECV_CHUNKS = 64
RECV_CHUNK_BYTES = 65536


def _tune(sock: socket.socket) -> None:
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    sock.setblocking(False)


class _TcpStream:
    """Non-blocking send/receive on one connected socket, with counting done by the owner."""

    def __init__(self, sock: socket.socket) -> None:
        _tune(sock)
        self.sock = sock
        self.peer_closed = False

    def send_all(self, data: bytes, timeout_s: float) -> str | None:
        """Send everything or return the reason it could not be sent."""
        view = memoryview(data)
        deadline = time.monotonic() + timeout_s
        while view:
            try:
                sent = self.sock.send(view)
            except (BlockingIOError, InterruptedError):
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return f"send timeout after {timeout_s} s ({len(view)} bytes unsent)"
                select.select([], [self.sock], [], remaining)
                continue
            except OSError as exc:
                self.peer_closed = True
                return exc.strerror or str(exc)
            view = view[sent:]
        return None

    def receive(self) -> tuple[bytes, str | None]:
        chunks = []
        for _ in range(MAX_RECV_CHUNKS):
            try:
                chunk = self.sock.recv(RECV_CHUNK_BYTES)
            except (BlockingIOError, InterruptedError):
                break
            except OSError as exc:
                self.peer_closed = True
                return b"".join(chunks), exc.strerror or str(exc)
            if not chunk:
                self.peer_closed = True
                return b"".join(chunks), "peer closed the connection"
            chunks.append(chunk)
        return b"".join(chunks), None


def _send_counted(link: Link, stream: _TcpStream, data: bytes) -> None:
    """Send all of `data` on `stream`, counting the bytes or the error on `link`."""
    error = stream.send_all(data, SEND_TIMEOUT_S)
    if error is None:
        link._count_out(len(data))
    else:
        link._count_send_error(error)


def _receive_counted(link: Link, stream: _TcpStream) -> bytes:
    """What `stream` has now (b"" if nothing), counting the bytes and any error on `link`."""
    data, error = stream.receive()
    if data:
        link._count_in(len(data))
    if error is not None:
        link._count_recv_error(error)
    return data


class TcpClientLink(Link):
    """Connects at open (LinkOpenError if the server is not there within CONNECT_TIMEOUT_S)."""

    def __init__(self, spec: LinkSpec, connect_timeout_s: float = CONNECT_TIMEOUT_S) -> None:
        super().__init__(spec.url)
        try:
            sock = socket.create_connection((spec.host, spec.port), timeout=connect_timeout_s)
        except OSError as exc:
            raise LinkOpenError(exc.errno or errno.ECONNREFUSED,
                                f"{spec.url}: cannot connect: {exc.strerror or exc}") from exc
        self._stream = _TcpStream(sock)

    @property
    def local_address(self) -> tuple[str, int]:
        address = self._stream.sock.getsockname()
        return address[0], address[1]

    @property
    def peer_closed(self) -> bool:
        return self._stream.peer_closed

    def fileno(self) -> int | None:
        return None if self._closed else self._stream.sock.fileno()

    def send_bytes(self, data: bytes) -> None:
        self._check_open()
        if self._stream.peer_closed:
            self._count_send_error("peer closed the connection")
            return
        _send_counted(self, self._stream, data)

    def recv_bytes(self) -> bytes:
        self._check_open()
        if self._stream.peer_closed:
            return b""
        return _receive_counted(self, self._stream)

    def wait_readable(self, timeout_s: float) -> bool:
        self._check_open()
        if self._stream.peer_closed:
            time.sleep(max(0.0, timeout_s))
            return False
        readable, _, _ = select.select([self._stream.sock], [], [], max(0.0, timeout_s))
        return bool(readable)

    def close(self) -> None:
        if not self._closed:
            self._stream.sock.close()
        super().close()


class TcpServerLink(Link):
    """Listens on HOST:PORT. A new client replaces the previous one, so a restarted peer is
    served without restarting this side. Sends before any client are counted as errors."""

    def __init__(self, spec: LinkSpec) -> None:
        super().__init__(spec.url)
        family = socket.AF_INET6 if ":" in spec.host else socket.AF_INET
        listener = socket.socket(family, socket.SOCK_STREAM)
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            listener.bind((spec.host, spec.port))
            listener.listen(4)
        except OSError as exc:
            listener.close()
            raise LinkOpenError(exc.errno, f"{spec.url}: cannot listen: {exc.strerror}") from exc
        listener.setblocking(False)
        self._listener = listener
        self._stream: _TcpStream | None = None
        self.connections_accepted = 0

    @property
    def local_address(self) -> tuple[str, int]:
        address = self._listener.getsockname()
        return address[0], address[1]

    @property
    def connected(self) -> bool:
        return self._stream is not None and not self._stream.peer_closed

    def _accept_pending(self) -> None:
        while True:
            try:
                sock, _ = self._listener.accept()
            except (BlockingIOError, InterruptedError):
                return
            except OSError as exc:
                self._count_recv_error(f"accept: {exc.strerror or exc}")
                return
            if self._stream is not None:
                self._stream.sock.close()
            self._stream = _TcpStream(sock)
            self.connections_accepted += 1

    def fileno(self) -> int | None:
        """The client's socket while one is connected, else the listener's. It changes when a
        client arrives or leaves, so re-read it before each select (or use wait_readable)."""
        if self._closed:
            return None
        if self.connected:
            return self._stream.sock.fileno()
        return self._listener.fileno()

    def send_bytes(self, data: bytes) -> None:
        self._check_open()
        self._accept_pending()
        if not self.connected:
            self._count_send_error("no client connected")
            return
        _send_counted(self, self._stream, data)

    def recv_bytes(self) -> bytes:
        self._check_open()
        self._accept_pending()
        if not self.connected:
            return b""
        return _receive_counted(self, self._stream)

    def wait_readable(self, timeout_s: float) -> bool:
        self._check_open()
        deadline = time.monotonic() + max(0.0, timeout_s)
        while True:
            handles = [self._listener]
            if self.connected:
                handles.append(self._stream.sock)
            readable, _, _ = select.select(handles, [], [], max(0.0, deadline - time.monotonic()))
            if not readable:
                return False
            if self._stream is not None and self._stream.sock in readable:
                return True
            self._accept_pending()  # only the listener fired: take the client, keep waiting
            if time.monotonic() >= deadline:
                return False

    def close(self) -> None:
        if not self._closed:
            if self._stream is not None:
                self._stream.sock.close()
            self._listener.close()
        super().close()


def open_tcp(spec: LinkSpec) -> Link:
    """Open a tcp (client) or tcpin (server) link from a parsed spec."""
    return TcpClientLink(spec) if spec.kind == "tcp" else TcpServerLink(spec)
