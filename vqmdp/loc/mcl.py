"""Monte Carlo localisation with resetting (thesis Sec. 6.1.3, App. B; Fig. B.2).

Particles (x, y, theta) with weights summing to one. Each filter update takes the robot's
odometry since the last update (the move it commanded) and one observation d = <h, phi_hat>
of an identified landmark:

1. predict (Eq. B.2): every particle moves by the odometry with uniform noise, sigma
   ``motion_rel`` times the step plus ``motion_xy_mm`` / ``motion_theta_deg`` (standing still
   too, so the particles do not degenerate);
2. alpha = sum_i w_i p(d | l_i) (Eq. B.5, the particles' estimate of the integral) and
   beta = 1 - alpha / alpha_th (Eq. B.6);
3. beta <= 0 (or no resetting): weight by p(d | l) (Eq. B.3), resample (systematic) when the
   effective sample size falls under ``resample_ess`` N;
   beta > 0: reset by the variant's rule:
   - sensor resetting (Eq. B.7): weight and resample, then replace round(N beta / (1 + beta))
     particles, chosen at random, by draws from p(l | d) (all N when alpha = 0, b_t then being
     undefined);
   - expansion resetting (Eq. B.8): all N particles uniform in a box centred on the weighted
     mean of the particles before this observation, edges 6 sigma (weighted standard deviations)
     but at least 300 mm, 300 mm, 60 deg; the observation only triggers it, and the next one
     that still gives beta > 0 expands again (b0_new <- f[b0_new] "until beta becomes zero or
     less");
   - blend (App. B.2.4): sensor resetting if sigma_x > 300 mm, sigma_y > 300 mm or
     omega_theta = 6 sigma_theta > 60 deg, else expansion resetting.

The uniform MCL of Sec. 6.1.3 ([Ueda, 2002], the localiser of the thesis's ball experiments)
is the same filter with a binary likelihood: "the robot knows the direction of the landmark and
the maximum distance" and "particles that are inconsistent with this information are erased":
a particle is kept when the landmark's direction from it is within the direction errors of the
table and its distance at most the farthest at which the table saw that width; erased particles are restored between the survivors (resampling, spread by the
next prediction's noise); alpha is then the surviving weight and the reset is expansion
resetting (App. B.2.2: "we have used [it] since RoboCup 2002 in ... uniform Monte Carlo
localization"), with alpha_th just above zero so that it fires when every particle is erased.

alpha_th (the thesis gives none) is 0.001 by default: about a hundredth of alpha at a filter
that has converged (about 0.1 with the default camera) and under the alpha of particles spread
over the whole field (0.001-0.003), so that expansion resetting, which never weights its
particles, can end; at 0.01 it expands for ever once the box covers the field.

Angles in degrees, theta wrapped to [-180, 180); theta's mean is circular and its standard
deviation that of the wrapped differences from it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..tasks.robocup import FIELD_X, FIELD_Y, robot_motion, wrap_deg
from .model import consistent, draw_pose, likelihood

VARIANTS = ("uniform", "plain", "sensor", "expansion", "blend")
RESET_NONE, RESET_SENSOR, RESET_EXPANSION, RESET_BLEND = 0, 1, 2, 3
_RESETS = {"uniform": RESET_EXPANSION, "plain": RESET_NONE, "sensor": RESET_SENSOR,
           "expansion": RESET_EXPANSION, "blend": RESET_BLEND}
# what an update did, as the kernels return it
DID_UPDATE, DID_SENSOR_RESET, DID_EXPANSION_RESET, DID_IGNORE = 0, 1, 2, 3

# App. B.2.4: box edges at least 300 mm, 300 mm, 60 deg; the blend's switch
MIN_BOX = (300.0, 300.0, 60.0)
BLEND_SIGMA_XY_MM, BLEND_OMEGA_THETA_DEG = 300.0, 60.0
N_PARTICLES = 1000  # App. B.2.4


@dataclass(frozen=True)
class FilterSettings:
    """A variant of the filter and its constants (the module docstring)."""

    variant: str = "blend"
    n_particles: int = N_PARTICLES
    alpha_th: float = 0.001
    motion_rel: float = 0.1
    motion_xy_mm: float = 10.0
    motion_theta_deg: float = 1.0
    resample_ess: float = 0.5

    def __post_init__(self):
        if self.variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}, got {self.variant!r}")
        if self.n_particles < 1 or self.alpha_th <= 0:
            raise ValueError("n_particles must be at least 1 and alpha_th positive")

    @property
    def binary(self) -> bool:
        return self.variant == "uniform"

    def params(self) -> np.ndarray:
        """(alpha_th, motion_rel, motion_xy, motion_theta, resample_ess, reset code, binary)."""
        alpha_th = 1e-9 if self.binary else self.alpha_th
        return np.array([alpha_th, self.motion_rel, self.motion_xy_mm, self.motion_theta_deg,
                         self.resample_ess, float(_RESETS[self.variant]), float(self.binary)])


# ----------------------------------------------------------------------------- kernels
@numba.njit(cache=True, fastmath=True)
def predict(px, py, pt, dx, dy, dth, fp):
    """Eq. B.2 by sampling: each particle moves by (dx, dy, dth) with noise of the settings'
    standard deviations, uniform (a third of the cost of Gaussian draws, the prediction being
    half of an update's time)."""
    rel, s_xy, s_th = fp[1], fp[2], fp[3]
    root12 = np.sqrt(12.0)  # a uniform variable of width root12 sigma has deviation sigma
    sx, sy = root12 * (rel * abs(dx) + s_xy), root12 * (rel * abs(dy) + s_xy)
    st = root12 * (rel * abs(dth) + s_th)
    for i in range(px.size):
        px[i], py[i], pt[i] = robot_motion(px[i], py[i], pt[i],
                                           dx + sx * (np.random.random() - 0.5),
                                           dy + sy * (np.random.random() - 0.5),
                                           dth + st * (np.random.random() - 0.5))


@numba.njit(cache=True)
def weighted_pose(px, py, pt, w):
    """Weighted mean (x, y, theta) and standard deviations (sigma_x, sigma_y, sigma_theta)."""
    mx = my = c = s = 0.0
    for i in range(px.size):
        mx += w[i] * px[i]
        my += w[i] * py[i]
        t = np.radians(pt[i])
        c += w[i] * np.cos(t)
        s += w[i] * np.sin(t)
    mt = np.degrees(np.arctan2(s, c))
    vx = vy = vt = 0.0
    for i in range(px.size):
        vx += w[i] * (px[i] - mx) ** 2
        vy += w[i] * (py[i] - my) ** 2
        vt += w[i] * wrap_deg(pt[i] - mt) ** 2
    return mx, my, mt, np.sqrt(vx), np.sqrt(vy), np.sqrt(vt)


@numba.njit(cache=True)
def _resample(px, py, pt, w, tmp):
    """Systematic (low-variance) resampling to equal weights; ``tmp`` (3, N) scratch."""
    n = px.size
    u = np.random.random() / n
    acc = w[0]
    j = 0
    for i in range(n):
        target = u + i / n
        while target > acc and j < n - 1:
            j += 1
            acc += w[j]
        tmp[0, i], tmp[1, i], tmp[2, i] = px[j], py[j], pt[j]
    for i in range(n):
        px[i], py[i], pt[i] = tmp[0, i], tmp[1, i], tmp[2, i]
        w[i] = 1.0 / n


@numba.njit(cache=True)
def _expand(px, py, pt, w):
    """Expansion resetting (Eq. B.8, App. B.2.4): all particles uniform in the box."""
    mx, my, mt, sx, sy, st = weighted_pose(px, py, pt, w)
    wx, wy, wt = max(6.0 * sx, 300.0), max(6.0 * sy, 300.0), max(6.0 * st, 60.0)
    n = px.size
    for i in range(n):
        px[i] = min(max(mx + wx * (np.random.random() - 0.5), FIELD_X[0]), FIELD_X[1])
        py[i] = min(max(my + wy * (np.random.random() - 0.5), FIELD_Y[0]), FIELD_Y[1])
        pt[i] = wrap_deg(mt + wt * (np.random.random() - 0.5))
        w[i] = 1.0 / n


@numba.njit(cache=True, fastmath=True)
def correct(px, py, pt, w, lik, tmp, k, h, phi_hat, lm_pos, p_eps, p_h, p_r, r_max, mp, fp):
    """One observation (landmark k, h, phi_hat): Eq. B.3 with the resetting of the variant.
    Returns (what it did, alpha, beta); ``lik`` (N,) and ``tmp`` (3, N) scratch."""
    n = px.size
    alpha_th, ess_frac, reset, binary = fp[0], fp[4], int(fp[5]), fp[6] > 0.5
    alpha = 0.0
    for i in range(n):
        if binary:
            v = 1.0 if consistent(px[i], py[i], pt[i], k, h, phi_hat, lm_pos, p_eps, r_max,
                                  mp) else 0.0
        else:
            v = likelihood(px[i], py[i], pt[i], k, h, phi_hat, lm_pos, p_eps, p_h, mp)
        lik[i] = v
        alpha += w[i] * v
    beta = 1.0 - alpha / alpha_th
    if beta > 0.0 and reset != RESET_NONE:
        kind = reset
        if kind == RESET_BLEND:
            _, _, _, sx, sy, st = weighted_pose(px, py, pt, w)
            big = sx > BLEND_SIGMA_XY_MM or sy > BLEND_SIGMA_XY_MM or \
                6.0 * st > BLEND_OMEGA_THETA_DEG
            kind = RESET_SENSOR if big else RESET_EXPANSION
        if kind == RESET_EXPANSION:
            _expand(px, py, pt, w)
            return DID_EXPANSION_RESET, alpha, beta
        # sensor resetting, Eq. B.7
        n_new = n
        if alpha > 0.0:
            for i in range(n):
                w[i] = w[i] * lik[i] / alpha
            _resample(px, py, pt, w, tmp)
            n_new = int(np.floor(n * beta / (1.0 + beta) + 0.5))
        for m in range(n_new):
            i = m if n_new == n else np.random.randint(n)
            found, x, y, t = draw_pose(k, h, phi_hat, lm_pos, p_eps, p_r, mp, 100)
            if found:
                px[i], py[i], pt[i] = x, y, t
        for i in range(n):
            w[i] = 1.0 / n
        return DID_SENSOR_RESET, alpha, beta
    if alpha <= 0.0:
        return DID_IGNORE, alpha, beta  # nothing consistent and no resetting: keep b_t
    ess_inv = 0.0
    for i in range(n):
        w[i] = w[i] * lik[i] / alpha
        ess_inv += w[i] * w[i]
    if 1.0 / ess_inv < ess_frac * n or binary:
        _resample(px, py, pt, w, tmp)
    return DID_UPDATE, alpha, beta


@numba.njit(cache=True)
def seed_numba(seed):
    np.random.seed(seed)


@numba.njit(cache=True)
def uniform_particles(px, py, pt, w):
    """Global localisation's b_0: uniform over the field and the headings."""
    n = px.size
    for i in range(n):
        px[i] = np.random.uniform(FIELD_X[0], FIELD_X[1])
        py[i] = np.random.uniform(FIELD_Y[0], FIELD_Y[1])
        pt[i] = np.random.uniform(-180.0, 180.0)
        w[i] = 1.0 / n


# ----------------------------------------------------------------------------- Python front
class ParticleFilter:
    """A filter over the kernels: ``update(odometry, observation)`` and ``estimate()``."""

    def __init__(self, model, landmarks, settings: FilterSettings = FilterSettings(),
                 seed: int = 0, start=None):
        self.model, self.landmarks, self.settings = model, landmarks, settings
        n = settings.n_particles
        self.x, self.y, self.theta, self.w = (np.empty(n) for _ in range(4))
        self._lik, self._tmp = np.empty(n), np.empty((3, n))
        self._mp, self._fp = model.params(), settings.params()
        seed_numba(int(seed))
        if start is None:
            uniform_particles(self.x, self.y, self.theta, self.w)
        else:
            self.x[:], self.y[:], self.theta[:] = start
            self.w[:] = 1.0 / n

    def predict(self, dx=0.0, dy=0.0, dtheta=0.0):
        predict(self.x, self.y, self.theta, float(dx), float(dy), float(dtheta), self._fp)

    def correct(self, landmark: int, h: float, phi_hat: float):
        """Returns (what it did: DID_*, alpha, beta)."""
        m = self.model
        return correct(self.x, self.y, self.theta, self.w, self._lik, self._tmp,
                       int(landmark), float(h), float(phi_hat), self.landmarks.positions,
                       m.p_eps, m.p_h, m.p_r, m.r_max, self._mp, self._fp)

    def estimate(self):
        """(x, y, theta, sigma_x, sigma_y, sigma_theta)."""
        return weighted_pose(self.x, self.y, self.theta, self.w)
