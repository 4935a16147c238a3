"""Going to ball as the thesis's robot ran it (Sec. 6.2.6): the ``protocol`` mode of Table 6.9,
beside the ``strict`` mode of ``sim.ball``.

What the thesis says its robot did, and how it is read here:
- "The robot then marched forward when it sensed a final state to push the ball": in a sensed
  final state the action is Forward (a_0), and the trial goes on (a sensed final state is not
  an end, the push is).
- "The trial was determined to be a success if the ball rolled to the side of the target goal
  (i.e., if x value of the ball increased)": after each action, the true ball touches the robot
  when it lies ahead within ``contact_ahead_mm`` (about 150 mm: the ERS-210's chest and the
  ball's radius) and within ``contact_half_width_mm`` sideways (115 mm: half its 150 mm width
  plus the ball's radius); the ball then rolls away from the robot along the line from the
  robot's origin through the ball (heading + phi), and the trial ends: a success when that
  direction has a positive x component, a "wrong roll" (a careless touch) otherwise. Walking
  into the ball is a touch like any other.
- "Actions are assigned for states in the r < 120, phi >= 75 or phi < -75 area. The robot
  returns to the state space with the assigned actions": a sensed |phi| >= 75 deg turns towards
  the ball (TurnLeft / TurnRight); a sensed r < 120 mm steps back on the ball's side
  (LeftBackward15 / RightBackward15: the ball comes back towards phi = 0). Other estimates
  outside the state space are clipped into its nearest cell, as in ``strict``.
- "If the ball goes to one of the robot's blind spots ... the trial is a failure": the true
  ball out of the head's reach, |phi| > ``ball_visible_phi_deg`` (the ERS-210's head pans about
  90 deg either way, its camera sees 28.8 deg beyond: 118 deg); the trial also fails at the
  step cap. The walls stop the robot (its centre stays 75 mm inside); the robot never leaves
  the field, so leaving the state space is no failure.

Sensing (each a reading of the thesis's "self-localization result" and ball measurement):
- ``gaussian``: the pose estimate is the true pose plus an error of ``SensorNoise``'s size that
  persists: e_t = rho e_{t-1} + sqrt(1 - rho^2) xi_t (rho = ``persistence``: 0 draws afresh
  each step as ``strict`` does, 1 keeps one error for the whole trial; the marginal is the same);
- ``mcl``: the estimate of a particle filter (``vqmdp.loc``) fed by the simulated camera's
  landmark observations, standing ``burn_in`` steps at the start before the trial begins;
- the ball (both): r_hat = r (1 + e) with e Gaussian of mean |e| = ``ball_distance_rel``
  (``ball_error = "gaussian"``) or uniform in +-``ball_distance_rel`` (``"uniform"``), drawn
  afresh each step, and phi_hat = phi + N(0, sigma_phi^2).
Reasons per trial: ``REASONS``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..loc.mcl import predict, uniform_particles, weighted_pose
from ..loc.runs import observe_and_correct, true_move
from ..tasks.ball import ACTION_TABLE, DISPLACEMENTS, FORWARD, BallGrid, terminal_mask
from ..tasks.robocup import relative_ball
from .ball import Trials, clipped_index
from .sensing import SensorNoise

REASONS = ("success", "wrong_roll", "blind_spot", "step_cap")
POSE_SENSING = ("gaussian", "mcl")
BALL_ERRORS = ("gaussian", "uniform")
TURN_LEFT, TURN_RIGHT = ACTION_TABLE.index("TurnLeft"), ACTION_TABLE.index("TurnRight")
BACK_LEFT = ACTION_TABLE.index("LeftBackward15")
BACK_RIGHT = ACTION_TABLE.index("RightBackward15")
RECOVERY_R_MM, RECOVERY_PHI_DEG = 120.0, 75.0  # Sec. 6.2.6


@dataclass(frozen=True)
class Protocol:
    """The constants of the protocol mode (the module docstring)."""

    contact_ahead_mm: float = 150.0
    contact_half_width_mm: float = 115.0
    ball_visible_phi_deg: float = 118.0
    true_motion: tuple = (0.0, 0.0, 0.0)  # relative, mm, deg: the DP's deterministic steps
    burn_in: int = 20

    def params(self) -> np.ndarray:
        return np.array([self.contact_ahead_mm, self.contact_half_width_mm,
                         self.ball_visible_phi_deg])


@dataclass
class ProtocolTrials(Trials):
    """``Trials`` with each trial's reason, an index into ``REASONS``."""

    reason: np.ndarray = None

    def reason_counts(self) -> dict:
        return {name: int((self.reason == k).sum()) for k, name in enumerate(REASONS)}


