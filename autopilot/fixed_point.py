"""Fixed-point numbers with C semantics, as the firmware would run them on an int32 MCU.

`Q16_16` holds a signed 32-bit raw integer with 16 fractional bits (range -32768 .. 32767.99998,
resolution 2**-16 = 1.53e-5): every signal, gain and limit of the laws. `Q2_30` (30 fractional bits,
range -2 .. 2, resolution 9.3e-10) holds only the unit vectors of the leg geometry, so that the
cross-track error does not lose precision with distance (in Q16.16 a unit vector's rounding of 7.6e-6
would cost 3.8 mm per 500 m of range); its one operation is Q16_16 * Q2_30 -> Q16_16 (shift by 30).
Every operation behaves like this C:

    int32_t q_add(int32_t a, int32_t b) { return sat32((int64_t)a + b); }
    int32_t q_mul(int32_t a, int32_t b) { return sat32(((int64_t)a * b) / 65536); }  /* C99 '/' truncates toward 0 */

i.e. a 64-bit intermediate, truncation toward zero (not the floor an arithmetic `>>` would give), and an
explicit saturation to int32 on every result. A saturation never passes silently: the result carries a
sticky `sat` flag, OR-ed through every later operation, so any signal that depended on a saturated
intermediate is marked (the per-value analogue of the ARM Q flag). The frame counts flagged signals.

Conversion from and to float exists only for the edges (parameter load, NavInput in, ActuatorCommand out):
`from_float` rounds to nearest (ties away from zero, like C `lround`) and saturates; `to_float` is exact.
There is no division, no `**`, no `__float__` (so `math.sin(q)` fails loudly instead of leaving the fixed
path) and no mixing with Python int/float operands: a stray literal in a law raises TypeError.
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


class _Q16Cell:
    """The two fields of a Q16_16, writable: a result is filled in here, then becomes a Q16_16 (same layout).

    Why: a frozen instance can only be filled through its slot descriptors' __set__, a C call each, about as
    dear as the arithmetic; a plain attribute store into a cell is a few ns, and re-typing it one step.
    """

    __slots__ = ("raw", "sat")
    raw: int
    sat: bool


class Q16_16(_Q16Cell):
    """An immutable Q16.16 value: `raw` (int32 as a Python int) and the sticky saturation flag `sat`.

    The operators inline the C model of the module docstring (64-bit result, truncation toward zero,
    saturation to int32, the flags OR-ed): one Python call per operation, no helper calls, no tuples.
    """

    __slots__ = ()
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
        if x != x:
            raise ValueError("cannot convert NaN to Q16_16")
        scaled = x * ONE_RAW
        m = abs(scaled) + 0.5  # round half away from zero: raw = +-floor(m); inf stays inf
        q = _Q16Cell()
        if scaled >= 0:
            if m < 2147483648.0:  # floor(m) <= RAW_MAX
                q.raw = int(m)
                q.sat = False
            else:
                q.raw = RAW_MAX
                q.sat = True
        elif m < 2147483649.0:  # -floor(m) >= RAW_MIN
            q.raw = -int(m)
            q.sat = False
        else:
            q.raw = RAW_MIN
            q.sat = True
        q.__class__ = Q16_16
        return q  # type: ignore[return-value]  # re-typed on the line above

    def to_float(self) -> float:
        """The exact value as a float (a 32-bit raw always fits a double exactly)."""
        return self.raw / ONE_RAW

    def trunc_int(self) -> int:
        """Integer part truncated toward zero (a C cast `(int32_t)(raw / 65536)`)."""
        return trunc_shift(self.raw, FRAC_BITS)

    # ---- arithmetic: each is sat32(exact result), flags OR-ed, written out (the hot path) ---------
    def __add__(self, other):
        if type(other) is not Q16_16:
            return _refuse("+", other)
        r = self.raw + other.raw
        q = _Q16Cell()
        if RAW_MIN <= r <= RAW_MAX:
            q.raw = r
            q.sat = self.sat or other.sat
        else:
            q.raw = RAW_MAX if r > 0 else RAW_MIN
            q.sat = True
        q.__class__ = Q16_16
        return q

    def __sub__(self, other):
        if type(other) is not Q16_16:
            return _refuse("-", other)
        r = self.raw - other.raw
        q = _Q16Cell()
        if RAW_MIN <= r <= RAW_MAX:
            q.raw = r
            q.sat = self.sat or other.sat
        else:
            q.raw = RAW_MAX if r > 0 else RAW_MIN
            q.sat = True
        q.__class__ = Q16_16
        return q

    def __mul__(self, other):
        kind = type(other)
        if kind is Q16_16:
            r = self.raw * other.raw
            r = r >> 16 if r >= 0 else (r + 0xFFFF) >> 16  # C division by 2**16: toward zero
        elif kind is Q2_30:
            r = self.raw * other.raw
            r = r >> 30 if r >= 0 else (r + 0x3FFFFFFF) >> 30
        else:
            return _refuse("*", other)
        q = _Q16Cell()
        if RAW_MIN <= r <= RAW_MAX:
            q.raw = r
            q.sat = self.sat or other.sat
        else:
            q.raw = RAW_MAX if r > 0 else RAW_MIN
            q.sat = True
        q.__class__ = Q16_16
        return q

    def __neg__(self):
        r = -self.raw
        q = _Q16Cell()
        if r <= RAW_MAX:
            q.raw = r
            q.sat = self.sat
        else:  # -RAW_MIN
            q.raw = RAW_MAX
            q.sat = True
        q.__class__ = Q16_16
        return q

    def __abs__(self):
        r = self.raw
        if r >= 0:
            return self  # immutable: the same value and flag
        r = -r
        q = _Q16Cell()
        if r <= RAW_MAX:
            q.raw = r
            q.sat = self.sat
        else:  # -RAW_MIN
            q.raw = RAW_MAX
            q.sat = True
        q.__class__ = Q16_16
        return q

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
    def __lt__(self, other):
        if type(other) is not Q16_16:
            return _refuse("compare", other)
        return self.raw < other.raw

    def __le__(self, other):
        if type(other) is not Q16_16:
            return _refuse("compare", other)
        return self.raw <= other.raw

    def __gt__(self, other):
        if type(other) is not Q16_16:
            return _refuse("compare", other)
        return self.raw > other.raw

    def __ge__(self, other):
        if type(other) is not Q16_16:
            return _refuse("compare", other)
        return self.raw >= other.raw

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
    raw: int
    sat: bool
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


_set_raw = _Q16Cell.__dict__["raw"].__set__
_set_sat = _Q16Cell.__dict__["sat"].__set__


def _make(raw: int, sat: bool) -> Q16_16:
    """Construct without re-checking: raw is already saturated to int32."""
    q = _Q16Cell()
    q.raw = raw
    q.sat = sat
    q.__class__ = Q16_16
    return q  # type: ignore[return-value]  # re-typed on the line above


def _refuse(op: str, other):
    raise TypeError(
        f"Q16_16 {op} {type(other).__name__}: mixing fixed point with Python numbers; "
        "convert constants once with Q16_16.from_float when parameters are loaded"
    )
