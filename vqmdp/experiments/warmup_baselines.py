"""Compile the baselines' numba kernels once, before their parallel jobs start (as ``warmup``).

Kept apart from ``warmup`` so that the maps' own jobs do not depend on this code.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .. import dp
from ..tasks import puddle
def compile_baseline_kernels(path=None) -> float:
    """The kernels of the baselines and peers (value-function agents, tile layers, trees)."""
    from ..baselines import interpolation, peers, tilecoding, tree, valuefn

    t0 = time.perf_counter()
    model = puddle.build_model(10, reward_points_per_axis=2)
    result = dp.value_iteration(model, theta=1e-3)
    start = np.array([[0.5, 0.5]])
    for value in (valuefn.table(result.V, 10, 8), interpolation.interpolated(result.V, 10, 8)):
        valuefn.ValueFunctionPolicy(value, 2).evaluate(start, max_steps=5)
    tiles = tilecoding.tile_coding(2, shifts=((0.0, 0.0), (0.4, 0.4)), theta=1e-2,
                                   reward_points_per_axis=2)
    valuefn.ValueFunctionPolicy(tiles.value_function(8), 2).evaluate(start, max_steps=5)
    d = np.random.default_rng(0).random((100, 4))
    t = tree.build_tree(d, 20).tree
    t.to_policy(t.exact_resolution)
    t.leaf_areas()
    peers.LearnedTreePolicy([0], [5], [[0, 1]], 10, 4).to_policy()
    seconds = time.perf_counter() - t0
    if path is not None:
        Path(path).write_text(f"baseline kernels compiled or loaded in {seconds:.1f} s\n")
    return seconds
