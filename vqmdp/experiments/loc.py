"""Localisation (App. B, Sec. 6.1.3) and the going-to-ball trials under the thesis's protocol
(Sec. 6.2.6, Table 6.9), config to csv.

- ``build``: landmarks, camera, Eq. B.9's tables (tabulated anew, seconds) and filter settings
  from the ``localisation`` config section;
- ``errors``: the error of each filter variant standing still and walking at random, and the
  steps to re-find a kidnapped robot; the figure of particles and error over time;
- ``table6_9``: conditions I-III (and III's second start reading) under the ``protocol`` mode
  for each sensing reading, and the ``strict`` mode beside, for the uncompressed and the chosen
  VQ map, with 95 % Wilson intervals, at the thesis's 50 trials and at 1,000 (the first 50 of
  the 1,000 are the 50-trial row); Fig. 6.18's trajectories.
"""
from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np
from ..lazy import pandas as pd

from .. import store
from ..checkpoint import fingerprint, resumable_steps
from ..loc import mcl
from ..loc import model as lm
from ..loc.camera import Camera, Landmarks
from ..loc.runs import run_track
from ..sim import ball as sim
from ..sim import ball_protocol as bp
from ..sim.sensing import SensorNoise
from ..tasks.ball import DISPLACEMENTS
from ..tasks.ball_blockings import parse_blocking
from .ball import load_operator, load_policy
from .ball_vq import vq_map

log = logging.getLogger(__name__)

THESIS_STANDING = {"position_mm": 233.0, "theta_deg": 6.5}  # uniform MCL, Sec. 6.1.3
# Table 6.9: (uncompressed success, steps, VQ success, steps)
THESIS_TABLE6_9 = {"I": (1.00, 21.1, 1.00, 21.1), "II": (0.96, 30.0, 0.94, 29.2),
                   "III": (0.68, 28.5, 0.68, 27.2)}
CONDITIONS = (("I", "both_200mm"), ("II", "both_200mm"), ("III", "both_200mm"),
              ("III", "robot_at_wall"))


def build(cfg: dict, variant: str | None = None):
    """(model, landmarks, camera, settings) from the ``localisation`` section."""
    land = cfg["landmarks"]
    landmarks = Landmarks.from_config([tuple(p) for p in land["poles"]],
                                      [tuple(g) for g in land["goals"]], land["pole_width_mm"],
                                      land["goal_width_mm"])
    c = dict(cfg["camera"])
    c["pan_deg"] = tuple(c["pan_deg"])
    camera = Camera(**c)
    sm = cfg["sensor_model"]
    model = lm.tabulate(landmarks, camera, DISPLACEMENTS, sm["n_measurements"], sm["seed"],
                        sm["eps_max_deg"])
    settings = settings_for(cfg, variant or "uniform")
    return model, landmarks, camera, settings


def settings_for(cfg: dict, variant: str) -> mcl.FilterSettings:
    return mcl.FilterSettings(variant=variant, **cfg["filter"])


def wilson(k, n, z: float = 1.959964):
    """95 % Wilson score interval of a proportion k / n."""
    k, n = np.asarray(k, dtype=float), np.asarray(n, dtype=float)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


# ----------------------------------------------------------------------------- localisation
def _walk_actions(rng, n_steps, walking):
    if not walking:
        return -np.ones(n_steps, dtype=np.int64)
    return rng.integers(0, DISPLACEMENTS.shape[0], n_steps)


