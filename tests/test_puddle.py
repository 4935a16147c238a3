"""vqmdp.tasks.puddle: Eq. 2.14, 2.17 / A.3, 2.18, the goal, and the wall rule of App. A.2."""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy import integrate, stats

from conftest import dense_row, ref_kernels, ref_penalty, ref_row, ref_wall_share
from vqmdp.tasks import puddle

SIGMA = puddle.SIGMA

# ----------------------------------------------------------------------------- constants
def test_actions_and_controls():
    # Fig. 2.12's codes: a_left 00, a_right 01, a_down 10, a_up 11; controls are (dx, dy)
    assert puddle.ACTIONS == ("left", "right", "down", "up")
    assert_allclose(puddle.CONTROLS, [[-0.05, 0], [0.05, 0], [0, -0.05], [0, 0.05]])


# ----------------------------------------------------------------------------- reward (Eq. 2.14, 2.18)
@pytest.mark.parametrize("x, y, expected", [
    (0.45, 0.6, 40.0),          # on L1
    (0.45, 0.35, 20.0),         # 0.05 below L1's lower end
    (0.45, 0.3, 0.0),           # 0.1 below: the puddle's edge
    (0.30, 0.80, 20.0),         # 0.05 above L2
    (0.05, 0.75, 20.0),         # 0.05 left of L2's end
    (0.45 + 0.03, 0.75 + 0.04, 400 * (0.1 - 0.03)),  # nearer L1 (0.03) than L2 (0.04)
    (0.9, 0.9, 0.0),
])
def test_puddle_penalty_hand_values(x, y, expected):
    assert puddle.puddle_penalty(x, y, 0.1, 400.0) == pytest.approx(expected, abs=1e-9)


def test_puddle_penalty_matches_reference():
    rng = np.random.default_rng(3)
    pts = rng.random((2000, 2))
    got = np.array([puddle.puddle_penalty(x, y, 0.1, 400.0) for x, y in pts])
    assert_allclose(got, ref_penalty(pts[:, 0], pts[:, 1]), atol=1e-10)
    assert (got > 0).mean() > 0.1  # the sample does hit the puddle


@pytest.mark.parametrize("radius", [0.1, 0.03, 0.25])
def test_puddle_penalty_shortcut_is_exact(radius):
    """Far from the segments' bounding box the penalty is 0.0 without the distances: the same
    bits as the distance formula, also just inside and outside the box's reach."""
    rng = np.random.default_rng(4)
    offsets = np.array([-1e-7, -1e-12, 0.0, 1e-12, 1e-7])
    near_x = np.concatenate([e + offsets for e in (0.1 - radius, 0.45 + radius)])
    near_y = np.concatenate([e + offsets for e in (0.4 - radius, 0.8 + radius)])
    free = rng.random(40)
    pts = np.concatenate([rng.random((3000, 2)) * 1.2 - 0.1,
                          np.stack(np.meshgrid(near_x, free), -1).reshape(-1, 2),
                          np.stack(np.meshgrid(free, near_y), -1).reshape(-1, 2)])
    for x, y in pts:
        d = min(puddle._segment_distance(x, y, 0.45, 0.4, 0.45, 0.8),
                puddle._segment_distance(x, y, 0.1, 0.75, 0.45, 0.75))
        assert puddle.puddle_penalty(x, y, radius, 400.0) == 400.0 * max(radius - d, 0.0)


@pytest.mark.parametrize("n, k", [(10, 1), (10, 4), (20, 3)])
def test_cell_penalties_are_reticular_means(n, k):
    got = puddle.cell_penalties(n, k)
    iy, ix = np.divmod(np.arange(n * n), n)
    off = (np.arange(k) + 0.5) / k
    ys = (iy[:, None, None] + off[None, :, None]) / n
    xs = (ix[:, None, None] + off[None, None, :]) / n
    ys, xs = np.broadcast_arrays(ys, xs)
    assert_allclose(got, ref_penalty(xs, ys).mean(axis=(1, 2)), atol=1e-10)


