"""The goalkeeper (thesis App. C), store to store: factor tables, value iteration, Table C.2,
Fig. C.4-C.6 and the evaluation from random starts. The model's readings are in
``tasks.goalkeeper``; the compressed maps are in ``goalkeeper_vq``.
"""
from __future__ import annotations

import logging
import time

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..mdp import factored as fm
from ..sim import goalkeeper as sim
from ..tasks import goalkeeper as tg
from .factored_vi import sweep_tables, value_iterate_tables

log = logging.getLogger(__name__)

THESIS_TABLE_C2 = {"sweep": 40.7, "total": 2.9e3, "sweeps": 71}
TABLE_NAMES = ("robot_ptr", "robot_di", "robot_dj", "robot_k", "robot_p", "ball_ptr",
               "ball_h", "ball_l", "ball_p")
# Fig. C.6: starts (x, y, theta, ball_x, ball_y) [mm, deg]; nan: no ball seen at all
FIG_C6_STARTS = np.array([
    [1300.0, -900.0, 0.0, 1600.0, 500.0],      # ball ahead to the left, in view
    [2250.0, 100.0, 180.0, 1200.0, -700.0],    # in the goal, the ball far out to its left
    [1500.0, 0.0, 0.0, 1200.0, 200.0],         # facing the goal, the ball behind: not seen
    [1400.0, 900.0, 90.0, np.nan, np.nan],     # no ball anywhere: ball-invisible throughout
    [1900.0, -300.0, -90.0, 2000.0, 900.0],    # the ball behind, near the goal
])
FIG_C5_BALLS = ((1300.0, 0.0), (1600.0, -800.0), (2000.0, 700.0))


# ----------------------------------------------------------------------------- tables
def build_tables(grid_spec, action_set: str, path, csv_robot, csv_ball, robot_samples: int,
                 ball_samples: int, cutoff: float, seed: int) -> fm.FactorTables:
    grid = tg.grid_from(grid_spec, action_set)
    t0 = time.perf_counter()
    tables = tg.factor_tables(grid, robot_samples, ball_samples, cutoff, seed)
    seconds = time.perf_counter() - t0
    kinds = tg.final_kinds(grid)
    tables.robot_frame().to_csv(csv_robot, index=False, float_format="%.6g")
    tables.ball_frame().to_csv(csv_ball, index=False, float_format="%.6g")
    arrays = {n: getattr(tables, n) for n in TABLE_NAMES}
    arrays["final_kind"] = kinds
    counts = np.bincount(kinds, minlength=len(tg.FINAL_KINDS))
    store.write_store(path, arrays, store.provenance(
        __name__, kind="goalkeeper_tables", task="goalkeeper", grid=grid.to_dict(),
        robot_samples=robot_samples, ball_samples=ball_samples, cutoff=cutoff, seed=seed,
        robot_rows=int(tables.robot_ptr[-1]), ball_rows=int(tables.ball_ptr[-1]),
        lost_rows=int((tables.ball_h == fm.LOST).sum()),
        out_rows=int((tables.ball_h == fm.OUT).sum()), n_states=grid.n_states,
        n_invisible=grid.n_invisible,
        final_states={k: int(c) for k, c in zip(tg.FINAL_KINDS[1:], counts[1:])},
        tables_seconds=round(seconds, 3)))
    log.info("P_robot %d rows, P_ball %d rows (%.1f s); final states %s", tables.robot_ptr[-1],
             tables.ball_ptr[-1], seconds, counts[1:])
    return tables


def load_operator(tables_path) -> tuple[tg.GoalkeeperGrid, fm.FactoredMDP]:
    arrays, attrs = store.read_store(tables_path)
    grid = tg.GoalkeeperGrid.from_dict(attrs["grid"])
    tables = fm.FactorTables(grid.shape, *(arrays[n] for n in TABLE_NAMES))
    return grid, tg.operator(grid, tables, arrays["final_kind"].astype(np.int8))


# ----------------------------------------------------------------------------- DP
def value_iterate(tables_path, path, initial: str, max_sweeps: int,
                  checkpoint_every_seconds: float = 30.0, code: str = ""):
    """Sweeps to Delta = 0, checkpointed beside ``path``; stores costs, policy, Delta and time
    per sweep."""
    grid, op = load_operator(tables_path)
    return value_iterate_tables(op, tables_path, path, initial, max_sweeps,
                                checkpoint_every_seconds, code,
                                {"task": "goalkeeper", "grid": grid.to_dict()})