@numba.njit(cache=True)
def _run(policy, terminal, ex, ey, et, er, ep, starts, max_steps, proto, true_noise, sigmas,
         persistence, ball_uniform, use_mcl, lm_pos, lm_w, cam, pans, p_eps, p_h, p_r, r_max,
         mp, fp, n_particles, burn_in, seed, record, traj):
    np.random.seed(seed)
    n = starts.shape[0]
    success = np.zeros(n, dtype=np.bool_)
    steps = np.zeros(n, dtype=np.int64)
    reason = np.full(n, 3, dtype=np.int64)
    ahead_max, half_width, visible = proto[0], proto[1], proto[2]
    keep = np.sqrt(1.0 - persistence * persistence)
    frames = int(cam[6])
    npart = n_particles if use_mcl else 1
    px, py, pt, w = np.empty(npart), np.empty(npart), np.empty(npart), np.empty(npart)
    lik, tmp = np.empty(npart), np.empty((3, npart))
    ids = np.empty(lm_pos.shape[0], dtype=np.int64)
    hs, phis = np.empty(lm_pos.shape[0]), np.empty(lm_pos.shape[0])
    for t in range(n):
        x, y, th, bx, by = starts[t, 0], starts[t, 1], starts[t, 2], starts[t, 3], starts[t, 4]
        e0 = sigmas[0] * np.random.normal()
        e1 = sigmas[0] * np.random.normal()
        e2 = sigmas[1] * np.random.normal()
        frame = 0
        if use_mcl:
            uniform_particles(px, py, pt, w)
            for _ in range(burn_in):
                predict(px, py, pt, 0.0, 0.0, 0.0, fp)
                for _ in range(frames):
                    observe_and_correct(x, y, th, pans, frame, lm_pos, lm_w, cam, px, py, pt, w,
                                        lik, tmp, p_eps, p_h, p_r, r_max, mp, fp, ids, hs, phis)
                    frame += 1
        for step in range(max_steps + 1):
            r, ph = relative_ball(x, y, th, bx, by)
            if record:
                traj[t, step, 0], traj[t, step, 1], traj[t, step, 2] = x, y, th
            if abs(ph) > visible:
                reason[t] = 2
                break
            if step == max_steps:
                break  # step cap (reason 3)
            if use_mcl:
                sx, sy, sth, _, _, _ = weighted_pose(px, py, pt, w)
            else:
                if step > 0:
                    e0 = persistence * e0 + keep * sigmas[0] * np.random.normal()
                    e1 = persistence * e1 + keep * sigmas[0] * np.random.normal()
                    e2 = persistence * e2 + keep * sigmas[1] * np.random.normal()
                sx, sy, sth = x + e0, y + e1, th + e2
            if ball_uniform:
                sr = r * (1.0 + sigmas[2] * (2.0 * np.random.random() - 1.0))
            else:
                sr = r * (1.0 + sigmas[2] * np.random.normal())
            sph = ph + sigmas[3] * np.random.normal()
            if abs(sph) >= RECOVERY_PHI_DEG:
                a = TURN_LEFT if sph > 0.0 else TURN_RIGHT
            elif sr < RECOVERY_R_MM:
                a = BACK_LEFT if sph >= 0.0 else BACK_RIGHT
            else:
                s = clipped_index(ex, ey, et, er, ep, sx, sy, sth, sr, sph)
                a = FORWARD if terminal[s] else policy[s]
            dx, dy, dth = DISPLACEMENTS[a, 0], DISPLACEMENTS[a, 1], DISPLACEMENTS[a, 2]
            x, y, th = true_move(x, y, th, dx, dy, dth, true_noise)
            steps[t] += 1
            r, ph = relative_ball(x, y, th, bx, by)
            p = np.radians(ph)
            ahead, side = r * np.cos(p), r * np.sin(p)
            if 0.0 < ahead < ahead_max and abs(side) < half_width:
                success[t] = np.cos(np.radians(th + ph)) > 0.0
                reason[t] = 0 if success[t] else 1
                if record:
                    traj[t, step + 1, 0], traj[t, step + 1, 1], traj[t, step + 1, 2] = x, y, th
                break
            if use_mcl:
                predict(px, py, pt, dx, dy, dth, fp)
                for _ in range(frames):
                    observe_and_correct(x, y, th, pans, frame, lm_pos, lm_w, cam, px, py, pt, w,
                                        lik, tmp, p_eps, p_h, p_r, r_max, mp, fp, ids, hs, phis)
                    frame += 1
    return success, steps, reason


