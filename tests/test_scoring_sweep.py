"""The 8-D scoring backup (Eq. 6.16-6.18, ``tasks.scoring_sweep``) against a written-out
backup of each state's joint actions and virtual transitions, and the fixed point it ends on."""
import numpy as np
import pytest
from numpy.testing import assert_array_equal

from conftest import scoring_coarse_tables
from vqmdp.experiments import scoring as es
from vqmdp.mdp import factored as fm
from vqmdp.tasks import scoring as ts
from vqmdp.tasks import scoring_sweep as sw
from vqmdp.vq import distortion as vqd

COARSE = ts.GRIDS["coarse"]


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    grid, arrays, _ = es.load_tables(scoring_coarse_tables(tmp_path_factory))
    return grid, arrays, sw.Sweep8.from_arrays(grid, arrays)


def _rows(arrays, walk, k, nt):
    p = arrays["robot_ptr"]
    a, b = p[walk * nt + k], p[walk * nt + k + 1]
    return zip(arrays["robot_di"][a:b], arrays["robot_dj"][a:b], arrays["robot_k"][a:b],
               arrays["robot_p"][a:b])


def _index(grid, cells):
    """Eq. 6.20's flat index of (x1, x2, y1, y2, theta1, theta2, r, phi), row-major, written out
    in plain integers (the reference enumerates ~10^5 successors)."""
    flat = 0
    for c, n in zip(cells, grid.shape8):
        assert 0 <= c < n, (cells, grid.shape8)
        flat = flat * n + int(c)
    return flat


def reference_backup(grid, arrays, C, s):
    """T(C)(s) and its code, every joint action's successors enumerated (Eq. 6.16-6.18)."""
    nx, ny, nt, nr, nph = grid.shape5
    x1, x2, y1, y2, t1, t2, h, l = ts.unravel(grid, s)
    s5 = np.ravel_multi_index((x2, y2, t2, h, l), grid.shape5)
    if arrays["final5"][s5]:
        return 0, ts.FINAL_CODE
    if arrays["teleport"][s5] >= 0:
        return int(C[_index(grid, [x1, x2, y1, y2, t1, t2, arrays["teleport"][s5], l])]), \
            ts.BALL_OUT_CODE
    c = np.ravel_multi_index((x1 - x2 + nx - 1, y1 - y2 + ny - 1, t1, t2, h, l),
                             grid.shape_relative)
    if arrays["reverse"][c]:
        a, b = arrays["rev_ptr"][c], arrays["rev_ptr"][c + 1]
        acc = 0.0
        for cell, count in zip(arrays["rev_cell"][a:b], arrays["rev_count"][a:b]):
            hh, ll = divmod(int(cell), nph)
            acc += count * float(C[_index(grid, [x2, x1, y2, y1, t2, t1, hh, ll])])
        return min(fm.SATURATED, int(acc / arrays["rev_total"][c] + 0.5)), ts.REVERSE_CODE
    Q = reference_action_costs(grid, arrays, C, s)
    if not np.isfinite(Q).any():
        return fm.SATURATED, 0
    code = int(np.flatnonzero(Q <= Q.min() + 1e-9)[0])   # ties to the lowest joint action
    return min(fm.SATURATED, int(Q[code] + 0.5)), code


def reference_action_costs(grid, arrays, C, s):
    """Q(s, a) of every joint action at an ordinary state s (inf: not allowed)."""
    nx, ny, nt, nr, nph = grid.shape5
    x1, x2, y1, y2, t1, t2, h, l = ts.unravel(grid, s)
    Q = np.full(ts.N_JOINT, np.inf)
    if grid.kick_zone()[h, l]:
        for kick, (hh, ll) in enumerate(arrays["kick_cells"]):
            Q[ts.FIRST_JOINT_KICK + kick] = 100.0 + float(
                C[_index(grid, [x1, x2, y1, y2, t1, t2, hh, ll])])
        return Q
    bptr = arrays["ball_ptr"]
    for a, (a1, a2) in enumerate(ts.JOINT_ACTIONS[:ts.FIRST_JOINT_KICK]):
        w1 = ts.WALKS.index(ts.ROBOT1_ACTIONS.names[a1])
        w2 = ts.WALKS.index(ts.ROBOT2_ACTIONS.names[a2])
        key = (a2 * nr + h) * nph + l
        balls = list(zip(arrays["ball_h"][bptr[key]:bptr[key + 1]],
                         arrays["ball_l"][bptr[key]:bptr[key + 1]],
                         arrays["ball_p"][bptr[key]:bptr[key + 1]]))
        if not balls or any(hh == fm.OUT for hh, _, _ in balls):
            continue
        rows1, rows2 = list(_rows(arrays, w1, t1, nt)), list(_rows(arrays, w2, t2, nt))
        if any(not (0 <= x1 + di < nx and 0 <= y1 + dj < ny) for di, dj, _, _ in rows1) or \
                any(not (0 <= x2 + di < nx and 0 <= y2 + dj < ny) for di, dj, _, _ in rows2):
            continue
        q = 100.0
        for di1, dj1, k1, p1 in rows1:
            for di2, dj2, k2, p2 in rows2:
                for hh, ll, pb in balls:
                    q += p1 * p2 * pb * float(C[_index(
                        grid, [x1 + di1, x2 + di2, y1 + dj1, y2 + dj2, k1, k2, hh, ll])])
        Q[a] = q
    return Q


