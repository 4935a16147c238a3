"""Any ``Task`` through the whole chain, from config alone: transitions -> value iteration
-> (per blocking) distortions, PNN and Lloyd over the N_c grid, VQ value iteration, DLVQ ->
evaluation (in Gymnasium, in the task's own simulator, or on the model) -> summary and the
size-return figure.

A task is named in the config by a spec: ``{gym: MountainCar-v0, params: {...}}`` for a
Gymnasium environment (``vqmdp.tasks.gym``), or ``{module: examples/…/my_task.py,
factory: task, params: {...}}`` for a user's module (a file path or a dotted module name),
whose factory returns a ``vqmdp.tasks.Task``. Blockings are widths per grid axis, 0 = the
whole axis.
"""
from __future__ import annotations

import json
import logging
import time

import numpy as np
from ..lazy import pandas as pd

from .. import dp, store
from ..checkpoint import fingerprint, resumable_steps
from ..grid import Grid
from ..mdp.stored import load_mdp, save_mdp
from ..samap import StateActionMap
from ..sim import gym as sim_gym
from ..sim import task as sim_task
from ..tasks.registry import load_task, module_path  # noqa: F401 (the workflow reads them here too)
from ..tasks.task import build_mdp
from ..vq import distortion as vqd
from ..vq import entropy, multilayer
from ..vq.blocking import Blocking
from ..vq.lloyd import lloyd
from ..vq.pnn import pnn
from ..vq.vqmap import VQMap
from ..vq.vqvi import vq_value_iteration
from .puddle import resumable_value_iteration

log = logging.getLogger(__name__)


def task_attrs(task) -> dict:
    return {"task": task.name, "grid": task.stored_grid.to_dict(),
            "full_grid": task.grid.to_dict(), "actions": task.action_labels(),
            "mirror_actions": None if task.mirror_actions is None else list(task.mirror_actions),
            "discount": float(task.discount), "gym": (task.info or {}).get("gym")}


def parse_blocking(widths, shape) -> Blocking:
    return Blocking(tuple(shape), tuple(int(w) or s for w, s in zip(widths, shape)))


def blocking_name(widths) -> str:
    return "w" + "-".join(str(int(w)) for w in widths)


# ----------------------------------------------------------------------------- stages
def transitions(spec: dict, path, name: str | None = None):
    """The task's MDP, stored with its grid and actions."""
    task = load_task(spec, name)
    t0 = time.perf_counter()
    mdp = build_mdp(task)
    seconds = time.perf_counter() - t0
    log.info("task %s: %d states x %d actions, %d entries, %.1f s", task.name, mdp.n_states,
             mdp.n_actions, mdp.nnz, seconds)
    save_mdp(path, mdp, store.provenance(__name__, **task_attrs(task),
                                         spec=json.loads(json.dumps(spec)),
                                         seconds=round(seconds, 3)))
    return mdp


def value_iterate(mdp_path, path, theta: float, max_sweeps: int, code: str = "",
                  checkpoint_every_seconds: float | None = 60.0):
    """Fig. 2.5 on the task's MDP, checkpointed beside ``path``."""
    model = load_mdp(mdp_path)
    attrs = store.read_attrs(mdp_path)
    result, _, sweeps = resumable_value_iteration(
        model, path, fingerprint(mdp=attrs, theta=theta, max_sweeps=max_sweeps, code=code),
        theta, max_sweeps, every_seconds=checkpoint_every_seconds, log=log)
    samap = StateActionMap(result.policy, model.n_actions)
    keep = ("task", "grid", "full_grid", "actions", "mirror_actions", "discount", "gym", "spec")
    store.write_store(path, {
        "V": result.V, "policy": result.policy.astype(np.uint8), "residuals": result.residuals,
        "map_bytes": np.frombuffer(samap.tobytes(), dtype=np.uint8), "terminal": model.terminal,
    }, store.provenance(__name__, kind="task_value_iteration",
                        **{k: attrs.get(k) for k in keep}, n_states=model.n_states,
                        n_actions=model.n_actions, theta=theta, sweeps=result.sweeps,
                        seconds=round(result.seconds, 4), size_bits=samap.size_bits))
    sweeps.finish()
    log.info("converged after %d sweeps in %.2f s", result.sweeps, result.seconds)
    return result


def load_solution(vi_path):
    """(V, policy, terminal, attrs) of a task's value-iteration store."""
    return (store.read_array(vi_path, "V"), store.read_array(vi_path, "policy").astype(np.int64),
            store.read_array(vi_path, "terminal"), store.read_attrs(vi_path))


def model_value(mdp, policy) -> float:
    """Mean over non-final cells of the map's value on the model (policy evaluation)."""
    try:
        V = dp.policy_evaluation(mdp, policy, method="direct", traps="inf").V
    except ValueError:
        V = dp.policy_evaluation(mdp, policy, theta=1e-6, max_sweeps=20_000).V
    live = ~mdp.terminal
    return float(np.mean(V[live])) if live.any() else 0.0


