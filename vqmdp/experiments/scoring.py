"""Two-robot scoring (thesis Sec. 6.3-6.6), store to store: the tables and state kinds of the
8-D map (Table 6.13, the counts of Sec. 6.4), the 5-D map of Sec. 6.4.9 and its evaluation
(Table 6.14). The model's readings are in ``tasks.scoring``; the 8-D value iteration and its
compression build on the tables store written here.
"""
from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..checkpoint import fingerprint
from ..mdp import factored as fm
from ..sim import scoring as sim
from ..tasks import scoring as ts
from .factored_vi import factored_value_iterate

log = logging.getLogger(__name__)

THESIS_ROWS = {"P_robot": 1024, "P_ball": 7485, "P_rev": 45242367}
THESIS_STATES = {"all": 610829100, "ball_out": 118788390}
THESIS_SIZE_BITS = 4275803700
# Table 6.14: success rate, average steps, success rate when collisions stop a trial
THESIS_TABLE6_14 = {"8d": (0.974, 36.3, 0.959), "5d_two": (0.938, 40.9, 0.709),
                    "5d_one": (0.832, 50.5, float("nan"))}
TABLE_ARRAYS = ("robot_ptr", "robot_di", "robot_dj", "robot_k", "robot_p", "ball_ptr", "ball_h",
                "ball_l", "ball_p")


