"""The 8-D scoring map's VQ maps in the two-robot simulator (thesis Sec. 6.5.2, 6.6, 7.2.4):
Fig. 6.30 / 7.5 (every half-step's map), Table 6.17, Table 7.6 and Fig. 6.31-6.33.

VQ maps hold actions only (no virtual or final codes), so every VQ map and, for comparison,
the 8-D map act with the shot decision (a) and reverse detection (b). A table's steps are
averaged over the starts every compared case scores from (Sec. 6.4.9); a figure's per map
over the starts both it and the 8-D map score from.
"""
from __future__ import annotations

import hashlib
import json
import logging
from pathlib import Path

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..samap import bits_per_action
from ..tasks import scoring as ts
from ..plots import scoring as plots
from ..sim import scoring as sim
from .scoring import load_tables, read_map
from .scoring_figures import FIG6_25_START
from .scoring_vq import read_vqmap

log = logging.getLogger(__name__)

THESIS_FIG6_30 = {"converged_success_rate": 0.980, "converged_mean_steps": 43.3,
                  "smallest_step_half_step": "6th composition"}
THESIS_TABLE6_17 = {   # success rate, steps, changes of Robot1/2, success with collisions
    "8d": (0.974, 37.5, 3.2, 0.959), "smallest_step_vq": (0.974, 40.4, 2.4, 0.956),
    "convergent_vq": (0.980, 41.9, 2.4, 0.961), "5d_two": (0.938, 42.8, np.nan, 0.709)}
THESIS_TABLE7_6 = {
    ("state_value", "smallest_step_vq"): (0.974, 41.5, 2.4, 0.956),
    ("state_value", "convergent_vq"): (0.980, 43.0, 2.4, 0.961),
    ("difference_count", "smallest_step_vq"): (0.981, 42.0, 3.0, 0.957),
    ("difference_count", "convergent_vq"): (0.980, 42.4, 2.9, 0.955)}


class Evaluation:
    """The tables, the starts and the 8-D map of one evaluation run."""

    def __init__(self, tables_path, vi8, n_trials: int, seed: int, max_decisions: int):
        self.grid, arrays, self.attrs = load_tables(tables_path)
        self.common = {"teleport5": arrays["teleport"].reshape(self.grid.shape5),
                       "goal_counts": arrays["goal_counts"], "max_decisions": max_decisions}
        self.starts = sim.random_starts(n_trials, seed)
        self.vi8, self.n_trials = vi8, n_trials
        self._map8 = None

    @property
    def map8(self) -> np.ndarray:
        if self._map8 is None:
            self._map8 = read_map(self.vi8)
        return self._map8

    def actions8(self, vq) -> np.ndarray:
        return vq.to_policy().astype(np.uint8)

    def run8(self, actions8, **kw) -> sim.ScoringTrials:
        return sim.run("8d", self.grid, self.starts, actions8=actions8, **self.common, **kw)


def _maps(manifest) -> tuple[dict, list[dict]]:
    man = json.loads(Path(manifest).read_text())
    return man, man["maps"]


def half_step_table(tables_path, vi8, vq_manifest, csv_path, n_trials: int, seed: int,
                    max_decisions: int) -> pd.DataFrame:
    """Fig. 6.30's (and Fig. 7.5's) data: each half-step map's success rate and steps."""
    ev = Evaluation(tables_path, vi8, n_trials, seed, max_decisions)
    man, maps = _maps(vq_manifest)
    base = ev.run8(ev.map8)
    rows = [{"half_step": 0, "iteration": 0, "kind": "8d map", "total_distortion": 0,
             "success_rate": base.success_rate, "mean_steps": base.mean_steps,
             "mean_steps_common_8d": base.mean_steps, **base.role_columns()}]
    for m in maps:
        vq = read_vqmap(m["path"], ev.grid)
        tr = ev.run8(ev.actions8(vq))
        total = store.read_attrs(m["path"])["total_distortion"]
        rows.append({"half_step": m["half_step"], "iteration": m["iteration"], "kind": m["kind"],
                     "total_distortion": total, "success_rate": tr.success_rate,
                     "mean_steps": tr.mean_steps,
                     "mean_steps_common_8d": sim.common_mean_steps([tr, base])[0],
                     **tr.role_columns()})
        log.info("half-step %d (%s %d): success %.3f, %.1f steps", m["half_step"], m["kind"],
                 m["iteration"], tr.success_rate, tr.mean_steps)
    df = pd.DataFrame(rows).assign(measure=man["measure"], start=man["start"],
                                   n_codewords=man["n_codewords"], n_trials=n_trials,
                                   grid=ev.attrs["grid_name"])
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


