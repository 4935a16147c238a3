"""Figures of the scoring task's maps (Sec. 6.4.7-6.4.9): trajectories of the robots and the
ball, and slices of the 5-D map."""
from __future__ import annotations

import numpy as np

from .. import store
from ..plots import scoring as plots
from ..sim import scoring as sim
from .scoring import load_tables

# Fig. 6.25's start: RobotA in the bottom-left corner, RobotB in front of the sky-blue goal,
# the ball at the centre; the headings are not given: each robot faces the ball
FIG6_25_START = (-1800.0, -1050.0, 30.0, 1500.0, 0.0, 180.0, 0.0, 0.0)


def figures_5d(tables_path, vi5_path, fig6_26_path, map_path, max_decisions: int = 180):
    """Fig. 6.26 (two robots, each with the 5-D map, chase the ball without cooperating),
    beside one robot with it from the same start, and the 5-D map on the field."""
    grid, arrays, _ = load_tables(tables_path)
    policy5 = store.read_array(vi5_path, "map")
    start = np.array([FIG6_25_START])
    common = {"policy5": policy5, "teleport5": arrays["teleport"].reshape(grid.shape5),
              "goal_counts": arrays["goal_counts"], "max_decisions": max_decisions,
              "record": True}
    paths, titles = [], []
    for mode, label in (("5d_two", "two robots"), ("5d_one", "one robot")):
        trials, states, _ = sim.run(mode, grid, start, **common)
        paths.append(states[0])
        titles.append(f"5-D map, {label}: {sim.REASONS[trials.reason[0]]} after "
                      f"{trials.steps[0]} decisions")
    plots.trajectories(paths, fig6_26_path, titles)
    plots.map5_slices(grid, policy5, map_path)