# ----------------------------------------------------------------------------- tables and kinds
def table_arrays(grid: ts.ScoringGrid, robot_samples: int, ball_samples: int, cutoff: float,
                 seed: int, zeta: int, reverse_test: str = "seen_majority") -> tuple[dict, dict]:
    """Every table of Sec. 6.4.4 and the final and virtual states of ``grid``, as the arrays
    of the tables store, with the seconds each part took."""
    seconds = {}
    t0 = time.perf_counter()
    robot = ts.robot_table(grid, robot_samples, cutoff, seed)
    seconds["P_robot"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    ball = ts.ball_table(grid, ball_samples, cutoff, seed + 1)
    seconds["P_ball"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    ball_out = ts.ball_out_cells(grid)
    teleport = ts.teleport_targets(ball_out)
    seconds["ball_out"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    goal_counts = ts.kick_goal_counts(grid, zeta, seed + 2)
    final5 = ts.final_mask5(grid, ts.final_pose_cells(goal_counts, zeta))
    seconds["final"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    rev = ts.reverse_table(grid, reverse_test)
    seconds["P_rev"] = time.perf_counter() - t0
    arrays = dict(zip(TABLE_ARRAYS, robot + ball))
    arrays.update(kick_cells=ts.kick_table(grid), ball_out=ball_out.ravel(),
                  teleport=teleport.ravel(), goal_counts=goal_counts, final5=final5,
                  reverse=rev.reverse, rev_ptr=rev.ptr, rev_cell=rev.cell, rev_count=rev.count,
                  rev_total=rev.total)
    return arrays, seconds


def build_tables(grid_name: str, path, table6_13_csv, states_csv, robot_samples: int,
                 ball_samples: int, cutoff: float, seed: int, zeta: int,
                 reverse_test: str = "seen_majority", readings_csv=None) -> dict:
    """Every table of Sec. 6.4.4 and the final and virtual states, in one store; Table 6.13
    and the state counts beside the thesis's; with ``readings_csv`` what every reverse test
    of ``tasks.scoring.REVERSE_TESTS`` gives on the grid, the chosen one marked."""
    grid = ts.grid_from(grid_name)
    arrays, seconds = table_arrays(grid, robot_samples, ball_samples, cutoff, seed, zeta,
                                   reverse_test)
    final5, ball_out = arrays["final5"], arrays["ball_out"].reshape(grid.shape5)
    rev = ts.ReverseTable(*(arrays[n] for n in ("reverse", "rev_ptr", "rev_cell", "rev_count",
                                                "rev_total")))
    robot = tuple(arrays[n] for n in TABLE_ARRAYS[:5])
    ball = tuple(arrays[n] for n in TABLE_ARRAYS[5:])
    kicks = arrays["kick_cells"]
    t0 = time.perf_counter()
    kinds = ts.count_kinds(grid, final5, ball_out.ravel(), rev.reverse)
    seconds["kinds"] = time.perf_counter() - t0
    reverse_any = ts.reverse_state_count(grid, rev.reverse)

    rows = {"P_robot": int(robot[0][-1]), "P_ball": int(ball[0][-1]), "P_kick": len(kicks),
            "P_rev": rev.n_rows}
    store.write_store(path, arrays, store.provenance(
        __name__, kind="scoring_tables", task="scoring", grid=grid.to_dict(), grid_name=grid_name,
        robot_samples=robot_samples, ball_samples=ball_samples, cutoff=cutoff, seed=seed,
        zeta=zeta, reverse_test=reverse_test, rows=rows, kinds=kinds,
        reverse_states=reverse_any,
        reverse_configurations=int(rev.reverse.sum()),
        seconds={k: round(v, 3) for k, v in seconds.items()}))
    log.info("rows %s; kinds %s; %s s", rows, kinds, {k: round(v, 1) for k, v in seconds.items()})

    keyed = {"P_robot": "(walk, theta) of Robot2 or Robot1, 14 walks",
             "P_ball": "(Robot2 walk, r, phi), 10 walks",
             "P_kick": "kick (deterministic)",
             "P_rev": "reverse configuration (Delta i, Delta j, theta1, theta2, r, phi)"}
    pd.DataFrame({"table": list(rows), "keyed_by": [keyed[k] for k in rows],
                  "rows": list(rows.values()),
                  "thesis_rows": [THESIS_ROWS.get(k, np.nan) for k in rows]}).to_csv(
        table6_13_csv, index=False, float_format="%.0f")
    n5 = grid.n_states5
    states = [
        ("8d", "all", grid.n_states, grid.n_states),
        ("8d", "final", kinds["final"], kinds["final"]),
        ("8d", "ball_out", int(ball_out.sum()) * grid.n_x * grid.n_y * grid.n_theta,
         kinds["ball_out"]),
        ("8d", "reverse", reverse_any, kinds["reverse"]),
        ("8d", "ordinary", kinds["ordinary"], kinds["ordinary"]),
        ("5d", "all", n5, n5),
        ("5d", "final", int(final5.sum()), int(final5.sum())),
        ("5d", "ball_out", int(ball_out.sum()), int((ball_out.ravel() & ~final5).sum())),
    ]
    df = pd.DataFrame(states, columns=["map", "kind", "states", "states_by_precedence"])
    df["thesis_states"] = [THESIS_STATES.get(k, np.nan) if m == "8d" else np.nan
                           for m, k in zip(df["map"], df["kind"])]
    df.to_csv(states_csv, index=False, float_format="%.0f")
    if readings_csv is not None:
        reverse_readings(grid, grid_name, reverse_test, readings_csv)
    return {"rows": rows, "kinds": kinds}


def reverse_readings(grid: ts.ScoringGrid, grid_name: str, chosen: str, csv_path) -> pd.DataFrame:
    """Each reverse test's counts on ``grid`` (``tasks.scoring.reverse_test_counts``) beside
    the thesis's 45,242,367 P_rev rows; ``chosen`` marks the one the tables use."""
    rows = [ts.reverse_test_counts(grid, test) for test in ts.REVERSE_TESTS]
    df = pd.DataFrame(rows).assign(grid=grid_name)
    df["chosen"] = df["reverse_test"] == chosen
    df["thesis_P_rev_rows"] = THESIS_ROWS["P_rev"] if grid_name == "thesis" else np.nan
    df.to_csv(csv_path, index=False, float_format="%.0f")
    return df


def load_tables(tables_path) -> tuple[ts.ScoringGrid, dict, dict]:
    arrays, attrs = store.read_store(tables_path)
    return ts.ScoringGrid.from_dict(attrs["grid"]), arrays, attrs


# ----------------------------------------------------------------------------- the 8-D map
def open_result(manifest_or_run) -> tuple[ts.ScoringGrid, Path, dict]:
    """(grid, zarr store, its attributes) of an 8-D value iteration, from its manifest (the
    workflow's output) or its folder (``vi8`` when finished, ``vi8.work`` while it runs)."""
    path = Path(manifest_or_run)
    if path.suffix == ".json":
        path = Path(json.loads(path.read_text())["store"])
    if (path / "store.zarr").is_dir():
        path = path / "store.zarr"
    attrs = store.read_attrs(path)
    return ts.ScoringGrid.from_dict(attrs["grid"]), path, attrs


def read_map(path) -> np.ndarray:
    """The 8-D map (uint8 codes) as one flat array."""
    _, path, _ = open_result(path)
    return store.read_array(path, "map").ravel()


def read_values(path) -> np.ndarray:
    """The 8-D costs to go (uint16, -1 step = 100) of the last finished sweep."""
    _, path, attrs = open_result(path)
    name = attrs.get("final_values") or f"values_{len(run_history(path.parent)) % 2}"
    return store.read_array(path, name).ravel()


def run_history(run) -> list[dict]:
    """Delta, states changed and seconds of each finished sweep of an 8-D run folder."""
    return json.loads((Path(run) / "history.json").read_text())


# ----------------------------------------------------------------------------- the 5-D map
def operator5(grid: ts.ScoringGrid, arrays: dict) -> fm.FactoredMDP:
    """Robot2 alone on (x2, y2, theta2, r, phi) with its 13 actions, the kick zone, the final
    states and the ball-out teleportation (Sec. 6.4.9)."""
    robot = tuple(arrays[n] for n in TABLE_ARRAYS[:5])
    ball = tuple(arrays[n] for n in TABLE_ARRAYS[5:])
    tables = ts.robot2_factor_tables(grid, robot, ball)
    return fm.FactoredMDP(tables, arrays["final5"].astype(bool),
                          teleport=arrays["teleport"].astype(np.int8))


def map5(policy: np.ndarray, final5: np.ndarray, ball_out: np.ndarray) -> np.ndarray:
    """The 5-D map as the robots read it: Robot2's action (0-12), FINAL_CODE at final states
    and BALL_OUT_CODE at ball-out states (whose action is the teleported cell's)."""
    out = np.asarray(policy).astype(np.uint8)
    out[ball_out.astype(bool)] = ts.BALL_OUT_CODE
    out[final5.astype(bool)] = ts.FINAL_CODE
    return out


def value_iterate5(tables_path, path, initial: str, max_sweeps: int, code: str = "",
                   checkpoint_every_seconds: float = 30.0):
    grid, arrays, attrs = load_tables(tables_path)
    op = operator5(grid, arrays)
    final5, ball_out = arrays["final5"], arrays["ball_out"]
    return factored_value_iterate(
        op, path, fingerprint(tables=attrs, initial=initial, code=code), initial, max_sweeps,
        checkpoint_every_seconds, attrs={"task": "scoring", "map": "5d", "grid": grid.to_dict()},
        extra_arrays=lambda Q, policy: {"map": map5(policy, final5, ball_out)})


def convergence_table(vi_path, csv_path) -> pd.DataFrame:
    """Delta per sweep of a value iteration [steps] (wall-clock times stay in the store)."""
    deltas = store.read_array(vi_path, "deltas")
    df = pd.DataFrame({"sweep": np.arange(1, deltas.size + 1), "delta_steps": deltas})
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


# ----------------------------------------------------------------------------- Table 6.14
def table6_14(tables_path, vi5_path, csv_path, n_trials: int, seed: int,
              max_decisions: int, vi8_path=None) -> pd.DataFrame:
    """Success rate and steps of two robots with the 5-D map, one robot with it, and (when
    its store is given) two robots with the 8-D map, from the same starts; steps averaged
    over the starts every case scores from (Sec. 6.4.9); success with collisions stopping a
    trial in the last column."""
    grid, arrays, attrs = load_tables(tables_path)
    grid_name = attrs["grid_name"]
    policy5 = store.read_array(vi5_path, "map")
    common = {"teleport5": arrays["teleport"].reshape(grid.shape5), "goal_counts": arrays["goal_counts"],
              "max_decisions": max_decisions}
    starts = sim.random_starts(n_trials, seed)
    cases = [("5d_two", {"policy5": policy5}), ("5d_one", {"policy5": policy5})]
    if vi8_path is not None:
        cases.insert(0, ("8d", {"actions8": read_map(vi8_path)}))
    trials, collided = {}, {}
    for mode, maps in cases:
        trials[mode] = sim.run(mode, grid, starts, **maps, **common)
        if mode != "5d_one":
            collided[mode] = sim.run(mode, grid, starts, collisions=True, **maps, **common)
    steps = dict(zip(trials, sim.common_mean_steps(list(trials.values()))))
    rows = []
    for mode, tr in trials.items():
        thesis = THESIS_TABLE6_14[mode]
        rows.append({"case": mode, "success_rate": tr.success_rate,
                     "mean_steps_common": steps[mode], "mean_steps_own": tr.mean_steps,
                     "success_rate_collisions": collided[mode].success_rate
                     if mode in collided else np.nan,
                     "thesis_success_rate": thesis[0], "thesis_mean_steps": thesis[1],
                     "thesis_success_rate_collisions": thesis[2], "n_trials": n_trials,
                     **(tr.role_columns() if mode == "8d" else {}),
                     **{f"ended_{k}": v for k, v in tr.reason_counts().items()}})
    columns = ["grid"] + list(dict.fromkeys(k for row in rows for k in row))
    if vi8_path is None:   # the thesis's 8-D row, to be measured once the 8-D map exists
        thesis = THESIS_TABLE6_14["8d"]
        rows.insert(0, {"case": "8d", "thesis_success_rate": thesis[0],
                        "thesis_mean_steps": thesis[1],
                        "thesis_success_rate_collisions": thesis[2], "n_trials": n_trials})
    df = pd.DataFrame(rows).assign(grid=grid_name)[columns]
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


THESIS_TABLE6_15 = {"without (a)": (0.973, 39.3), "with (a)": (0.974, 38.8)}
THESIS_TABLE6_16 = {"without (b)": 0.627, "with (b)": 0.974}


def tables6_15_16(tables_path, vi8_path, csv6_15, csv6_16, n_trials: int, seed: int,
                  max_decisions: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Table 6.15 (the 8-D map without and with the shot decision (a), both with (b)) and
    Table 6.16 (without and with the detection of reverse states (b), both with (a)), from
    Table 6.14's starts; steps averaged over the starts both cases score from."""
    grid, arrays, attrs = load_tables(tables_path)
    common = {"actions8": read_map(vi8_path), "teleport5": arrays["teleport"].reshape(
        grid.shape5), "goal_counts": arrays["goal_counts"], "max_decisions": max_decisions}
    starts = sim.random_starts(n_trials, seed)
    frames = []
    for cases, thesis, path in (
            ({"without (a)": {"shot_decision": False}, "with (a)": {}}, THESIS_TABLE6_15,
             csv6_15),
            ({"without (b)": {"reverse_detection": False}, "with (b)": {}}, THESIS_TABLE6_16,
             csv6_16)):
        trials = {name: sim.run("8d", grid, starts, **common, **kw) for name, kw in cases.items()}
        steps = sim.common_mean_steps(list(trials.values()))
        rows = []
        for (name, tr), mean in zip(trials.items(), steps):
            ref = thesis[name]
            row = {"grid": attrs["grid_name"], "case": name, "success_rate": tr.success_rate,
                   "mean_steps_common": mean, **tr.role_columns(),
                   "thesis_success_rate": ref[0] if isinstance(ref, tuple) else ref,
                   "thesis_mean_steps": ref[1] if isinstance(ref, tuple) else np.nan,
                   "n_trials": n_trials,
                   **{f"ended_{k}": v for k, v in tr.reason_counts().items()}}
            rows.append(row)
        df = pd.DataFrame(rows)
        df.to_csv(path, index=False, float_format="%.6g")
        frames.append(df)
    return frames[0], frames[1]