def chosen_maps(half_steps: pd.DataFrame) -> dict[str, dict]:
    """The smallest-step VQ map (fewest mean steps over the starts it and the 8-D map score
    from, ties to the earliest) and the convergent one (the last half-step)."""
    vq = half_steps[half_steps["half_step"] > 0]
    if vq.empty:
        raise ValueError("no half-step maps to choose from")
    smallest = vq.loc[vq["mean_steps_common_8d"].fillna(np.inf).idxmin()]
    return {"smallest_step_vq": smallest.to_dict(), "convergent_vq": vq.iloc[-1].to_dict()}


def path_of(vq_manifest, half_step: int) -> str:
    _, maps = _maps(vq_manifest)
    return next(m["path"] for m in maps if m["half_step"] == int(half_step))


def table6_17(tables_path, vi8, vi5_path, vq_manifest, half_steps_csv, csv_path,
              n_trials: int, seed: int, max_decisions: int) -> pd.DataFrame:
    """Table 6.17: the 8-D map, the smallest-step and the convergent VQ maps and the 5-D map
    (two robots) from the same starts."""
    ev = Evaluation(tables_path, vi8, n_trials, seed, max_decisions)
    chosen = chosen_maps(pd.read_csv(half_steps_csv))
    policy5 = store.read_array(vi5_path, "map")
    cases = {"8d": ev.map8}
    for name, row in chosen.items():
        cases[name] = ev.actions8(read_vqmap(path_of(vq_manifest, row["half_step"]), ev.grid))
    trials = {name: ev.run8(a) for name, a in cases.items()}
    collided = {name: ev.run8(a, collisions=True) for name, a in cases.items()}
    trials["5d_two"] = sim.run("5d_two", ev.grid, ev.starts, policy5=policy5, **ev.common)
    collided["5d_two"] = sim.run("5d_two", ev.grid, ev.starts, policy5=policy5,
                                 collisions=True, **ev.common)
    df = _table(ev, trials, collided, THESIS_TABLE6_17, chosen)
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


def _table(ev, trials, collided, thesis, chosen, key=lambda name: name) -> pd.DataFrame:
    steps = dict(zip(trials, sim.common_mean_steps(list(trials.values()))))
    rows = []
    for name, tr in trials.items():
        ref = thesis.get(key(name), (np.nan,) * 4)
        row = {"grid": ev.attrs["grid_name"], "case": name,
               "half_step": chosen[name]["half_step"] if name in chosen else np.nan,
               "half_step_kind": chosen[name]["kind"] if name in chosen else "",
               "success_rate": tr.success_rate, "mean_steps_common": steps[name],
               **({k: np.nan for k in tr.role_columns()} if name.startswith("5d")
                  else tr.role_columns()),
               "success_rate_collisions": collided[name].success_rate,
               "thesis_success_rate": ref[0], "thesis_mean_steps": ref[1],
               "thesis_mean_changes": ref[2], "thesis_success_rate_collisions": ref[3],
               "n_trials": ev.n_trials,
               **{f"ended_{k}": v for k, v in tr.reason_counts().items()}}
        rows.append(row)
    return pd.DataFrame(rows)


def table7_6(tables_path, vi8, manifests: dict, half_steps_csvs: dict, csv_path,
             n_trials: int, seed: int, max_decisions: int) -> pd.DataFrame:
    """Table 7.6: the smallest-step and convergent VQ maps of each distortion measure
    (``manifests`` and ``half_steps_csvs`` keyed by measure), from the same starts."""
    ev = Evaluation(tables_path, vi8, n_trials, seed, max_decisions)
    cases, chosen = {}, {}
    for measure, manifest in manifests.items():
        for name, row in chosen_maps(pd.read_csv(half_steps_csvs[measure])).items():
            label = f"{measure}:{name}"
            cases[label] = ev.actions8(read_vqmap(path_of(manifest, row["half_step"]),
                                                  ev.grid))
            chosen[label] = row
    trials = {name: ev.run8(a) for name, a in cases.items()}
    collided = {name: ev.run8(a, collisions=True) for name, a in cases.items()}
    df = _table(ev, trials, collided, THESIS_TABLE7_6, chosen,
                key=lambda name: tuple(name.split(":")))
    df.insert(1, "measure", [c.split(":")[0] for c in df["case"]])
    df["case"] = [c.split(":")[1] for c in df["case"]]
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df


