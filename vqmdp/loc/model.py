"""The sensor model of Eq. B.9, tabulated by the thesis's procedure (App. B.2.4).

p(d | l) = p(phi_hat - phi*_i(l)) p(h | r_i(l)): a frequency table of the direction error in
1 deg bins, and of the width h in 3 px bins for each 100 mm bin of the distance r, from the
measurements of a random walk of the robot in the simulator (the thesis: 71,920 of them;
landmarks closer than 300 mm dropped, as the camera does). The h table is kept per landmark,
Eq. B.9's subscript i (poles and goals differ in width). An r bin the walk never saw gets a
uniform h row, so every row is a distribution. p(l | d) for sensor resetting is the table read
the other way: p(r | h) proportional to p(h | r) over r bins (uniform prior on r), the error
from the direction table and the robot's bearing of the landmark uniform.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..tasks.robocup import FIELD_X, FIELD_Y, robot_motion, wrap_deg
from .camera import Camera, Landmarks, landmark_range_bearing, observe_frame

EPS_BIN_DEG = 1.0
R_BIN_MM = 100.0
H_BIN_PX = 3.0
THESIS_MEASUREMENTS = 71_920


@dataclass(frozen=True)
class SensorModel:
    """Eq. B.9's tables. ``p_eps[e]``: P(phi_hat - phi* in bin e), bins of ``eps_bin`` from
    ``-eps_max``; ``p_h[i, b, c]``: P(h in bin c | r in bin b) for landmark i, r bins of
    ``r_bin`` from ``r_lo``, h bins of ``h_bin`` from 0; ``p_r[i, c, b]``: P(r bin b | h bin
    c); ``r_max[i, c]``: the far edge of the farthest r bin with P(h bin c | r) > 0, the
    "maximum distance" a width tells the uniform MCL (Sec. 6.1.3); -inf where no r gave it."""

    p_eps: np.ndarray
    p_h: np.ndarray
    p_r: np.ndarray
    r_max: np.ndarray
    eps_max: float
    r_lo: float
    eps_bin: float = EPS_BIN_DEG
    r_bin: float = R_BIN_MM
    h_bin: float = H_BIN_PX
    n_measurements: int = 0

    def params(self) -> np.ndarray:
        """(eps_max, eps_bin, r_lo, r_bin, h_bin) for the kernels."""
        return np.array([self.eps_max, self.eps_bin, self.r_lo, self.r_bin, self.h_bin])


@numba.njit(cache=True)
def _random_walk(lm_pos, lm_width, cam, pans_lo, pans_hi, displacements, n_wanted, seed,
                 out_id, out_r, out_eps, out_h):
    """Measurements (landmark, true r, phi_hat - phi*, h) of a random walk: a random action of
    ``displacements`` each step (kept off the walls), one frame with the head at a random pan."""
    np.random.seed(seed)
    x, y, th = 0.0, 0.0, 0.0
    ids = np.empty(lm_pos.shape[0], dtype=np.int64)
    hs = np.empty(lm_pos.shape[0])
    phis = np.empty(lm_pos.shape[0])
    n = 0
    while n < n_wanted:
        a = np.random.randint(displacements.shape[0])
        nx, ny, nth = robot_motion(x, y, th, displacements[a, 0], displacements[a, 1],
                                   displacements[a, 2])
        if FIELD_X[0] + 100.0 < nx < FIELD_X[1] - 100.0 and \
                FIELD_Y[0] + 100.0 < ny < FIELD_Y[1] - 100.0:
            x, y = nx, ny
        th = nth
        pan = pans_lo + (pans_hi - pans_lo) * np.random.random()
        m = observe_frame(x, y, th, pan, lm_pos, lm_width, cam, ids, hs, phis)
        for j in range(m):
            if n >= n_wanted:
                break
            k = ids[j]
            r, phi = landmark_range_bearing(x, y, th, lm_pos[k, 0], lm_pos[k, 1])
            out_id[n], out_r[n], out_eps[n], out_h[n] = k, r, wrap_deg(phis[j] - phi), hs[j]
            n += 1


def tabulate(landmarks: Landmarks, camera: Camera, displacements,
             n_measurements: int = THESIS_MEASUREMENTS, seed: int = 0,
             eps_max: float = 45.5) -> SensorModel:
    """Eq. B.9's frequency tables from ``n_measurements`` of a random walk (the head panning
    over the camera's pan range). The direction bins run from ``-eps_max`` (a half-integer:
    bins centred on whole degrees, zero error in the middle of one)."""
    pans = camera.pans
    n = int(n_measurements)
    ids, r = np.empty(n, dtype=np.int64), np.empty(n)
    eps, h = np.empty(n), np.empty(n)
    _random_walk(landmarks.positions, landmarks.widths, camera.params(), float(pans.min()),
                 float(pans.max()), np.ascontiguousarray(displacements, dtype=np.float64), n,
                 int(seed), ids, r, eps, h)
    r_lo = np.floor(camera.min_range_mm / R_BIN_MM) * R_BIN_MM
    n_r = int(np.ceil((camera.max_range_mm - r_lo) / R_BIN_MM))
    n_h = int(np.ceil((camera.focal_px * landmarks.widths.max() / camera.min_range_mm
                       + 4 * camera.h_sigma_px + 2) / H_BIN_PX))
    n_eps = int(round(2 * eps_max / EPS_BIN_DEG))
    e_bin = np.floor((eps + eps_max) / EPS_BIN_DEG).astype(np.int64)
    ok = (e_bin >= 0) & (e_bin < n_eps)
    p_eps = np.bincount(e_bin[ok], minlength=n_eps).astype(np.float64)
    p_eps /= p_eps.sum()
    rb = np.clip(((r - r_lo) // R_BIN_MM).astype(np.int64), 0, n_r - 1)
    hb = np.clip((h // H_BIN_PX).astype(np.int64), 0, n_h - 1)
    counts = np.zeros((landmarks.n, n_r, n_h))
    np.add.at(counts, (ids, rb, hb), 1.0)
    totals = counts.sum(axis=2, keepdims=True)
    p_h = np.where(totals > 0, counts / np.maximum(totals, 1.0), 1.0 / n_h)
    col = p_h.transpose(0, 2, 1).copy()  # (K, n_h, n_r)
    col_tot = col.sum(axis=2, keepdims=True)
    p_r = np.where(col_tot > 0, col / np.maximum(col_tot, 1e-300), 1.0 / n_r)
    seen = counts.transpose(0, 2, 1) > 0  # (K, n_h, n_r)
    far = n_r - 1 - np.argmax(seen[:, :, ::-1], axis=2)
    r_max = np.where(seen.any(axis=2), r_lo + R_BIN_MM * (far + 1), -np.inf)
    return SensorModel(p_eps, p_h, p_r, r_max, float(eps_max), float(r_lo), n_measurements=n)


@numba.njit(cache=True, inline="always", fastmath=True)
def likelihood(x, y, theta, k, h, phi_hat, lm_pos, p_eps, p_h, mp):
    """p(d | l) of Eq. B.9 for observation (landmark k, h, phi_hat) at pose l = (x, y, theta);
    ``mp``: ``SensorModel.params()``. The distance factor first: most particles of a spread
    filter fail it, and it needs no arctangent."""
    ddx, ddy = lm_pos[k, 0] - x, lm_pos[k, 1] - y
    b = int(np.floor((np.sqrt(ddx * ddx + ddy * ddy) - mp[2]) / mp[3]))
    c = int(np.floor(h / mp[4]))
    if b < 0 or b >= p_h.shape[1] or c < 0 or c >= p_h.shape[2]:
        return 0.0
    ph = p_h[k, b, c]
    if ph == 0.0:
        return 0.0
    phi = np.degrees(np.arctan2(ddy, ddx)) - theta
    e = int(np.floor((wrap_deg(phi_hat - phi) + mp[0]) / mp[1]))
    if e < 0 or e >= p_eps.size:
        return 0.0
    return p_eps[e] * ph


@numba.njit(cache=True, inline="always", fastmath=True)
def consistent(x, y, theta, k, h, phi_hat, lm_pos, p_eps, r_max, mp):
    """The uniform MCL's test (Sec. 6.1.3): the landmark's direction from pose l within the
    direction errors the sensor makes (p_eps > 0), and its distance at most the maximum
    distance the width h allows."""
    ddx, ddy = lm_pos[k, 0] - x, lm_pos[k, 1] - y
    c = min(int(np.floor(h / mp[4])), r_max.shape[1] - 1)
    if ddx * ddx + ddy * ddy > r_max[k, c] * r_max[k, c] or r_max[k, c] < 0.0:
        return False
    phi = np.degrees(np.arctan2(ddy, ddx)) - theta
    e = int(np.floor((wrap_deg(phi_hat - phi) + mp[0]) / mp[1]))
    return 0 <= e < p_eps.size and p_eps[e] > 0.0


@numba.njit(cache=True)
def _draw_bin(p):
    u = np.random.random()
    acc = 0.0
    for i in range(p.size):
        acc += p[i]
        if u < acc:
            return i
    return p.size - 1


@numba.njit(cache=True)
def draw_pose(k, h, phi_hat, lm_pos, p_eps, p_r, mp, max_tries=100):
    """(found, x, y, theta): a pose drawn from p(l | d) (sensor resetting), kept on the
    field; found is False when ``max_tries`` draws all fall outside."""
    c = min(int(np.floor(h / mp[4])), p_r.shape[1] - 1)
    for _ in range(max_tries):
        r = mp[2] + (_draw_bin(p_r[k, c]) + np.random.random()) * mp[3]
        eps = -mp[0] + (_draw_bin(p_eps) + np.random.random()) * mp[1]
        psi = np.random.uniform(-np.pi, np.pi)  # field direction from robot to landmark
        x = lm_pos[k, 0] - r * np.cos(psi)
        y = lm_pos[k, 1] - r * np.sin(psi)
        if FIELD_X[0] < x < FIELD_X[1] and FIELD_Y[0] < y < FIELD_Y[1]:
            return True, x, y, wrap_deg(np.degrees(psi) - (phi_hat - eps))
    return False, 0.0, 0.0, 0.0


def sensor_model_frame(model: SensorModel):
    """The tables as long data frames (Fig. B.4): (error_deg, p) and (landmark, r_lo_mm,
    h_lo_px, p)."""
    import pandas as pd

    eps = pd.DataFrame({"error_lo_deg": -model.eps_max + model.eps_bin * np.arange(
        model.p_eps.size), "p": model.p_eps})
    k, b, c = np.nonzero(model.p_h > 0)
    h = pd.DataFrame({"landmark": k, "r_lo_mm": model.r_lo + model.r_bin * b,
                      "h_lo_px": model.h_bin * c, "p": model.p_h[k, b, c]})
    return eps, h