def run(policy, grid: BallGrid, starts, max_steps: int = 100,
        noise: SensorNoise = SensorNoise(), persistence: float = 0.0,
        ball_error: str = "gaussian", localiser=None, protocol: Protocol = Protocol(),
        seed: int = 0, terminal=None, record: bool = False):
    """Trials from ``starts`` (n, 5) under the protocol. ``localiser``: None for Gaussian pose
    errors, else (model, landmarks, camera, filter settings) of ``vqmdp.loc`` (the pose
    entries of ``noise`` are then unused). Returns ``ProtocolTrials`` (and the robot poses
    (n, max_steps + 2, 3) when ``record``)."""
    if ball_error not in BALL_ERRORS:
        raise ValueError(f"ball_error must be one of {BALL_ERRORS}, got {ball_error!r}")
    if not 0.0 <= persistence <= 1.0:
        raise ValueError("persistence must lie in [0, 1]")
    policy = np.ascontiguousarray(policy, dtype=np.int64)
    if policy.shape != (grid.n_states,):
        raise ValueError(f"policy must have {grid.n_states} entries, got {policy.shape}")
    terminal = terminal_mask(grid) if terminal is None else np.asarray(terminal, dtype=bool)
    starts = np.ascontiguousarray(starts, dtype=np.float64)
    sigmas = noise.sigmas()
    if ball_error == "uniform":
        sigmas[2] = noise.ball_distance_rel  # the bound itself
    if localiser is None:
        from ..loc.camera import Camera, Landmarks
        from ..loc.mcl import FilterSettings
        from ..loc.model import SensorModel
        lm = Landmarks.from_config()
        cam, fs = Camera(), FilterSettings(n_particles=1)
        empty = np.zeros((1, 1, 1))
        model = SensorModel(np.ones(1), empty, empty, np.zeros((1, 1)), 1.0, 0.0)
    else:
        model, lm, cam, fs = localiser
    traj = np.full((starts.shape[0] if record else 1, max_steps + 2, 3), np.nan)
    success, steps, reason = _run(
        policy, terminal, *grid.edges(), starts, int(max_steps), protocol.params(),
        np.asarray(protocol.true_motion, dtype=np.float64), sigmas, float(persistence),
        ball_error == "uniform", localiser is not None, lm.positions, lm.widths, cam.params(),
        cam.pans, model.p_eps, model.p_h, model.p_r, model.r_max, model.params(), fs.params(),
        int(fs.n_particles), int(protocol.burn_in), int(seed), bool(record), traj)
    trials = ProtocolTrials(success, steps, reason)
    return (trials, traj) if record else trials
