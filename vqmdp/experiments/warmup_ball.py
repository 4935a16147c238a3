"""Compile the going-to-ball kernels once, before the parallel compress jobs start (as
``warmup``): one compress job's whole chain, on the coarse grid in a scratch folder, so every
kernel a job calls is in numba's cache when the 135 jobs start two at a time."""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

from ..tasks.ball import GRIDS
from ..tasks.ball_blockings import blockings


def compile_ball_kernels(path=None) -> float:
    from . import ball, ball_vq

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        tables, vi = tmp / "tables.zarr", tmp / "vi.zarr"
        ball.build_tables("coarse", tables, tmp / "robot.csv", tmp / "ball.csv",
                          robot_samples=500, ball_samples=200, cutoff=0.01, seed=0)
        ball.value_iterate(tables, vi, "zero", max_sweeps=3000)
        widths = blockings(GRIDS["coarse"], 3, 20, 200)[0]
        ball_vq.compress_blocking(tables, vi, widths, tmp / "maps.csv", tmp / "labels.npz",
                                  n_parts=3, n_trials=20, max_steps=20, seed=0,
                                  start_distribution="cells", stops=(1, 2))
    seconds = time.perf_counter() - t0
    if path is not None:
        Path(path).write_text(f"ball kernels compiled or loaded in {seconds:.1f} s\n")
    return seconds
