"""The MAVLink parameter microservice over autopilot.params, as a state machine with no I/O.

    proto = ParamProtocol(ParamSet.default())
    out = proto.handle(msg, now_us)     # PARAM_REQUEST_LIST / PARAM_REQUEST_READ / PARAM_SET -> replies
    out += proto.tick(now_us)           # the next burst of a list being streamed
    new_params = proto.take_change()    # a ParamSet for the autopilot to swap in between frames

Every parameter of PARAM_TABLE is published under its table name (<= 16 characters) with
param_index = its position in the table and param_count = the table's length.

Types and encoding: every parameter is published as MAV_PARAM_TYPE_REAL32, the integer ones
(FRAME_PERIOD_MS, SMC_FUNC, WP_CAPTURE, FS_TIMEOUT_MS, ...) too, whose values are all far inside float32's
exact integers (2**24). For REAL32 the two encodings of the spec coincide, so the declaration in
AUTOPILOT_VERSION (MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE, the spec's recommendation) is true for
every client. Why not INT32 on the wire: with MAV_AUTOPILOT_GENERIC, MAVSDK and QGroundControl read and
write INT32 bytewise while MAVProxy reads PARAM_VALUE by value (bytewise only for MAV_AUTOPILOT_PX4), so
an INT32 parameter shows wrong in one of them whatever the encoding (docs/ground-station.md §5.1).
The vehicle still holds integers: a REAL32 PARAM_SET of an integer parameter is taken by value and must
be integral; an INT32-typed PARAM_SET (a client that assumes the type) is decoded bytewise, as declared.

PARAM_SET is always answered: the new value (PARAM_VALUE) when accepted; when refused, PARAM_ERROR
(common.xml's MAV_PARAM_ERROR code: VALUE_OUT_OF_RANGE for a bad value, DOES_NOT_EXIST for an unknown
name), then the old value echoed once (PARAM_VALUE, for clients that predate PARAM_ERROR), plus a
STATUSTEXT naming the reason:
- wrong type: param_type neither REAL32 nor (for an integer parameter) INT32;
- not finite (NaN, inf); out of range (the table's [min, max]); a fraction for an integer parameter.
An unknown name cannot be echoed (there is no old value, and a PARAM_VALUE under that name would make
ground stations list a parameter that does not exist): it gets PARAM_ERROR and the STATUSTEXT, and is
counted. The same holds for PARAM_REQUEST_READ of an unknown name or index.

float32 on the wire: a value is taken as the shortest decimal that rounds to the same float32
(0.1 arrives as 0.100000001490116 and is stored as 0.1), so the limits of the table (e.g. 0.01) can be
set exactly from a ground station.
"""
from __future__ import annotations

import math
import struct
from collections import Counter, deque
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

from autopilot.params import PARAM_DEFS, PARAM_TABLE, ParamDef, ParamError, ParamSet
from firmware_iface.gcs_common import SEVERITY_ERROR, TextNote, sender

PARAM_TYPE_REAL32 = mavlink.MAV_PARAM_TYPE_REAL32
PARAM_TYPE_INT32 = mavlink.MAV_PARAM_TYPE_INT32
PARAM_INDEX = {d.name: i for i, d in enumerate(PARAM_TABLE)}
PARAM_MESSAGES = frozenset(("PARAM_REQUEST_LIST", "PARAM_REQUEST_READ", "PARAM_SET"))
ERROR_DOES_NOT_EXIST = mavlink.MAV_PARAM_ERROR_DOES_NOT_EXIST
ERROR_VALUE_OUT_OF_RANGE = mavlink.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE


def wire_type(d: ParamDef) -> int:
    """MAV_PARAM_TYPE the parameter is published with: REAL32 for every parameter (module docstring)."""
    return PARAM_TYPE_REAL32


def accepted_set_types(d: ParamDef) -> tuple[int, ...]:
    """param_types a PARAM_SET of `d` may carry: REAL32 (by value), and INT32 (bytewise) for an integer."""
    return (PARAM_TYPE_REAL32, PARAM_TYPE_INT32) if d.integer else (PARAM_TYPE_REAL32,)


def bytewise_int32(value: float) -> int:
    """The int32 whose four bytes a bytewise-encoded param_value carries."""
    return struct.unpack("<i", struct.pack("<f", value))[0]


def param_error_message(name: str, index: int, error: int, peer: tuple[int, int]):
    """PARAM_ERROR (common.xml) to `peer` for parameter `name` / `index` (-1 when unknown)."""
    return mavlink.MAVLink_param_error_message(target_system=peer[0], target_component=peer[1],
                                               param_id=name.encode("ascii", "replace")[:16], param_index=index,
                                               error=error)


def float32_shortest(value: float) -> float:
    """The shortest decimal (as a float) that rounds to the same float32 as `value`: what the sender
    meant when it typed it. Non-finite values are returned unchanged (the caller refuses them)."""
    if not math.isfinite(value):
        return value
    try:
        target = struct.pack("<f", value)
    except OverflowError:     # beyond float32: cannot have come off the wire; leave it to the range check
        return value
    for digits in range(1, 10):   # 9 significant digits always round-trip a float32
        candidate = float(f"{value:.{digits}g}")
        if struct.pack("<f", candidate) == target:
            return candidate
    return value


