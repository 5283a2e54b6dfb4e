"""MAVLink 2 message signing: key files, signing what we send, verifying what we receive.

    signing = attach_signing(endpoint, "/etc/auv/gcs.key", policy="gcs")   # --signing-key FILE
    ...
    signing.stats()   # accepted signed / unsigned, refused by reason

Key file: 32 bytes, either raw or as 64 hexadecimal digits (whitespace ignored), mode 0600 or
stricter (refused otherwise, with the `chmod 600 FILE` to run). The key never appears in a repr, a
log line or an exception message; see docs/security.md.

Outgoing: pymavlink's own signer (`endpoint.tx_mav.signing`) signs every frame: link id, a 48-bit
timestamp in 10 µs units since 2015-01-01 00:00 UTC, then the first 6 bytes of
SHA-256(key + frame + link id + timestamp). Our timestamp follows the injected wall clock and never
repeats or goes back (it is at least the last one + 1, even if the clock steps back).

Incoming (`SignatureVerifier`, a frame filter, so the refusals land in the endpoint's
`counters.refused`): a signed frame is checked first (`signing.bad_signature`), then its timestamp
against the newest seen for its (system id, component id, link id) stream (`signing.replay`: seen
before, or older than the replay window), and a stream's first frame against our clock
(`signing.stale_stream`: more than `new_stream_max_age_s` old). An unsigned frame is accepted only if
the `UnsignedPolicy` allows its message id (`signing.unsigned` otherwise). The signature is verified
before the stream's timestamp is advanced, so a forged frame cannot push a stream into the future.
"""
from __future__ import annotations

import bisect
import hashlib
import hmac
import os
import secrets
import stat
import time
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

from firmware_iface.frame_filters import add_frame_filter
from firmware_iface.mav_framing import CRC_LEN, HEADER_LEN, SIGNATURE_LEN, FrameHeader

KEY_LEN = 32
SIGNING_EPOCH_UNIX_NS = 1_420_070_400 * 1_000_000_000     # 2015-01-01T00:00:00Z
TICK_NS = 10_000                                          # the timestamp counts 10 µs
TIMESTAMP_MASK = (1 << 48) - 1
DEFAULT_REPLAY_WINDOW = 64          # timestamps remembered per stream: tolerates that much reordering
DEFAULT_NEW_STREAM_MAX_AGE_S = 60.0  # the MAVLink spec's "one minute" for a stream not seen before
MAX_KEY_FILE_BYTES = 4096

REASON_UNSIGNED = "signing.unsigned"
REASON_BAD_SIGNATURE = "signing.bad_signature"
REASON_REPLAY = "signing.replay"
REASON_STALE_STREAM = "signing.stale_stream"
REASON_MALFORMED = "signing.malformed"

ClockNs = Callable[[], int]


class SigningKeyError(ValueError):
    """A key file that cannot be used; the message names the file, never the key."""


class SigningKey:
    """A 32-byte MAVLink signing secret. Its repr and str name only where it came from; it
    cannot be pickled or copied into logs by accident."""

    __slots__ = ("_secret", "source")

    def __init__(self, secret: bytes, source: str = "<memory>") -> None:
        if not isinstance(secret, (bytes, bytearray)) or len(secret) != KEY_LEN:
            raise SigningKeyError(f"signing key from {source}: must be exactly {KEY_LEN} bytes")
        if not any(secret):
            # An all-zero key is MAVLink's SETUP_SIGNING code for "signing off": never a real key.
            raise SigningKeyError(f"signing key from {source}: all zero bytes, which means 'no signing'")
        self._secret = bytes(secret)
        self.source = source

    def secret_bytes(self) -> bytes:
        """The raw key, for the signer and the verifier only."""
        return self._secret

    def __repr__(self) -> str:
        return f"<SigningKey from {self.source}>"

    __str__ = __repr__

    def __eq__(self, other) -> bool:
        return isinstance(other, SigningKey) and hmac.compare_digest(self._secret, other._secret)

    __hash__ = None  # type: ignore[assignment]

    def __reduce__(self):
        raise TypeError("a SigningKey is not picklable (keys live in key files only)")


