"""The general product form of factored MDPs: the ball task's operator is one instance, a
two-robot product another; both checked against independent computations."""
import itertools

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from vqmdp.mdp import factored as fm
from vqmdp.tasks import ball as b


def _random_factor(rng, shape, axes, key_axes, shift, n_actions, max_rows=3, leave=0.1):
    """Rows of a factor: offsets in -1..1 on shift axes, new values (sometimes OUT) else."""
    n_keys = n_actions * int(np.prod([shape[a] for a in key_axes]))
    ptr, values, p = [0], [], []
    for _ in range(n_keys):
        k = int(rng.integers(1, max_rows + 1))
        for _ in range(k):
            row = [int(rng.integers(-1, 2)) if sh else
                   (fm.OUT if rng.random() < leave else int(rng.integers(0, shape[ax])))
                   for ax, sh in zip(axes, shift)]
            values.append(row)
        w = rng.random(k) + 0.1
        p.extend(w / w.sum())
        ptr.append(ptr[-1] + k)
    return fm.Factor(axes, key_axes, shift, np.array(ptr), np.array(values), np.array(p))


def _brute_q(mdp, C):
    """Q by enumerating each (s, a)'s successors with itertools.product, in Python."""
    shape, N, M = mdp.shape, mdp.n_states, mdp.n_actions
    Q = np.zeros((N, M))
    for s in range(N):
        if mdp.terminal[s]:
            continue
        coords = np.unravel_index(s, shape)
        for a in range(M):
            blocks = []
            for f, factor in enumerate(mdp.factors):
                key = mdp.action_map[a, f]
                for ax in factor.key_axes:
                    key = key * shape[ax] + coords[ax]
                blocks.append(range(factor.ptr[key], factor.ptr[key + 1]))
            q, allowed = 0.0, True
            for rows in itertools.product(*blocks):
                new, prob = list(coords), 1.0
                for factor, r in zip(mdp.factors, rows):
                    prob *= factor.p[r]
                    for ax, sh, v in zip(factor.axes, factor.shift, factor.values[r]):
                        new[ax] = coords[ax] + v if sh else v
                if any(not 0 <= new[ax] < shape[ax] for ax in range(len(shape))):
                    allowed = False
                    break
                q += prob * C[np.ravel_multi_index(new, shape)]
            allowed = allowed and all(len(rows) for rows in blocks)
            Q[s, a] = 1.0 + q if allowed else np.inf
    return Q


@pytest.fixture(scope="module")
def two_robots():
    """Robot1's pose (x1, y1, theta1) by its own action, Robot2's (x2, y2, theta2) and the
    ball's (r, phi) seen by Robot2 by Robot2's action; axes interleaved as Eq. 6.20."""
    rng = np.random.default_rng(7)
    shape = (3, 3, 2, 2, 2, 2, 3, 2)   # x1, x2, y1, y2, theta1, theta2, r, phi
    m1, m2 = 2, 3
    robot1 = _random_factor(rng, shape, (0, 2, 4), (4,), (True, True, False), m1, leave=0)
    robot2 = _random_factor(rng, shape, (1, 3, 5), (5,), (True, True, False), m2, leave=0)
    ball = _random_factor(rng, shape, (6, 7), (6, 7), (False, False), m2)
    joint = np.array([(a1, a2, a2) for a1 in range(m1) for a2 in range(m2)])
    N = int(np.prod(shape))
    terminal = np.zeros(N, dtype=bool)
    terminal[rng.choice(N, 40, replace=False)] = True
    return fm.ProductMDP(shape, [robot1, robot2, ball], joint, terminal)


def test_two_robot_q_matches_enumeration(two_robots):
    C = np.random.default_rng(1).random(two_robots.n_states) * 10
    C[two_robots.terminal] = 0.0
    want = _brute_q(two_robots, C)
    got = fm.product_q_costs(two_robots, C)
    assert_array_equal(np.isfinite(got), np.isfinite(want))
    assert np.isinf(want).any() and np.isfinite(want[~two_robots.terminal]).any()
    fin = np.isfinite(want)
    assert_allclose(got[fin], want[fin], rtol=1e-12)


def test_two_robot_value_iteration_is_a_fixed_point_of_the_enumerated_operator(two_robots):
    C, policy, sweeps, converged = fm.product_value_iteration(two_robots, theta=1e-12)
    assert converged and sweeps > 1
    Q = _brute_q(two_robots, C)
    saturated = fm.SATURATED * fm.COST_UNIT   # no way to a final state: the cap
    best = np.minimum(Q.min(axis=1), saturated)
    live = ~two_robots.terminal
    assert_allclose(C[live], best[live], rtol=1e-9)
    reach = live & (C < saturated)
    assert 20 < reach.sum() < live.sum()
    assert (C[two_robots.terminal] == 0).all()
    assert_array_equal(policy[reach], np.argmin(Q, axis=1)[reach])


def test_ball_operator_is_one_instance():
    """The fast going-to-ball kernel and the general product give the same Q."""
    grid = b.GRIDS["coarse"]
    tables = b.factor_tables(grid, robot_samples=4000, ball_samples=2000, seed=3)
    terminal = b.terminal_mask(grid)
    C = np.random.default_rng(0).integers(0, 3000, grid.n_states).astype(np.uint16)
    C[terminal] = 0
    fast = fm.q_costs(fm.FactoredMDP(tables, terminal), C)
    general = fm.product_q_costs(fm.ProductMDP.from_factor_tables(tables, terminal),
                                 C * fm.COST_UNIT)
    assert_array_equal(np.isfinite(fast), np.isfinite(general))
    fin = np.isfinite(fast)
    assert fin.sum() > grid.n_states   # many allowed actions
    assert_allclose(fast[fin], general[fin], rtol=1e-6, atol=1e-5)   # fast Q is float32


def test_factor_checks():
    with pytest.raises(ValueError, match="key_axes must be among axes"):
        fm.Factor((0,), (1,), (True,), [0, 1], [[0]], [1.0])
    with pytest.raises(ValueError, match="disagree"):
        fm.Factor((0,), (0,), (True,), [0, 2], [[0]], [1.0])
