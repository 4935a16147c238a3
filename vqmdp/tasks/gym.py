"""Gymnasium's classic-control environments as Tasks (gymnasium is optional).

A Gymnasium environment with a continuous observation and a discrete action space (or a
continuous one given as a list of actions) becomes a ``Task`` whose step function sets the
unwrapped environment's internal state to a cell's sample point, calls its own ``step`` with
each action and reads the state it moved to, its reward and ``terminated``. The grid is over
that internal state; ``obs_to_state`` turns an observation into it when the map is run back
in Gymnasium (``vqmdp.sim.gym``). Episode ends by time limit (truncation) are not part of the
MDP: tasks without a terminal goal take a discount instead.

``SPECS`` holds what each environment needs: its state axes (bounds, wrapped angles), the
default cell counts, the actions, the discount, the mirror symmetry and what counts as
success. The solved thresholds are Gymnasium's own ``spec.reward_threshold``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..grid import Axis, Grid
from .task import Task, TaskError


def _identity(obs):
    return np.asarray(obs, dtype=np.float64)


def _acrobot_state(obs):
    o = np.asarray(obs, dtype=np.float64)
    return np.stack([np.arctan2(o[..., 1], o[..., 0]), np.arctan2(o[..., 3], o[..., 2]),
                     o[..., 4], o[..., 5]], axis=-1)


def _pendulum_state(obs):
    o = np.asarray(obs, dtype=np.float64)
    return np.stack([np.arctan2(o[..., 1], o[..., 0]), o[..., 2]], axis=-1)


def _reached_goal(ret, steps, terminated):
    return terminated


def _survived(ret, steps, terminated):
    return ~np.asarray(terminated, bool)


def _pendulum_up(ret, steps, terminated):     # filled by the evaluator from the final state
    return None


@dataclass(frozen=True)
class GymSpec:
    """What turns one Gymnasium environment into a Task."""

    env_id: str
    names: tuple[str, ...]
    lows: tuple[float, ...]
    highs: tuple[float, ...]
    periodic: tuple[bool, ...]
    counts: tuple[int, ...]                   # default cells per axis
    actions: tuple = ()                       # () = Discrete(n)'s 0 .. n-1
    continuous: bool = False                  # actions are values of a Box action space
    discount: float = 1.0
    ends_in_step: bool = True
    mirror_actions: tuple | None = None
    obs_to_state: Callable = field(default=_identity)
    success: str = "terminated"               # terminated | survived | upright
    samples_per_axis: int = 2
    note: str = ""


SPECS = {
    "MountainCar-v0": GymSpec(
        "MountainCar-v0", ("position", "velocity"), (-1.2, -0.07), (0.6, 0.07), (False, False),
        (120, 120), samples_per_axis=4,
        note="reward -1 a step until position >= 0.5; 200-step limit"),
    "CartPole-v1": GymSpec(
        "CartPole-v1", ("x", "x_dot", "theta", "theta_dot"), (-2.4, -3.0, -0.2095, -3.5),
        (2.4, 3.0, 0.2095, 3.5), (False,) * 4, (8, 8, 16, 16), discount=0.99,
        mirror_actions=(1, 0), success="survived",
        note="reward +1 a step until the pole falls or the cart leaves; 500-step limit; "
             "discounted 0.99 (no goal); mirror: every axis negated, push left <-> right"),
    "Acrobot-v1": GymSpec(
        "Acrobot-v1", ("theta1", "theta2", "theta1_dot", "theta2_dot"),
        (-np.pi, -np.pi, -4 * np.pi, -9 * np.pi), (np.pi, np.pi, 4 * np.pi, 9 * np.pi),
        (True, True, False, False), (12, 12, 10, 10), mirror_actions=(2, 1, 0),
        obs_to_state=_acrobot_state,
        note="reward -1 a step until the tip is 1 m above the base; 500-step limit; "
             "mirror: every axis negated, torque negated"),
    "Pendulum-v1": GymSpec(
        "Pendulum-v1", ("theta", "theta_dot"), (-np.pi, -8.0), (np.pi, 8.0), (True, False),
        (64, 64), actions=(-2.0, -1.0, 0.0, 1.0, 2.0), continuous=True, discount=0.98,
        ends_in_step=False, mirror_actions=(4, 3, 2, 1, 0), obs_to_state=_pendulum_state,
        success="upright",
        note="reward -(theta^2 + 0.1 theta_dot^2 + 0.001 u^2); torque discretised; no "
             "termination, 200-step limit, discounted 0.98"),
}


def spec(env_id: str) -> GymSpec:
    if env_id not in SPECS:
        raise TaskError(f"no Gymnasium spec for {env_id!r}; known: {sorted(SPECS)} (add a "
                        f"GymSpec to vqmdp.tasks.gym.SPECS)")
    return SPECS[env_id]


def make_env(env_id: str):
    try:
        import gymnasium
    except ImportError as err:      # pragma: no cover - gymnasium is a test dependency
        raise TaskError("Gymnasium tasks need gymnasium: pip install 'gymnasium>=1.0,<2'") \
            from err
    return gymnasium.make(env_id)


def env_actions(s: GymSpec, env) -> tuple:
    if s.actions:
        return tuple(s.actions)
    n = getattr(env.action_space, "n", None)
    if n is None:
        raise TaskError(f"{s.env_id}: its action space {env.action_space} is not discrete; "
                        f"give the actions (values) to discretise it")
    return tuple(range(int(n)))


def env_action(s: GymSpec, actions, a: int):
    """What ``env.step`` takes for action index a."""
    return np.array([actions[a]], dtype=np.float32) if s.continuous else int(a)


class GymStep:
    """The unwrapped environment's step from given internal states (vectorised by a loop)."""

    def __init__(self, s: GymSpec, actions):
        self.spec, self.actions = s, actions
        self.env = make_env(s.env_id)
        self.env.reset(seed=0)
        self.raw = self.env.unwrapped

    def __call__(self, points, a):
        points = np.asarray(points, dtype=np.float64)
        nxt = np.empty_like(points)
        reward = np.empty(points.shape[0])
        done = np.zeros(points.shape[0], dtype=bool)
        act = env_action(self.spec, self.actions, a)
        raw = self.raw
        for i in range(points.shape[0]):
            raw.state = points[i].copy()
            if hasattr(raw, "steps_beyond_terminated"):
                raw.steps_beyond_terminated = None
            _, r, terminated, _, _ = raw.step(act)
            nxt[i] = raw.state
            reward[i] = r
            done[i] = terminated
        if self.spec.env_id == "Pendulum-v1":     # its internal angle is not wrapped
            nxt[:, 0] = (nxt[:, 0] + np.pi) % (2 * np.pi) - np.pi
        return nxt, reward, done