def load_key_file(path: str | os.PathLike) -> SigningKey:
    """Read a key file: 32 raw bytes or 64 hex digits, mode 0600 or stricter. SigningKeyError
    (naming the file, never its content) for anything else."""
    path = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError as exc:
        raise SigningKeyError(f"signing key file {path}: cannot open ({exc.strerror})") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise SigningKeyError(f"signing key file {path}: not a regular file")
        mode = stat.S_IMODE(info.st_mode)
        if mode & 0o077:
            raise SigningKeyError(f"signing key file {path} has mode {mode:04o}: group or others may read or "
                                  f"write it; run `chmod 600 {path}`")
        raw = os.read(fd, MAX_KEY_FILE_BYTES + 1)
    finally:
        os.close(fd)
    return SigningKey(_key_from_file_bytes(path, raw), source=path)


def _key_from_file_bytes(path: str, raw: bytes) -> bytes:
    if len(raw) == KEY_LEN:
        return raw
    text = b"".join(raw.split())
    if len(text) == 2 * KEY_LEN and all(c in b"0123456789abcdefABCDEF" for c in text):
        return bytes.fromhex(text.decode("ascii"))
    raise SigningKeyError(f"signing key file {path}: must hold {KEY_LEN} raw bytes or {2 * KEY_LEN} hex digits "
                          f"(found {len(raw)} bytes that are neither)")


def create_key_file(path: str | os.PathLike) -> SigningKey:
    """Write a new random key as hex text to a NEW file created with mode 0600 (never overwrites)."""
    path = str(path)
    secret = secrets.token_bytes(KEY_LEN)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except OSError as exc:
        raise SigningKeyError(f"signing key file {path}: cannot create ({exc.strerror})") from None
    try:
        os.fchmod(fd, 0o600)   # the umask may only have removed bits; make the mode exact
        os.write(fd, secret.hex().encode("ascii") + b"\n")
    finally:
        os.close(fd)
    return SigningKey(secret, source=path)


