"""Going to ball (thesis Sec. 6.2), store to store: factor tables, value iteration and
evaluation. The figures and the VQ maps are in ``ball_vq``.

Values are 0.01-step fixed point (``mdp.factored``); the model's readings are in
``tasks.ball``.
"""
from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..mdp import factored as fm
from ..sim import ball as sim
from ..tasks import ball as tb
from ..tasks.ball_blockings import grid_from
from .factored_vi import sweep_tables, value_iterate_tables

log = logging.getLogger(__name__)

THESIS_ROWS = {"robot": 3741, "ball": 20013}
THESIS_TABLE6_4 = {"table6_3a": 13.6, "table6_3b": 16.0, "sweep": 5.9, "total": 1.3e3}
THESIS_SUCCESS, THESIS_STEPS = 0.999, 10.9
AXES = ("x", "y", "theta", "r", "phi")


# ----------------------------------------------------------------------------- tables
def build_tables(grid_spec, path, csv_robot, csv_ball, robot_samples: int, ball_samples: int,
                 cutoff: float, seed: int) -> fm.FactorTables:
    grid = grid_from(grid_spec)
    t0 = time.perf_counter()
    robot = tb.robot_table(grid, robot_samples, cutoff, seed)
    t_robot = time.perf_counter() - t0
    ball = tb.ball_table(grid, ball_samples, cutoff, seed + 1)
    t_ball = time.perf_counter() - t0 - t_robot
    tables = fm.FactorTables(grid.shape, *robot, *ball)
    tables.robot_frame().to_csv(csv_robot, index=False, float_format="%.6g")
    tables.ball_frame().to_csv(csv_ball, index=False, float_format="%.6g")
    names = ("robot_ptr", "robot_di", "robot_dj", "robot_k", "robot_p", "ball_ptr", "ball_h",
             "ball_l", "ball_p")
    arrays = {n: getattr(tables, n) for n in names}
    arrays["terminal"] = tb.terminal_mask(grid)
    store.write_store(path, arrays, store.provenance(
        __name__, kind="ball_tables", task="ball", grid=grid.to_dict(),
        robot_samples=robot_samples, ball_samples=ball_samples, cutoff=cutoff, seed=seed,
        robot_rows=int(robot[0][-1]), ball_rows=int(ball[0][-1]),
        thesis_robot_rows=THESIS_ROWS["robot"], thesis_ball_rows=THESIS_ROWS["ball"],
        final_states=int(arrays["terminal"].sum()), robot_seconds=round(t_robot, 3),
        ball_seconds=round(t_ball, 3)))
    log.info("P_robot %d rows (%.1f s), P_ball %d rows (%.1f s), %d final states",
             robot[0][-1], t_robot, ball[0][-1], t_ball, arrays["terminal"].sum())
    return tables


def load_operator(tables_path, off_field=None) -> tuple[tb.BallGrid, fm.FactoredMDP]:
    """The grid and Bellman operator of the tables store; ``off_field``: a ``tb.OffField``
    (or its dict), or the path of a value-iteration store whose reading to use (default
    "leave")."""
    arrays, attrs = store.read_store(tables_path)
    grid = tb.BallGrid.from_dict(attrs["grid"])
    names = ("robot_ptr", "robot_di", "robot_dj", "robot_k", "robot_p", "ball_ptr", "ball_h",
             "ball_l", "ball_p")
    tables = fm.FactorTables(grid.shape, *(arrays[n] for n in names))
    terminal = arrays["terminal"].astype(bool)
    off = off_field_of(off_field)
    return grid, fm.FactoredMDP(tables, terminal,
                                **tb.off_field_operator_args(grid, terminal, off))


def off_field_of(spec) -> tb.OffField:
    """A ``tb.OffField`` from itself, its dict, None (the default reading) or a
    value-iteration store (its ``off_field`` attribute; a store from before the option: "leave"
    with the plain distortion, as it was built)."""
    if isinstance(spec, tb.OffField):
        return spec
    if spec is None:
        return tb.OffField()
    if isinstance(spec, dict):
        return tb.OffField.from_dict(spec)
    return tb.OffField.from_dict(store.read_attrs(spec).get("off_field", {"states": "leave"}))


# ----------------------------------------------------------------------------- DP
def value_iterate(tables_path, path, initial: str, max_sweeps: int,
                  checkpoint_every_seconds: float = 30.0, code: str = "", off_field=None):
    """Sweeps to Delta = 0, checkpointed beside ``path``; stores costs, policy, Delta and time
    per sweep, and the off-field reading (``off_field`` attribute). Delta is also stored over
    the states whose ball is on the field at the cell's centre (``deltas_on_field``) and over
    those whose ball is on the field at some corner of the cell (``deltas_not_off_field``),
    whatever the reading."""
    off = off_field_of(off_field)
    grid, op = load_operator(tables_path, off)
    on_field = ~tb.off_field_mask(grid, "centre")
    not_off = ~tb.off_field_mask(grid, "corners")
    return value_iterate_tables(op, tables_path, path, initial, max_sweeps,
                                checkpoint_every_seconds, code,
                                {"task": "ball", "grid": grid.to_dict(),
                                 "off_field": off.to_dict(),
                                 "off_field_states": int(tb.off_field_mask(grid, off.test).sum())},
                                delta_masks={"on_field": on_field, "not_off_field": not_off})


