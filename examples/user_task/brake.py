"""A new task in one module: bring a sliding block to rest at the origin (a double
integrator), the worked example of vqmdp's task interface (README "Your own task").

State (x, v): position in [-1, 1] m, velocity in [-1, 1] m/s. Actions: accelerations
-1, 0, +1 m/s^2 held for 0.1 s. Every step costs 1; the run ends at rest near the origin
(|x| < 0.1 and |v| < 0.1, value 0) or when the block leaves [-1, 1] (value -50). The task
is symmetric under (x, v) -> (-x, -v) with the acceleration negated, so only x < 0 is
stored. The position axis is uneven: finer near the goal.

Run it: snakemake --cores 2 --configfile examples/user_task/config.yaml
"""
import numpy as np

from vqmdp.grid import Axis, Grid
from vqmdp.tasks import Task

DT = 0.1
ACCELERATIONS = (-1.0, 0.0, 1.0)


def step(points, action):
    """Deterministic, vectorised over points (n, 2): (next points, reward, done)."""
    x, v = points[:, 0], points[:, 1]
    v2 = np.clip(v + ACCELERATIONS[action] * DT, -1.0, 1.0)
    x2 = x + v2 * DT
    return np.stack([x2, v2], axis=1), -1.0, np.abs(x2) > 1.0


def at_rest(points):
    return (np.abs(points[..., 0]) < 0.1) & (np.abs(points[..., 1]) < 0.1)


def final_value(points):
    return np.where(np.abs(points[..., 0]) > 1.0, -50.0, 0.0)


def start(rng, n):
    return rng.uniform(-0.9, 0.9, size=(n, 2))


def task(n_x: int = 24, n_v: int = 24, samples_per_axis: int = 3) -> Task:
    t = np.linspace(-1.0, 1.0, n_x + 1)
    x_edges = np.sign(t) * np.abs(t) ** 1.5          # uneven, symmetric about 0
    grid = Grid((Axis("x", x_edges), Axis("v", np.linspace(-1.0, 1.0, n_v + 1))))
    return Task(name="brake", grid=grid, actions=ACCELERATIONS, step=step, reward="step",
                final=at_rest, final_value=final_value, ends_in_step=True,
                samples_per_axis=samples_per_axis, mirror_actions=(2, 1, 0), start=start,
                max_steps=300)