def signing_timestamp(unix_ns: int) -> int:
    """MAVLink signing time: 10 µs ticks since 2015-01-01 UTC, 48 bits (0 before the epoch)."""
    return max(0, (int(unix_ns) - SIGNING_EPOCH_UNIX_NS) // TICK_NS) & TIMESTAMP_MASK


def signature_of(secret: bytes, signed_part: bytes) -> bytes:
    """The 6-byte signature of a frame: SHA-256(key + header..CRC + link id + timestamp)[:6]."""
    return hashlib.sha256(secret + signed_part).digest()[:6]


# --- what we send ----------------------------------------------------------------------------
class ClockedSigning(mavlink.MAVLinkSigning):
    """pymavlink's signing state with a timestamp that follows `clock_ns` (Unix ns) and only rises.

    pymavlink reads `timestamp` for each frame and then does `timestamp += 1`; the property makes
    that read max(last + 1, now), so the stream stays strictly monotonic and near wall time."""

    def __init__(self, key: SigningKey, link_id: int, clock_ns: ClockNs) -> None:
        self._clock_ns = clock_ns
        self._last = 0
        super().__init__()
        self.secret_key = key.secret_bytes()
        self.link_id = link_id
        self.sign_outgoing = True

    @property
    def timestamp(self) -> int:
        return max(self._last, signing_timestamp(self._clock_ns()))

    @timestamp.setter
    def timestamp(self, value: int) -> None:
        self._last = max(self._last, int(value))

    def __repr__(self) -> str:
        return f"<ClockedSigning link_id={self.link_id}>"


def sign_outgoing(endpoint, key: SigningKey, *, link_id: int = 0, clock_ns: ClockNs = time.time_ns) -> ClockedSigning:
    """Make `endpoint` sign every frame it sends with `key` and `link_id` (0..255)."""
    if isinstance(link_id, bool) or not isinstance(link_id, int) or not 0 <= link_id <= 255:
        raise ValueError(f"signing link id must be an integer 0..255, got {link_id!r}")
    signing = ClockedSigning(key, link_id, clock_ns)
    endpoint.tx_mav.signing = signing
    return signing


# --- what we accept unsigned -------------------------------------------------------------------
def _ids(names: Iterable[str]) -> frozenset:
    ids = set()
    for name in names:
        cls = getattr(mavlink, f"MAVLink_{name.lower()}_message", None)
        if cls is None:
            raise ValueError(f"unknown MAVLink message {name!r}")
        ids.add(cls.id)
    return frozenset(ids)


_GCS_PROTECTED_PREFIXES = ("MISSION_", "PARAM_", "COMMAND_", "SET_", "LOG_")
_GCS_PROTECTED_NAMES = ("SETUP_SIGNING", "MANUAL_CONTROL", "RC_CHANNELS_OVERRIDE", "FILE_TRANSFER_PROTOCOL",
                        "REQUEST_DATA_STREAM", "CHANGE_OPERATOR_CONTROL", "PING")
GCS_PROTECTED_MSG_IDS = frozenset(
    msg_id for msg_id, cls in mavlink.mavlink_map.items()
    if cls.msgname.startswith(_GCS_PROTECTED_PREFIXES) or cls.msgname in _GCS_PROTECTED_NAMES)
"""Messages that change the vehicle or read its configuration: missions, parameters, commands,
SET_* set-points, logs, signing setup, manual control. Never accepted unsigned under "gcs"."""

POLICY_NAMES = ("strict", "heartbeat", "gcs")


@dataclass(frozen=True)
class UnsignedPolicy:
    """Per message id, whether an unsigned frame is acceptable on a link where signing is on.

    `allowed` lists the ids that may arrive unsigned; when `allow_all_except` is set instead, every
    id may arrive unsigned except those in it. Signed frames are always verified, whatever this says.
    """

    name: str
    allowed: frozenset = frozenset()
    allow_all_except: frozenset | None = None

    def unsigned_acceptable(self, msg_id: int) -> bool:
        if self.allow_all_except is not None:
            return msg_id not in self.allow_all_except
        return msg_id in self.allowed

    @classmethod
    def strict(cls) -> UnsignedPolicy:
        """Nothing unsigned is accepted (the default)."""
        return cls("strict")

    @classmethod
    def heartbeat_and_radio_status(cls) -> UnsignedPolicy:
        """Only HEARTBEAT and RADIO_STATUS may arrive unsigned: what the MAVLink spec lets a
        system accept so that it can see (and report) a peer that has no key."""
        return cls("heartbeat", allowed=_ids(("HEARTBEAT", "RADIO_STATUS")))

    @classmethod
    def gcs(cls) -> UnsignedPolicy:
        """Ground-station link: mission, parameter, command (and other state-changing) traffic only
        signed (GCS_PROTECTED_MSG_IDS); telemetry and heartbeats may be unsigned."""
        return cls("gcs", allow_all_except=GCS_PROTECTED_MSG_IDS)

    @classmethod
    def parse(cls, text: str) -> UnsignedPolicy:
        """"strict" | "heartbeat" | "gcs" -> the policy; ValueError naming the bad name."""
        makers = {"strict": cls.strict, "heartbeat": cls.heartbeat_and_radio_status, "gcs": cls.gcs}
        key = text.strip().lower() if isinstance(text, str) else text
        if key not in makers:
            raise ValueError(f"unsigned-frame policy {text!r}: expected one of {', '.join(POLICY_NAMES)}")
        return makers[key]()


# --- what we receive --------------------------------------------------------------------------
@dataclass
class SigningCounters:
    accepted_signed: int = 0
    accepted_unsigned: int = 0
    refused: Counter = field(default_factory=Counter)

    @property
    def refused_total(self) -> int:
        return sum(self.refused.values())


class SignatureVerifier:
    """Frame filter that enforces signing on an inbound link (see the module docstring)."""

    def __init__(self, key: SigningKey, policy: UnsignedPolicy | None = None, *,
                 replay_window: int = DEFAULT_REPLAY_WINDOW,
                 new_stream_max_age_s: float | None = DEFAULT_NEW_STREAM_MAX_AGE_S,
                 clock_ns: ClockNs = time.time_ns) -> None:
        if not isinstance(key, SigningKey):
            raise TypeError(f"key must be a SigningKey, got {type(key).__name__}")
        if isinstance(replay_window, bool) or not isinstance(replay_window, int) or not 1 <= replay_window <= 4096:
            raise ValueError(f"replay_window must be an integer 1..4096, got {replay_window!r}")
        self._secret = key.secret_bytes()
        self.policy = policy or UnsignedPolicy.strict()
        self.replay_window = replay_window
        self._max_age_ticks = None if new_stream_max_age_s is None else int(new_stream_max_age_s * 1e9) // TICK_NS
        self._clock_ns = clock_ns
        self.counters = SigningCounters()
        self._recent: dict[tuple[int, int, int], list[int]] = {}   # stream -> sorted recent timestamps

    def _refuse(self, reason: str) -> str:
        self.counters.refused[reason] += 1
        return reason

    def __call__(self, header: FrameHeader, frame: bytes) -> str | None:
        if not header.signed:
            if self.policy.unsigned_acceptable(header.msg_id):
                self.counters.accepted_unsigned += 1
                return None
            return self._refuse(REASON_UNSIGNED)
        if len(frame) != HEADER_LEN + header.payload_len + CRC_LEN + SIGNATURE_LEN:
            return self._refuse(REASON_MALFORMED)
        if not hmac.compare_digest(signature_of(self._secret, frame[:-6]), frame[-6:]):
            return self._refuse(REASON_BAD_SIGNATURE)
        link_id = frame[-13]
        timestamp = int.from_bytes(frame[-12:-6], "little")
        reason = self._check_timestamp((header.system_id, header.component_id, link_id), timestamp)
        if reason is not None:
            return self._refuse(reason)
        self.counters.accepted_signed += 1
        return None

    def _check_timestamp(self, stream: tuple[int, int, int], timestamp: int) -> str | None:
        recent = self._recent.get(stream)
        if recent is None:
            if self._max_age_ticks is not None:
                now = signing_timestamp(self._clock_ns())
                if timestamp + self._max_age_ticks < now:
                    return REASON_STALE_STREAM
            self._recent[stream] = [timestamp]
            return None
        if timestamp > recent[-1]:
            recent.append(timestamp)
        else:
            # Older than the newest: accepted only if it falls between remembered timestamps and was
            # not seen (a reordered packet). Older than everything remembered may have been
            # forgotten, or predate the stream's first frame here: refused either way.
            i = bisect.bisect_left(recent, timestamp)
            if i == 0 or recent[i] == timestamp:
                return REASON_REPLAY
            recent.insert(i, timestamp)
        if len(recent) > self.replay_window:
            del recent[0]
        return None

    def stats(self) -> dict:
        return {"policy": self.policy.name, "accepted_signed": self.counters.accepted_signed,
                "accepted_unsigned": self.counters.accepted_unsigned, "refused": dict(self.counters.refused),
                "streams": len(self._recent)}

    def __repr__(self) -> str:
        return f"<SignatureVerifier policy={self.policy.name} window={self.replay_window}>"


@dataclass
class LinkSigning:
    """What `attach_signing` installed on one endpoint: the signer and the verifier."""

    key: SigningKey
    signer: ClockedSigning
    verifier: SignatureVerifier

    def stats(self) -> dict:
        return {"key_file": self.key.source, "link_id": self.signer.link_id, **self.verifier.stats()}


def attach_signing(endpoint, key_file: str | os.PathLike | None, *, policy: str | UnsignedPolicy = "strict",
                   link_id: int = 0, clock_ns: ClockNs = time.time_ns,
                   replay_window: int = DEFAULT_REPLAY_WINDOW,
                   new_stream_max_age_s: float | None = DEFAULT_NEW_STREAM_MAX_AGE_S) -> LinkSigning | None:
    """The `--signing-key FILE` factory: sign what `endpoint` sends and verify what it receives.
    None (signing off, endpoint untouched) when `key_file` is None or empty. SigningKeyError for a
    bad key file, ValueError for a bad policy name or link id."""
    if key_file is None or not str(key_file).strip():
        return None
    if isinstance(policy, str):
        policy = UnsignedPolicy.parse(policy)
    key = load_key_file(Path(key_file))
    signer = sign_outgoing(endpoint, key, link_id=link_id, clock_ns=clock_ns)
    verifier = SignatureVerifier(key, policy, replay_window=replay_window,
                                 new_stream_max_age_s=new_stream_max_age_s, clock_ns=clock_ns)
    add_frame_filter(endpoint, verifier)
    return LinkSigning(key=key, signer=signer, verifier=verifier)