def compress_one(mdp, V, policy, blocking: Blocking, n_codewords, measure: str,
                 lloyd_max_iterations: int, controls=None, vqvi: dict | None = None,
                 n_layers: int = 2):
    """The VQ maps of one blocking at every N_c: PNN then Lloyd, then (``vqvi``) VQ value
    iteration, and each map's DLVQ size. (rows, {N_c: VQMap})."""
    M = mdp.n_actions
    d = vqd.distortion_table(measure, mdp, V, policy, controls=controls)
    table = vqd.blocked(d, blocking)
    grid = sorted({int(c) for c in n_codewords if 1 <= int(c) <= blocking.n_vectors})
    start = pnn(table, grid)
    rows, maps = [], {}
    for c in grid:
        refined = lloyd(table, start[c].codebook, max_iterations=lloyd_max_iterations)
        vqmap = VQMap.from_clustering(refined.clustering, blocking, M)
        row = {"n_codewords": c, "size_bits": vqmap.size_bits,
               "pnn_distortion": start[c].total, "lloyd_distortion": refined.clustering.total,
               "lloyd_iterations": refined.iterations, "vqvi_sweeps": 0}
        if vqvi:
            res = vq_value_iteration(mdp, vqmap, V0=V, method=vqvi.get("method", "monotone"),
                                     theta=float(vqvi.get("theta", 1e-6)),
                                     max_sweeps=int(vqvi.get("max_sweeps", 50)))
            vqmap, row["vqvi_sweeps"] = res.vqmap, res.sweeps
        layered = multilayer.layered_vqmap(vqmap, n_layers)
        row["dlvq_size_bits"] = int(layered.size_bits)
        row["model_value"] = model_value(mdp, vqmap.to_policy())
        rows.append(row)
        maps[c] = vqmap
    return rows, maps


def compress(mdp_path, vi_path, path, widths, n_codewords, measure: str = "state_value",
             lloyd_max_iterations: int = 100, vqvi: dict | None = None, n_layers: int = 2,
             spec: dict | None = None):
    """One blocking's VQ maps of a task, stored (omega, codebook per N_c) with their rows."""
    mdp = load_mdp(mdp_path)
    V, policy, _, attrs = load_solution(vi_path)
    grid = Grid.from_dict(attrs["grid"])
    blocking = parse_blocking(widths, grid.shape)
    controls = load_task(spec).control_vectors() if measure == "control_input" else None
    rows, maps = compress_one(mdp, V, policy, blocking, n_codewords, measure,
                              lloyd_max_iterations, controls, vqvi, n_layers)
    arrays = {}
    for c, vqmap in maps.items():
        arrays[f"omega_{c}"] = vqmap.omega.astype(np.uint32)
        arrays[f"codebook_{c}"] = vqmap.codebook.astype(np.uint8)
    ent = entropy.normalised_entropy(policy, blocking, mdp.n_actions)
    for r in rows:
        r.update(blocking=blocking_name(blocking.widths), n_elements=blocking.n_elements,
                 n_vectors=blocking.n_vectors, normalised_entropy=ent)
    store.write_store(path, arrays, store.provenance(
        __name__, kind="task_vqmaps", **{k: attrs.get(k) for k in (
            "task", "grid", "full_grid", "actions", "mirror_actions", "gym", "spec")},
        measure=measure, blocking=blocking.to_dict(), n_actions=mdp.n_actions,
        n_codewords=sorted(maps), summary=rows, vqvi=vqvi or None))
    for r in rows:
        log.info("%s N_c=%d: %d bit (DLVQ %d), model value %.4g", r["blocking"],
                 r["n_codewords"], r["size_bits"], r["dlvq_size_bits"], r["model_value"])
    return rows


def load_vqmaps(path) -> dict[int, VQMap]:
    attrs = store.read_attrs(path)
    blocking = Blocking(**{k: tuple(v) for k, v in attrs["blocking"].items()})
    return {int(c): VQMap(store.read_array(path, f"omega_{c}"),
                          store.read_array(path, f"codebook_{c}"), blocking, attrs["n_actions"])
            for c in attrs["n_codewords"]}


def _evaluate_policy(task, mdp, policy, episodes, seed):
    out = {"model_value": model_value(mdp, policy)}
    if (task.info or {}).get("gym"):
        out.update(sim_gym.evaluate_map(task, policy, episodes, seed))
    elif task.step is not None or task.simulate is not None:
        out.update(sim_task.evaluate_map(task, policy, episodes, seed))
    return out


