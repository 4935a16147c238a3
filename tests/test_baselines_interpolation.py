"""vqmdp.baselines.interpolation: Eq. 2.23, overlap-weighted means of the cells around a point
(Sec. 2.4.3, Fig. 2.16, 2.17)."""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from vqmdp import dp
from vqmdp.baselines import interpolation as ip
from vqmdp.baselines import valuefn as vfn
from vqmdp.sim import puddle as sim
from vqmdp.tasks import puddle


def _eq_2_23(V, n, x, y):
    """Eq. 2.23 from its definition: weights are overlap areas of the unit square around x."""
    w = ip.overlap_weights(x, y, n)
    return sum(V[i] * wi for i, wi in w.items()) / sum(w.values())


def test_hand_example_on_four_cells():
    V = np.array([1.0, 2.0, 3.0, 4.0])                # (iy, ix) = (0,0) (0,1) (1,0) (1,1)
    f = ip.interpolated(V, 2)
    assert f(np.array([0.5, 0.5])) == pytest.approx(2.5)
    # (0.4, 0.6): t_x = 0.4*2 - 0.5 = 0.3, t_y = 0.7
    want = 0.3 * (0.7 * 1 + 0.3 * 2) + 0.7 * (0.7 * 3 + 0.3 * 4)
    assert f(np.array([0.4, 0.6])) == pytest.approx(want)
    w = ip.overlap_weights(0.4, 0.6, 2)
    assert_allclose([w[0], w[1], w[2], w[3]], [0.7 * 0.3, 0.3 * 0.3, 0.7 * 0.7, 0.3 * 0.7])


def test_equals_the_table_at_cell_centres():
    V = np.random.default_rng(0).normal(size=49)
    centres = puddle.grid(7).centers()[:, ::-1]
    assert_allclose(ip.interpolate(V, 7, centres), V, atol=1e-12)


def test_linear_between_centres():
    n = 8
    V = np.random.default_rng(1).normal(size=n * n)
    c = (np.arange(n) + 0.5) / n
    t = np.linspace(0, 1, 11)
    for iy, ix in [(2, 3), (0, 0), (6, 6)]:
        # along x at a centre row, and along y at a centre column
        xs = c[ix] + t / n
        got = ip.interpolate(V, n, np.stack([xs, np.full_like(xs, c[iy])], 1))
        assert_allclose(got, (1 - t) * V[iy * n + ix] + t * V[iy * n + ix + 1], atol=1e-12)
        ys = c[iy] + t / n
        got = ip.interpolate(V, n, np.stack([np.full_like(ys, c[ix]), ys], 1))
        assert_allclose(got, (1 - t) * V[iy * n + ix] + t * V[(iy + 1) * n + ix], atol=1e-12)


def test_bilinear_form_is_eq_2_23_everywhere_walls_included():
    n = 6
    V = np.random.default_rng(2).normal(size=n * n)
    pts = np.random.default_rng(3).random((300, 2))
    pts = np.vstack([pts, [[0.0, 0.0], [1.0, 1.0], [0.01, 0.5], [0.5, 0.99], [1.0, 0.2]]])
    want = [_eq_2_23(V, n, x, y) for x, y in pts]
    assert_allclose(ip.interpolate(V, n, pts), want, atol=1e-12)


def test_constant_across_a_wall_within_half_a_cell():
    n = 5
    V = np.random.default_rng(4).normal(size=n * n)
    c = (np.arange(n) + 0.5) / n
    ys = np.linspace(0.0, c[0], 7)                     # below the first centre
    got = ip.interpolate(V, n, np.stack([np.full_like(ys, c[2]), ys], 1))
    assert_allclose(got, V[2], atol=1e-12)
    xs = np.linspace(c[-1], 1.0, 7)                    # right of the last centre
    got = ip.interpolate(V, n, np.stack([xs, np.full_like(xs, c[3])], 1))
    assert_allclose(got, V[3 * n + n - 1], atol=1e-12)


def test_size_is_the_table_size():
    V = np.zeros(400)
    for z in (8, 16):
        f = ip.interpolated(V, 20, z)
        assert f.size_bits == 400 * z == vfn.table(V, 20, z).size_bits
        assert f.interpolate and f.kind == "interpolation"
    with pytest.raises(ValueError, match="n\\*n"):
        ip.interpolated(np.zeros(10), 3)


def test_quantised_interpolation_interpolates_the_decoded_table():
    V = np.random.default_rng(5).uniform(-60, 0, 100)
    f = ip.interpolated(V, 10, 8)
    pts = np.random.default_rng(6).random((100, 2))
    assert_allclose(f(pts), ip.interpolate(f.values, 10, pts), atol=1e-12)
    step = (V.max() - V.min()) / 255
    assert np.abs(f(pts) - ip.interpolate(V, 10, pts)).max() <= step / 2 + 1e-9


def test_interpolated_agent_runs_as_well_as_the_plain_one():
    """Sec. 2.4.4: interpolation helps little once the look-ahead samples smooth the table."""
    model = puddle.build_model(20)
    res = dp.value_iteration(model)
    starts = sim.start_points(30)
    plain = vfn.ValueFunctionPolicy(vfn.table(res.V, 20, 16), 10).evaluate(starts, seed=2)
    interp = vfn.ValueFunctionPolicy(ip.interpolated(res.V, 20, 16), 10).evaluate(starts, seed=2)
    assert interp.summary()["capped_runs"] == 0
    assert abs(interp.summary()["minus_J_steps"] - plain.summary()["minus_J_steps"]) < 1.0