def grid_for(s: GymSpec, counts=None, edges=None) -> Grid:
    """The spec's grid with ``counts`` cells per axis (default the spec's), or given edges
    per axis (uneven axes)."""
    counts = tuple(counts or s.counts)
    if len(counts) != len(s.names):
        raise TaskError(f"{s.env_id}: counts needs {len(s.names)} values ({s.names}), got "
                        f"{list(counts)}")
    axes = []
    for k, name in enumerate(s.names):
        e = (np.asarray(edges[k], dtype=np.float64) if edges and edges[k] is not None
             else np.linspace(s.lows[k], s.highs[k], int(counts[k]) + 1))
        axes.append(Axis(name, e, s.periodic[k]))
    return Grid(tuple(axes))


def gym_task(env_id: str, counts=None, edges=None, samples_per_axis: int | None = None,
             discount: float | None = None, actions=None, mirror: bool = True,
             max_steps: int | None = None) -> Task:
    """A Gymnasium environment as a Task (its step sampled per cell)."""
    s = spec(env_id)
    env = make_env(env_id)
    if actions is not None:
        s = GymSpec(**{**s.__dict__, "actions": tuple(actions),
                       "mirror_actions": None if s.mirror_actions is None
                       else tuple(range(len(actions)))[::-1]})
    acts = env_actions(s, env)
    steps = max_steps or env.spec.max_episode_steps or 1000
    env.close()
    return Task(
        name=env_id, grid=grid_for(s, counts, edges), actions=acts, step=GymStep(s, acts),
        reward="step", ends_in_step=s.ends_in_step,
        discount=s.discount if discount is None else float(discount),
        samples_per_axis=int(samples_per_axis or s.samples_per_axis),
        mirror_actions=s.mirror_actions if mirror else None,
        controls=np.asarray(acts, dtype=np.float64)[:, None] if s.continuous else None,
        max_steps=int(steps), info={"gym": env_id, "note": s.note})
