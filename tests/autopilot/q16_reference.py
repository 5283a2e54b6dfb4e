"""The Q16.16 / Q2.30 model as it was before the fast paths (autopilot/fixed_point.py at 2e9d1df): the
reference the fast one is checked against, value for value and flag for flag (test_fixed_point_reference.py).

Kept only as a test oracle: plain code, each operation through saturate_int32 and trunc_shift.
"""
from __future__ import annotations

import math

FRAC_BITS = 16
ONE_RAW = 1 << FRAC_BITS
RAW_MAX = (1 << 31) - 1
RAW_MIN = -(1 << 31)


def saturate_int32(value: int) -> tuple[int, bool]:
    """Clamp an exact integer to int32; returns (raw, saturated)."""
    if value > RAW_MAX:
        return RAW_MAX, True
    if value < RAW_MIN:
        return RAW_MIN, True
    return value, False


def trunc_shift(value: int, bits: int) -> int:
    """value / 2**bits truncated toward zero (C99 integer division by a power of two)."""
    if value >= 0:
        return value >> bits
    return -((-value) >> bits)


class Q16_16:
    """An immutable Q16.16 value: `raw` (int32 as a Python int) and the sticky saturation flag `sat`."""

    __slots__ = ("raw", "sat")
    FORMAT = "Q16.16"
    RESOLUTION = 1.0 / ONE_RAW
    MAX_VALUE = RAW_MAX / ONE_RAW
    MIN_VALUE = RAW_MIN / ONE_RAW

    def __init__(self, raw: int, sat: bool = False) -> None:
        if type(raw) is not int:
            raise TypeError(f"Q16_16 raw value must be int, got {type(raw).__name__}")
        checked, clipped = saturate_int32(raw)
        _set_raw(self, checked)
        _set_sat(self, bool(sat) or clipped)

    def __setattr__(self, name, value):
        raise AttributeError("Q16_16 is immutable")

    # ---- edges -------------------------------------------------------------------------------
    @classmethod
    def from_float(cls, x: float) -> Q16_16:
        """Nearest Q16.16 to x (ties away from zero), saturated to the int32 range; NaN is refused."""
        x = float(x)
        if math.isnan(x):
            raise ValueError("cannot convert NaN to Q16_16")
        if math.isinf(x):
            return _make(RAW_MAX if x > 0 else RAW_MIN, True)
        scaled = x * ONE_RAW
        rounded = math.floor(abs(scaled) + 0.5)
        raw, sat = saturate_int32(int(rounded) if scaled >= 0 else -int(rounded))
        return _make(raw, sat)

    def to_float(self) -> float:
        """The exact value as a float (a 32-bit raw always fits a double exactly)."""
        return self.raw / ONE_RAW

    def trunc_int(self) -> int:
        """Integer part truncated toward zero (a C cast `(int32_t)(raw / 65536)`)."""
        return trunc_shift(self.raw, FRAC_BITS)

    # ---- arithmetic --------------------------------------------------------------------------
    def __add__(self, other):
        if type(other) is not Q16_16:
            return _refuse("+", other)
        raw, sat = saturate_int32(self.raw + other.raw)
        return _make(raw, sat or self.sat or other.sat)

    def __sub__(self, other):
        if type(other) is not Q16_16:
            return _refuse("-", other)
        raw, sat = saturate_int32(self.raw - other.raw)
        return _make(raw, sat or self.sat or other.sat)

    def __mul__(self, other):
        kind = type(other)
        if kind is Q16_16:
            raw, sat = saturate_int32(trunc_shift(self.raw * other.raw, FRAC_BITS))
        elif kind is Q2_30:
            raw, sat = saturate_int32(trunc_shift(self.raw * other.raw, UNIT_FRAC_BITS))
        else:
            return _refuse("*", other)
        return _make(raw, sat or self.sat or other.sat)

    def __neg__(self):
        raw, sat = saturate_int32(-self.raw)
        return _make(raw, sat or self.sat)

    def __abs__(self):
        raw, sat = saturate_int32(abs(self.raw))
        return _make(raw, sat or self.sat)

    def __pos__(self):
        return self

    __radd__ = __add__
    __rmul__ = __mul__

    def __rsub__(self, other):
        return _refuse("-", other)

    def __truediv__(self, other):
        raise TypeError("Q16_16 has no division: precompute the reciprocal when parameters are loaded")

    __rtruediv__ = __floordiv__ = __rfloordiv__ = __mod__ = __pow__ = __rpow__ = __truediv__

    # ---- comparisons (raw order; the flag does not take part) --------------------------------
    def _other_raw(self, other) -> int:
        if type(other) is not Q16_16:
            _refuse("compare", other)
        return other.raw

    def __lt__(self, other):
        return self.raw < self._other_raw(other)

    def __le__(self, other):
        return self.raw <= self._other_raw(other)

    def __gt__(self, other):
        return self.raw > self._other_raw(other)

    def __ge__(self, other):
        return self.raw >= self._other_raw(other)

    def __eq__(self, other):
        if type(other) is not Q16_16:
            return NotImplemented
        return self.raw == other.raw

    def __hash__(self):
        return hash(self.raw)

    def __bool__(self):
        # Same truthiness as the float it stands for, so generic code cannot diverge on `if x:`.
        return self.raw != 0

    def __repr__(self):
        flag = ", sat" if self.sat else ""
        return f"Q16_16({self.to_float()!r}, raw={self.raw}{flag})"


