"""Byte transports for MAVLink, opened from pymavlink-style URLs: `open_link(url) -> Link`.

A Link moves bytes and nothing else: framing and parsing live in `codec`, so every transport
(UDP, TCP, serial, pyserial URLs, in-memory) is interchangeable under the codec, and a fault
injector (issue 7) can wrap any Link because the interface is this one small class.

URLs (see docs/hil-interface.md):
    udpin:HOST:PORT     bind, receive from anyone, reply to the last sender   (udp: is an alias)
    udpout:HOST:PORT    send to HOST:PORT, receive its replies
    tcp:HOST:PORT       connect as a client
    tcpin:HOST:PORT     listen; the newest client connection is the peer
    DEVICE,BAUD         a serial device through pyserial, e.g. /dev/ttyUSB0,115200
    SCHEME://...[,BAUD] any pyserial URL (loop://, spy://, socket://, rfc2217://)
    mem:NAME            in-process pair for tests: the first two opens of NAME are joined
PORT 0 on udpin/tcpin binds an ephemeral port (see `local_address`), which is what tests use.
"""
from __future__ import annotations

import importlib.util
from abc import ABC, abstractmethod
from dataclasses import asdict, dataclass

MAX_BAUD = 20_000_000


class LinkOpenError(OSError):
    """A well-formed URL whose transport could not be opened (no device, connection refused)."""


@dataclass(slots=True)
class LinkCounters:
    """Traffic and error counts of one link since it was opened. "Packets" are datagrams on UDP,
    send calls / non-empty reads on streams."""

    bytes_in: int = 0
    bytes_out: int = 0
    packets_in: int = 0
    packets_out: int = 0
    send_errors: int = 0
    recv_errors: int = 0
    last_error: str = ""

    def as_dict(self) -> dict:
        return asdict(self)


class Link(ABC):
    """One bidirectional byte channel. Non-blocking except `wait_readable`.

    Sending never raises for transport trouble (peer not up, buffer full, line gone): the error is
    counted in `counters.send_errors` with `counters.last_error`, because a HIL peer that is not up
    yet is normal. Using a closed link is a programming error and raises ValueError.
    """

    def __init__(self, url: str) -> None:
        self.url = url
        self.counters = LinkCounters()
        self._closed = False

    # --- the interface -------------------------------------------------------------------------
    @abstractmethod
    def send_bytes(self, data: bytes) -> None:
        """Queue `data` for the peer; transport errors are counted, not raised."""

    @abstractmethod
    def recv_bytes(self) -> bytes:
        """Everything readable now, without blocking; b"" when nothing is waiting."""

    @abstractmethod
    def wait_readable(self, timeout_s: float) -> bool:
        """Block up to `timeout_s` seconds until `recv_bytes` would return data; True if it would."""

    def fileno(self) -> int | None:
        """The OS handle to select on, or None for links without one (memory, some pyserial URLs)."""
        return None

    def close(self) -> None:
        """Release the transport. Idempotent."""
        self._closed = True

    @property
    def closed(self) -> bool:
        return self._closed

    # --- shared plumbing -----------------------------------------------------------------------
    def _check_open(self) -> None:
        if self._closed:
            raise ValueError(f"link {self.url!r} is closed")

    def _count_send_error(self, reason: str) -> None:
        self.counters.send_errors += 1
        self.counters.last_error = f"send: {reason}"

    def _count_recv_error(self, reason: str) -> None:
        self.counters.recv_errors += 1
        self.counters.last_error = f"recv: {reason}"

    def _count_out(self, n_bytes: int) -> None:
        self.counters.bytes_out += n_bytes
        self.counters.packets_out += 1

    def _count_in(self, n_bytes: int) -> None:
        self.counters.bytes_in += n_bytes
        self.counters.packets_in += 1

    def __enter__(self) -> Link:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._closed else "open"
        return f"<{type(self).__name__} {self.url!r} {state}>"


class ForwardingLink(Link):
    """A Link that delegates everything to `inner`: subclass it and override `send_bytes` /
    `recv_bytes` to inject faults (loss, duplication, delay, corruption) on any transport.
    Counters are the inner link's, so the wire's real traffic stays what is reported."""

    def __init__(self, inner: Link) -> None:
        super().__init__(inner.url)
        self.inner = inner
        self.counters = inner.counters

    def send_bytes(self, data: bytes) -> None:
        self.inner.send_bytes(data)

    def recv_bytes(self) -> bytes:
        return self.inner.recv_bytes()

    def wait_readable(self, timeout_s: float) -> bool:
        return self.inner.wait_readable(timeout_s)

    def fileno(self) -> int | None:
        return self.inner.fileno()

    @property
    def local_address(self):
        """The inner link's bound address (udpin/tcpin with port 0 need it to be found), or None."""
        return getattr(self.inner, "local_address", None)

    def close(self) -> None:
        self.inner.close()
        super().close()