def load_policy(vi_path):
    attrs = store.read_attrs(vi_path)
    return tb.BallGrid.from_dict(attrs["grid"]), store.read_array(vi_path, "policy").astype(
        np.int64)


def fig6_10(vi_path, csv_path, times_path) -> pd.DataFrame:
    """Delta per sweep and the wall-clock time of each sweep (``sweep_tables``)."""
    return sweep_tables(vi_path, csv_path, times_path)


def table6_4(tables_path, vi_path, csv_path) -> pd.DataFrame:
    t = store.read_attrs(tables_path)
    sweeps = store.read_array(vi_path, "seconds")
    rows = [("creation of table 6.3(a)", t["robot_seconds"], THESIS_TABLE6_4["table6_3a"]),
            ("creation of table 6.3(b)", t["ball_seconds"], THESIS_TABLE6_4["table6_3b"]),
            ("value iteration, one sweep (median)", float(np.median(sweeps)),
             THESIS_TABLE6_4["sweep"]),
            (f"value iteration, all {sweeps.size} sweeps (thesis 253)", float(sweeps.sum()),
             THESIS_TABLE6_4["total"])]
    df = pd.DataFrame(rows, columns=["procedure", "time_s", "thesis_time_s"])
    df["rows"] = [t["robot_rows"], t["ball_rows"], np.nan, np.nan]
    df["thesis_rows"] = [THESIS_ROWS["robot"], THESIS_ROWS["ball"], np.nan, np.nan]
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


# ----------------------------------------------------------------------------- evaluation
def evaluate(vi_path, json_path, n_trials: int, max_steps: int, seed: int) -> dict:
    """Success rate and mean steps of the map from both start distributions (Sec. 6.2.2)."""
    grid, policy = load_policy(vi_path)
    terminal = tb.terminal_mask(grid)
    out = {"n_trials": n_trials, "max_steps": max_steps, "thesis_success_rate": THESIS_SUCCESS,
           "thesis_mean_steps": THESIS_STEPS}
    for dist in sim.START_DISTRIBUTIONS:
        starts = sim.random_starts(grid, n_trials, dist, seed, terminal)
        tr = sim.run(policy, grid, starts, max_steps, terminal=terminal)
        out[dist] = {"success_rate": tr.success_rate, "mean_steps": tr.mean_steps,
                     "failures": int((~tr.success).sum())}
        log.info("starts %s: %.2f %% success, %.2f steps", dist, 100 * tr.success_rate,
                 tr.mean_steps)
    Path(json_path).write_text(json.dumps(out, indent=1))
    return out


# ----------------------------------------------------------------------------- Table 6.4's sweeps
THESIS_SWEEPS = {"delta_below_1": 41, "delta_at_most_0.01": 160, "delta_zero": 256}


def sweep_counts(deltas) -> dict:
    """The first sweep with Delta < 1, with Delta <= 0.01 and with Delta = 0 (Sec. 6.2.1's
    41, 160 and 256); None where Delta never gets there."""
    deltas = np.asarray(deltas, dtype=np.float64)

    def first(ok):
        hit = np.flatnonzero(ok)
        return int(hit[0]) + 1 if hit.size else None

    # Delta is a multiple of 0.01 step: compare in units so 0.01 is not lost to rounding
    units = np.rint(deltas / fm.COST_UNIT)
    return {"delta_below_1": first(units < 100), "delta_at_most_0.01": first(units <= 1),
            "delta_zero": first(units == 0)}


def sweeps_table(vi_path, csv_path) -> pd.DataFrame:
    """Sweeps to Delta < 1, <= 0.01 and = 0 over all states and over the states whose ball is
    on the field, the thesis's counts beside (it does not say over which states)."""
    arrays, attrs = store.read_store(vi_path)
    rows = []
    for states, key in (("all", "deltas"), ("ball on the field (cell centre)", "deltas_on_field"),
                        ("ball on the field at some corner", "deltas_not_off_field")):
        if key not in arrays:
            continue
        for threshold, n in sweep_counts(arrays[key]).items():
            rows.append({"states": states, "threshold": threshold, "sweeps": n,
                         "thesis_sweeps": THESIS_SWEEPS[threshold]})
    df = pd.DataFrame(rows)
    off = attrs.get("off_field", {"states": "leave"})
    df["off_field_states"], df["off_field_test"] = off.get("states"), off.get("test")
    df.to_csv(csv_path, index=False)
    return df
