"""The Acrobot (Sec. 5.1) and the constants of its height task (Sec. 5.2-5.3).

Two links hang from a free joint; torque tau acts at joint 2 only. theta1 is link 1's angle
from hanging straight down, theta2 link 2's angle relative to link 1 (Fig. 5.1), both
counter-clockwise; positive tau drives theta2 positive. The dynamics are Eq. 5.1-5.2, the
"book" dynamics of Sutton & Barto (1998) that Gymnasium's acrobot.py also implements:

    d1 = m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos th2) + I1 + I2
    d2 = m2 (lc2^2 + l1 lc2 cos th2) + I2
    phi2 = m2 lc2 g cos(th1 + th2 - pi/2)
    phi1 = -m2 l1 lc2 (dth2^2 + 2 dth2 dth1) sin th2 + (m1 lc1 + m2 l1) g cos(th1 - pi/2) + phi2
    ddth2 = (tau + phi1 d2/d1 - m2 l1 lc2 dth1^2 sin th2 - phi2) / (m2 lc2^2 + I2 - d2^2/d1)
    ddth1 = -(d2 ddth2 + phi1) / d1

Eq. 5.1 as printed has "dth1^{-2}"; that is a typesetting error for dth1^2 (the centripetal
term of the Lagrangian, as in the sources above). cos(x - pi/2) is written sin x. I1, I2 are
the links' moments of inertia about their centres of mass.

Angles are not wrapped here: ``derivatives``, ``rk4_step``, ``_derivs`` and ``rk4`` take and
return them unwrapped, and the caller wraps to [0, 2 pi) (Sec. 5.3.1) where it needs to.
The physics is written once, in the numba kernel ``_derivs``; the numpy functions run the same
source (its ``py_func``) on arrays.
"""
from __future__ import annotations

from dataclasses import astuple, dataclass
from math import pi

import numba
import numpy as np

TORQUES = (-1.0, 0.0, 1.0)          # [N m], action index 0, 1, 2 (Sec. 5.3, set A)
HEIGHT = 1.9                        # h [m]: success when y2 >= h (Sec. 5.2, 5.3.2)
DECISION_INTERVAL = 0.2             # [s] between torque decisions (Sec. 5.2)
SIM_STEP = 0.02                     # [s] RK4 step of the evaluation simulator (Sec. 5.3.3)
VELOCITY_LIMITS = (np.deg2rad(720.0), np.deg2rad(1620.0))  # |dth1|, |dth2| [rad/s] (Table 5.2(b))
TWO_PI = 2.0 * pi


@dataclass(frozen=True)
class AcrobotParams:
    """Link parameters of Table 5.1; the defaults are Table 5.2(a) (Sutton 1996; Boone 1997).

    App. A.3 evaluates maps under m1 = 1.1, m2 = 1.1 or (l1, l2) = (0.9, 1.1): pass those here.
    """

    l1: float = 1.0     # [m] length of link 1
    l2: float = 1.0     # [m] length of link 2
    lc1: float = 0.5    # [m] joint 1 to the centre of mass of link 1
    lc2: float = 0.5    # [m] joint 2 to the centre of mass of link 2
    m1: float = 1.0     # [kg]
    m2: float = 1.0     # [kg]
    I1: float = 1.0     # [kg m^2] about the centre of mass
    I2: float = 1.0     # [kg m^2]
    g: float = 9.8      # [m/s^2]

    def as_array(self) -> np.ndarray:
        """float64 [l1, l2, lc1, lc2, m1, m2, I1, I2, g], the ``p`` of the numba kernels."""
        return np.array(astuple(self), dtype=np.float64)


_DEFAULT = AcrobotParams()


def _p(params) -> np.ndarray:
    return (_DEFAULT if params is None else params).as_array()


# ----------------------------------------------------------------------------- kernels
@numba.njit(cache=True)
def _derivs(th1, th2, dth1, dth2, tau, p):
    """(dth1, dth2, ddth1, ddth2) by Eq. 5.1-5.2; p = AcrobotParams.as_array().

    Also valid on numpy arrays through ``_derivs.py_func`` (used by ``derivatives``).
    """
    l1, lc1, lc2 = p[0], p[2], p[3]
    m1, m2, I1, I2, g = p[4], p[5], p[6], p[7], p[8]
    s2, c2 = np.sin(th2), np.cos(th2)
    k = m2 * l1 * lc2
    d1 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + I1 + I2
    d2 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2
    phi2 = m2 * lc2 * g * np.sin(th1 + th2)
    phi1 = k * (-dth2 * dth2 - 2.0 * dth2 * dth1) * s2 + (m1 * lc1 + m2 * l1) * g * np.sin(th1) + phi2
    ddth2 = (tau + phi1 * d2 / d1 - k * dth1 * dth1 * s2 - phi2) / (m2 * lc2 * lc2 + I2 - d2 * d2 / d1)
    ddth1 = -(d2 * ddth2 + phi1) / d1
    return dth1, dth2, ddth1, ddth2


