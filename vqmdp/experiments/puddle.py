"""The puddle-world chain of thesis ch. 2 as store-to-store steps (used by the workflow and CLI).

discretise -> transitions -> value iteration -> evaluation -> tables. Each step reads what
the previous one wrote and records its parameters in the store it writes.
"""
from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
from ..lazy import pandas as pd

from .. import dp, store
from ..checkpoint import ResumableSweeps, fingerprint
from ..mdp.base import initial_values
from ..mdp.stored import load_mdp, save_mdp
from ..samap import StateActionMap
from ..sim import puddle as sim
from ..tasks import puddle

log = logging.getLogger(__name__)

# -J [step] of the uncompressed maps, Table 3.1 / 4.2 (N = n^2).
THESIS_MINUS_J = {10: 21.29, 20: 20.87, 40: 20.51, 100: 20.35, 200: 20.30}


def discretise(n: int, path) -> dict:
    """Grid and final states of the n x n puddle world, as JSON."""
    g = puddle.grid(n)
    info = {"task": "puddle", "n": n, "N": g.n_states, "n_actions": len(puddle.ACTIONS),
            "actions": list(puddle.ACTIONS), "final_states": int(puddle.final_states(n).sum()),
            "grid": g.to_dict()}
    Path(path).write_text(json.dumps(info, indent=1))
    return info


def transitions(n: int, path, eta: float, renormalise: bool, reward_points_per_axis: int):
    model = puddle.build_model(n, eta=eta, renormalise=renormalise,
                               reward_points_per_axis=reward_points_per_axis)
    log.info("n=%d: kernels x %s y %s, %d wall entries, dropped mass %.3g", n,
             model.kx_weights.shape, model.ky_weights.shape, model.boundary_succ.size,
             float(model.dropped.max()))
    save_mdp(path, model, store.provenance(
        __name__, task="puddle", n=n, grid=puddle.grid(n).to_dict(), eta=eta, renormalise=renormalise,
        reward_points_per_axis=reward_points_per_axis))
    return model


def resumable_value_iteration(mdp, path, fingerprint: str, theta: float, max_sweeps: int,
                              order: str = "ascending", every_sweeps: int | None = None,
                              every_seconds: float | None = 60.0, log=None):
    """``value_iteration`` checkpointed beside the store ``path`` (``checkpoint.
    ResumableSweeps``) and resumed from it after a kill; a checkpoint of another
    ``fingerprint`` is discarded. Returns (result, sweeps before the resume, the checkpoint):
    call the checkpoint's ``finish()`` once the store is written. Raises if not converged."""
    sweeps = ResumableSweeps(path, fingerprint, every_sweeps, every_seconds, log)
    V0, residuals0 = None, None
    if sweeps.saved is not None:
        V0, residuals0 = sweeps.saved["V"], sweeps.saved["residuals"]
    resumed_after = 0 if residuals0 is None else len(residuals0)
    sweeps.start(initial_values(mdp, V0), resumed_after)

    def progress(sweep, V, residuals):
        sweeps.record(sweep, residuals[-1], V,
                      lambda: {"V": V, "residuals": np.asarray(residuals)})

    result = dp.value_iteration(mdp, theta=theta, max_sweeps=max_sweeps, order=order,
                             callback=progress, V0=V0, residuals0=residuals0)
    if not result.converged:
        raise RuntimeError(f"value iteration did not reach theta={theta} in {max_sweeps} sweeps")
    return result, resumed_after, sweeps


def value_iterate(mdp_path, path, theta: float, max_sweeps: int, order: str,
                  checkpoint_every_sweeps: int | None = None,
                  checkpoint_every_seconds: float | None = 60.0, code: str = ""):
    """Value iteration of a stored MDP, checkpointed beside ``path`` and resumed after a kill.

    The checkpoint's fingerprint covers the MDP store's provenance, the parameters and
    ``code`` (the caller's hash of the library): any change starts afresh.
    """
    model = load_mdp(mdp_path)
    attrs = store.read_attrs(mdp_path)
    result, resumed_after, sweeps = resumable_value_iteration(
        model, path, fingerprint(mdp=attrs, theta=theta, max_sweeps=max_sweeps, order=order,
                                 code=code),
        theta, max_sweeps, order, checkpoint_every_sweeps, checkpoint_every_seconds, log)
    samap = StateActionMap(result.policy, model.n_actions)
    store.write_store(path, {
        "V": result.V, "policy": result.policy.astype(np.uint8),
        "residuals": result.residuals,
        "map_bytes": np.frombuffer(samap.tobytes(), dtype=np.uint8),
        "terminal": model.terminal,
    }, store.provenance(__name__, kind="value_iteration", task="puddle", n=attrs["n"],
                        grid=attrs["grid"],
                        n_states=model.n_states, n_actions=model.n_actions,
                        theta=theta, order=order, sweeps=result.sweeps,
                        seconds=round(result.seconds, 4), size_bits=samap.size_bits,
                        resumed_after_sweep=resumed_after,
                        transitions={k: attrs[k] for k in ("eta", "renormalise",
                                                           "reward_points_per_axis")}))
    sweeps.finish()
    log.info("converged after %d sweeps in %.2f s", result.sweeps, result.seconds)
    return result


def evaluate(vi_path, path, starts_per_axis: int, seed: int, max_steps: int) -> dict:
    attrs = store.read_attrs(vi_path)
    n = int(attrs["n"])
    policy = store.read_array(vi_path, "policy").astype(np.int64)
    ev = sim.evaluate(policy, n, sim.start_points(starts_per_axis), seed=seed, max_steps=max_steps)
    out = {"n": n, "N": n * n, "size_bits": int(attrs["size_bits"]), **ev.summary(),
           "seed": seed, "max_steps": max_steps, "sweeps": int(attrs["sweeps"])}
    Path(path).write_text(json.dumps(out, indent=1))
    log.info("n=%d: -J = %.3f +- %.3f, %d capped", n, out["minus_J_steps"],
             out["minus_J_stderr"], out["capped_runs"])
    return out


def size_efficiency_table(evaluation_paths, path) -> pd.DataFrame:
    """Fig. 2.13's numbers: one row per N."""
    rows = [json.loads(Path(p).read_text()) for p in evaluation_paths]
    df = pd.DataFrame(rows).sort_values("N")
    df["thesis_minus_J_steps"] = [THESIS_MINUS_J.get(n, np.nan) for n in df["n"]]
    cols = ["N", "size_bits", "minus_J_steps", "minus_J_stderr", "capped_runs",
            "thesis_minus_J_steps", "minus_J_steps_penalty_left", "minus_J_steps_outside_goal",
            "mean_steps", "n_runs", "starts_in_goal", "sweeps"]
    df = df[cols]
    df.to_csv(path, index=False, float_format="%.6g")
    return df


def bitstring(vi_path, path) -> str:
    """Fig. 2.12: the raw map, one grid row (sqrt N states) per line, state 0 first."""
    attrs = store.read_attrs(vi_path)
    n = int(attrs["n"])
    samap = StateActionMap.frombytes(store.read_array(vi_path, "map_bytes").tobytes(),
                                     n * n, int(attrs["n_actions"]))
    text = samap.to_bitstring(row_length=n)
    Path(path).write_text(text + "\n")
    return text


def load_solution(vi_path):
    """(n, V, policy, terminal) of a value-iteration store."""
    n = int(store.read_attrs(vi_path)["n"])
    return (n, store.read_array(vi_path, "V"), store.read_array(vi_path, "policy").astype(np.int64),
            store.read_array(vi_path, "terminal"))
