"""vqmdp.grid: flat numbering (Eq. 2.16), uneven and periodic axes, centres and bounds."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from numpy.testing import assert_array_equal

from vqmdp.grid import Axis, Grid
from vqmdp.tasks import puddle

shapes = st.lists(st.integers(1, 7), min_size=1, max_size=4)


def _brute_interval(edges, x):
    """Interval k with edges[k] <= x < edges[k+1], -1 below, size above."""
    if x < edges[0]:
        return -1
    for k in range(len(edges) - 1):
        if edges[k] <= x < edges[k + 1]:
            return k
    return len(edges) - 1


@st.composite
def uneven_edges(draw):
    widths = draw(hnp.arrays(np.float64, st.integers(1, 8),
                             elements=st.floats(0.05, 3.0)))
    low = draw(st.floats(-5, 5))
    return low + np.concatenate([[0.0], np.cumsum(widths)])


# ----------------------------------------------------------------------------- ravel / unravel
@settings(max_examples=60, deadline=None)
@given(shape=shapes, data=st.data())
def test_ravel_unravel_round_trip(shape, data):
    g = Grid.uniform([f"a{k}" for k in range(len(shape))], [0.0] * len(shape),
                     [1.0] * len(shape), shape)
    N = int(np.prod(shape))
    assert g.n_states == N and g.shape == tuple(shape)
    idx = np.arange(N)
    multi = g.unravel(idx)
    # C order, last axis fastest: the same as numpy's own unravel_index
    assert_array_equal(multi, np.stack(np.unravel_index(idx, shape), axis=-1))
    assert_array_equal(g.ravel(multi), idx)
    some = np.asarray(data.draw(st.lists(st.integers(0, N - 1), min_size=1, max_size=20)))
    assert_array_equal(g.ravel(g.unravel(some)), some)


def test_ravel_strides_and_errors():
    g = Grid.uniform(("a", "b", "c"), (0, 0, 0), (1, 1, 1), (2, 3, 4))
    assert_array_equal(g.strides, [12, 4, 1])
    assert g.ravel([1, 2, 3]) == 1 * 12 + 2 * 4 + 3
    with pytest.raises(ValueError):
        g.ravel([2, 0, 0])
    with pytest.raises(ValueError):
        g.ravel([0, 0, -1])
    with pytest.raises(ValueError):
        g.ravel([0, 0])
    with pytest.raises(ValueError):
        g.unravel(24)
    with pytest.raises(ValueError):
        g.unravel(-1)


def test_axis_validation():
    with pytest.raises(ValueError, match="strictly increasing"):
        Axis("x", [0.0, 0.5, 0.5, 1.0])
    with pytest.raises(ValueError, match="at least 2"):
        Axis("x", [0.0])
    with pytest.raises(ValueError, match="unique"):
        Grid((Axis("x", [0, 1]), Axis("x", [0, 1])))


# ----------------------------------------------------------------------------- uneven axes
@settings(max_examples=60, deadline=None)
@given(edges=uneven_edges(), data=st.data())
def test_uneven_axis_interval_matches_brute_force(edges, data):
    ax = Axis("x", edges)
    assume(not ax.is_uniform)  # uniform axes use the floor formula, tested below
    xs = data.draw(st.lists(st.floats(edges[0] - 1, edges[-1] + 1), min_size=1, max_size=30))
    xs = np.concatenate([xs, edges])  # the edges themselves belong to the interval above
    got = ax.interval(xs)
    assert_array_equal(got, [_brute_interval(edges, x) for x in xs])


def test_uneven_grid_index_centres_bounds():
    g = Grid((Axis("y", [0.0, 0.1, 0.5, 2.0]), Axis("x", [-1.0, 0.0, 0.25, 0.3, 3.0])))
    assert g.shape == (3, 4)
    c = g.centers()
    assert_array_equal(g.index(c), np.arange(12))
    lo, hi = g.bounds(np.arange(12))
    np.testing.assert_allclose(c, 0.5 * (lo + hi))
    # cell 6 = (iy=1, ix=2): y in [0.1, 0.5), x in [0.25, 0.3)
    np.testing.assert_allclose(lo[6], [0.1, 0.25])
    np.testing.assert_allclose(hi[6], [0.5, 0.3])
    assert g.index([0.1, 0.25]) == 6          # lower edges are inside
    assert g.index([0.5, 0.25]) == 10         # the upper y edge belongs to the next row
    assert g.index([2.0, 0.0]) == -1          # the top edge is outside
    assert g.index([-0.001, 0.0]) == -1
    assert g.index([2.5, 5.0], clip=True) == 11
    assert g.index([-9.0, -9.0], clip=True) == 0


@settings(max_examples=60, deadline=None)
@given(low=st.floats(-5, 5), width=st.floats(0.01, 2.0), count=st.integers(1, 50),
       data=st.data())
def test_uniform_axis_interval(low, width, count, data):
    ax = Axis("x", low + width * np.arange(count + 1))
    assert ax.is_uniform and ax.size == count
    k = np.asarray(data.draw(st.lists(st.integers(-2, count + 1), min_size=1, max_size=20)))
    f = np.asarray(data.draw(st.lists(st.floats(1e-6, 1 - 1e-6), min_size=k.size,
                                      max_size=k.size)))
    x = low + width * (k + f)
    assert_array_equal(ax.interval(x), np.clip(k, -1, count))


# ----------------------------------------------------------------------------- periodic axes
def test_periodic_axis_wraps():
    span = 2 * np.pi
    ax = Axis("theta", np.linspace(0.0, span, 37), periodic=True)
    centres = ax.centers
    for k in (-3, -1, 1, 2, 5):
        assert_array_equal(ax.interval(centres + k * span), np.arange(36))
    assert ax.interval(-1e-3) == 35
    assert ax.interval(span) == 0
    assert ax.interval(-1e-300) == 35            # wraps to just below the top edge
    g = Grid((ax, Axis("v", [-1.0, 0.0, 1.0])))
    # a periodic coordinate is never outside, the other one still is
    assert g.index([7 * span + centres[4], 0.5]) == 4 * 2 + 1
    assert g.index([centres[4], 1.5]) == -1


def test_grid_dict_round_trip():
    g = Grid((Axis("t", np.linspace(0, 1, 5), True), Axis("v", [0.0, 0.2, 1.0])))
    h = Grid.from_dict(g.to_dict())
    assert h.names == g.names
    for a, b in zip(g.axes, h.axes):
        assert_array_equal(a.edges, b.edges)
        assert a.periodic == b.periodic


# ----------------------------------------------------------------------------- puddle grid, Eq. 2.16
def _eq_2_16(n, yx):
    return np.floor(yx[..., 0] * n).astype(np.int64) * n + np.floor(yx[..., 1] * n).astype(np.int64)


@pytest.mark.parametrize("n", [10, 13, 20, 40, 100, 400])
def test_puddle_index_is_eq_2_16(n):
    g = puddle.grid(n)
    assert g.names == ("y", "x") and g.shape == (n, n)
    rng = np.random.default_rng(n)
    yx = rng.random((20000, 2))
    assert_array_equal(g.index(yx), _eq_2_16(n, yx))
    # axes are (y, x): moving in y by one cell moves the index by n
    assert g.index([0.5 / n, 1.5 / n]) == 1
    assert g.index([1.5 / n, 0.5 / n]) == n


@settings(max_examples=100, deadline=None)
@given(n=st.integers(10, 500), y=st.floats(0, 1, exclude_max=True),
       x=st.floats(0, 1, exclude_max=True))
def test_puddle_index_is_eq_2_16_hypothesis(n, y, x):
    yx = np.array([y, x])
    # reference on exact rationals would be floor(y n); the thesis's floating formula is the
    # contract (the simulator uses it), so only compare where it is unambiguous
    assume(abs(y * n - round(y * n)) > 1e-9 and abs(x * n - round(x * n)) > 1e-9)
    assert puddle.grid(n).index(yx) == _eq_2_16(n, yx)


@pytest.mark.parametrize("n", [10, 20, 40])
def test_puddle_index_eq_2_16_at_cell_edges(n):
    g = puddle.grid(n)
    k = np.arange(n) / n
    yx = np.stack([k, k], axis=1)
    assert_array_equal(g.index(yx), _eq_2_16(n, yx))


@pytest.mark.parametrize("n", [10, 20])
def test_puddle_centres_bounds_consistent(n):
    g = puddle.grid(n)
    N = n * n
    c = g.centers()
    iy, ix = np.divmod(np.arange(N), n)
    np.testing.assert_allclose(c, np.stack([(iy + 0.5) / n, (ix + 0.5) / n], axis=1), atol=1e-15)
    assert_array_equal(g.index(c), np.arange(N))
    lo, hi = g.bounds(np.arange(N))
    np.testing.assert_allclose(lo, np.stack([iy / n, ix / n], axis=1), atol=1e-15)
    np.testing.assert_allclose(hi - lo, 1.0 / n, rtol=1e-12)
    rng = np.random.default_rng(1)
    frac = rng.uniform(0.001, 0.999, size=(N, 2))
    assert_array_equal(g.index(lo + frac * (hi - lo)), np.arange(N))


def test_puddle_outside_points():
    n = 10
    g = puddle.grid(n)
    outside = np.array([[-0.01, 0.5], [0.5, -1e-12], [1.0, 0.5], [0.5, 1.0], [1.5, 1.5]])
    assert_array_equal(g.index(outside), -1)
    # clip puts them in the nearest cell: the wall row / column
    assert_array_equal(g.index(outside, clip=True), [0 * n + 5, 5 * n + 0, 9 * n + 5,
                                                     5 * n + 9, 99])
    assert puddle.grid(n).index([1.0, 1.0], clip=True) == n * n - 1


def test_puddle_grid_rejects_bad_n():
    for bad in (0, -3, 2.5):
        with pytest.raises(ValueError):
            puddle.grid(bad)
