"""Whether the scoring maps do what the DP's values promise (issue: scoring fidelity): the DP's
predicted steps from each start against the steps the two-robot simulator realises, by the
kind of the start state, and how often the simulator met each modelling choice of the DP and
found it as modelled.

Predictions: the 8-D map's V (Sec. 6.4.6, the start's 8-D state with Robot2 named by Sec.
6.4.1's rule) for the 8-D map and for its VQ maps (which have no values of their own: their
gap adds the compression's loss to the model's); the 5-D map's V per robot for the 5-D maps
(two robots: the smaller of the two, the robot the DP expects to score first; one robot: A's,
undefined when A does not see the ball). A start's kind is its 8-D state's (final before
ball-out before reverse, then the kick zone), the same row for every map.

Paired rows (section "paired"): each 8-D-like map against two robots with the 5-D map from
the same starts, the starts grouped by what the map's own trial met at reverse codes, so that
what the reverse states cost is read apart from what every map of the grid shares.

The modelling choices audited (the thesis's sentence, the code that reads it, the test on a
hand-made state, the event row here):

| choice | thesis | code | test | row |
|---|---|---|---|---|
| reverse states | Sec. 6.4.4 "In a reverse state, the change of Robot1/2 occurs instantaneously" | ``tasks.scoring.reverse_table``, ``sim.scoring._map8_actions`` | ``test_sim_scoring``: ``test_reverse_code_*``; ``test_scoring_model``: ``test_reverse_test_*`` | map_swaps, fallback_blind, fallback_loop |
| the kick | Eq. 6.17 "if we assume that the ball never collides with the wall or a robot" | ``tasks.scoring.kick_table``, ``sim.scoring.kick_ball`` | ``test_map_kick_into_a_wall_is_counted_as_a_rebound`` | map_kicks |
| the kick zone | Sec. 6.4.2 "Robot2 always chooses a kick action when 150 <= r < 250 and -35 <= phi < 35" | ``ScoringGrid.kick_zone``, ``sim.scoring.in_kick_zone`` | ``test_kick_without_the_ball_in_the_kick_zone_misses`` | start kind kick_zone |
| final states | Sec. 6.4.3 "If one of the kicking actions can yield more than zeta/2 goals, the discrete state is regarded as a final state" | ``tasks.scoring.final_pose_cells``, ``sim.scoring.best_kick`` | ``test_final_code_takes_the_best_kick`` | final_kicks, final_kicks_without_a |
| ball-out states | Sec. 6.4.4 "the ball returns from the outside of the field to the inside instantaneously" | ``tasks.scoring.teleport_targets``, ``_map8_actions`` | ``test_ball_out_code_*`` | teleports, start kind ball_out |
| losing the ball | Sec. 6.4.5 "When both of the robots cannot observe the ball, R = -inf" | ``mdp.factored.allowed_blocks``, ``scoring_sweep._part_sums`` | ``test_map_walk_that_loses_the_ball_is_counted`` | map_walks, searches |
| collisions | Sec. 6.4.4 "(3) and (4) are neglected in value iteration" | ``sim.scoring`` ``collisions`` | ``test_collision_ends_the_trial`` | collisions |
"""
from __future__ import annotations

import logging

import numba
import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..mdp.factored import COST_UNIT, SATURATED
from ..sim import scoring as sim
from ..tasks import scoring as ts
from . import scoring_vq_eval
from .scoring import load_tables, read_map, read_values
from .scoring_vq import read_vqmap

log = logging.getLogger(__name__)

START_KINDS = ("all", "ordinary", "kick_zone", "reverse", "ball_out", "final")
# event row: what the DP assumed, and the counters (numerator, denominator) of the share of
# occurrences that went as it assumed (None: no such share)
EVENT_ROWS = {
    "changes": ("Robot1/2 renamed by the rule in X (Table 6.17's changes)", None),
    "map_swaps": ("a reverse code swaps Robot1/2 at no cost and the swapped state's action "
                  "is taken (Eq. 6.18)", ("swaps_executed", "reverse_codes")),
    "fallback_blind": ("reverse code with the other robot blind to the ball: no swap possible",
                       None),
    "fallback_loop": ("reverse code at the swapped state too (Fig. 6.28): nothing to execute",
                      None),
    "deadlocks": ("without (b): no robot acts", None),
    "searches": ("neither robot sees the ball: not in the DP (R = -inf, Sec. 6.4.5)", None),
    "shots": ("shot decision (a) in X", None),
    "final_kicks": ("a final state's best kick scores (Sec. 6.4.3); with (a), which takes "
                    "every kick that scores first", ("final_goals", "final_kicks")),
    "final_kicks_without_a": ("the same without (a): the final-state test alone",
                              ("final_goals_without_a", "final_kicks_without_a")),
    "map_kicks": ("a kick puts the ball in P_kick's cell, never meeting a wall (Eq. 6.17)",
                  ("map_kicks_clear", "map_kicks")),
    "teleports": ("a ball-out code reads the teleported state (Sec. 6.4.4)", None),
    "map_walks": ("a walk the DP allowed keeps the ball in the walker's view (Sec. 6.4.5)",
                  ("map_walks_kept_ball", "map_walks")),
    "outside_grid": ("a state outside the grid: no action", None),
    "collisions": ("collisions are neglected (Sec. 6.4.4 (4)); share of trials a collision "
                   "would stop", ("collided", "trials")),
}


