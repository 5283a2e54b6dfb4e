"""The horizontal navigation filter's covariance algebra: 6 states, multiply / add / compare per sample.

State x = (north m, east m, c_n cm/s, c_e cm/s, k %, b crad): position, the ocean current over the ground,
the DVL scale correction and the heading bias correction (both constant to the vehicle). With d the water
velocity rotated to NED on the AHRS heading (m/s), the velocity over the ground is

    v_n = d_n + (c_n + k d_n + b d_e) / 100        v_e = d_e + (c_e + k d_e - b d_n) / 100

(to first order: a heading read b high and a DVL scale 1 + s give a true velocity d (1 - s) + b (d_e, -d_n)).
Because k and b multiply d, they turn with the vehicle while c does not: one leg makes c + (k, b) d
observable, a turn separates them. Units are chosen so that every variance is of the order of one
(a current of 1 m/s is 1e4 (cm/s)^2 at start, the state's largest), well inside Q16.16.

The covariance P is the upper triangle of the 6 x 6 matrix, row by row (21 numbers, `IDX[i][j]`). A
prediction is x <- F x with F = I + G, G non-zero in the two position rows only, so
P <- P + G P + (G P)^T + G P G^T + Q (about 40 products). A measurement of one state component j (a fix
measures 0 and 1, bottom track 2 and 3) is a scalar update: gain = P[:, j] / S, with S = P[j, j] + R one
bounded reciprocal; two components are applied in turn, which is the joint update exactly.
A late fix is compared with the state at its measurement time; the present state's cross-covariance
with that past state is Phi P_past, Phi = I + sum of the G since then (the G of a prediction never feeds
another: G G' = 0, so the product of the F is one plus their sum).
"""
from __future__ import annotations

from autopilot.arith import clamp
from autopilot.nav.scalar import reciprocal

N_STATES = 6
IDX = tuple(tuple((min(i, j) * (2 * N_STATES - min(i, j) + 1)) // 2 + abs(i - j) for j in range(N_STATES))
            for i in range(N_STATES))
N_COV = N_STATES * (N_STATES + 1) // 2
DIAG = tuple(IDX[i][i] for i in range(N_STATES))


def col(cov: tuple, j: int) -> list:
    """Column j of the symmetric matrix."""
    row = IDX[j]
    return [cov[row[i]] for i in range(N_STATES)]


def velocity_error(x, dn, de) -> tuple:
    """(north, east) of the velocity correction c + k d + b d_perp, cm/s (d in m/s)."""
    return x[2] + x[4] * dn + x[5] * de, x[3] + x[4] * de - x[5] * dn


def predict(cov: tuple, a, dn, de, q_diag: tuple) -> tuple:
    """P after a prediction of a = dt / 100 (s per cm/s-to-m/s) on the water velocity (dn, de) m/s; q_diag:
    the process noise added to each diagonal entry."""
    c0, c1 = col(cov, 2), col(cov, 3)
    c4, c5 = col(cov, 4), col(cov, 5)
    g0 = [a * (c0[j] + dn * c4[j] + de * c5[j]) for j in range(N_STATES)]    # (G P)[0, :]
    g1 = [a * (c1[j] + de * c4[j] - dn * c5[j]) for j in range(N_STATES)]    # (G P)[1, :]
    out = list(cov)
    for j in range(2, N_STATES):
        out[IDX[0][j]] = cov[IDX[0][j]] + g0[j]
        out[IDX[1][j]] = cov[IDX[1][j]] + g1[j]
    out[IDX[0][0]] = cov[IDX[0][0]] + g0[0] + g0[0] + a * (g0[2] + dn * g0[4] + de * g0[5])
    out[IDX[0][1]] = cov[IDX[0][1]] + g0[1] + g1[0] + a * (g0[3] + de * g0[4] - dn * g0[5])
    out[IDX[1][1]] = cov[IDX[1][1]] + g1[1] + g1[1] + a * (g1[3] + de * g1[4] - dn * g1[5])
    for i in range(N_STATES):
        out[DIAG[i]] = out[DIAG[i]] + q_diag[i]
    return tuple(out)


def phi_col(c: list, a, sn, se) -> list:
    """Phi c for Phi = I + G(a, sums): a = elapsed s / 100, (sn, se) = the water-velocity displacement / 100 (m)."""
    out = list(c)
    out[0] = c[0] + a * c[2] + sn * c[4] + se * c[5]
    out[1] = c[1] + a * c[3] + se * c[4] - sn * c[5]
    return out


def downdate(cov: tuple, k: list, c: list) -> tuple:
    """P - k c^T (k = c / S: the symmetric rank-one update of a scalar measurement)."""
    out = list(cov)
    for i in range(N_STATES):
        row = IDX[i]
        ki = k[i]
        for j in range(i, N_STATES):
            out[row[j]] = cov[row[j]] - ki * c[j]
    return tuple(out)


def clamp_diag(cov: tuple, lo, hi: tuple) -> tuple:
    """The diagonal held within [lo, hi[i]] (rounding must not make a variance negative; a long silence
    must not overflow the format)."""
    out = list(cov)
    for i in range(N_STATES):
        out[DIAG[i]] = clamp(cov[DIAG[i]], lo, hi[i])
    return tuple(out)


def update2(rt, x: tuple, cov: tuple, j0: int, j1: int, inn0, inn1, m0: list, m1: list, c0: list, c1: list,
            r, gate):
    """Measure components j0 then j1 of a (past) state whose covariance columns are m0, m1, with the
    present state's cross-covariance columns c0, c1 (the same lists as m0, m1 for a measurement of now:
    then the past state's gain is the present one's and is not formed twice).
    Returns (x, cov, accepted): nothing changes when the normalised innovation squared of the pair passes
    `gate` (the two sequential terms add up to the joint chi-square)."""
    inv0 = reciprocal(rt, m0[j0] + r)
    kp0 = [m * inv0 for m in m0]                     # the past state's gain (for the second component)
    inn1c = inn1 - kp0[j1] * inn0                     # second innovation given the first
    m1c = [m1[i] - kp0[i] * m0[j1] for i in range(N_STATES)]
    inv1 = reciprocal(rt, m1c[j1] + r)
    if inn0 * inn0 * inv0 + inn1c * inn1c * inv1 > gate:
        return x, cov, False
    now = c0 is m0 and c1 is m1
    k0 = kp0 if now else [c * inv0 for c in c0]
    c1c = m1c if now else [c1[i] - k0[i] * m0[j1] for i in range(N_STATES)]
    k1 = [c * inv1 for c in c1c]
    x = tuple(x[i] + k0[i] * inn0 + k1[i] * inn1c for i in range(N_STATES))
    cov = downdate(downdate(cov, k0, c0), k1, c1c)
    return x, cov, True
