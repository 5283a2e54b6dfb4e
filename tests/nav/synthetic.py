"""Sample streams of a vehicle in straight-line motion, for the filter's table tests."""
from autopilot.nav.samples import (
    FIX_USBL,
    AhrsSample,
    DepthSample,
    DvlSample,
    FixSample,
)


def straight_run(seconds_total: float, speed_m_s: float = 1.5, current_n_m_s: float = 0.0,
                 current_e_m_s: float = 0.0, fix_every_s: float = 2.0, fix_latency_s: float = 0.0,
                 fix_offset_m: tuple = (0.0, 0.0), depth_m: float = 10.0, fixes: bool = True):
    """Heading north at `speed_m_s` through the water, the water moving at (current_n, current_e): the exact
    samples (no noise), AHRS at 20 Hz, DVL water track at 5 Hz, depth at 10 Hz, fixes every fix_every_s
    delivered fix_latency_s late. Yields samples in delivery order; returns nothing."""
    out = []
    pending = []
    step_us = 10_000
    for k in range(int(seconds_total * 100) + 1):
        t = k * step_us
        ts = t * 1e-6
        north = (speed_m_s + current_n_m_s) * ts
        east = current_e_m_s * ts
        if t % 50_000 == 0:
            out.append(AhrsSample(t, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        if t % 200_000 == 0:
            out.append(DvlSample(t, False, 0.0, 0.0, 0.0, True, speed_m_s, 0.0, 0.0))
        if t % 100_000 == 0:
            out.append(DepthSample(t, depth_m))
        if fixes and (t == 0 or t % int(fix_every_s * 1e6) == 0):
            fix = FixSample(t, north + fix_offset_m[0], east + fix_offset_m[1], 0.5, FIX_USBL)
            pending.append((t + (0 if t == 0 else int(fix_latency_s * 1e6)), fix))
        while pending and pending[0][0] <= t:
            out.append(pending.pop(0)[1])
    return out


def truth_north(t_s: float, speed_m_s: float = 1.5, current_n_m_s: float = 0.0) -> float:
    return (speed_m_s + current_n_m_s) * t_s