def exact_action_costs(grid, op, C, s):
    """Q(s, a) of every joint action at an ordinary state s, each sum in the kernel's order
    (Robot1's rows outer; inside, Robot2's rows, then the ball's): the costs to the last bit,
    as Python floats (IEEE doubles, the kernel's arithmetic)."""
    nx, ny, nt, nr, nph = grid.shape5
    st = [int(v) for v in grid.strides8]
    x1, x2, y1, y2, t1, t2, h, l = (int(v) for v in ts.unravel(grid, s))
    Q = [np.inf] * ts.N_JOINT
    if grid.kick_zone()[h, l]:
        for kick, (hh, ll) in enumerate(op.kick_cells):
            Q[ts.FIRST_JOINT_KICK + kick] = 100.0 + float(C[s + (hh - h) * st[6] + (ll - l)])
        return Q
    n_walk2 = (op.r2_ptr.size - 1) // nt
    for a1 in range((op.r1_ptr.size - 1) // nt):
        rows1 = range(op.r1_ptr[a1 * nt + t1], op.r1_ptr[a1 * nt + t1 + 1])
        poses = [(int(op.q_di[e]), int(op.q_dj[e]), int(op.q_k[e]), float(op.r1_p[r]))
                 for r in rows1 for e in [op.q_ptr[t1] + op.r1_q[r]]]
        if any(not (0 <= x1 + di < nx and 0 <= y1 + dj < ny) for di, dj, _, _ in poses):
            continue
        for a2 in range(n_walk2):
            key2, bkey = a2 * nt + t2, (a2 * nr + h) * nph + l
            rows2 = range(op.r2_ptr[key2], op.r2_ptr[key2 + 1])
            balls = range(op.b_ptr[bkey], op.b_ptr[bkey + 1])
            if not op.ball_ok[bkey] or any(
                    not (0 <= x2 + op.r2_di[r] < nx and 0 <= y2 + op.r2_dj[r] < ny)
                    for r in rows2):
                continue
            q = 100.0
            for di, dj, k, p in poses:
                e = 0.0
                for r in rows2:
                    for b in balls:
                        succ = ((x1 + di) * st[0] + (x2 + op.r2_di[r]) * st[1] + (y1 + dj) * st[2]
                                + (y2 + op.r2_dj[r]) * st[3] + k * st[4] + op.r2_k[r] * st[5]
                                + op.b_h[b] * st[6] + op.b_l[b])
                        e += float(op.r2_p[r] * op.b_p[b]) * float(C[succ])
                q += p * e
            Q[a1 * n_walk2 + a2] = q
    return Q


def test_backup_is_the_sums_in_the_kernels_order_bit_for_bit(model):
    """The kernel's vectorised layout (``robot1_inner``, a Robot2 part's Robot1 parts at
    once) changes no bit: each value and code equals the scalar sums in the documented order,
    rounded as the backup rounds, on sampled states of every kind, from random values."""
    grid, arrays, op = model
    rng = np.random.default_rng(7)
    C = rng.integers(0, 60000, grid.n_states).astype(np.uint16)
    C[rng.random(C.size) < 0.05] = fm.SATURATED
    values, codes = _jacobi(op, C)
    kinds = np.array([ts.state_kind(s, np.array(grid.shape8), arrays["final5"],
                                    arrays["teleport"] >= 0, arrays["reverse"])
                      for s in range(grid.n_states)])
    cells = ts.unravel(grid, np.arange(grid.n_states))
    zone = grid.kick_zone()[cells[:, 6], cells[:, 7]]
    picks = []
    for kind in range(4):
        for z in (False, True):
            where = np.flatnonzero((kinds == kind) & (zone == z))
            if where.size:
                picks += list(rng.choice(where, min(80, where.size), replace=False))
    picks += list(rng.choice(grid.n_states, 200, replace=False))
    ordinary = 0
    for s in picks:
        v, code = reference_backup(grid, arrays, C, s)
        if code < ts.N_JOINT:            # an action: its costs in the kernel's order
            Q = exact_action_costs(grid, op, C, s)
            best, code = np.inf, 0
            for a, q in enumerate(Q):
                if q < best:
                    best, code = q, a
            v = fm.SATURATED if best == np.inf else min(fm.SATURATED, int(best + 0.5))
            ordinary += 1
        assert (int(values[s]), int(codes[s])) == (v, code), s
    assert ordinary > 150


def _evaluated(op, C, policy):
    """One evaluation backup of the flat values C by the codes ``policy`` (Jacobi)."""
    window = C.reshape(op.n_slabs, op.slab_size)
    out = window.copy()
    codes, _, _ = sw.backup_slabs(op, np.arange(op.n_slabs), window, np.arange(op.n_slabs),
                                  out, jacobi=True,
                                  policy=np.asarray(policy).reshape(window.shape))
    return out.ravel(), codes.ravel()


def test_an_evaluation_backup_is_the_cost_of_the_stored_action_bit_for_bit(model):
    """An evaluation backup costs each ordinary state's stored action (any of the 73, allowed
    or not) by the same sums as the full backup, to the last bit: so it is never below the
    full backup from the same values, and with the full backup's own codes it is the full
    backup; virtual and final states are backed up as there."""
    grid, arrays, op = model
    rng = np.random.default_rng(11)
    C = rng.integers(0, 60000, grid.n_states).astype(np.uint16)
    C[rng.random(C.size) < 0.05] = fm.SATURATED
    full, full_codes = _jacobi(op, C)
    own, own_codes = _evaluated(op, C, full_codes)
    assert_array_equal(own, full)
    assert_array_equal(own_codes, full_codes)
    drawn = rng.integers(0, ts.N_JOINT, grid.n_states).astype(np.uint8)
    drawn[full_codes >= ts.N_JOINT] = full_codes[full_codes >= ts.N_JOINT]   # virtual, final
    values, codes = _evaluated(op, C, drawn)
    assert_array_equal(codes, drawn)
    assert (values >= full).all() and (values > full).mean() > 0.5
    ordinary = np.flatnonzero(full_codes < ts.N_JOINT)
    for s in rng.choice(ordinary, 300, replace=False):
        q = exact_action_costs(grid, op, C, s)[int(drawn[s])]
        expected = fm.SATURATED if q == np.inf else min(fm.SATURATED, int(q + 0.5))
        assert int(values[s]) == expected, s
    virtual = np.flatnonzero(full_codes >= ts.N_JOINT)
    assert_array_equal(values[virtual], full[virtual])


def _modified(op, evaluation_sweeps):
    """Sweeps from saturated (Gauss-Seidel inside a slab), up to ``evaluation_sweeps``
    evaluation sweeps after each full one, cut short by one that changes nothing, to a full
    sweep with no change (``experiments.scoring_vi.next_kind``'s schedule). Every iterate is
    checked to descend. Returns (values, codes, full sweeps, evaluation sweeps)."""
    V = sw.initial_values(op)
    every = np.arange(op.n_slabs)
    full = evaluations = 0
    while True:
        new = V.copy()
        policy, deltas, _ = sw.backup_slabs(op, every, V, every, new)
        assert (new <= V).all()
        V, full = new, full + 1
        if deltas.max() == 0:
            return V.ravel(), policy.ravel(), full, evaluations
        for _ in range(evaluation_sweeps):
            new = V.copy()
            _, deltas, _ = sw.backup_slabs(op, every, V, every, new, policy=policy)
            assert (new <= V).all()
            V, evaluations = new, evaluations + 1
            if deltas.max() == 0:
                break


def test_evaluation_sweeps_end_on_the_plain_sweeps_fixed_point_bit_for_bit(grid_and_op):
    """Modified policy iteration from saturated: whatever the number of evaluation sweeps,
    the values descend and end, at the first full sweep that changes nothing, on the plain
    sweeps' greatest fixed point and their codes, bit for bit, in fewer full sweeps."""
    grid, arrays, op = grid_and_op
    V_plain, codes_plain, n_plain = _solve(op)
    for m in (1, 4, 50):
        V, codes, full, evaluations = _modified(op, m)
        assert_array_equal(V, V_plain)
        assert_array_equal(codes, codes_plain)
        assert full < n_plain and evaluations > 0


def test_robot1_inner_is_the_slab_with_robot1_innermost(model):
    grid, arrays, op = model
    nx, ny, nt, nr, nph = grid.shape5
    W = np.random.default_rng(3).integers(0, 65535, (op.n_slabs, op.slab_size)).astype(np.uint16)
    want = W.reshape(-1, ny, ny, nt, nt, nr, nph).transpose(0, 2, 4, 5, 6, 3, 1)
    assert_array_equal(sw.robot1_inner(op, W), want.reshape(W.shape))


def _jacobi(op, C):
    """One application of the operator to the flat values C: (values, codes)."""
    window = C.reshape(op.n_slabs, op.slab_size)
    out = window.copy()
    policy, _, _ = sw.backup_slabs(op, np.arange(op.n_slabs), window, np.arange(op.n_slabs),
                                   out, jacobi=True)
    return out.ravel(), policy.ravel()


def _solve(op, jacobi=False, start=None):
    V = sw.initial_values(op) if start is None else start.copy()
    row = np.arange(op.n_slabs)
    for n in range(1, 5000):
        new = V.copy()
        policy, deltas, _ = sw.backup_slabs(op, np.arange(op.n_slabs), V, row, new, jacobi)
        V = new
        if deltas.max() == 0:
            return V.ravel(), policy.ravel(), n
    raise AssertionError("no fixed point")


def test_backup_equals_the_written_out_backup_on_sampled_states(model):
    grid, arrays, op = model
    rng = np.random.default_rng(0)
    C = rng.integers(0, 60000, grid.n_states).astype(np.uint16)
    values, codes = _jacobi(op, C)
    kinds = np.array([ts.state_kind(s, np.array(grid.shape8), arrays["final5"],
                                    arrays["teleport"] >= 0, arrays["reverse"])
                      for s in range(grid.n_states)])
    zone = grid.kick_zone()[ts.unravel(grid, np.arange(grid.n_states))[:, 6],
                            ts.unravel(grid, np.arange(grid.n_states))[:, 7]]
    picks = []
    for kind in range(4):
        for z in (False, True):
            where = np.flatnonzero((kinds == kind) & (zone == z))
            if where.size:
                picks += list(rng.choice(where, min(60, where.size), replace=False))
    assert len(picks) > 200
    for s in picks:
        v, code = reference_backup(grid, arrays, C, s)
        assert abs(int(values[s]) - v) <= 1, (s, values[s], v)
        assert codes[s] == code, (s, codes[s], code)


TINY = ts.ScoringGrid(n_x=3, n_y=2, n_theta=3, r_edges=(150.0, 250.0, 950.0, 3150.0),
                      phi_edges=(-95.0, -35.0, 35.0, 95.0))


@pytest.fixture(scope="module")
def tiny_arrays():
    """The tables of a 2,916-state grid; final and ball-out states are made by hand (no cell of
    so coarse a grid passes the kicking test or the 32-corner test) so that all four kinds
    occur. Read-only for the tests that share it."""
    arrays, _ = es.table_arrays(TINY, 2000, 1000, 0.01, 0, 100, "literal")   # any reverse states
    final5 = np.zeros(TINY.shape5, dtype=bool)
    final5[2, :, 1, 0, 1] = True          # facing the goal from the last x cell, in the zone
    arrays["final5"] = final5.ravel()
    teleport = np.full(TINY.shape5, -1, dtype=np.int8)
    teleport[0, :, 0, 2, :] = 1           # at the left wall facing away, the ball far: out
    arrays["teleport"] = teleport.ravel()
    assert arrays["reverse"].any()
    return arrays


@pytest.fixture(params=["tiny", pytest.param("coarse", marks=pytest.mark.slow)])
def grid_and_op(request, tiny_arrays):
    """The tiny grid with its hand-made final and ball-out states (seconds), and under ``slow``
    the coarse grid, whose tables have them of their own (a minute)."""
    if request.param == "tiny":
        return TINY, tiny_arrays, sw.Sweep8.from_arrays(TINY, tiny_arrays)
    return request.getfixturevalue("model")


def test_fixed_point_is_the_same_for_gauss_seidel_and_jacobi_sweeps(grid_and_op):
    grid, arrays, op = grid_and_op
    V_gs, pol_gs, n_gs = _solve(op)
    V_j, pol_j, n_j = _solve(op, jacobi=True)
    # a monotone operator from above ends on its greatest fixed point either way
    assert_array_equal(V_gs, V_j)
    assert n_gs < n_j
    values, codes = _jacobi(op, V_gs)
    assert_array_equal(values, V_gs)             # a fixed point of the operator
    assert_array_equal(codes, pol_j)
    # every kind of state is in the fixed point: final, ball-out (teleported), reverse, moves
    assert {ts.FINAL_CODE, ts.BALL_OUT_CODE, ts.REVERSE_CODE} <= set(codes.tolist())
    assert (codes < ts.N_JOINT).any()
    # the written-out backup agrees at the fixed point too
    rng = np.random.default_rng(1)
    for s in rng.choice(grid.n_states, 300, replace=False):
        v, code = reference_backup(grid, arrays, V_gs, s)
        assert abs(int(V_gs[s]) - v) <= 1 and codes[s] == code
    finite = V_gs < fm.SATURATED
    assert finite.sum() > grid.n_states // 2 and (V_gs == 0).sum() == (codes == ts.FINAL_CODE).sum()


# a 4 x 2 field with three headings (5,184 states): room for the cycle below. Its cells are too
# coarse for the kicking test, so final states are made by hand (facing the goal from the last
# x cell, the ball close ahead), as on the tiny grid: values then spread from them
SMALL = ts.ScoringGrid(n_x=4, n_y=2, n_theta=3, r_edges=(150.0, 250.0, 950.0, 3150.0),
                       phi_edges=(-95.0, -35.0, 35.0, 95.0))


@pytest.fixture(scope="module")
def small_arrays():
    arrays, _ = es.table_arrays(SMALL, 4000, 2000, 0.01, 0, 100)
    final5 = np.zeros(SMALL.shape5, dtype=bool)
    final5[3, :, 1, 0, 1] = True
    arrays["final5"] = final5.ravel()
    return arrays


def test_a_zero_cost_reverse_cycle_stays_saturated_from_above_and_not_from_zero(small_arrays):
    """Two relative configurations whose P_rev rows lead into each other (Fig. 6.28): from
    saturated values the cycle, with no action out of it, keeps 655.35 steps; sweeps from 0
    would leave it at 0, as if it scored."""
    grid, arrays = SMALL, small_arrays
    nx, ny, nt, nr, nph = grid.shape5
    # Robot1 at (2, 1, theta 2), Robot2 at (3, 1, theta 2), ball in (r 2, phi 2); swapped:
    # Robot1 (3, 1, 2), Robot2 (2, 1, 2), ball (r 2, phi 0)
    a = np.ravel_multi_index((2 - 3 + nx - 1, ny - 1, 2, 2, 2, 2), grid.shape_relative)
    b = np.ravel_multi_index((3 - 2 + nx - 1, ny - 1, 2, 2, 2, 0), grid.shape_relative)
    arr = dict(arrays)
    reverse = np.zeros_like(arrays["reverse"])
    reverse[[a, b]] = True
    ptr = np.zeros(reverse.size + 1, dtype=np.int64)
    ptr[a + 1:] += 1
    ptr[b + 1:] += 1
    arr.update(reverse=reverse, rev_ptr=ptr, rev_cell=np.array(sorted(
        [(a, 2 * nph + 0), (b, 2 * nph + 2)])).T[1].astype(np.int16),
               rev_count=np.ones(2, np.uint8), rev_total=np.ones(reverse.size, np.uint8))
    op = sw.Sweep8.from_arrays(grid, arr)
    s_a = ts.state_index(grid, [2, 3, 1, 1, 2, 2, 2, 2])
    s_b = ts.state_index(grid, [3, 2, 1, 1, 2, 2, 2, 0])
    V, codes, _ = _solve(op)
    assert V[s_a] == V[s_b] == fm.SATURATED
    assert codes[s_a] == codes[s_b] == ts.REVERSE_CODE
    V0, _, _ = _solve(op, start=np.zeros_like(sw.initial_values(op)))
    assert V0[s_a] == V0[s_b] == 0
    # the rest of the map is untouched by where the cycle starts; values did spread from the
    # final states (not a map saturated throughout)
    others = np.setdiff1d(np.arange(grid.n_states), [s_a, s_b])
    assert (V0[others] <= V[others]).all()
    assert (V[others] < fm.SATURATED).sum() > grid.n_states // 2


def test_initial_values_and_neighbours(model):
    grid, arrays, op = model
    V = sw.initial_values(op).ravel()
    kinds = ts.unravel(grid, np.flatnonzero(V == 0))
    s5 = np.ravel_multi_index((kinds[:, 1], kinds[:, 3], kinds[:, 5], kinds[:, 6], kinds[:, 7]),
                              grid.shape5)
    assert arrays["final5"][s5].all() and (V == 0).sum() == arrays["final5"].sum() * 90
    assert set(V[V > 0]) == {fm.SATURATED}
    nx = grid.n_x
    assert op.neighbours(0) == sorted({0, 1, nx, nx + 1})
    assert op.neighbours(1 * nx + 4) == sorted({4 * nx + 1} | {a * nx + b for a in (0, 1, 2)
                                                                for b in (3, 4, 5)})


def test_the_sweep_equals_the_materialised_backup_of_every_state_on_a_tiny_grid(tiny_arrays):
    """Every state of a 2,916-state grid, every joint action's successors enumerated, from
    random values; final and ball-out states are made by hand (no cell of so coarse a grid
    passes the kicking test or the 32-corner test) so that all four kinds occur."""
    arrays = tiny_arrays
    op = sw.Sweep8.from_arrays(TINY, arrays)
    rng = np.random.default_rng(4)
    C = rng.integers(0, 60000, TINY.n_states).astype(np.uint16)
    values, codes = _jacobi(op, C)
    expected = [reference_backup(TINY, arrays, C, s) for s in range(TINY.n_states)]
    want_v = np.array([v for v, _ in expected])
    want_c = np.array([c for _, c in expected])
    assert np.abs(values.astype(int) - want_v).max() <= 1
    assert_array_equal(codes, want_c)
    assert {ts.FINAL_CODE, ts.BALL_OUT_CODE, ts.REVERSE_CODE} <= set(codes.tolist())
    assert (codes < ts.FIRST_JOINT_KICK).sum() > 0 and (
        (codes >= ts.FIRST_JOINT_KICK) & (codes < ts.N_JOINT)).sum() > 0


def test_vector_distortions_are_eq_3_22_of_the_written_out_costs_on_a_tiny_grid(tiny_arrays):
    """Every vector of the tiny grid: d(s, a) = Q(s, a) - Q(s, pi(s)) in units, each Q rounded
    as the backup rounds it, not-allowed actions saturated, zero at virtual and final states
    (Sec. 6.5.1), in Eq. 6.21's vector and element order."""
    arrays = tiny_arrays
    op = sw.Sweep8.from_arrays(TINY, arrays)
    C = np.random.default_rng(5).integers(0, 60000, TINY.n_states).astype(np.uint16)
    _, codes = _jacobi(op, C)
    ordinary = codes < ts.N_JOINT
    codes[ordinary & (np.random.default_rng(6).random(codes.size) < 0.2)] = 3   # not greedy
    window = C.reshape(op.n_slabs, op.slab_size)
    ny = TINY.shape5[1]
    got = np.concatenate([
        np.stack([sw.vector_distortions(op, slab, y2, window, np.arange(op.n_slabs),
                                        codes.reshape(op.n_slabs, -1)[slab])[y1]
                  for y1 in range(ny) for y2 in range(ny)])
        for slab in range(op.n_slabs)])          # vectors in Eq. 6.21's order
    Q = np.zeros((TINY.n_states, ts.N_JOINT))
    for s in np.flatnonzero(ordinary):
        q = reference_action_costs(TINY, arrays, C, s)
        Q[s] = np.where(np.isfinite(q), np.minimum(fm.SATURATED, np.floor(q + 0.5)),
                        fm.SATURATED)
    policy = np.where(ordinary, codes, 0).astype(np.int64)
    want = vqd.state_value_distortion_from_q(-Q, policy, ~ordinary)   # rewards: -costs
    want = want.reshape(got.shape)
    assert np.abs(got - want).max() <= 1
    assert (got == want).mean() > 0.999
    assert (got[ordinary.reshape(got.shape[:2])] < 0).any()           # where pi is not greedy
    assert not got[~ordinary.reshape(got.shape[:2])].any()
    assert (got == fm.SATURATED - Q[np.arange(Q.shape[0]), policy].reshape(
        got.shape[:2])[..., None]).any()                             # a not-allowed action
