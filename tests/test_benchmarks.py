"""The parts of benchmarks/bench_dp.py that need none of its peers (QuantEcon, pymdptoolbox):
the synthetic MDPs it solves, the discounted problem as an undiscounted one, the previous CSR
kernel it times against ours, and the shared sweep timer."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from common import timed_sweeps  # noqa: E402
from dpbench.mdps import discounted_as_terminal, synthetic_mdp  # noqa: E402
from dpbench.ours import run_previous_csr  # noqa: E402

from vqmdp import dp  # noqa: E402

N, M, K = 600, 3, 5


def test_synthetic_rows_are_distributions_and_the_window_changes_only_the_successors():
    full = synthetic_mdp(N, M, K, 0.1, seed=3)
    window = synthetic_mdp(N, M, K, 0.1, seed=3, window=60)
    for mdp in (full, window):
        counts = np.diff(mdp.indptr).reshape(N, M)
        assert (counts[mdp.terminal] == 0).all() and (counts[~mdp.terminal] == K).all()
        rows = mdp.succ.reshape(-1, K)
        assert (np.diff(rows, axis=1) > 0).all()  # sorted and distinct
        np.testing.assert_allclose(mdp.prob.reshape(-1, K).sum(axis=1), 1.0)
    assert full.terminal.sum() == 60
    live = np.repeat(np.flatnonzero(~window.terminal), M)
    rows = window.succ.reshape(-1, K)
    first = np.clip(live - 30, 0, N - 60)
    assert (rows >= first[:, None]).all() and (rows < first[:, None] + 60).all()
    assert not np.array_equal(full.succ, window.succ)
    for name in ("prob", "reward", "terminal", "indptr"):
        np.testing.assert_array_equal(getattr(full, name), getattr(window, name))


def test_discounted_as_terminal_solves_the_discounted_problem():
    mdp = synthetic_mdp(N, M, K, 0.1, seed=4)
    beta = 0.9
    V = dp.value_iteration(discounted_as_terminal(mdp, beta), theta=1e-12).V[:N]
    # the discounted Bellman fixed point, by dense Jacobi sweeps
    P = np.zeros((N * M, N))
    rows = np.repeat(np.arange(N * M), np.diff(mdp.indptr))
    np.add.at(P, (rows, mdp.succ), mdp.prob)
    R = mdp.reward.ravel()
    W = np.zeros(N)
    for _ in range(2000):
        W_new = np.where(mdp.terminal, 0.0, (R + beta * P @ W).reshape(N, M).max(axis=1))
        if np.abs(W_new - W).max() < 1e-13:
            break
        W = W_new
    np.testing.assert_allclose(V, W, atol=1e-9)


@pytest.mark.parametrize("window", [None, 40])
def test_previous_csr_kernel_gives_ours_bit_for_bit(window):
    mdp = synthetic_mdp(N, M, K, 0.1, seed=5, window=window)
    ours = dp.value_iteration(mdp, theta=1e-10)
    previous = run_previous_csr(mdp, 1e-10, 100_000)
    assert previous.sweeps == ours.sweeps
    np.testing.assert_array_equal(previous.V, ours.V)
    assert len(previous.sweep_seconds) == previous.sweeps - 1  # the first sweep left out


def test_timed_sweeps_stops_at_theta_or_the_cap():
    deltas = iter([4.0, 2.0, 1.0, 0.5, 0.25])
    assert len(timed_sweeps(lambda: next(deltas), 0.75, 10)) == 4
    assert len(timed_sweeps(lambda: 1.0, 0.5, 3)) == 3
