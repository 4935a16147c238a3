"""Compile every numba kernel once, before parallel jobs start.

numba's on-disk cache can race when several jobs compile the same function at once; the
workflow runs this first so that later jobs only load compiled code.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .. import dp
from ..checkpoint import count_and_copy
from ..sim import puddle as sim
from ..tasks import puddle
from ..vq.lloyd import lloyd
from ..vq.pnn import pnn, pnn_bruteforce


def compile_bytecode() -> int:
    """Write the package's bytecode once, where its folder is writable. A machine that sets
    PYTHONDONTWRITEBYTECODE (as this project's does) otherwise compiles every module again in
    each job's process (about 0.3 s a job); Python still reads bytecode written here. Returns
    how many modules had none, or -1 when the folder is not writable."""
    import compileall
    import importlib.util
    import os
    package = Path(__file__).resolve().parent.parent
    if not os.access(package, os.W_OK):
        return -1
    missing = sum(1 for f in package.rglob("*.py")
                  if not Path(importlib.util.cache_from_source(str(f))).is_file())
    compileall.compile_dir(str(package), quiet=1)
    return missing


def compile_kernels(path=None) -> float:
    t0 = time.perf_counter()
    compile_bytecode()
    model = puddle.build_model(10, reward_points_per_axis=2)
    sparse = model.to_sparse()
    for mdp in (model, sparse):
        result = dp.value_iteration(mdp, theta=1e-3)
        dp.policy_evaluation(mdp, result.policy, theta=1e-3)
        dp.q_values(mdp, result.V)
    count_and_copy(result.V, np.zeros_like(result.V))   # the sweep log's change count
    sim.evaluate(result.policy, 10, np.array([[0.5, 0.5]]), max_steps=5)
    sim.visit_counts(result.policy, 10, np.array([[0.5, 0.5]]), max_steps=5)
    table = np.random.default_rng(0).random((6, 3, 4))
    for clustering in (pnn(table, [2]), pnn_bruteforce(table, [2])):
        lloyd(table, clustering[2].codebook)
    seconds = time.perf_counter() - t0
    if path is not None:
        Path(path).write_text(f"numba kernels compiled or loaded in {seconds:.1f} s\n")
    return seconds
