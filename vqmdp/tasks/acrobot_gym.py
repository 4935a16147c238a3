"""Acrobot maps acting in Gymnasium's ``Acrobot-v1`` (an adapter; gymnasium is optional).

``Acrobot-v1`` integrates the same "book" dynamics (Sutton & Barto) with the parameters of
Table 5.2(a), decides every 0.2 s with actions 0, 1, 2 = torques -1, 0, +1 N m (our order),
measures theta1 from hanging straight down as we do, and observes
(cos t1, sin t1, cos t2, sin t2, t1_dot, t2_dot). It differs in its goal (y2 > 1.0 m, not
1.9 m), clips the velocities at 4 pi and 9 pi rad/s instead of failing there (our limits are
the same numbers), and truncates episodes at 500 steps. A map read at a clipped velocity on
the domain's edge stays inside its last interval.
"""
from __future__ import annotations

import numpy as np

from .acrobot_grid import AcrobotGrid, torque_index

ZERO_TORQUE = 1          # action index of tau = 0, used where the map has no entry


def observation_to_state(observation) -> np.ndarray:
    """(theta1, theta2, theta1_dot, theta2_dot) in radians, angles in [0, 2 pi)."""
    o = np.asarray(observation, dtype=np.float64)
    t1 = np.arctan2(o[..., 1], o[..., 0]) % (2 * np.pi)
    t2 = np.arctan2(o[..., 3], o[..., 2]) % (2 * np.pi)
    return np.stack([t1, t2, o[..., 4], o[..., 5]], axis=-1)


class MapPolicy:
    """obs -> action of a stored map (``policy``, one action per stored cell of ``grid``)."""

    def __init__(self, grid: AcrobotGrid, policy):
        self.grid = grid
        self.policy = np.asarray(policy)
        if self.policy.shape != (grid.n_states,):
            raise ValueError(f"policy must have {grid.n_states} entries, got {self.policy.shape}")

    @classmethod
    def from_vqmap(cls, grid: AcrobotGrid, vqmap) -> "MapPolicy":
        return cls(grid, vqmap.to_policy())

    def __call__(self, observation) -> int:
        a = int(torque_index(self.grid, self.policy, observation_to_state(observation))[0])
        return ZERO_TORQUE if a < 0 else a


def run_episodes(policy, episodes: int = 10, seed: int = 0, env=None) -> list[dict]:
    """Episodes of ``Acrobot-v1`` under ``policy``: steps taken and whether the goal was reached."""
    import gymnasium

    env = env or gymnasium.make("Acrobot-v1")
    out = []
    for k in range(int(episodes)):
        obs, _ = env.reset(seed=seed + k)
        steps, terminated, truncated = 0, False, False
        while not (terminated or truncated):
            obs, _, terminated, truncated, _ = env.step(policy(obs))
            steps += 1
        out.append({"episode": k, "steps": steps, "terminated": bool(terminated)})
    env.close()
    return out
