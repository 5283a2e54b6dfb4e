"""The attitude filters integrate the filtered body rates: gyro noise moves the angles less than one raw
gyro integration would, and a turn is still followed."""
import math
import random

from autopilot.arith import FLOAT
from autopilot.nav.filter import initial_nav_state, make_nav_params, nav_step
from autopilot.nav.samples import AhrsSample
from autopilot.params import ParamSet

GYRO_SIGMA_RAD_S = math.radians(0.1)
HEADING_SIGMA_RAD = math.radians(0.3)
AHRS_US = 50_000


def _headings(seconds, yaw_rate_rad_s=0.0, seed=3, params=None):
    """Heading estimate at every 10th AHRS sample (2 Hz frames) and the true heading there."""
    rng = random.Random(seed)
    p = make_nav_params(FLOAT, params or ParamSet.default())
    s = initial_nav_state(p)
    est, true = [], []
    for k in range(int(seconds * 20)):
        t_us = k * AHRS_US
        psi = math.remainder(yaw_rate_rad_s * t_us * 1e-6, 2 * math.pi)
        s = nav_step(p, s, AhrsSample(t_us, 0.0, 0.0, psi + rng.gauss(0.0, HEADING_SIGMA_RAD), 0.0, 0.0,
                                      yaw_rate_rad_s + rng.gauss(0.0, GYRO_SIGMA_RAD_S)))
        if k % 10 == 0:
            est.append(s.heading)
            true.append(psi)
    return est, true


def test_gyro_noise_moves_the_heading_less_than_a_raw_integration():
    est, _ = _headings(120.0)
    steps = [b - a for a, b in zip(est[60:], est[61:])]
    rms_step = math.sqrt(sum(x * x for x in steps) / len(steps))
    raw_step = GYRO_SIGMA_RAD_S * 0.05 * math.sqrt(10)     # ten raw gyro samples integrated per frame
    assert rms_step < 0.7 * raw_step


def test_a_steady_turn_is_followed_within_a_few_tenths_of_a_degree():
    # the rate filter without its steering model (a turn with the rudder at 0 is not the model's; in the loop
    # the model has the rudder in force)
    params = ParamSet.default().with_values({f"NAV_M_{k}": 0.0 for k in ("VV", "VR", "VD", "RV", "RR", "RD")})
    est, true = _headings(60.0, yaw_rate_rad_s=math.radians(4.0), params=params)
    late = [abs(math.remainder(e - t, 2 * math.pi)) for e, t in zip(est[60:], true[60:])]
    assert max(late) < math.radians(0.5)