@numba.njit(cache=True)
def rk4(th1, th2, dth1, dth2, tau, dt, substeps, p):
    """Classical 4th-order Runge-Kutta over dt in ``substeps`` equal steps, tau held constant."""
    h = dt / substeps
    for _ in range(substeps):
        a1, a2, a3, a4 = _derivs(th1, th2, dth1, dth2, tau, p)
        b1, b2, b3, b4 = _derivs(th1 + 0.5 * h * a1, th2 + 0.5 * h * a2,
                                 dth1 + 0.5 * h * a3, dth2 + 0.5 * h * a4, tau, p)
        c1, c2, c3, c4 = _derivs(th1 + 0.5 * h * b1, th2 + 0.5 * h * b2,
                                 dth1 + 0.5 * h * b3, dth2 + 0.5 * h * b4, tau, p)
        e1, e2, e3, e4 = _derivs(th1 + h * c1, th2 + h * c2, dth1 + h * c3, dth2 + h * c4, tau, p)
        th1 = th1 + h / 6.0 * (a1 + 2.0 * b1 + 2.0 * c1 + e1)
        th2 = th2 + h / 6.0 * (a2 + 2.0 * b2 + 2.0 * c2 + e2)
        dth1 = dth1 + h / 6.0 * (a3 + 2.0 * b3 + 2.0 * c3 + e3)
        dth2 = dth2 + h / 6.0 * (a4 + 2.0 * b4 + 2.0 * c4 + e4)
    return th1, th2, dth1, dth2


# ----------------------------------------------------------------------------- numpy API
def derivatives(state, torque, params: AcrobotParams | None = None) -> np.ndarray:
    """Time derivative (dth1, dth2, ddth1, ddth2) of ``state`` (..., 4) under ``torque``.

    ``state`` is (theta1, theta2, theta1_dot, theta2_dot) in rad, rad/s; ``torque`` [N m] is a
    scalar or broadcasts against state[..., 0]. Eq. 5.1-5.2, angles not wrapped.
    """
    x = np.asarray(state, dtype=np.float64)
    tau = np.asarray(torque, dtype=np.float64)
    out = _derivs.py_func(x[..., 0], x[..., 1], x[..., 2], x[..., 3], tau, _p(params))
    return np.stack(np.broadcast_arrays(*out), axis=-1)


@numba.njit(cache=True)
def _rk4_rows(x, tau, dt, substeps, p, out):
    for r in range(x.shape[0]):
        out[r, 0], out[r, 1], out[r, 2], out[r, 3] = rk4(x[r, 0], x[r, 1], x[r, 2], x[r, 3],
                                                          tau[r], dt, substeps, p)


def rk4_step(state, torque, dt, params: AcrobotParams | None = None, substeps: int = 1) -> np.ndarray:
    """State (..., 4) after dt [s] of constant ``torque``, by RK4 in ``substeps`` equal steps:
    ``rk4`` applied to every state (torque broadcasts against state[..., 0]); angles are not
    wrapped."""
    substeps = int(substeps)
    if substeps < 1:
        raise ValueError(f"substeps must be >= 1, got {substeps}")
    x = np.asarray(state, dtype=np.float64)
    tau = np.asarray(torque, dtype=np.float64)
    shape = np.broadcast_shapes(x.shape[:-1], tau.shape)
    rows = np.ascontiguousarray(np.broadcast_to(x, shape + (4,)).reshape(-1, 4))
    out = np.empty_like(rows)
    _rk4_rows(rows, np.ascontiguousarray(np.broadcast_to(tau, shape).ravel()), float(dt),
              substeps, _p(params), out)
    return out.reshape(shape + (4,))


def height(theta1, theta2, params: AcrobotParams | None = None):
    """Height y2 of the free end of link 2 above joint 1 (Eq. 5.3): -l1 cos th1 - l2 cos(th1 + th2)."""
    p = _DEFAULT if params is None else params
    return -p.l1 * np.cos(theta1) - p.l2 * np.cos(np.add(theta1, theta2))


def wrap_angle(a):
    """Angle(s) in [0, 2 pi)."""
    w = np.mod(a, TWO_PI)
    return np.where(w >= TWO_PI, 0.0, w)  # mod of a tiny negative rounds up to 2 pi


def mirror(state) -> np.ndarray:
    """The symmetry of Sec. 5.3.1: (th1, th2, dth1, dth2) -> (-th1, -th2, -dth1, -dth2).

    Angles of the result are wrapped to [0, 2 pi). Torque tau at a state equals torque -tau
    at its mirror image, so trajectories map onto trajectories under tau -> -tau.
    """
    x = np.asarray(state, dtype=np.float64)
    out = -x
    out[..., :2] = wrap_angle(out[..., :2])
    return out


def energy(state, params: AcrobotParams | None = None):
    """Total mechanical energy T + U [J] of ``state`` (..., 4), U = 0 with both centres of mass
    at the height of joint 1. Conserved when tau = 0.

    T = (d1 dth1^2 + 2 d2 dth1 dth2 + (m2 lc2^2 + I2) dth2^2) / 2 (the mass matrix of Eq. 5.1-5.2),
    U = -(m1 lc1 + m2 l1) g cos th1 - m2 lc2 g cos(th1 + th2).
    """
    p = _DEFAULT if params is None else params
    x = np.asarray(state, dtype=np.float64)
    th1, th2, dth1, dth2 = x[..., 0], x[..., 1], x[..., 2], x[..., 3]
    c2 = np.cos(th2)
    d1 = p.m1 * p.lc1**2 + p.m2 * (p.l1**2 + p.lc2**2 + 2.0 * p.l1 * p.lc2 * c2) + p.I1 + p.I2
    d2 = p.m2 * (p.lc2**2 + p.l1 * p.lc2 * c2) + p.I2
    d3 = p.m2 * p.lc2**2 + p.I2
    kinetic = 0.5 * (d1 * dth1 * dth1 + 2.0 * d2 * dth1 * dth2 + d3 * dth2 * dth2)
    potential = (-(p.m1 * p.lc1 + p.m2 * p.l1) * p.g * np.cos(th1)
                 - p.m2 * p.lc2 * p.g * np.cos(th1 + th2))
    return kinetic + potential
