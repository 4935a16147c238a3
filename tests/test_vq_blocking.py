"""vqmdp.vq.blocking: nu, epsilon and mu of rectangular blocking (Eq. 3.10-3.16, 3.30-3.33)."""
from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_array_equal

from vq_reference import eq_3_30, ref_nu_eps, ref_state_table
from vqmdp.vq.blocking import Blocking

# Fig. 3.7: N = 10^2, w_x = 5, w_y = 2; rows are i_y = 0..9, columns i_x = 0..9.
FIG_3_7_NU = np.array([
    [0, 0, 0, 0, 0, 1, 1, 1, 1, 1],
    [0, 0, 0, 0, 0, 1, 1, 1, 1, 1],
    [2, 2, 2, 2, 2, 3, 3, 3, 3, 3],
    [2, 2, 2, 2, 2, 3, 3, 3, 3, 3],
    [4, 4, 4, 4, 4, 5, 5, 5, 5, 5],
    [4, 4, 4, 4, 4, 5, 5, 5, 5, 5],
    [6, 6, 6, 6, 6, 7, 7, 7, 7, 7],
    [6, 6, 6, 6, 6, 7, 7, 7, 7, 7],
    [8, 8, 8, 8, 8, 9, 9, 9, 9, 9],
    [8, 8, 8, 8, 8, 9, 9, 9, 9, 9],
])
FIG_3_7_EPS = np.array([[0, 1, 2, 3, 4, 0, 1, 2, 3, 4],
                        [5, 6, 7, 8, 9, 5, 6, 7, 8, 9]] * 5)


def divisors(s):
    return [d for d in range(1, s + 1) if s % d == 0]


# ----------------------------------------------------------------------------- Eq. 3.30
@pytest.mark.parametrize("n, w_x, w_y", [(10, 5, 2), (10, 10, 1), (10, 1, 10), (10, 2, 5),
                                         (12, 4, 3), (12, 3, 4), (20, 20, 1), (100, 10, 10),
                                         (100, 100, 1), (1, 1, 1)])
