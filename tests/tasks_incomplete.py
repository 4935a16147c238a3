"""Task factories for the tests, each lacking one required part (tests/test_tasks.py and
tests/bad_configs/tasks_*.yaml)."""
import numpy as np

from vqmdp.grid import Grid
from vqmdp.tasks import Task

GRID = Grid.uniform(["x"], [0.0], [1.0], [10])


def _step(points, action):
    return np.clip(points + (0.1 if action else -0.1), 0.0, 1.0), -1.0, points[:, 0] > 0.95


def no_source():
    return Task(name="no_source", grid=GRID, actions=("left", "right"), reward=-1.0,
                ends_in_step=True)


def no_reward():
    return Task(name="no_reward", grid=GRID, actions=("left", "right"), step=_step,
                ends_in_step=True)


def no_final():
    return Task(name="no_final", grid=GRID, actions=("left", "right"), step=_step, reward="step")


def complete(n: int = 10):
    return Task(name="line", grid=Grid.uniform(["x"], [0.0], [1.0], [n]),
                actions=("left", "right"), step=_step, reward="step", ends_in_step=True)