def errors(cfg: dict, errors_csv, kidnap_csv, figure_png) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Mean position and heading error standing and walking (random actions, walls blocking),
    from particles spread over the field, after ``burn_in`` steps; steps to re-find a kidnapped
    robot (within 300 mm and 20 deg in at least 80 % of the later steps)."""
    model, landmarks, camera, _ = build(cfg)
    e = cfg["errors"]
    rng = np.random.default_rng(e["seed"])
    poses = np.column_stack([rng.uniform(-1900, 1900, e["n_poses"]),
                             rng.uniform(-1150, 1150, e["n_poses"]),
                             rng.uniform(-180, 180, e["n_poses"])])
    rows, kid_rows, traces = [], [], {}
    for variant in cfg["variants"]:
        settings = settings_for(cfg, variant)
        for walking in (False, True):
            errs, ups, resets, seconds = [], 0, 0, 0.0
            for j, pose in enumerate(poses):
                acts = _walk_actions(np.random.default_rng(e["seed"] + j), e["n_steps"], walking)
                t0 = time.perf_counter()
                out = run_track(model, landmarks, camera, settings, pose, acts, DISPLACEMENTS,
                                true_noise=e["true_motion"], seed=e["seed"] + j)
                seconds += time.perf_counter() - t0
                errs.append(out["errors"][e["burn_in"]:])
                ups += int(out["counts"][:, 0].sum())
                resets += int(out["counts"][:, 1].sum())
            err = np.concatenate(errs)
            rows.append({"variant": variant, "motion": "walking" if walking else "standing",
                         "position_error_mm": err[:, 0].mean(),
                         "position_error_median_mm": np.median(err[:, 0]),
                         "theta_error_deg": err[:, 1].mean(), "updates": ups, "resets": resets,
                         "updates_per_s": ups / seconds,
                         "thesis_position_error_mm": THESIS_STANDING["position_mm"]
                         if variant == "uniform" and not walking else np.nan,
                         "thesis_theta_error_deg": THESIS_STANDING["theta_deg"]
                         if variant == "uniform" and not walking else np.nan})
            log.info("%s %s: %.0f mm, %.1f deg (%d updates, %.0f /s)", variant,
                     rows[-1]["motion"], err[:, 0].mean(), err[:, 1].mean(), ups, ups / seconds)
        k = cfg["kidnap"]
        for run in range(k["n_runs"]):
            r2 = np.random.default_rng(k["seed"] + run)
            start = (r2.uniform(-1900, 1900), r2.uniform(-1150, 1150), r2.uniform(-180, 180))
            target = (-start[0], -start[1], ((start[2] + 360.0) % 360.0) - 180.0)
            out = run_track(model, landmarks, camera, settings, start,
                            -np.ones(k["n_steps"], dtype=np.int64), DISPLACEMENTS,
                            true_noise=e["true_motion"], known_start=True,
                            kidnap_step=k["kidnap_step"], kidnap_pose=target,
                            seed=k["seed"] + run, snap_steps=[k["kidnap_step"] - 1,
                                                              k["kidnap_step"],
                                                              k["kidnap_step"] + 5])
            err = out["errors"][k["kidnap_step"]:]
            ok = (err[:, 0] < 300.0) & (err[:, 1] < 20.0)
            later = [ok[i:].mean() >= 0.8 for i in range(ok.size)]
            found = int(np.argmax(later)) if any(later) else -1
            obs = int(out["counts"][k["kidnap_step"]:k["kidnap_step"] + max(found, 0), 0].sum())
            kid_rows.append({"variant": variant, "run": run, "steps_to_refind": found,
                             "observations_to_refind": obs if found >= 0 else -1,
                             "kidnap_distance_mm": float(np.hypot(start[0] - target[0],
                                                                  start[1] - target[1]))})
            if run == 0:
                traces[variant] = out
    df = pd.DataFrame(rows)
    df.to_csv(errors_csv, index=False, float_format="%.6g")
    kd = pd.DataFrame(kid_rows)
    kd.to_csv(kidnap_csv, index=False, float_format="%.6g")
    from ..plots import loc as loc_plots

    loc_plots.particles_and_errors(traces, landmarks.positions, cfg["kidnap"]["kidnap_step"],
                                   figure_png)
    return df, kd


# ----------------------------------------------------------------------------- Table 6.9
def _maps(tables_path, vi_path, chosen_path, n_parts, vq_choice="chosen"):
    """The uncompressed map and the VQ map: ``chosen.json``'s (``vq_choice`` "chosen") or the
    one a {blocking, n_codewords} names (the thesis's: w1-1-3-9-15, N_c = 8)."""
    grid, op = load_operator(tables_path, vi_path)  # under the map's off-field reading
    _, policy = load_policy(vi_path)
    if vq_choice == "chosen":
        ch = json.loads(Path(chosen_path).read_text())
    else:
        ch = {"blocking": vq_choice["blocking"], "n_codewords": vq_choice["n_codewords"]}
    vq = vq_map(tables_path, vi_path, parse_blocking(ch["blocking"]), ch["n_codewords"], n_parts)
    return grid, op.terminal, {"uncompressed": policy, "vq": vq.to_policy()}, ch


def _rows(tr_success, tr_steps, reasons, n_list, base):
    out = []
    for n in n_list:
        s, st = tr_success[:n], tr_steps[:n]
        lo, hi = wilson(s.sum(), n)
        row = dict(base, n_trials=n, success_rate=s.mean(), ci_low=float(lo), ci_high=float(hi),
                   mean_steps=float(st[s].mean()) if s.any() else np.nan)
        if reasons is not None:
            for k, name in enumerate(bp.REASONS):
                row[f"n_{name}"] = int((reasons[:n] == k).sum())
        out.append(row)
    return out


def table6_9(cfg: dict, tables_path, vi_path, chosen_path, n_parts: int, csv_path,
             fig_png, code: str = "") -> pd.DataFrame:
    """``chosen_path`` is read when ``protocol.vq_map`` is "chosen" (None otherwise).

    Each (condition, map, reading)'s rows are saved as they are done (a localiser's 1,000
    trials take up to a minute), so a rerun after a kill runs only the readings still
    missing; a checkpoint of other inputs, settings or ``code`` is discarded."""
    p = cfg["protocol"]
    grid, terminal, maps, chosen = _maps(tables_path, vi_path, chosen_path, n_parts,
                                         p["vq_map"])
    n_list = sorted(p["n_trials"])
    n_max = n_list[-1]
    proto = bp.Protocol(p["contact_ahead_mm"], p["contact_half_width_mm"],
                        p["ball_visible_phi_deg"], tuple(p["true_motion"]), p["burn_in"])
    model, landmarks, camera, _ = build(cfg)
    keys = [[k, name, j] for k in range(len(CONDITIONS)) for name in maps
            for j in range(len(p["readings"]))]
    starts_of = {}

    def compute(key):
        k, name, j = key
        cond, reading = CONDITIONS[k]
        if k not in starts_of:
            starts_of.clear()
            starts_of[k] = sim.condition_starts(cond, n_max, p["seed"] + k, reading)
        starts, pol, r = starts_of[k], maps[name], p["readings"][j]
        t = THESIS_TABLE6_9[cond]
        thesis = {"thesis_success_rate": t[0] if name == "uncompressed" else t[2],
                  "thesis_mean_steps": t[1] if name == "uncompressed" else t[3]}
        noise = SensorNoise(p["position_mm"], p["theta_deg"], r["ball_rel"], p["ball_phi_deg"])
        base = {"condition": cond, "start_reading": reading, "map": name,
                "mode": r["mode"], "pose": r["pose"],
                "persistence": r.get("persistence", 0.0), "ball_error": r["ball_error"],
                "ball_rel": r["ball_rel"], **thesis}
        t0 = time.perf_counter()
        if r["mode"] == "strict":
            tr = sim.run(pol, grid, starts, p["max_steps"], noise=noise,
                         seed=p["seed"] + k, terminal=terminal)
            rows = _rows(tr.success, tr.steps, None, n_list, base)
        else:
            loc = None
            if r["pose"] == "mcl":
                loc = (model, landmarks, camera, settings_for(cfg, r["variant"]))
                base["pose"] = f"mcl_{r['variant']}"
            tr = bp.run(pol, grid, starts, p["max_steps"], noise,
                        r.get("persistence", 0.0), r["ball_error"], loc, proto,
                        seed=p["seed"] + k, terminal=terminal)
            rows = _rows(tr.success, tr.steps, tr.reason, n_list, base)
        log.info("%s %s %s %s: %.3f (%.1f s)", cond, reading, name, base["pose"],
                 rows[-1]["success_rate"], time.perf_counter() - t0)
        return {"rows": rows}, {}

    fp = fingerprint(cfg=cfg, tables=store.read_attrs(tables_path),
                     vi=store.read_attrs(vi_path), chosen=chosen, n_parts=n_parts, code=code)
    done, _, ckpt = resumable_steps(csv_path, fp, keys, compute)
    df = pd.DataFrame([row for d in done for row in d["rows"]])
    df["vq_blocking"], df["vq_n_codewords"] = chosen["blocking"], chosen["n_codewords"]
    df["vq_source"] = "chosen.json" if p["vq_map"] == "chosen" else "config"
    df.to_csv(csv_path, index=False, float_format="%.6g")
    _fig6_18(grid, terminal, maps, p, proto, fig_png)
    ckpt.clear()
    return df


def _fig6_18(grid, terminal, maps, p, proto, fig_png, n_each: int = 3):
    """Fig. 6.18: trajectories of the VQ map (and of the uncompressed map, from the same
    starts) in each condition, protocol mode with exact sensing (the thesis shows "ideal
    trajectories")."""
    from ..plots import loc as loc_plots

    panels = []
    exact = SensorNoise(0.0, 0.0, 0.0, 0.0)
    for name in ("vq", "uncompressed"):
        for k, (cond, reading) in enumerate(CONDITIONS):
            starts = sim.condition_starts(cond, n_each, p["seed"] + 100 + k, reading)
            tr, traj = bp.run(maps[name], grid, starts, p["max_steps"], exact, protocol=proto,
                              seed=p["seed"] + k, terminal=terminal, record=True)
            panels.append((f"{'VQ map' if name == 'vq' else 'uncompressed'}, condition {cond}"
                           + (" (robot at the wall)" if reading == "robot_at_wall" else ""),
                           starts, traj, tr.success))
    loc_plots.fig6_18(panels, fig_png)
