"""Figures of the scoring task's maps (Sec. 6.4.6-6.4.9): the 8-D value iteration's convergence,
trajectories of the robots and the ball, and slices of the 5-D map."""
from __future__ import annotations

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..plots import scoring as plots
from ..sim import scoring as sim
from ..tasks import scoring as ts
from .scoring import load_tables, open_result, read_map, run_history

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


def fig6_24(vi8_manifest, csv_path, times_path, png_path):
    """Fig. 6.24: the largest change of a value in each sweep of the 8-D value iteration
    (``csv_path``: sweep, its kind, Delta, states changed) and the computation time
    (``times_path``). A full sweep's Delta is the thesis's (one Bellman backup of every state);
    an evaluation sweep's is that of its fixed actions (``experiments.scoring_vi``)."""
    _, path, attrs = open_result(vi8_manifest)
    history = run_history(path.parent)
    df = pd.DataFrame({"sweep": [h["sweep"] for h in history],
                       "kind": [h.get("kind", "full") for h in history],
                       "delta_steps": [h["delta_steps"] for h in history],
                       "states_changed": [h["states_changed"] for h in history]})
    df.to_csv(csv_path, index=False, float_format="%.6g")
    seconds = np.array([h["seconds"] for h in history])
    times = pd.DataFrame({"sweep": df["sweep"], "seconds": seconds,
                          "elapsed_s": np.cumsum(seconds)})
    times.to_csv(times_path, index=False, float_format="%.6g")
    grid = ts.ScoringGrid.from_dict(attrs["grid"])
    plots.fig6_24(df["sweep"], df["delta_steps"], times["elapsed_s"] / 3600.0, png_path,
                  f"{grid.n_states:,} states", full=df["kind"] == "full")
    return df


def figures_8d(tables_path, vi8_manifest, fig6_25_path, fig6_28_29_path,
               max_decisions: int = 180):
    """Fig. 6.25 (two robots with the 8-D map from its start) and Fig. 6.28 / 6.29 (the same
    start without and with the detection of reverse states (b))."""
    grid, arrays, _ = load_tables(tables_path)
    common = {"actions8": read_map(vi8_manifest),
              "teleport5": arrays["teleport"].reshape(grid.shape5),
              "goal_counts": arrays["goal_counts"], "max_decisions": max_decisions,
              "record": True}
    start = np.array([FIG6_25_START])
    paths, titles = [], []
    for detect in (True, False):
        trials, states, _ = sim.run("8d", grid, start, reverse_detection=detect, **common)
        paths.append(states[0])
        titles.append(f"8-D map, {'with' if detect else 'without'} (b): "
                      f"{sim.REASONS[trials.reason[0]]} after {trials.steps[0]} decisions, "
                      f"{trials.changes[0]} changes of Robot1/2")
    plots.trajectories(paths[:1], fig6_25_path, titles[:1])
    plots.trajectories(paths[::-1], fig6_28_29_path, titles[::-1])