@numba.njit(cache=True)
def _kinds(s8, shape, final5, out5, reverse, kick_zone):
    nr, nph = shape[6], shape[7]
    out = np.full(s8.size, -1, dtype=np.int64)
    for t in range(s8.size):
        s = s8[t]
        if s < 0:
            continue
        kind = ts.state_kind(s, shape, final5, out5, reverse)
        if kind == ts.ORDINARY and kick_zone[((s // nph) % nr) * nph + s % nph]:
            out[t] = 4
        else:
            out[t] = kind
    return out


def start_kinds(grid: ts.ScoringGrid, arrays: dict, s8) -> np.ndarray:
    """The kind (a name of ``START_KINDS`` other than "all") of each start's 8-D state."""
    code = _kinds(np.asarray(s8, np.int64), np.array(grid.shape8, dtype=np.int64),
                  np.asarray(arrays["final5"], bool), np.asarray(arrays["ball_out"], bool),
                  np.asarray(arrays["reverse"], bool), grid.kick_zone().ravel())
    names = np.array(["ordinary", "final", "ball_out", "reverse", "kick_zone", "unseen"])
    return names[code]   # -1 picks "unseen"


def predicted_steps(costs, index) -> np.ndarray:
    """Steps the DP predicts from states ``index`` (-1: nan), inf where V is saturated."""
    index = np.asarray(index)
    out = np.full(index.shape, np.nan)
    ok = index >= 0
    v = np.asarray(costs)[index[ok]].astype(np.float64)
    out[ok] = np.where(v >= SATURATED, np.inf, v * COST_UNIT)
    return out


def _event_counts(trials: sim.ScoringTrials, collided: sim.ScoringTrials,
                  without_a: sim.ScoringTrials) -> dict:
    ev = {k: int(trials.event(k).sum()) for k in sim.EVENTS}
    ev["final_kicks_without_a"] = int(without_a.event("final_kicks").sum())
    ev["final_goals_without_a"] = int(without_a.event("final_goals").sum())
    ev["reverse_codes"] = ev["map_swaps"] + ev["fallback_blind"]
    ev["swaps_executed"] = ev["map_swaps"] - ev["fallback_loop"]
    ev["map_kicks_clear"] = ev["map_kicks"] - ev["map_kick_rebounds"]
    ev["map_walks_kept_ball"] = ev["map_walks"] - ev["map_walks_lost_ball"]
    ev["collided"] = int((collided.reason == sim.COLLISION).sum())
    ev["collisions"] = ev["collided"]
    ev["trials"] = trials.success.size
    return ev


def map_rows(name: str, trials: sim.ScoringTrials, collided: sim.ScoringTrials,
             without_a: sim.ScoringTrials, predicted: np.ndarray, kinds: np.ndarray,
             max_decisions: int) -> list[dict]:
    """The consistency rows of one map: one per start kind, one per event; ``collided`` and
    ``without_a`` are the same starts with collisions stopping a trial and without (a).

    A trial stops at ``max_decisions``, so the successful trials of starts predicted near or
    beyond it are the lucky ones: the ``*_inside`` columns keep the starts predicted at most
    half the cap, where the cut-off hardly biases the realised steps."""
    rows = []
    fallbacks = trials.fallbacks()
    for kind in START_KINDS:
        sel = np.ones(kinds.size, bool) if kind == "all" else kinds == kind
        ok = sel & trials.success & np.isfinite(predicted)
        gap = trials.steps[ok] - predicted[ok]
        finite = sel & ~np.isnan(predicted)
        inside = finite & (predicted <= max_decisions / 2)
        ok_inside = inside & trials.success
        gap_inside = trials.steps[ok_inside] - predicted[ok_inside]
        rows.append({
            "map": name, "section": "start", "item": kind, "n": int(sel.sum()),
            "success_rate": float(trials.success[sel].mean()) if sel.any() else np.nan,
            "predicted_success_rate": float(np.isfinite(predicted[finite]).mean())
            if finite.any() else np.nan,
            "predicted_steps": float(predicted[ok].mean()) if ok.any() else np.nan,
            "realised_steps": float(trials.steps[ok].mean()) if ok.any() else np.nan,
            "predicted_steps_all": float(predicted[finite & np.isfinite(predicted)].mean())
            if (finite & np.isfinite(predicted)).any() else np.nan,
            "gap_mean": float(gap.mean()) if ok.any() else np.nan,
            "gap_median": float(np.median(gap)) if ok.any() else np.nan,
            "n_inside": int(inside.sum()),
            "success_rate_inside": float(trials.success[inside].mean()) if inside.any()
            else np.nan,
            "gap_mean_inside": float(gap_inside.mean()) if ok_inside.any() else np.nan,
            "fallback_share": float(fallbacks[sel].sum() / max(trials.steps[sel].sum(), 1)),
        })
    ev = _event_counts(trials, collided, without_a)
    decisions = max(int(trials.steps.sum()), 1)
    for event, (reading, share) in EVENT_ROWS.items():
        rows.append({
            "map": name, "section": "event", "item": event, "n": ev[event],
            "per_trial": ev[event] / trials.success.size, "per_decision": ev[event] / decisions,
            "as_modelled_share": ev[share[0]] / ev[share[1]] if share and ev[share[1]] else
            np.nan, "dp_assumption": reading})
    return rows


PAIRED_GROUPS = ("no_reverse_code", "reverse_codes_no_fallback", "fallbacks_1_4",
                 "fallbacks_5_plus")


def paired_rows(name: str, trials: sim.ScoringTrials, five_d_two: sim.ScoringTrials) -> list[dict]:
    """An 8-D (or VQ) map against two robots with the 5-D map from the same starts, the starts
    grouped by what the map's own trial met at reverse codes (PAIRED_GROUPS: none; codes but
    every swap executed; 1-4 decisions with nothing to execute; 5 or more)."""
    codes = trials.event("map_swaps") + trials.event("fallback_blind")
    fallbacks = trials.fallbacks()
    groups = {"no_reverse_code": codes == 0,
              "reverse_codes_no_fallback": (codes > 0) & (fallbacks == 0),
              "fallbacks_1_4": (fallbacks >= 1) & (fallbacks <= 4),
              "fallbacks_5_plus": fallbacks >= 5}
    rows = []
    for group in PAIRED_GROUPS:
        sel = groups[group]
        rows.append({
            "map": name, "section": "paired", "item": group, "n": int(sel.sum()),
            "success_rate": float(trials.success[sel].mean()) if sel.any() else np.nan,
            "success_rate_5d_two": float(five_d_two.success[sel].mean()) if sel.any()
            else np.nan,
            "per_trial": float(fallbacks[sel].mean()) if sel.any() else np.nan})
    return rows


def consistency(tables_path, vi5_path, csv_path, n_trials: int, seed: int, max_decisions: int,
                vi8=None, vq_manifest=None, half_steps_csv=None) -> pd.DataFrame:
    """``consistency.csv`` on the tables' grid: the 5-D map (two robots and one), and when
    given the 8-D map (``vi8``: its manifest or folder) and a Lloyd run (``vq_manifest``,
    ``half_steps_csv``) its smallest-step and convergent VQ maps (Table 6.17's), all from
    Table 6.14's starts with (a) and (b)."""
    grid, arrays, attrs = load_tables(tables_path)
    vq_maps = {}
    if vq_manifest is not None:
        chosen = scoring_vq_eval.chosen_maps(pd.read_csv(half_steps_csv))
        for name, row in chosen.items():
            vq = read_vqmap(scoring_vq_eval.path_of(vq_manifest, row["half_step"]), grid)
            vq_maps[name] = vq.to_policy().astype(np.uint8)
    common = {"teleport5": arrays["teleport"].reshape(grid.shape5),
              "goal_counts": arrays["goal_counts"], "max_decisions": max_decisions}
    starts = sim.random_starts(n_trials, seed)
    s8, s5 = sim.start_states(grid, starts)
    kinds = start_kinds(grid, arrays, s8)
    costs5 = store.read_array(vi5_path, "costs")
    policy5 = store.read_array(vi5_path, "map")
    pred5 = predicted_steps(costs5, s5)
    cases = [("5d_two", "5d_two", {"policy5": policy5}, np.fmin(pred5[:, 0], pred5[:, 1])),
             ("5d_one", "5d_one", {"policy5": policy5}, pred5[:, 0])]
    if vi8 is not None:
        pred8 = predicted_steps(read_values(vi8), s8)
        cases.insert(0, ("8d", "8d", {"actions8": read_map(vi8)}, pred8))
        for name, actions8 in vq_maps.items():
            cases.append((name, "8d", {"actions8": actions8}, pred8))
    rows, paired = [], []
    five_d_two = sim.run("5d_two", grid, starts, policy5=policy5, **common)
    for name, mode, maps, predicted in cases:
        trials = five_d_two if name == "5d_two" else sim.run(mode, grid, starts, **maps,
                                                             **common)
        collided = sim.run(mode, grid, starts, collisions=True, **maps, **common) \
            if mode != "5d_one" else trials
        without_a = sim.run(mode, grid, starts, shot_decision=False, **maps, **common)
        rows += map_rows(name, trials, collided, without_a, predicted, kinds, max_decisions)
        log.info("%s: success %.3f, gap %.1f steps", name, trials.success_rate,
                 rows[-len(EVENT_ROWS) - len(START_KINDS)]["gap_mean"])
        if mode == "8d":
            paired += paired_rows(name, trials, five_d_two)
    df = pd.DataFrame(rows + paired)
    df.insert(0, "grid", attrs["grid_name"])
    df.insert(1, "reverse_test", attrs.get("reverse_test", "literal"))
    df["n_trials"] = n_trials
    df.to_csv(csv_path, index=False, float_format="%.6g")
    return df