def test_reward_is_eq_2_18(model10):
    expected = -1.0 - puddle.cell_penalties(10, 10)
    assert_allclose(model10.reward, np.repeat(expected[:, None], 4, axis=1))
    # the cell holding (0.45, 0.6) (on L1) pays a large penalty; the goal corner none
    assert model10.reward[6 * 10 + 4].max() < -20
    assert model10.reward[0, 0] == -1.0


# ----------------------------------------------------------------------------- goal
def test_final_states_brute_force():
    for n in range(1, 120):
        first = -(-9 * n // 10)           # ceil(0.9 n) in integers: cell i lies in (0.9, 1)
        inside = np.arange(n) >= first    # iff i / n >= 0.9
        assert_array_equal(puddle.final_states(n), np.outer(inside, inside).ravel(), err_msg=f"n={n}")
    assert not puddle.final_states(9).any()
    assert puddle.final_states(10).sum() == 1 and puddle.final_states(10)[99]
    assert puddle.final_states(20).sum() == 4


# ----------------------------------------------------------------------------- 1-D kernel vs quad
def _quad_axis_prob(n, shift, d, sigma=SIGMA):
    """n * int_0^w P(d w <= x + shift + e < (d+1) w) dx, e ~ N(0, sigma^2)."""
    w = 1.0 / n
    f = lambda x: (stats.norm.cdf(((d + 1) * w - x - shift) / sigma)  # noqa: E731
                   - stats.norm.cdf((d * w - x - shift) / sigma))
    kinks = [p for p in ((d + 1) * w - shift, d * w - shift) if 0 < p < w]
    val, _ = integrate.quad(f, 0.0, w, points=kinks or None, epsabs=1e-15, epsrel=1e-12,
                            limit=200)
    return n * val


@pytest.mark.parametrize("n", [10, 20, 37])
@pytest.mark.parametrize("shift", [0.05, -0.05, 0.0, 0.013])
def test_axis_kernel_matches_quad(n, shift):
    eta = 1e-7
    off, w, dropped = puddle.axis_kernel(n, shift, SIGMA, eta)
    ref = np.array([_quad_axis_prob(n, shift, off + j) for j in range(w.size)])
    assert_allclose(w, ref, rtol=1e-9, atol=1e-15)
    assert np.all(w >= eta)
    # the neighbours just outside the kept run are below the cut-off
    assert _quad_axis_prob(n, shift, off - 1) < eta
    assert _quad_axis_prob(n, shift, off + w.size) < eta
    assert dropped == pytest.approx(1.0 - w.sum(), abs=1e-15)
    assert 0.0 <= dropped < 1e-6


def test_axis_kernel_hand_value():
    # n = 10, no shift: P(stay) = 1 - 2 * (sigma/w) * G(-w/sigma) ... computed from the CDF
    # antiderivative: leaving a cell of width w from a uniform start has probability
    # 2 * sigma / w * (phi(0) - phi(h) - h * Phi(-h)) with h = w / sigma = 10.
    off, w, _ = puddle.axis_kernel(10, 0.0, SIGMA, 1e-12)
    h = 10.0
    leave_one_side = (SIGMA / 0.1) * (stats.norm.pdf(0) - stats.norm.pdf(h) - h * stats.norm.cdf(-h))
    assert off == -1 and w.size == 3
    assert_allclose(w, [leave_one_side, 1 - 2 * leave_one_side, leave_one_side], rtol=1e-12)
    assert_allclose(leave_one_side, 0.0398942280401433, rtol=1e-12)  # sigma/(w sqrt(2 pi))


def test_axis_kernel_eta_cuts_everything():
    with pytest.raises(ValueError, match="eta"):
        puddle.axis_kernel(10, 0.0, SIGMA, 0.99)


# ----------------------------------------------------------------------------- rows: sums and dropped
@pytest.mark.parametrize("n", [10, 20])
def test_row_sums_unnormalised_equal_one_minus_dropped(n):
    mdp = puddle.build_mdp(n, renormalise=False)
    free = ~mdp.terminal
    sums = mdp.row_sums()
    assert_allclose(sums[free], 1.0 - mdp.dropped[free], rtol=0, atol=1e-12)
    # dropped is per axis: 1 - (1 - dx)(1 - dy) from the 1-D kernels' cut-off mass
    for a, (ux, uy) in enumerate(puddle.CONTROLS):
        _, _, dx = puddle.axis_kernel(n, ux, SIGMA, 1e-7)
        _, _, dy = puddle.axis_kernel(n, uy, SIGMA, 1e-7)
        assert_allclose(mdp.dropped[:, a], 1 - (1 - dx) * (1 - dy), rtol=1e-9, atol=1e-18)
    assert np.all(mdp.dropped > 0) and np.all(mdp.dropped < 1e-6)
    # final states are absorbing: their rows are empty
    assert np.all(sums[mdp.terminal] == 0)


@pytest.mark.parametrize("n", [10, 20])
def test_row_sums_renormalised_are_one(n):
    mdp = puddle.build_mdp(n)
    assert_allclose(mdp.row_sums()[~mdp.terminal], 1.0, rtol=0, atol=1e-12)
    mdp.check_stochastic(atol=1e-12)
    # the mass removed before renormalising is still reported
    assert_allclose(mdp.dropped, puddle.build_mdp(n, renormalise=False).dropped)
    assert np.all(mdp.dropped > 0)


# ----------------------------------------------------------------------------- Eq. 2.17 / A.3
def _interior_row_closed_form(n, iy, ix, a):
    """Eq. A.3: the 2-D integral factors into the 1-D integrals along x and y."""
    ux, uy = puddle.CONTROLS[a]
    row = np.zeros(n * n)
    for dy in range(-3, 4):
        py = _quad_axis_prob(n, uy, dy)
        for dx in range(-3, 4):
            row[(iy + dy) * n + ix + dx] = py * _quad_axis_prob(n, ux, dx)
    return row


@pytest.mark.parametrize("s, a", [(5 * 20 + 7, 0), (12 * 20 + 4, 1), (9 * 20 + 9, 2), (4 * 20 + 15, 3)])
def test_interior_rows_match_eq_a3(s, a):
    n = 20
    mdp = puddle.build_mdp(n, renormalise=False)
    got = dense_row(mdp, s, a)
    ref = _interior_row_closed_form(n, *divmod(s, n), a)
    ref[ref < 1e-14] = 0.0   # the cut-off removes these
    kept = got > 0
    assert_allclose(got[kept], ref[kept], rtol=1e-9)
    assert ref[~kept].sum() < 1e-6


def test_interior_rows_match_monte_carlo():
    """Sample x uniform in s, x' = x + u + N(0, 0.01^2 I) (Eq. 2.13), count x' in s'."""
    n, K = 20, 200_000
    mdp = puddle.build_mdp(n, renormalise=False)
    rng = np.random.default_rng(2017)
    pairs = [(int(rng.integers(3, 17)) * n + int(rng.integers(3, 17)), int(rng.integers(0, 4)))
             for _ in range(6)] + [(8 * n + 8, a) for a in range(4)]
    checked = 0
    for s, a in pairs:
        iy, ix = divmod(s, n)
        x = (ix + rng.random(K)) / n + puddle.CONTROLS[a, 0] + SIGMA * rng.standard_normal(K)
        y = (iy + rng.random(K)) / n + puddle.CONTROLS[a, 1] + SIGMA * rng.standard_normal(K)
        jx, jy = np.floor(x * n).astype(int), np.floor(y * n).astype(int)
        assert jx.min() >= 0 and jy.min() >= 0 and jx.max() < n and jy.max() < n  # interior
        freq = np.bincount(jy * n + jx, minlength=n * n) / K
        p = dense_row(mdp, s, a)
        se = np.sqrt(np.maximum(p * (1 - p), 1e-12) / K)
        big = p > 1e-3
        assert np.all(np.abs(freq[big] - p[big]) < 4.5 * se[big]), (s, a)
        checked += big.sum()
        # nothing lands where the model has no successor (cut-off mass ~ 2e-8)
        assert freq[p == 0].sum() <= 3.0 / K
    assert checked >= 30


# ----------------------------------------------------------------------------- wall rule (App. A.2)
@pytest.mark.parametrize("args, expected", [
    # n=10, (iy=5, ix=9) -> (6, 10): the line between centres meets x = 1 at y = 0.6; the
    # segment [0.55, 0.65] is split evenly between cells (5, 9) and (6, 9)
    ((10, 5, 9, 6, 10), [(59, 0.5), (69, 0.5)]),
    # (0, 3) -> (-2, 4): meets y = 0 at x = 0.35 + 0.025 = 0.375; [0.325, 0.425] splits at
    # x = 0.4: 0.75 to (0, 3), 0.25 to (0, 4)
    ((10, 0, 3, -2, 4), [(3, 0.75), (4, 0.25)]),
    # (3, 0) -> (2, -2): meets x = 0 at y = 0.35 - 0.025 = 0.325; [0.275, 0.375] splits at
    # y = 0.3: 0.25 to (2, 0), 0.75 to (3, 0)
    ((10, 3, 0, 2, -2), [(20, 0.25), (30, 0.75)]),
    # corner: (0, 0) -> (-1, -2) meets x = 0 first (t = 1/4 vs 1/2) at y = 0.025; the segment
    # [-0.025, 0.075] has both ends nearest cell 0
    ((10, 0, 0, -1, -2), [(0, 1.0)]),
    # straight through the corner (0, 0) -> (-1, -1): all to the corner cell
    ((10, 0, 0, -1, -1), [(0, 1.0)]),
    # straight out of the top: (9, 4) -> (10, 4) meets y = 1 at x = 0.45; [0.4, 0.5] is cell 4
    ((10, 9, 4, 10, 4), [(94, 1.0)]),
    # n = 20, (19, 10) -> (21, 13): dy = 0.1, dx = 0.15, meets y = 1 at t = 0.25,
    # x = 0.525 + 0.0375 = 0.5625; [0.5375, 0.5875] splits at 0.55: 0.25 / 0.75
    ((20, 19, 10, 21, 13), [(19 * 20 + 10, 0.25), (19 * 20 + 11, 0.75)]),
])
def test_wall_share_hand_cases(args, expected):
    c1, p1, c2, p2 = puddle.wall_share(*args)
    got = {}
    for c, p in ((c1, p1), (c2, p2)):
        if p > 1e-12:
            got[c] = got.get(c, 0.0) + p
    assert sorted(got) == sorted(c for c, _ in expected)
    for c, p in expected:
        assert got[c] == pytest.approx(p, abs=1e-12)
    assert p1 + p2 == pytest.approx(1.0, abs=1e-12)
    # the reference implementation (brute-force nearest states) agrees
    ref = {c: p for c, p in ref_wall_share(*args) if p > 1e-12}
    assert sorted(ref) == sorted(got)
    for c in ref:
        assert ref[c] == pytest.approx(got[c], abs=1e-12)


EDGE_CASES = [
    # n = 100, straight out of the bottom from (0, 1): meets y = 0 at x = 0.015, the segment
    # [0.01, 0.02] is exactly cell (0, 1)
    ((100, 0, 1, -5, 1), 1),
    # n = 100, straight out of the left wall from (7, 0): y = 0.075, [0.07, 0.08] is (7, 0)
    ((100, 7, 0, 7, -3), 700),
    # n = 20, (0, 2) -> (-1, 0): meets y = 0 at x = 0.125 - 0.05 = 0.075; [0.05, 0.1] is (0, 1)
    ((20, 0, 2, -1, 0), 1),
]


def _shares(pairs):
    got = {}
    for c, p in pairs:
        if p > 1e-12:
            got[int(c)] = got.get(int(c), 0.0) + float(p)
    return got


@pytest.mark.parametrize("args, cell", EDGE_CASES)
def test_reference_wall_share_segment_on_cell_edges(args, cell):
    assert _shares(ref_wall_share(*args)) == {cell: pytest.approx(1.0, abs=1e-12)}


@pytest.mark.parametrize("args, cell", EDGE_CASES)
def test_wall_share_segment_on_cell_edges(args, cell):
    c1, p1, c2, p2 = puddle.wall_share(*args)
    assert _shares([(c1, p1), (c2, p2)]) == {cell: pytest.approx(1.0, abs=1e-12)}


def _ring(n):
    iy, ix = np.divmod(np.arange(n * n), n)
    return (iy == 0) | (iy == n - 1) | (ix == 0) | (ix == n - 1)


@pytest.mark.parametrize("n", [10, 20])
def test_boundary_mass_only_on_wall_cells(n):
    model = puddle.build_model(n)
    assert model.boundary_succ.size > 0
    assert np.all(_ring(n)[model.boundary_succ])
    assert np.all(model.boundary_prob > 0)
    # no boundary rows for final states or for cells whose kernel stays inside
    rows = np.repeat(np.arange(n * n * 4), np.diff(model.boundary_indptr))
    s = rows // 4
    assert not model.terminal[s].any()
    iy, ix = np.divmod(s, n)
    assert np.all(np.minimum.reduce([iy, ix, n - 1 - iy, n - 1 - ix]) <= 2)


@pytest.mark.parametrize("n, renormalise", [
    (10, True), (10, False),
    (20, True), (40, True),
])
def test_wall_rows_match_reference_wall_rule(n, renormalise):
    """Every row whose kernel leaves the world equals the kernel product with A.2 applied."""
    mdp = puddle.build_mdp(n, renormalise=renormalise)
    kernels = ref_kernels(n, renormalise=renormalise)
    iy, ix = np.divmod(np.arange(n * n), n)
    near = (np.minimum.reduce([iy, ix, n - 1 - iy, n - 1 - ix]) <= 1) & ~mdp.terminal
    count = 0
    for s in np.flatnonzero(near):
        for a in range(4):
            ref = ref_row(n, s, a, kernels)
            got = dense_row(mdp, s, a)
            assert_allclose(got, ref, rtol=0, atol=1e-12, err_msg=f"s={s}, a={a}")
            count += 1
            # mass is conserved by the wall rule
            expected_sum = 1.0 if renormalise else 1.0 - mdp.dropped[s, a]
            assert got.sum() == pytest.approx(expected_sum, abs=1e-12)
    assert count > 100


def test_wall_row_hand_case():
    """n = 10, cell (5, 9), a_right: everything that crosses x = 1 stays in column 9."""
    n = 10
    mdp = puddle.build_mdp(n)
    s = 5 * n + 9
    row = dense_row(mdp, s, 1)
    assert row.sum() == pytest.approx(1.0, abs=1e-12)
    assert set(np.flatnonzero(row > 1e-12) % n) == {9}
    ox, kx, _ = puddle.axis_kernel(n, 0.05, SIGMA, 1e-7)
    oy, ky, _ = puddle.axis_kernel(n, 0.0, SIGMA, 1e-7)
    assert ox == 0 and kx.size == 2 and oy == -1 and ky.size == 3
    kx, ky = kx / kx.sum(), ky / ky.sum()
    # offset dx = 0 stays in column 9; dx = +1 lands in column 10, outside: straight across
    # (dy = 0) it all goes back to (5, 9); diagonally (dy = +-1) the line between centres
    # meets x = 1 on the edge between rows 5 and 5 +- 1, so it is shared 0.5 / 0.5
    expected = np.zeros(n * n)
    expected[4 * n + 9] = ky[0] * (kx[0] + 0.5 * kx[1])
    expected[5 * n + 9] = ky[1] * (kx[0] + kx[1]) + 0.5 * kx[1] * (ky[0] + ky[2])
    expected[6 * n + 9] = ky[2] * (kx[0] + 0.5 * kx[1])
    assert_allclose(row, expected, atol=1e-12)
