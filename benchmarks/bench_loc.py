"""Filter updates per second with 1,000 particles on one core (issue: at least 10^4).

Rates per wall-clock second and per CPU second of the process. One update = one observation (Eq. B.3 with the variant's resetting); the prediction (Eq. B.2)
runs once a step, before the step's observations, and is timed apart and also as one update
each (the worst case: one observation a step). The robot stands at random poses with the
calibrated camera of config.yaml, the filter converged first. Prints a table and writes
results/bench/loc.md.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_loc.py [--updates 20000]
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
import yaml

from vqmdp.experiments.loc import build, settings_for
from vqmdp.loc import mcl
from vqmdp.loc.camera import observe_frame

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--updates", type=int, default=20_000)
    args = ap.parse_args()
    cfg = yaml.safe_load((ROOT / "config.yaml").read_text())["localisation"]
    model, landmarks, camera, _ = build(cfg)
    rng = np.random.default_rng(0)
    ids, hs, phis = np.empty(8, dtype=np.int64), np.empty(8), np.empty(8)
    rows = []
    for variant in cfg["variants"]:
        settings = settings_for(cfg, variant)
        pose = (rng.uniform(-1500, 1500), rng.uniform(-900, 900), rng.uniform(-180, 180))
        f = mcl.ParticleFilter(model, landmarks, settings, seed=1, start=pose)
        obs = []
        frame = 0
        while len(obs) < 2000:
            n = observe_frame(*pose, camera.pans[frame % camera.pans.size], landmarks.positions,
                              landmarks.widths, camera.params(), ids, hs, phis)
            obs += [(ids[j], hs[j], phis[j]) for j in range(n)]
            frame += 1
        for k, h, p in obs[:50]:  # compiled and converged
            f.predict(0.0, 50.0, 0.0)
            f.correct(k, h, p)
        t0, c0 = time.perf_counter(), time.process_time()
        for i in range(args.updates):
            k, h, p = obs[i % len(obs)]
            f.correct(k, h, p)
        t_correct = (time.perf_counter() - t0) / args.updates
        c_correct = (time.process_time() - c0) / args.updates
        t0, c0 = time.perf_counter(), time.process_time()
        for i in range(args.updates):
            f.predict(0.0, 50.0, 0.0)
        t_predict = (time.perf_counter() - t0) / args.updates
        c_predict = (time.process_time() - c0) / args.updates
        rows.append((variant, 1 / t_correct, 1 / t_predict, 1 / (t_correct + t_predict),
                     1 / c_correct, 1 / c_predict, 1 / (c_correct + c_predict)))
    load = os.getloadavg()[0]
    lines = [f"# Localisation: filter updates per second, {settings.n_particles} particles, one "
             f"core (load average {load:.1f} on {os.cpu_count()} cores)", "",
             "Per second of wall time, and per second of this process's CPU time (what one "
             "free core would give when the machine is shared).", "",
             "| variant | observation updates/s | predictions/s | predict + observe /s "
             "| per CPU s: observation | prediction | predict + observe |",
             "|---|---|---|---|---|---|---|"]
    lines += ["| " + " | ".join([r[0]] + [f"{v:,.0f}" for v in r[1:]]) + " |" for r in rows]
    text = "\n".join(lines) + "\n"
    print(text)
    out = ROOT / "results" / "bench"
    out.mkdir(parents=True, exist_ok=True)
    (out / "loc.md").write_text(text)


if __name__ == "__main__":
    main()