def convergence_figure(half_steps_csvs, csv_path, png_path, measure: str) -> pd.DataFrame:
    """Fig. 6.30 (state-value distortion) / Fig. 7.5 (difference count): success rate and -J
    of every half-step's map, one curve per Lloyd start (the first the configured one)."""
    df = pd.concat([pd.read_csv(p) for p in half_steps_csvs], ignore_index=True)
    thesis = THESIS_FIG6_30 if measure == "state_value" else None
    if thesis:
        df = df.assign(**{f"thesis_{k}": v for k, v in thesis.items()})
    df.to_csv(csv_path, index=False, float_format="%.6g")
    figure = "6.30" if measure == "state_value" else "7.5"
    grid = df["grid"].iloc[0]
    plots.vq_convergence(df, png_path, f"Lloyd on the 8-D map ({grid} grid), "
                         f"{measure.replace('_', '-')} distortion, N_c = "
                         f"{df['n_codewords'].iloc[0]} (Fig. {figure})", thesis)
    return df


def export_chosen(vq_manifest, half_steps_csv, bin_path, json_path) -> dict:
    """The smallest-step VQ map as a robot stores it: omega at ceil(log2 N_c) bits a vector,
    then the codebook at ceil(log2 73) bits an element (Fig. 3.6, Eq. 6.22), zero-padded to
    whole bytes; the JSON says how to read it."""
    man = json.loads(Path(vq_manifest).read_text())
    chosen = chosen_maps(pd.read_csv(half_steps_csv))["smallest_step_vq"]
    path = path_of(vq_manifest, chosen["half_step"])
    grid = ts.ScoringGrid.from_dict(man["grid"])
    vq = read_vqmap(path, grid)
    data = vq.tobytes()
    with open(bin_path, "wb") as fh:
        fh.write(data)
    info = {"grid": man["grid"], "blocking": vq.blocking.to_dict(),
            "n_codewords": vq.n_codewords, "n_actions": vq.n_actions,
            "omega_bits": bits_per_action(vq.n_codewords),
            "codebook_bits": bits_per_action(vq.n_actions), "size_bits": vq.size_bits,
            "size_bytes": len(data), "half_step": int(chosen["half_step"]),
            "half_step_kind": chosen["kind"], "iteration": int(chosen["iteration"]),
            "measure": man["measure"], "start": man["start"],
            "sha256": hashlib.sha256(data).hexdigest(),
            "lookup": "a = codebook[omega[i // N_eps], i % N_eps] (Eq. 6.21), joint action "
                      "a = 10 * Robot1's + Robot2's walk, 70-72 kicks"}
    Path(json_path).write_text(json.dumps(store.jsonable(info), indent=1))
    return info


def figures(tables_path, vi8, vq_manifest, half_steps_csv, fig6_31_path, fig6_32_path,
            fig6_33_path, max_decisions: int = 180):
    """Fig. 6.31 (two robots with the smallest-step VQ map and with the 8-D map from Fig.
    6.25's start) and Fig. 6.32 / 6.33 (its quantisation table on (x2, y2) for fixed Robot1
    cells and on (x1, y1) for fixed Robot2 cells)."""
    ev = Evaluation(tables_path, vi8, 1, 0, max_decisions)
    chosen = chosen_maps(pd.read_csv(half_steps_csv))["smallest_step_vq"]
    vq = read_vqmap(path_of(vq_manifest, chosen["half_step"]), ev.grid)
    start = np.array([FIG6_25_START])
    paths, titles = [], []
    for label, actions in (("8-D map", ev.map8),
                           (f"smallest-step VQ map ({chosen['kind']} {chosen['iteration']})",
                            ev.actions8(vq))):
        trials, states, _ = sim.run("8d", ev.grid, start, actions8=actions, record=True,
                                    **ev.common)
        paths.append(states[0])
        titles.append(f"{label}: {sim.REASONS[trials.reason[0]]} after {trials.steps[0]} "
                      f"decisions, {trials.changes[0]} changes of Robot1/2")
    plots.trajectories(paths, fig6_31_path, titles)
    nx, ny = ev.grid.shape5[0], ev.grid.shape5[1]
    omega = vq.omega.reshape(nx, nx, ny, ny)             # x1, x2, y1, y2 (Eq. 6.21)
    plots.quantisation_tables(ev.grid, omega, "robot1", fig6_32_path)
    plots.quantisation_tables(ev.grid, omega, "robot2", fig6_33_path)
