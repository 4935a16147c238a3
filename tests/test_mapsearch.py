"""vqmdp compress over every map kind (experiments.mapsearch) against the exhaustive search
on the 10 x 10 puddle world: every blocking, every candidate of every kind evaluated."""
from __future__ import annotations

import numpy as np
import pytest

from vqmdp import dp
from vqmdp.experiments import mapsearch as ms
from vqmdp.tasks import puddle

LEAVES = (2, 3, 5, 7, 10, 15, 20, 30, 50, 70)
N_C = (1, 2, 3, 4, 5, 6, 8, 10, 12, 16)


@pytest.fixture(scope="module")
def solved():
    model = puddle.build_model(10)
    res = dp.value_iteration(model, theta=1e-6)
    return model, res.V, res.policy.astype(np.int64), (10, 10)


def run(solved, full, **mode):
    mdp, V, policy, shape = solved
    return ms.search(mdp, V, policy, shape, full=full, n_codewords=N_C, leaf_counts=LEAVES,
                     **mode)


def per_kind(res):
    out = {k: v for k, v in res["runners_up"].items()}
    if res["chosen"] is not None:
        out[res["chosen"]["kind"]] = res["chosen"]
    return out


@pytest.mark.parametrize("loss", [0.05, 0.5])
def test_quality_mode_finds_the_smallest_of_its_candidates(solved, loss):
    fast, full = run(solved, False, max_loss=loss), run(solved, True, max_loss=loss)
    assert fast["chosen"]["minus_J"] <= fast["plain_minus_J"] + loss + 1e-9
    f, e = per_kind(fast), per_kind(full)
    assert set(f) == set(e) == set(ms.KINDS)                 # plain itself meets any loss
    # kinds whose candidates do not depend on the blockings: exactly the exhaustive answer
    for kind in ("plain", "cart", "kdtree", "kdtree_vi"):
        assert f[kind]["size_bits"] == e[kind]["size_bits"], kind
    # VQ kinds: the smallest the exhaustive search found among the fast search's blockings
    t = full["tried"]
    ok = t[t["minus_J"] <= full["threshold_minus_J"] + 1e-9]
    for kind in ("vq", "vq_vi", "dlvq"):
        searched = {r["params"] for _, r in fast["tried"][fast["tried"]["kind"] == kind].iterrows()}
        blockings = {p.split(" ")[0] for p in searched}
        mine = ok[(ok["kind"] == kind) & ok["params"].str.split(" ").str[0].isin(blockings)]
        assert f[kind]["size_bits"] == int(mine["size_bits"].min()), kind
        assert e[kind]["size_bits"] <= f[kind]["size_bits"]
    assert full["chosen"]["size_bits"] <= fast["chosen"]["size_bits"]
    assert fast["cost"]["evaluations"] < full["cost"]["evaluations"]


def test_target_return_is_a_bound_on_the_mean_return(solved):
    plain = run(solved, False, max_loss=0.0)["plain_minus_J"]
    res = run(solved, False, target_return=-(plain + 0.5))
    assert res["threshold_minus_J"] == pytest.approx(plain + 0.5)
    assert -res["chosen"]["minus_J"] >= -(plain + 0.5) - 1e-9
    assert res["chosen"]["size_bits"] < 200                 # smaller than the plain map


@pytest.mark.parametrize("budget", [100, 150])
def test_budget_mode_fits_and_is_near_the_exhaustive_best(solved, budget):
    fast, full = run(solved, False, budget=budget), run(solved, True, budget=budget)
    assert fast["chosen"]["size_bits"] <= budget
    assert full["chosen"]["minus_J"] <= fast["chosen"]["minus_J"]
    # measured: 0.7 % worse at 100 bit, 0.03 % at 150 (4 of 15 blockings searched, the 3 maps
    # of a kind that fit and lose least value evaluated)
    assert fast["chosen"]["minus_J"] <= 1.01 * full["chosen"]["minus_J"]


def test_a_mode_is_required_and_kinds_are_checked(solved):
    mdp, V, policy, shape = solved
    with pytest.raises(ValueError, match="exactly one"):
        ms.search(mdp, V, policy, shape)
    with pytest.raises(ValueError, match="unknown map kinds"):
        ms.search(mdp, V, policy, shape, budget=100, kinds=("vq", "octree"))


def _within_one_grid_step(fast, full, grid):
    """The fast pick's -J is no worse than the best the exhaustive search found among maps
    that fit with N_c at most one grid step below the N_c of its best map."""
    grid = sorted(grid)
    c = int(full["chosen"]["params"].split("N_c=")[1])
    lower = grid[max(0, grid.index(c) - 1)]
    t = full["tried"]
    n_c = t["params"].str.split("N_c=").str[1].astype(int)
    ok = t[(t["size_bits"] <= full["limit"]) & (n_c <= lower)]
    return fast["chosen"]["minus_J"] <= float(ok["minus_J"].min()) + 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("budget", [200, 300, 500])
def test_budget_mode_is_within_one_grid_step_of_the_full_search(tmp_path, budget):
    """On the 20 x 20 puddle world's VQ kinds, 8 blockings: the budget pick's -J is no worse
    than the exhaustive search's best among maps one N_c grid step below its best, at a tenth
    of its evaluations."""
    from vqmdp.experiments import puddle as P

    P.transitions(20, tmp_path / "mdp.zarr", 1e-7, True, 4)
    P.value_iterate(tmp_path / "mdp.zarr", tmp_path / "vi.zarr", 1e-6, 100000, "ascending")
    mdp, V, policy, shape, _ = ms.load_solved(tmp_path / "vi.zarr")
    kinds = ("vq", "vq_vi", "dlvq")
    fast = ms.search(mdp, V, policy, shape, budget=budget, kinds=kinds, top_blockings=8)
    full = ms.search(mdp, V, policy, shape, budget=budget, kinds=kinds, full=True)
    assert fast["chosen"]["size_bits"] <= budget
    assert _within_one_grid_step(fast, full, ms.DEFAULT_N_CODEWORDS)
    assert fast["cost"]["evaluations"] * 10 <= full["cost"]["evaluations"]


def test_partitioned_sizes_are_known_before_building(solved):
    """Eq. 4.14 from the slabs' Eq. 3.18 sizes equals the built map's size, so quality mode
    builds partitioned maps only as far as its scan goes."""
    mdp, V, policy, shape = solved
    cands = ms.Kinds(mdp, V, policy, shape, n_codewords=N_C, leaf_counts=LEAVES).partitioned()
    assert len(cands) > 10
    for c in cands:
        assert c.size_bits == c.build().size_bits, c.params