def evaluate(mdp_path, vi_path, vq_paths, path, episodes: int, seed: int,
             code: str = "") -> pd.DataFrame:
    """The random policy, the uncompressed map and every VQ map, one row each. Each map's
    row is saved as it is done (a Gymnasium task's thousand episodes per map take seconds to
    minutes), so a rerun after a kill evaluates only the maps still missing."""
    mdp = load_mdp(mdp_path)
    _, policy, _, attrs = load_solution(vi_path)
    task = load_task(attrs["spec"], attrs["task"])
    plain_bits = int(attrs["size_bits"])
    simulated = bool((task.info or {}).get("gym")) or task.step is not None \
        or task.simulate is not None
    vq = {str(p): (store.read_attrs(p), load_vqmaps(p)) for p in vq_paths}
    keys = ([["random"]] if simulated else []) + [["uncompressed"]] + [
        ["vq", p, int(c)] for p, (_, maps) in vq.items() for c in maps]

    def compute(key):
        if key[0] == "random":
            run = (sim_gym.evaluate_random(task.info["gym"], episodes, seed)
                   if (task.info or {}).get("gym") else
                   sim_task.evaluate_random(task, episodes, seed))
            return {"kind": "random", "size_bits": 0, **run}, {}
        if key[0] == "uncompressed":
            row = {"kind": "uncompressed", "size_bits": plain_bits, "n_states": mdp.n_states,
                   **_evaluate_policy(task, mdp, policy, episodes, seed)}
            log.info("uncompressed: %s", row)
            return row, {}
        a, maps = vq[key[1]]
        c = key[2]
        s = {r["n_codewords"]: r for r in a["summary"]}[c]
        row = {"kind": "vq", "blocking": s["blocking"], "measure": a["measure"],
               "n_codewords": c, "size_bits": s["size_bits"],
               "dlvq_size_bits": s["dlvq_size_bits"], "n_elements": s["n_elements"],
               "normalised_entropy": s["normalised_entropy"],
               **_evaluate_policy(task, mdp, maps[c].to_policy(), episodes, seed)}
        log.info("%s N_c=%d: %s", s["blocking"], c, row)
        return row, {}

    fp = fingerprint(vi=attrs.get("created"), vq=[a.get("created") for a, _ in vq.values()],
                     keys=keys, episodes=episodes, seed=seed, code=code)
    rows, _, ckpt = resumable_steps(path, fp, keys, compute)
    df = pd.DataFrame(rows)
    df["compression_ratio"] = df["size_bits"] / plain_bits
    if "dlvq_size_bits" in df:
        df["dlvq_compression_ratio"] = df["dlvq_size_bits"] / plain_bits
    df.insert(0, "task", task.name)
    df.to_csv(path, index=False, float_format="%.6g")
    ckpt.clear()
    return df


def summary(eval_csv, path, smallest_path, plot_path, threshold=None, threshold_episodes=100):
    """summary.csv (every map, with the threshold and whether it is met), smallest.csv (the
    uncompressed map and the smallest VQ map that still meets the threshold, with its
    compression ratio) and the size-return figure."""
    from ..plots.task import size_return

    df = pd.read_csv(eval_csv)
    score = "mean_return" if "mean_return" in df else "model_value"
    df["threshold"] = np.nan if threshold is None else float(threshold)
    df["meets_threshold"] = (df[score] >= float(threshold)) if threshold is not None else np.nan
    df.to_csv(path, index=False, float_format="%.6g")
    plain = df[df["kind"] == "uncompressed"].iloc[0]
    vq = df[df["kind"] == "vq"]
    goal = float(threshold) if threshold is not None else float(plain[score])
    ok = vq[vq[score] >= goal].sort_values(["size_bits", score], ascending=[True, False])
    rows = [{"kind": "uncompressed", "size_bits": int(plain["size_bits"]), score: plain[score],
             "target": goal, "meets": bool(plain[score] >= goal), "compression_ratio": 1.0}]
    if len(ok):
        b = ok.iloc[0]
        rows.append({"kind": "smallest_vq", "blocking": b["blocking"],
                     "n_codewords": int(b["n_codewords"]), "size_bits": int(b["size_bits"]),
                     score: b[score], "target": goal, "meets": True,
                     "compression_ratio": b["size_bits"] / plain["size_bits"],
                     "dlvq_size_bits": int(b["dlvq_size_bits"]),
                     "dlvq_compression_ratio": b["dlvq_size_bits"] / plain["size_bits"]})
    else:
        rows.append({"kind": "smallest_vq", "target": goal, "meets": False})
    out = pd.DataFrame(rows)
    out.insert(0, "task", df["task"].iloc[0])
    out.to_csv(smallest_path, index=False, float_format="%.6g")
    random = df[df["kind"] == "random"]
    size_return(vq, plain, None if random.empty else random.iloc[0], score, threshold,
                plot_path, str(df["task"].iloc[0]))
    return df, out
