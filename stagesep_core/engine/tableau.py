"""DOP853 tableau and step-size controller constants, exactly those of ``solve_ivp``.

The explicit Runge-Kutta 8(5,3) pair of Dormand & Prince (Hairer, Nørsett &
Wanner, *Solving Ordinary Differential Equations I*, Sec. II.10), taken from
``scipy.integrate._ivp.dop853_coefficients`` so the batch engine and the
one-case path use the very same numbers.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dop

N_STAGES = int(_dop.N_STAGES)                             # 12 stages
A = np.ascontiguousarray(_dop.A[:N_STAGES, :N_STAGES], dtype=np.float64)
B = np.ascontiguousarray(_dop.B, dtype=np.float64)
C = np.ascontiguousarray(_dop.C[:N_STAGES], dtype=np.float64)
E3 = np.ascontiguousarray(_dop.E3, dtype=np.float64)
E5 = np.ascontiguousarray(_dop.E5, dtype=np.float64)
A_DENSE = np.ascontiguousarray(_dop.A[N_STAGES + 1:, :], dtype=np.float64)   # dense-output stages
C_DENSE = np.ascontiguousarray(_dop.C[N_STAGES + 1:], dtype=np.float64)
D_DENSE = np.ascontiguousarray(_dop.D, dtype=np.float64)

SAFETY = 0.9                   # scipy.integrate._ivp.rk.SAFETY
MIN_FACTOR = 0.2               # rk.MIN_FACTOR
MAX_FACTOR = 10.0              # rk.MAX_FACTOR
ERR_EXP = -1.0 / 8.0           # -1 / (error_estimator_order + 1), DOP853

EVENT_XTOL = 4 * 2.220446049250313e-16   # event root tolerance, step fraction (brentq's 4 eps)
KINK_MIN = 1e-6                # kink aiming: smallest step fraction
KINK_AIMS = 3                  # kink aims per step, at most
KINK_OVERSHOOT = 1e-3          # aim this fraction past the estimated kink
PEAK_XTOL = 1e-4               # Brent tolerance, as a fraction of the bracket width
PEAK_BOTH = 0.15               # vertex this close to the middle sample: refine both steps
PEAK_EDGE = 1e-3               # probe offset (fraction of the bracket) of a boundary maximum
GOLD = 0.5 * (3.0 - math.sqrt(5.0))
SQRT_EPS = math.sqrt(2.220446049250313e-16)
MAX_STEPS = 100_000            # accepted steps per phase before a case is given up (status 4/14)
