"""Frames of a RocketPy flight and of this project, and the quaternion algebra between them.

RocketPy's body frame (``coordinate_system_orientation="tail_to_nose"``): z along the
longitudinal axis to the nose (``w3`` the roll rate), x and y across it.  This project's
body axes (Longren's Fig. 1): x forward (roll), y pitch, z yaw.  The mapping
(docs/trajectory.md derives it)::

    x_project = z_rocketpy
    y_project =  cos(phi) x_rocketpy + sin(phi) y_rocketpy
    z_project = -sin(phi) x_rocketpy + cos(phi) y_rocketpy       (phi = roll_offset_deg)

so x_p = y_p × z_p (right-handed, as both frames are).  A vector's components go
``v_rocketpy = B v_project`` with :func:`project_to_rocketpy` ``B`` (its columns: the
project's axes in RocketPy body components).  Quaternions are scalar first (RocketPy's
``e0, e1, e2, e3``); ``K(q)`` (:func:`quat_to_matrix`) is the body-to-inertial matrix, as
RocketPy's ``Matrix.transformation``.  numpy only: no RocketPy import.
"""

from __future__ import annotations

import math

import numpy as np

from ..inputs.parameters import InputError

__all__ = ["project_to_rocketpy", "to_rocketpy_body", "to_project_body", "quat_to_matrix",
           "matrix_to_quat", "quat_multiply", "quat_normalized", "attitude_history"]


def _offset(roll_offset_deg) -> float:
    phi = float(roll_offset_deg)
    if not math.isfinite(phi) or abs(phi) > 360.0:
        raise InputError("roll_offset_deg", roll_offset_deg, "must be a finite angle in [-360, 360] deg")
    return math.radians(phi)


def project_to_rocketpy(roll_offset_deg: float = 0.0) -> np.ndarray:
    """``B``, 3 × 3: RocketPy body components of a vector given in the project's body axes
    (``v_rocketpy = B @ v_project``); orthogonal with determinant +1, ``B.T`` the inverse."""
    phi = _offset(roll_offset_deg)
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[0.0, c, -s],
                     [0.0, s, c],
                     [1.0, 0.0, 0.0]])


def to_rocketpy_body(v_project, roll_offset_deg: float = 0.0) -> np.ndarray:
    """A vector (or rates ``(p, q, r)``) in the project's body axes -> RocketPy body
    components (``(w1, w2, w3)``)."""
    return project_to_rocketpy(roll_offset_deg) @ np.asarray(v_project, dtype=float)


def to_project_body(v_rocketpy, roll_offset_deg: float = 0.0) -> np.ndarray:
    """RocketPy body components (``(w1, w2, w3)``) -> the project's body axes
    (``(p, q, r)``)."""
    return project_to_rocketpy(roll_offset_deg).T @ np.asarray(v_rocketpy, dtype=float)


def quat_normalized(q) -> np.ndarray:
    """``q`` / |q| (scalar first); a zero or non-finite quaternion is refused."""
    q = np.asarray(q, dtype=float)
    n = float(np.linalg.norm(q))
    if q.shape != (4,) or not math.isfinite(n) or n == 0.0:
        raise InputError("quaternion", list(np.atleast_1d(q)), "must be 4 finite numbers, not all 0")
    return q / n


def quat_to_matrix(q) -> np.ndarray:
    """``K(q)``: body-to-inertial rotation matrix of the scalar-first quaternion ``q``
    (normalized first; the same matrix as RocketPy's ``Matrix.transformation``)."""
    w, x, y, z = quat_normalized(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def matrix_to_quat(m, near=None) -> np.ndarray:
    """The unit quaternion of the rotation matrix ``m`` (Shepperd's method: from the largest
    of the four squared components), sign chosen nearest ``near`` (else e0 >= 0)."""
    m = np.asarray(m, dtype=float)
    tr = np.trace(m)
    squares = np.array([1 + tr, 1 + 2 * m[0, 0] - tr, 1 + 2 * m[1, 1] - tr, 1 + 2 * m[2, 2] - tr])
    k = int(np.argmax(squares))
    big = 0.5 * math.sqrt(squares[k])
    f = 0.25 / big
    if k == 0:
        q = [big, (m[2, 1] - m[1, 2]) * f, (m[0, 2] - m[2, 0]) * f, (m[1, 0] - m[0, 1]) * f]
    elif k == 1:
        q = [(m[2, 1] - m[1, 2]) * f, big, (m[0, 1] + m[1, 0]) * f, (m[0, 2] + m[2, 0]) * f]
    elif k == 2:
        q = [(m[0, 2] - m[2, 0]) * f, (m[0, 1] + m[1, 0]) * f, big, (m[1, 2] + m[2, 1]) * f]
    else:
        q = [(m[1, 0] - m[0, 1]) * f, (m[0, 2] + m[2, 0]) * f, (m[1, 2] + m[2, 1]) * f, big]
    q = quat_normalized(q)
    ref = np.array([1.0, 0.0, 0.0, 0.0]) if near is None else np.asarray(near, dtype=float)
    return -q if float(q @ ref) < 0.0 else q


def quat_multiply(a, b) -> np.ndarray:
    """Hamilton product ``a ⊗ b`` (scalar first): ``K(a ⊗ b) = K(a) K(b)``."""
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def _kinematics(t, q, spline):
    # dq/dt = ½ q ⊗ (0, ω_body), ω in the body's own axes
    w = spline(t)
    return 0.5 * quat_multiply(q, (0.0, w[0], w[1], w[2]))


def attitude_history(t, p, q, r, rtol: float = 1e-11) -> np.ndarray:
    """Attitude quaternions (scalar first, body to the frame of t = 0) of a body whose rates
    in its own axes are sampled as ``p, q, r`` at increasing times ``t`` (a sample that
    appears twice, at a phase boundary, is taken once), by integrating
    dq/dt = ½ q ⊗ (0, ω) on a cubic spline of the rates, piece by piece between repeated
    samples (where the rates' derivatives may jump).  Shape (len(unique t), 4); the
    unique times are ``np.unique(t)``."""
    from scipy.integrate import solve_ivp
    from scipy.interpolate import CubicSpline

    t = np.asarray(t, dtype=float)
    w = np.column_stack([p, q, r]).astype(float)
    cut = np.flatnonzero(np.diff(t) <= 0.0)            # repeated samples: piece boundaries
    starts = np.concatenate([[0], cut + 1])
    ends = np.concatenate([cut + 1, [len(t)]])
    times, quats = [], []
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    for a, b in zip(starts, ends):
        ts, ws = t[a:b], w[a:b]
        if len(ts) < 2:
            continue
        spline = CubicSpline(ts, ws, axis=0)
        sol = solve_ivp(_kinematics, (ts[0], ts[-1]), q0, method="DOP853", t_eval=ts,
                        rtol=rtol, atol=rtol * 1e-2, args=(spline,),
                        max_step=float(np.max(np.diff(ts))))
        qs = sol.y.T / np.linalg.norm(sol.y.T, axis=1)[:, None]
        keep = slice(1, None) if times and times[-1][-1] == ts[0] else slice(None)
        times.append(ts[keep])
        quats.append(qs[keep])
        q0 = qs[-1]
    return np.concatenate(quats)