def test_eq_3_30_on_square_grids(n, w_x, w_y):
    b = Blocking((n, n), (w_y, w_x))
    i = np.arange(n * n)
    i_y, i_x = i // n, i % n
    nu = np.floor(i_x / w_x) + (n / w_x) * np.floor(i_y / w_y)
    eps = i_x % w_x + w_x * (i_y % w_y)
    assert_array_equal(b.nu(i), nu.astype(np.int64))
    assert_array_equal(b.epsilon(i), eps)
    assert b.n_vectors == n * n // (w_x * w_y) and b.n_elements == w_x * w_y
    assert b.n_vectors * b.n_elements == b.n_states == n * n
    for s in (0, n * n - 1, (n * n) // 3):   # scalar indices too
        assert int(b.nu(s)) == int(nu[s]) and int(b.epsilon(s)) == int(eps[s])


@pytest.mark.parametrize("n_y, n_x, w_y, w_x", [(6, 10, 3, 5), (4, 9, 2, 3), (8, 2, 4, 1)])
def test_eq_3_30_on_rectangular_grids(n_y, n_x, w_y, w_x):
    b = Blocking((n_y, n_x), (w_y, w_x))
    nu, eps = eq_3_30(n_x, w_x, w_y, np.arange(n_y * n_x))
    assert_array_equal(b.nu(np.arange(n_y * n_x)), nu)
    assert_array_equal(b.epsilon(np.arange(n_y * n_x)), eps)


def test_fig_3_7_example():
    b = Blocking((10, 10), (2, 5))                      # (w_y, w_x) = (2, 5)
    i = np.arange(100)
    assert (b.n_vectors, b.n_elements) == (10, 10)
    assert_array_equal(b.nu(i).reshape(10, 10), FIG_3_7_NU)
    assert_array_equal(b.epsilon(i).reshape(10, 10), FIG_3_7_EPS)
    # vector 3 is the block i_x = 5..9, i_y = 2..3, read row by row
    assert_array_equal(b.mu(3, np.arange(10)), [25, 26, 27, 28, 29, 35, 36, 37, 38, 39])
    assert_array_equal(b.state_table()[8], [80, 81, 82, 83, 84, 90, 91, 92, 93, 94])


@pytest.mark.parametrize("n_y, n_x", [(10, 10), (20, 20), (3, 7), (1, 5)])
def test_horizontal_blocking_eq_3_31_to_3_33(n_y, n_x):
    b = Blocking.horizontal((n_y, n_x))
    assert b == Blocking((n_y, n_x), (1, n_x))          # (w_x, w_y) = (sqrt N, 1)
    i = np.arange(n_y * n_x)
    assert_array_equal(b.nu(i), i // n_x)               # i_nu = i_y
    assert_array_equal(b.epsilon(i), i % n_x)           # i_eps = i_x
    iv, ie = np.meshgrid(np.arange(n_y), np.arange(n_x), indexing="ij")
    assert_array_equal(b.mu(iv, ie), ie + iv * n_x)     # Eq. 3.32
    pi = np.random.default_rng(n_y).integers(0, 4, size=n_y * n_x)
    vecs = b.vectors(pi)
    for v in range(n_y):                                 # Eq. 3.33: consecutive states
        assert_array_equal(vecs[v], pi[v * n_x:(v + 1) * n_x])


@pytest.mark.parametrize("shape, widths", [
    ((4, 6, 8), (2, 3, 4)), ((4, 6, 8), (1, 6, 2)), ((6, 4, 3), (6, 4, 3)),
    ((2, 3, 2, 4, 3), (1, 3, 2, 2, 3)), ((2, 3, 2, 4, 3), (2, 1, 1, 4, 1)), ((12,), (4,)),
])
def test_nd_blocking_matches_ravel_reference(shape, widths):
    check_blocking(shape, widths)


def check_blocking(shape, widths):
    b = Blocking(shape, widths)
    N = int(np.prod(shape))
    i = np.arange(N)
    nu, eps = ref_nu_eps(shape, widths, i)
    assert_array_equal(b.nu(i), nu)
    assert_array_equal(b.epsilon(i), eps)
    assert b.blocks_shape == tuple(s // w for s, w in zip(shape, widths))
    # mu inverts (nu, eps) ...
    assert_array_equal(b.mu(b.nu(i), b.epsilon(i)), i)
    # ... and is a bijection I_V x I_E -> I_S
    table = b.state_table()
    assert table.shape == (b.n_vectors, b.n_elements)
    assert_array_equal(np.sort(table.ravel()), i)
    assert_array_equal(table, ref_state_table(shape, widths))
    iv, ie = np.meshgrid(np.arange(b.n_vectors), np.arange(b.n_elements), indexing="ij")
    assert_array_equal(b.nu(table), iv)
    assert_array_equal(b.epsilon(table), ie)


@st.composite
def shapes_and_widths(draw):
    ndim = draw(st.integers(1, 5))
    shape = tuple(draw(st.lists(st.integers(1, 6), min_size=ndim, max_size=ndim)))
    widths = tuple(draw(st.sampled_from(divisors(s))) for s in shape)
    return shape, widths


@settings(max_examples=150, deadline=None)
@given(shapes_and_widths())
def test_nd_blocking_hypothesis(sw):
    check_blocking(*sw)


@settings(max_examples=60, deadline=None)
@given(shapes_and_widths(), st.integers(0, 2), st.integers(0, 2**32 - 1))
def test_vectors_unblock_round_trip(sw, extra_dims, seed):
    shape, widths = sw
    b = Blocking(shape, widths)
    rng = np.random.default_rng(seed)
    x = rng.integers(-50, 50, size=(b.n_states,) + (2,) * extra_dims)
    vecs = b.vectors(x)
    assert vecs.shape == (b.n_vectors, b.n_elements) + (2,) * extra_dims
    nu, eps = ref_nu_eps(shape, widths, np.arange(b.n_states))
    assert_array_equal(vecs[nu, eps], x)                 # Eq. 3.15: v_(nu(i), eps(i)) = x_i
    assert_array_equal(b.unblock(vecs), x)
    y = rng.random((b.n_vectors, b.n_elements))
    assert_array_equal(b.vectors(b.unblock(y)), y)


# ----------------------------------------------------------------------------- errors
@pytest.mark.parametrize("shape, widths, axis", [
    ((10, 10), (3, 1), 0), ((10, 12), (2, 7), 1), ((10, 10), (1, 11), 1),
    ((10, 10), (0, 1), 0), ((10, 10), (-2, 1), 0), ((4, 6, 9), (2, 6, 2), 2),
])
def test_width_that_does_not_divide_lists_allowed(shape, widths, axis):
    allowed = divisors(shape[axis])
    with pytest.raises(ValueError, match=re.escape(f"allowed widths: {allowed}")) as err:
        Blocking(shape, widths)
    assert f"axis {axis}" in str(err.value)


def test_other_errors():
    with pytest.raises(ValueError, match="one width per axis"):
        Blocking((10, 10), (2,))
    b = Blocking((10, 10), (2, 5))
    for bad in (-1, 100, [0, 100]):
        with pytest.raises(ValueError, match="state index"):
            b.nu(bad)
        with pytest.raises(ValueError, match="state index"):
            b.epsilon(bad)
    with pytest.raises(ValueError, match="vector index"):
        b.mu(10, 0)
    with pytest.raises(ValueError, match="element index"):
        b.mu(0, -1)
    with pytest.raises(ValueError, match="100 states"):
        b.vectors(np.zeros(99))
    with pytest.raises(ValueError, match=re.escape("(10, 10, ...)")):
        b.unblock(np.zeros((10, 9)))


def test_to_dict_round_trip():
    b = Blocking((10, 20), (2, 5))
    assert b.to_dict() == {"shape": [10, 20], "widths": [2, 5]}
    assert Blocking(**{k: tuple(v) for k, v in b.to_dict().items()}) == b