def load_policy(vi_path):
    attrs = store.read_attrs(vi_path)
    return tg.GoalkeeperGrid.from_dict(attrs["grid"]), store.read_array(
        vi_path, "policy").astype(np.int64)


def figC_4(vi_path, csv_path, times_path) -> pd.DataFrame:
    """Fig. C.4: Delta per sweep and the wall-clock time of each sweep (``sweep_tables``)."""
    return sweep_tables(vi_path, csv_path, times_path)


def tableC_2(tables_path, vi_path, csv_path) -> pd.DataFrame:
    """Table C.2: the tables' Monte Carlo time (the thesis's is lost), one sweep (median and
    first) and all sweeps, beside the thesis's 40.7 s, 71 sweeps, 2.9e3 s (49 min)."""
    t = store.read_attrs(tables_path)
    sweeps = store.read_array(vi_path, "seconds")
    tables = (f"Monte Carlo integration for P_robot ({t['robot_samples']:.0e} samples) and "
              f"P_ball ({t['ball_samples']:.0e} samples)")
    rows = [(tables, t["tables_seconds"], np.nan, t["robot_rows"] + t["ball_rows"]),
            ("value iteration, first sweep", float(sweeps[0]), THESIS_TABLE_C2["sweep"],
             np.nan),
            ("value iteration, one sweep (median)", float(np.median(sweeps)),
             THESIS_TABLE_C2["sweep"], np.nan),
            (f"value iteration, all {sweeps.size} sweeps (thesis 71)", float(sweeps.sum()),
             THESIS_TABLE_C2["total"], np.nan)]
    df = pd.DataFrame(rows, columns=["procedure", "time_s", "thesis_time_s", "rows"])
    df["sweeps"] = [np.nan, np.nan, np.nan, sweeps.size]
    df["thesis_sweeps"] = [np.nan, np.nan, np.nan, THESIS_TABLE_C2["sweeps"]]
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


# ----------------------------------------------------------------------------- evaluation
def trial_row(trials: sim.GoalkeeperTrials) -> dict:
    """Rates of each outcome, the rate of any final state, mean steps and cost."""
    return {**{f"rate_{k}": v for k, v in trials.rates().items()},
            "final_rate": trials.final_rate, "mean_steps": trials.mean_steps,
            "mean_cost_steps": float(trials.cost.mean())}


def evaluate(vi_path, csv_path, n_trials: int, max_steps: int, seed: int) -> pd.DataFrame:
    """From ``n_trials`` random starts of each start set (``sim.START_SETS``): the rate of
    reaching each final kind, leaving S and timing out, and the mean steps to a final state
    (beyond the thesis, which reports no rates)."""
    grid, policy = load_policy(vi_path)
    kinds = tg.final_kinds(grid)
    costs = store.read_array(vi_path, "costs")
    rows = []
    for k, start_set in enumerate(sim.START_SETS):
        starts = sim.random_starts(grid, n_trials, start_set, seed + k, kinds)
        tr = sim.run(policy, grid, starts, max_steps, kinds)
        cells = np.array([tg.state_of_ball(*grid.edges(), *row) for row in starts])
        rows.append({"starts": start_set, "n_trials": n_trials, "max_steps": max_steps,
                     **trial_row(tr),
                     "mean_cost_to_go_steps": float(costs[cells].mean() * fm.COST_UNIT)})
        log.info("%s starts: %s", start_set, rows[-1])
    df = pd.DataFrame(rows)
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


def figures(vi_path, figC_4_png, figC_5_png, figC_6_png, max_steps: int) -> None:
    # imported where drawn: matplotlib loads in the figure job only
    from ..plots import goalkeeper as gk_plots

    grid, policy = load_policy(vi_path)
    costs = store.read_array(vi_path, "costs")
    gk_plots.figC_4(store.read_array(vi_path, "deltas"), figC_4_png)
    gk_plots.figC_5(grid, costs * fm.COST_UNIT, FIG_C5_BALLS, figC_5_png)
    trials, traj = sim.run(policy, grid, FIG_C6_STARTS, max_steps, record=True)
    gk_plots.figC_6(grid, traj, FIG_C6_STARTS, trials, figC_6_png)