@dataclass(frozen=True, slots=True)
class LinkSpec:
    """A parsed link URL. `kind` is one of udpin, udpout, tcp, tcpin, serial, pyserial_url, mem."""

    kind: str
    url: str
    host: str = ""
    port: int = 0
    device: str = ""
    baud: int = 0
    name: str = ""


_NET_SCHEMES = {"udpin": "udpin", "udp": "udpin", "udpout": "udpout", "tcp": "tcp", "tcpin": "tcpin"}
DEFAULT_PYSERIAL_URL_BAUD = 115200


def _bad(url: str, why: str) -> ValueError:
    return ValueError(f"bad link URL {url!r}: {why}")


def _parse_baud(url: str, text: str) -> int:
    if not text.isdigit():
        raise _bad(url, f"baud rate {text!r} is not a positive integer")
    baud = int(text)
    if not 0 < baud <= MAX_BAUD:
        raise _bad(url, f"baud rate {baud} out of range 1..{MAX_BAUD}")
    return baud


def _parse_host_port(url: str, rest: str, allow_port_zero: bool) -> tuple[str, int]:
    host, sep, port_text = rest.rpartition(":")
    if not sep or not host:
        raise _bad(url, "expected HOST:PORT")
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
    if not port_text.isdigit():
        raise _bad(url, f"port {port_text!r} is not a number")
    port = int(port_text)
    low = 0 if allow_port_zero else 1
    if not low <= port <= 65535:
        raise _bad(url, f"port {port} out of range {low}..65535")
    return host, port


def parse_link_url(url: str) -> LinkSpec:
    """Parse a link URL into a LinkSpec; ValueError naming the URL and the fault when it is bad."""
    if not isinstance(url, str) or not url.strip():
        raise _bad(str(url), "empty")
    url = url.strip()
    if "://" in url:
        body, sep, baud_text = url.rpartition(",")
        baud = DEFAULT_PYSERIAL_URL_BAUD
        if sep and baud_text.isdigit():
            baud = _parse_baud(url, baud_text)
        else:
            body = url
        scheme = body.split("://", 1)[0]
        if not scheme.isidentifier() or importlib.util.find_spec(f"serial.urlhandler.protocol_{scheme}") is None:
            raise _bad(url, f"pyserial has no URL handler for {scheme!r}://")
        return LinkSpec(kind="pyserial_url", url=url, device=body, baud=baud)
    scheme, sep, rest = url.partition(":")
    if sep and scheme in _NET_SCHEMES:
        kind = _NET_SCHEMES[scheme]
        host, port = _parse_host_port(url, rest, allow_port_zero=kind in ("udpin", "tcpin"))
        return LinkSpec(kind=kind, url=url, host=host, port=port)
    if sep and scheme == "mem":
        if not rest:
            raise _bad(url, "mem: needs a NAME")
        return LinkSpec(kind="mem", url=url, name=rest)
    device, sep, baud_text = url.rpartition(",")
    if sep and device and "," not in device:
        return LinkSpec(kind="serial", url=url, device=device, baud=_parse_baud(url, baud_text))
    raise _bad(url, "expected udpin:|udpout:|tcp:|tcpin:HOST:PORT, DEVICE,BAUD, a pyserial URL or mem:NAME")


def open_link(url: str) -> Link:
    """Open the transport a URL names (see the module docstring). ValueError for a bad URL,
    LinkOpenError when a well-formed URL cannot be opened."""
    spec = parse_link_url(url)
    if spec.kind in ("udpin", "udpout"):
        from firmware_iface.links_udp import open_udp

        return open_udp(spec)
    if spec.kind in ("tcp", "tcpin"):
        from firmware_iface.links_tcp import open_tcp

        return open_tcp(spec)
    if spec.kind in ("serial", "pyserial_url"):
        from firmware_iface.links_serial import open_serial

        return open_serial(spec)
    from firmware_iface.links_memory import open_named_memory

    return open_named_memory(spec)
