"""A robot tracked by the filter: standing, walking at random, kidnapped (Sec. 6.1.3, App. B).

Each step the robot does an action (or stands still), the filter predicts with the commanded
move (the odometry), the true move carries Gaussian noise (``true_motion``: relative, mm, deg)
and is blocked by the walls (a robot pushing a wall does not move, its odometry still says it
did); then one camera frame per pan angle of the head, each seen landmark one filter update.
A kidnap moves the true robot to another pose between two steps and tells the filter nothing.
"""
from __future__ import annotations

import numba
import numpy as np

from ..tasks.robocup import FIELD_X, FIELD_Y, robot_motion, wrap_deg
from .camera import observe_frame
from .mcl import correct, predict, uniform_particles, weighted_pose

WALL_MARGIN_MM = 75.0  # half the ERS-210's width (Sec. 6.1.1): its centre stays this far in


@numba.njit(cache=True)
def true_move(x, y, th, dx, dy, dth, noise):
    """The true pose after a commanded move with noise (relative, mm, deg), walls blocking."""
    sx = noise[0] * abs(dx) + noise[1]
    sy = noise[0] * abs(dy) + noise[1]
    st = noise[0] * abs(dth) + noise[2]
    nx, ny, nth = robot_motion(x, y, th, dx + sx * np.random.normal(),
                               dy + sy * np.random.normal(), dth + st * np.random.normal())
    nx = min(max(nx, FIELD_X[0] + WALL_MARGIN_MM), FIELD_X[1] - WALL_MARGIN_MM)
    ny = min(max(ny, FIELD_Y[0] + WALL_MARGIN_MM), FIELD_Y[1] - WALL_MARGIN_MM)
    return nx, ny, nth


@numba.njit(cache=True)
def observe_and_correct(x, y, th, pans, frame, lm_pos, lm_w, cam, px, py, pt, w, lik, tmp,
                        p_eps, p_h, p_r, r_max, mp, fp, ids, hs, phis):
    """One camera frame with the head at ``pans[frame % len]``; every landmark seen is one
    filter update. Returns (updates, resets)."""
    m = observe_frame(x, y, th, pans[frame % pans.size], lm_pos, lm_w, cam, ids, hs, phis)
    resets = 0
    for j in range(m):
        did, _, _ = correct(px, py, pt, w, lik, tmp, ids[j], hs[j], phis[j], lm_pos, p_eps,
                            p_h, p_r, r_max, mp, fp)
        if did == 1 or did == 2:
            resets += 1
    return m, resets


@numba.njit(cache=True)
def track(lm_pos, lm_w, cam, pans, p_eps, p_h, p_r, r_max, mp, fp, n_particles, true_noise,
          start, known_start, actions, disp, kidnap_step, kidnap_pose, seed, snap_steps, out_true,
          out_est, out_counts, out_snap):
    """Runs ``actions.size`` steps (action -1: stand still) from ``start`` (x, y, theta);
    particles start on the true pose (``known_start``) or uniform. Writes the true pose and the
    estimate (x, y, theta) after each step, (updates, resets) per step, and the particles
    (x, y, theta) at ``snap_steps``."""
    np.random.seed(seed)
    n = n_particles
    px, py, pt, w = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    lik, tmp = np.empty(n), np.empty((3, n))
    ids = np.empty(lm_pos.shape[0], dtype=np.int64)
    hs, phis = np.empty(lm_pos.shape[0]), np.empty(lm_pos.shape[0])
    x, y, th = start[0], start[1], start[2]
    if known_start:
        for i in range(n):
            px[i], py[i], pt[i], w[i] = x, y, th, 1.0 / n
    else:
        uniform_particles(px, py, pt, w)
    frame = 0
    snap = 0
    frames = int(cam[6])
    for t in range(actions.size):
        if t == kidnap_step:
            x, y, th = kidnap_pose[0], kidnap_pose[1], kidnap_pose[2]
        a = actions[t]
        dx = dy = dth = 0.0
        if a >= 0:
            dx, dy, dth = disp[a, 0], disp[a, 1], disp[a, 2]
            x, y, th = true_move(x, y, th, dx, dy, dth, true_noise)
        predict(px, py, pt, dx, dy, dth, fp)
        ups = res = 0
        for _ in range(frames):
            u, r = observe_and_correct(x, y, th, pans, frame, lm_pos, lm_w, cam, px, py, pt, w,
                                       lik, tmp, p_eps, p_h, p_r, r_max, mp, fp, ids, hs,
                                       phis)
            ups += u
            res += r
            frame += 1
        mx, my, mt, _, _, _ = weighted_pose(px, py, pt, w)
        out_true[t, 0], out_true[t, 1], out_true[t, 2] = x, y, th
        out_est[t, 0], out_est[t, 1], out_est[t, 2] = mx, my, mt
        out_counts[t, 0], out_counts[t, 1] = ups, res
        if snap < snap_steps.size and snap_steps[snap] == t:
            for i in range(n):
                out_snap[snap, 0, i], out_snap[snap, 1, i], out_snap[snap, 2, i] = \
                    px[i], py[i], pt[i]
            snap += 1


def run_track(model, landmarks, camera, settings, start, actions, displacements,
              true_noise=(0.1, 5.0, 1.0), known_start=False, kidnap_step=-1,
              kidnap_pose=(0.0, 0.0, 0.0), seed=0, snap_steps=()):
    """``track`` from Python: returns dict of true, estimate (T, 3), errors (T, 2: position mm,
    heading deg), counts (T, 2), snapshots (S, 3, N)."""
    actions = np.ascontiguousarray(actions, dtype=np.int64)
    T = actions.size
    snaps = np.ascontiguousarray(snap_steps, dtype=np.int64)
    out_true, out_est = np.empty((T, 3)), np.empty((T, 3))
    counts = np.zeros((T, 2), dtype=np.int64)
    out_snap = np.empty((snaps.size, 3, settings.n_particles))
    track(landmarks.positions, landmarks.widths, camera.params(), camera.pans, model.p_eps,
          model.p_h, model.p_r, model.r_max, model.params(), settings.params(),
          settings.n_particles,
          np.asarray(true_noise, dtype=np.float64), np.asarray(start, dtype=np.float64),
          bool(known_start), actions, np.ascontiguousarray(displacements, dtype=np.float64),
          int(kidnap_step), np.asarray(kidnap_pose, dtype=np.float64), int(seed), snaps,
          out_true, out_est, counts, out_snap)
    err = np.column_stack([np.hypot(*(out_est[:, :2] - out_true[:, :2]).T),
                           np.abs(wrap_deg(out_est[:, 2] - out_true[:, 2]))])
    return {"true": out_true, "estimate": out_est, "errors": err, "counts": counts,
            "snapshots": out_snap}