def param_value_message(params: ParamSet, index: int):
    """PARAM_VALUE of parameter `index` of PARAM_TABLE in `params`."""
    d = PARAM_TABLE[index]
    return mavlink.MAVLink_param_value_message(param_id=d.name.encode("ascii"), param_value=float(params.values[index]),
                                               param_type=wire_type(d), param_count=len(PARAM_TABLE),
                                               param_index=index)


@dataclass(frozen=True, slots=True)
class ParamConfig:
    """`list_burst`: PARAM_VALUEs sent per call while streaming a list (the rest follow on later calls),
    so a list request never floods a slow link inside one frame."""

    list_burst: int = 16

    def __post_init__(self) -> None:
        if not isinstance(self.list_burst, int) or self.list_burst < 1:
            raise ValueError(f"ParamConfig.list_burst must be an integer >= 1, got {self.list_burst!r}")


class ParamProtocol:
    """See the module docstring."""

    def __init__(self, params: ParamSet, config: ParamConfig = ParamConfig()) -> None:
        if not isinstance(params, ParamSet):
            raise TypeError(f"params must be a ParamSet, got {type(params).__name__}")
        self._params = params
        self.config = config
        self._queue: deque = deque()
        self._change: ParamSet | None = None
        self.counters: Counter = Counter()
        self.refused: Counter = Counter()

    @property
    def params(self) -> ParamSet:
        """The values the ground station sees (accepted sets included, even before the autopilot took them)."""
        return self._params

    @property
    def streaming(self) -> bool:
        return bool(self._queue)

    def take_change(self) -> ParamSet | None:
        """The ParamSet to swap in (the newest, if several sets were accepted), then None."""
        change, self._change = self._change, None
        return change

    def set_params(self, params: ParamSet) -> list:
        """Replace the set from the autopilot's side (a file loaded, a change not applied); returns the
        PARAM_VALUEs of the values that differ, so ground stations follow."""
        old, self._params = self._params, params
        self._change = None
        return [param_value_message(params, i) for i in range(len(PARAM_TABLE)) if old.values[i] != params.values[i]]

    # ---- inbound -----------------------------------------------------------------------------------
    def handle(self, msg, now_us: int) -> list:
        """Run one decoded parameter message addressed to us; returns what to send."""
        kind = msg.get_type()
        if kind == "PARAM_REQUEST_LIST":
            self.counters["lists"] += 1
            self._queue = deque(range(len(PARAM_TABLE)))
            return self.tick(now_us)
        if kind == "PARAM_REQUEST_READ":
            return self._on_read(msg)
        if kind == "PARAM_SET":
            return self._on_set(msg)
        return []

    def tick(self, now_us: int) -> list:
        """The next burst of PARAM_VALUEs of a list being streamed."""
        out = []
        while self._queue and len(out) < self.config.list_burst:
            out.append(param_value_message(self._params, self._queue.popleft()))
        self.counters["values_streamed"] += len(out)
        return out

    def _on_read(self, msg) -> list:
        index = int(msg.param_index)
        if index >= 0:
            if index >= len(PARAM_TABLE):
                return [param_error_message(str(msg.param_id), index, ERROR_DOES_NOT_EXIST, sender(msg))] + \
                    self._refuse("unknown_index", f"param read refused: index {index}, the vehicle has "
                                                  f"{len(PARAM_TABLE)} parameters (0..{len(PARAM_TABLE) - 1})")
        else:
            name = msg.param_id
            if name not in PARAM_INDEX:
                return [param_error_message(str(name), -1, ERROR_DOES_NOT_EXIST, sender(msg))] + \
                    self._refuse("unknown_name", f"param read refused: unknown parameter {name!r}")
            index = PARAM_INDEX[name]
        self.counters["reads"] += 1
        return [param_value_message(self._params, index)]

    def _on_set(self, msg) -> list:
        name = msg.param_id
        peer = sender(msg)
        d = PARAM_DEFS.get(name) if isinstance(name, str) else None
        if d is None:
            return [param_error_message(str(name), -1, ERROR_DOES_NOT_EXIST, peer)] + \
                self._refuse("unknown_name", f"param set refused: unknown parameter {name!r}")
        index = PARAM_INDEX[name]
        refused = [param_error_message(name, index, ERROR_VALUE_OUT_OF_RANGE, peer),
                   param_value_message(self._params, index)]
        if msg.param_type not in accepted_set_types(d):
            return refused + self._refuse("wrong_type", f"param set refused: {name} takes REAL32"
                                                        f"{' or INT32' if d.integer else ''}, got param_type "
                                                        f"{msg.param_type}")
        raw = float(msg.param_value)
        if msg.param_type == PARAM_TYPE_INT32:
            value = float(bytewise_int32(raw))
        else:
            if not math.isfinite(raw):
                return refused + self._refuse("not_finite", f"param set refused: {name} value {raw!r} is not "
                                                            "finite")
            value = float32_shortest(raw)
        try:
            new = self._params.with_value(name, value)
        except ParamError as exc:
            reason = "out_of_range" if not d.min <= value <= d.max else "not_integer"
            return refused + self._refuse(reason, f"param set refused: {exc}")
        self.counters["sets_accepted"] += 1
        if new.values != self._params.values:
            self._params = new
            self._change = new
        return [param_value_message(self._params, index)]

    def _refuse(self, reason: str, text: str) -> list:
        self.refused[reason] += 1
        return [TextNote(SEVERITY_ERROR, text)]
