"""The Acrobot model (Sec. 5.1-5.3, Eq. 5.1-5.3) against an independent Lagrangian derivation,
conservation of energy, the mirror symmetry of Sec. 5.3.1 and hand-computed values."""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp.tasks import acrobot as A

TWO_PI = 2.0 * np.pi
W1, W2 = A.VELOCITY_LIMITS

PARAM_SETS = [
    A.AcrobotParams(),                                   # Table 5.2(a)
    A.AcrobotParams(m1=1.1),                             # Table A.1
    A.AcrobotParams(m2=1.1),                             # Table A.2
    A.AcrobotParams(l1=0.9, l2=1.1),                     # Table A.3
    A.AcrobotParams(l1=1.3, l2=0.7, lc1=0.4, lc2=0.6, m1=0.8, m2=1.7, I1=0.3, I2=0.9, g=9.81),
]


def random_states(n, seed, vel_scale=1.0):
    """Angles anywhere (also outside [0, 2 pi)), velocities within the domain of Table 5.2(b)."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-2 * TWO_PI, 2 * TWO_PI, (n, 2)),
                            vel_scale * rng.uniform(-W1, W1, n),
                            vel_scale * rng.uniform(-W2, W2, n)])


def angle_diff(a, b):
    """a - b folded into [-pi, pi)."""
    return np.mod(np.asarray(a) - b + np.pi, TWO_PI) - np.pi


# ----------------------------------------------------------------------------- independent derivation
def lagrangian(q, qd, p: A.AcrobotParams):
    """L = T - U of the two-link pendulum, from the Cartesian positions of the centres of mass.

    Pivot at the origin, y up; theta1 from hanging down, theta2 relative to link 1.
    """
    t1, t12 = q[0], q[0] + q[1]
    w1, w12 = qd[0], qd[0] + qd[1]
    # centre of mass of link 1 at lc1 (sin t1, -cos t1); of link 2 at l1 (...) + lc2 (sin t12, -cos t12)
    v1x, v1y = p.lc1 * np.cos(t1) * w1, p.lc1 * np.sin(t1) * w1
    v2x = p.l1 * np.cos(t1) * w1 + p.lc2 * np.cos(t12) * w12
    v2y = p.l1 * np.sin(t1) * w1 + p.lc2 * np.sin(t12) * w12
    T = (0.5 * p.m1 * (v1x**2 + v1y**2) + 0.5 * p.I1 * w1**2
         + 0.5 * p.m2 * (v2x**2 + v2y**2) + 0.5 * p.I2 * w12**2)
    y1 = -p.lc1 * np.cos(t1)
    y2 = -p.l1 * np.cos(t1) - p.lc2 * np.cos(t12)
    U = p.g * (p.m1 * y1 + p.m2 * y2)
    return T - U


def lagrange_accelerations(x, tau, p):
    """q_ddot from d/dt dL/dqd - dL/dq = (0, tau), every derivative of L by finite differences.

    L is quadratic in qd, so central differences in qd are exact for any step (unit steps are
    used); derivatives in q use the 4th-order five-point stencil.
    """
    q, qd = np.array(x[:2]), np.array(x[2:])
    e = np.eye(2)
    hv, hq = 1.0, 1e-3

    def L(qq, vv):
        return lagrangian(qq, vv, p)

    def dL_dqd(qq, vv, i):
        return (L(qq, vv + hv * e[i]) - L(qq, vv - hv * e[i])) / (2 * hv)

    def d_dq(f, j):
        return (-f(q + 2 * hq * e[j]) + 8 * f(q + hq * e[j]) - 8 * f(q - hq * e[j])
                + f(q - 2 * hq * e[j])) / (12 * hq)

    M = np.empty((2, 2))
    for i in range(2):
        for j in range(2):
            M[i, j] = (L(q, qd + hv * e[i] + hv * e[j]) - L(q, qd + hv * e[i] - hv * e[j])
                       - L(q, qd - hv * e[i] + hv * e[j]) + L(q, qd - hv * e[i] - hv * e[j])
                       ) / (4 * hv * hv)
    b = np.empty(2)  # (d^2 L / dqd_i dq_j) qd_j - dL/dq_i
    for i in range(2):
        b[i] = sum(d_dq(lambda qq: dL_dqd(qq, qd, i), j) * qd[j] for j in range(2))
        b[i] -= d_dq(lambda qq: L(qq, qd), i)
    return np.linalg.solve(M, np.array([0.0, tau]) - b)


@pytest.mark.parametrize("params", PARAM_SETS, ids=["table5.2", "m1", "m2", "l1l2", "generic"])
def test_derivatives_match_lagrangian(params):
    X = random_states(50, seed=11)
    for tau in A.TORQUES:
        D = A.derivatives(X, tau, params)
        assert D.shape == (50, 4)
        assert_array_equal(D[:, :2], X[:, 2:])
        ref = np.array([lagrange_accelerations(x, tau, params) for x in X])
        # measured: max |error| / max(|ref|, 1) = 5.8e-10 (|ref| up to 830 rad/s^2)
        assert_allclose(D[:, 2:], ref, rtol=1e-8, atol=1e-8)


def test_rest_hanging_down_hand_values():
    """At (0, 0, 0, 0), Table 5.2(a): d1 = 4.5, d2 = 1.75, phi1 = phi2 = 0, so
    ddth2 = tau / (1.25 - 1.75^2 / 4.5) = 72/41 tau and ddth1 = -1.75 ddth2 / 4.5 = -28/41 tau."""
    D = A.derivatives(np.zeros(4), 1.0)
    assert D[3] > 0 and D[2] < 0
    assert_allclose(D, [0.0, 0.0, -28.0 / 41.0, 72.0 / 41.0], rtol=1e-14, atol=0)
    assert_allclose(A.derivatives(np.zeros(4), -1.0), -D, rtol=1e-14, atol=0)
    assert_array_equal(A.derivatives(np.zeros(4), 0.0), np.zeros(4))
    # gravity alone, link 1 horizontal (th1 = 90 deg), link 2 straight on: (d1, d2) as above,
    # phi2 = 0.5 * 9.8, phi1 = 1.5 * 9.8 + phi2 = 19.6; ddth2 = (19.6 * 1.75/4.5 - 4.9) / (41/72)
    D = A.derivatives([np.pi / 2, 0.0, 0.0, 0.0], 0.0)
    ddth2 = (19.6 * 1.75 / 4.5 - 4.9) * 72.0 / 41.0
    assert_allclose(D[2:], [-(1.75 * ddth2 + 19.6) / 4.5, ddth2], rtol=1e-13)


def test_torque_broadcasting():
    X = random_states(7, seed=2)
    taus = np.array(A.TORQUES)[np.arange(7) % 3]
    D = A.derivatives(X, taus)
    for k in range(7):
        assert_array_equal(D[k], A.derivatives(X[k], taus[k]))
    # one state, several torques
    D3 = A.derivatives(X[0], np.array(A.TORQUES))
    assert D3.shape == (3, 4)
    R3 = A.rk4_step(X[0], np.array(A.TORQUES), 0.2)
    assert R3.shape == (3, 4)
    for a, tau in enumerate(A.TORQUES):
        assert_array_equal(D3[a], A.derivatives(X[0], tau))
        assert_array_equal(R3[a], A.rk4_step(X[0], tau, 0.2))


def test_params_as_array():
    p = A.AcrobotParams(l1=0.9, l2=1.1, lc1=0.4, lc2=0.6, m1=1.1, m2=1.2, I1=0.7, I2=0.8, g=9.81)
    a = p.as_array()
    assert a.dtype == np.float64
    assert_array_equal(a, [0.9, 1.1, 0.4, 0.6, 1.1, 1.2, 0.7, 0.8, 9.81])
    assert_array_equal(A.AcrobotParams().as_array(), [1, 1, 0.5, 0.5, 1, 1, 1, 1, 9.8])


def test_constants():
    assert A.TORQUES == (-1.0, 0.0, 1.0)
    assert A.HEIGHT == 1.9 and A.DECISION_INTERVAL == 0.2 and A.SIM_STEP == 0.02
    assert_allclose(A.VELOCITY_LIMITS, (4 * np.pi, 9 * np.pi), rtol=1e-15)


# ----------------------------------------------------------------------------- RK4 and energy
def test_rk4_substeps_are_repeated_steps():
    X = random_states(20, seed=3)
    x = X.copy()
    for _ in range(10):
        x = A.rk4_step(x, 1.0, 0.02)
    assert_allclose(A.rk4_step(X, 1.0, 0.2, substeps=10), x, rtol=1e-13, atol=1e-13)
    with pytest.raises(ValueError):
        A.rk4_step(X, 1.0, 0.2, substeps=0)


def test_rk4_single_step_against_taylor():
    """One RK4 step agrees with a very fine integration to O(dt^5): error(dt)/error(dt/2) ~ 32."""
    X = random_states(10, seed=4, vel_scale=0.2)
    errs = []
    for dt in (0.02, 0.01):
        ref = A.rk4_step(X, 1.0, dt, substeps=64)
        errs.append(np.abs(A.rk4_step(X, 1.0, dt) - ref).max(axis=1))
    ratio = errs[0] / errs[1]   # measured 31.4 - 35.1
    assert np.all((ratio > 24) & (ratio < 40)), ratio


def _max_energy_drift(X0, dt, t_end=10.0):
    E0 = A.energy(X0)
    x, drift = X0.copy(), np.zeros(len(X0))
    for _ in range(int(round(t_end / dt))):
        x = A.rk4_step(x, 0.0, dt)
        drift = np.maximum(drift, np.abs(A.energy(x) - E0))
    return drift


# (m1 lc1 + m2 l1 + m2 lc2) g: the potential energy ranges over +-19.6 J
ENERGY_SCALE = 2.0 * 9.8


def test_energy_conserved_and_fourth_order():
    rng = np.random.default_rng(5)
    gentle = np.column_stack([rng.uniform(-1.0, 1.0, (6, 2)), np.zeros((6, 2))])
    lively = np.column_stack([rng.uniform(0, TWO_PI, (14, 2)),
                              rng.uniform(-np.deg2rad(200), np.deg2rad(200), 14),
                              rng.uniform(-np.deg2rad(400), np.deg2rad(400), 14)])
    X0 = np.vstack([gentle, lively])
    d02 = _max_energy_drift(X0, 0.02) / ENERGY_SCALE
    d01 = _max_energy_drift(X0, 0.01) / ENERGY_SCALE
    # 10 s at dt = 0.02, max |E(t) - E(0)| / 19.6 J: measured 6.9e-8 (gentle), 1.4e-5 (all)
    assert d02[:6].max() < 3e-7, d02[:6]
    assert d02.max() < 3e-5, d02
    # halving dt: measured ratios 13.6 - 31.3, median 16.3
    ratio = d02 / d01
    assert np.all(ratio > 10), ratio
    assert 13 < np.median(ratio) < 19, ratio


def test_energy_hand_values():
    assert_allclose(A.energy(np.zeros(4)), -19.6, rtol=1e-15)            # both links down
    assert_allclose(A.energy([np.pi, 0, 0, 0]), 19.6, rtol=1e-15)        # both up
    # link 1 down, link 2 folded up: U = -1.5 g + 0.5 g; spinning th1 at 2 rad/s with th2 fixed:
    # T = d1(th2 = pi) * 4 / 2 with d1 = 0.25 + (1 + 0.25 - 1) + 2 = 2.5
    assert_allclose(A.energy([0.0, np.pi, 2.0, 0.0]), -9.8 + 5.0, rtol=1e-14)
    # only link 2 spinning at 3 rad/s: T = (m2 lc2^2 + I2) 9 / 2 = 5.625
    assert_allclose(A.energy([0.0, 0.0, 0.0, 3.0]), -19.6 + 5.625, rtol=1e-14)
    # the kinetic energy is that of the Lagrangian of this file
    p = A.AcrobotParams(l1=1.3, lc1=0.4, lc2=0.6, m1=0.8, m2=1.7, I1=0.3, I2=0.9)
    for x in random_states(10, seed=6):
        assert_allclose(A.energy(x, p), lagrangian(x[:2], x[2:], p) + 2 * p.g * (
            p.m1 * -p.lc1 * np.cos(x[0]) + p.m2 * (-p.l1 * np.cos(x[0]) - p.lc2 * np.cos(x[0] + x[1]))),
            rtol=1e-12)


# ----------------------------------------------------------------------------- mirror symmetry
def test_mirror_is_an_involution():
    X = random_states(50, seed=7)
    M = A.mirror(X)
    assert np.all((M[:, :2] >= 0) & (M[:, :2] < TWO_PI))
    assert_array_equal(M[:, 2:], -X[:, 2:])
    assert_allclose(angle_diff(M[:, :2], -X[:, :2]), 0, atol=1e-12)
    MM = A.mirror(M)
    assert_allclose(angle_diff(MM[:, :2], X[:, :2]), 0, atol=1e-12)
    assert_array_equal(MM[:, 2:], X[:, 2:])
    # exact on wrapped states; the boundary and tiny negatives stay inside [0, 2 pi)
    W = A.mirror(A.mirror(X))
    assert_array_equal(A.mirror(A.mirror(W)), W)
    edge = A.mirror(np.array([[0.0, -1e-300, 0.0, 0.0], [np.pi, 1e-300, 1.0, -1.0]]))
    assert_array_equal(edge, [[0.0, 1e-300, -0.0, -0.0], [np.pi, 0.0, -1.0, 1.0]])
    assert np.all(edge[:, :2] < TWO_PI)


def test_mirror_maps_trajectories_onto_trajectories():
    X = random_states(50, seed=8)
    for tau in A.TORQUES:
        assert_allclose(A.derivatives(A.mirror(X), -tau), -A.derivatives(X, tau),
                        rtol=1e-10, atol=1e-10)
        for dt, sub in ((A.DECISION_INTERVAL, 1), (A.DECISION_INTERVAL, 10)):
            a = A.rk4_step(A.mirror(X), -tau, dt, substeps=sub)
            b = A.mirror(A.rk4_step(X, tau, dt, substeps=sub))
            assert_allclose(angle_diff(a[:, :2], b[:, :2]), 0, atol=1e-9)
            assert_allclose(a[:, 2:], b[:, 2:], rtol=1e-9, atol=1e-9)
    # a symmetric start stays symmetric: tau = 0 from the mirror images of each other
    x = np.array([0.4, -0.3, 0.1, 0.2])
    assert_allclose(A.rk4_step(-x, 0.0, 1.0, substeps=50), -A.rk4_step(x, 0.0, 1.0, substeps=50),
                    rtol=1e-12, atol=1e-12)


# ----------------------------------------------------------------------------- height (Eq. 5.3)
def test_height_hand_values():
    assert_allclose(A.height(0.0, 0.0), -2.0, rtol=1e-15)
    assert_allclose(A.height(np.pi, 0.0), 2.0, rtol=1e-15)
    assert_allclose(A.height(np.pi / 2, 0.0), 0.0, atol=1e-15)
    assert_allclose(A.height(np.pi / 2, np.pi / 2), 1.0, rtol=1e-15)
    assert_allclose(A.height(0.0, np.pi), 0.0, atol=1e-15)
    assert_allclose(A.height(np.pi / 3, 0.0), -1.0, rtol=1e-15)
    assert_allclose(A.height(np.pi, np.pi / 3), 1.5, rtol=1e-15)
    p = A.AcrobotParams(l1=0.9, l2=1.1)
    assert_allclose(A.height(0.0, np.pi, p), 0.2, rtol=1e-14)
    assert_allclose(A.height(np.pi / 2, np.pi / 2, p), 1.1, rtol=1e-15)
    assert_allclose(A.height(np.pi, 0.0, p), 2.0, rtol=1e-15)
    # vectorised, 2 pi periodic in each angle, symmetric under the mirror
    th = np.random.default_rng(9).uniform(-10, 10, (2, 30))
    y = A.height(th[0], th[1])
    assert y.shape == (30,)
    assert_allclose(A.height(th[0] + TWO_PI, th[1] - TWO_PI), y, rtol=1e-12, atol=1e-12)
    assert_allclose(A.height(-th[0], -th[1]), y, rtol=1e-15, atol=1e-15)
    assert np.all(np.abs(y) <= 2.0)


# ----------------------------------------------------------------------------- numba kernels
@pytest.mark.parametrize("params", [PARAM_SETS[0], PARAM_SETS[4]], ids=["table5.2", "generic"])
def test_numba_kernels_match_numpy(params):
    p = params.as_array()
    X = random_states(60, seed=10)
    taus = np.array(A.TORQUES)[np.arange(60) % 3]
    D = A.derivatives(X, taus, params)
    K = np.array([A._derivs(x[0], x[1], x[2], x[3], t, p) for x, t in zip(X, taus)])
    assert_allclose(K, D, rtol=1e-12, atol=1e-12)        # measured: identical
    for dt, sub in ((A.DECISION_INTERVAL, 1), (A.DECISION_INTERVAL, 10), (A.SIM_STEP, 1)):
        R = A.rk4_step(X, taus, dt, params, substeps=sub)
        K = np.array([A.rk4(x[0], x[1], x[2], x[3], t, dt, sub, p) for x, t in zip(X, taus)])
        assert_allclose(K, R, rtol=1e-12, atol=1e-12)    # measured: identical