UNIT_FRAC_BITS = 30
UNIT_ONE_RAW = 1 << UNIT_FRAC_BITS


class Q2_30:
    """An immutable Q2.30 unit-vector component. Only `Q16_16 * Q2_30 -> Q16_16` is defined:

        int32_t q_mul_unit(int32_t a_q16, int32_t u_q30) { return sat32(((int64_t)a_q16 * u_q30) / (1 << 30)); }
    """

    __slots__ = ("raw", "sat")
    FORMAT = "Q2.30"
    RESOLUTION = 1.0 / UNIT_ONE_RAW

    def __init__(self, raw: int, sat: bool = False) -> None:
        if type(raw) is not int:
            raise TypeError(f"Q2_30 raw value must be int, got {type(raw).__name__}")
        checked, clipped = saturate_int32(raw)
        object.__setattr__(self, "raw", checked)
        object.__setattr__(self, "sat", bool(sat) or clipped)

    def __setattr__(self, name, value):
        raise AttributeError("Q2_30 is immutable")

    @classmethod
    def from_float(cls, x: float) -> Q2_30:
        """Nearest Q2.30 to x (ties away from zero), saturated to [-2, 2); NaN is refused."""
        x = float(x)
        if math.isnan(x):
            raise ValueError("cannot convert NaN to Q2_30")
        if math.isinf(x):
            return cls(RAW_MAX if x > 0 else RAW_MIN, True)
        scaled = x * UNIT_ONE_RAW
        rounded = math.floor(abs(scaled) + 0.5)
        raw, sat = saturate_int32(int(rounded) if scaled >= 0 else -int(rounded))
        return cls(raw, sat)

    def to_float(self) -> float:
        return self.raw / UNIT_ONE_RAW

    def __mul__(self, other):
        if type(other) is Q16_16:
            return other.__mul__(self)
        return _refuse("*", other)

    __rmul__ = __mul__

    def _no(self, *_):
        raise TypeError("Q2_30 only multiplies a Q16_16 (unit-vector projection)")

    __add__ = __radd__ = __sub__ = __rsub__ = __neg__ = __abs__ = __truediv__ = __rtruediv__ = _no
    __lt__ = __le__ = __gt__ = __ge__ = _no

    def __eq__(self, other):
        if type(other) is not Q2_30:
            return NotImplemented
        return self.raw == other.raw

    def __hash__(self):
        return hash(self.raw)

    def __repr__(self):
        return f"Q2_30({self.to_float()!r}, raw={self.raw})"


_set_raw = Q16_16.__dict__["raw"].__set__
_set_sat = Q16_16.__dict__["sat"].__set__
_new = object.__new__


def _make(raw: int, sat: bool) -> Q16_16:
    """Construct without re-checking: raw is already saturated to int32."""
    q = _new(Q16_16)
    _set_raw(q, raw)
    _set_sat(q, sat)
    return q


def _refuse(op: str, other):
    raise TypeError(
        f"Q16_16 {op} {type(other).__name__}: mixing fixed point with Python numbers; "
        "convert constants once with Q16_16.from_float when parameters are loaded"
    )
