"""The factored Bellman backup of the 8-D scoring map (Eq. 6.16-6.18), formed on the fly, one
(x1, x2) slab at a time (the thesis's 196 files).

Values are the thesis's fixed point (Sec. 6.4.6): uint16 costs to go, -1 step = 100 units,
saturating at 65,535. A state's kind (``tasks.scoring.state_kind``) decides its backup:
- final: 0;
- ball-out: the value of its teleport target (same slab, an inner r interval), no cost;
- reverse: the P_rev average of the swapped states (Robot1 and Robot2 exchange names, the
  ball as Robot1 saw it), no cost; the swapped state lies in slab (x2, x1);
- ordinary, ball in the kick zone: the three kicks (Robot1 Stay), the ball to P_kick's cell;
- ordinary elsewhere: the 70 walk pairs. For each Robot2 walk a2 and each Robot1 successor
  pose q the sum over Robot2's and the ball's successors, E[q, a2], is formed once per Robot2
  part (x2, y2, theta2, r, phi) of the slab and shared by its 135 Robot1 parts; a pair's cost
  is 100 + sum over Robot1's rows of p E[a2, q(row)]. An action with a successor outside the
  grid or the ball out of the (r, phi) domain is not allowed; no allowed action saturates.
  Ties go to the lowest joint action index.

Sweep order. Slabs read the previous sweep's values of the other slabs (Jacobi between slabs)
and their own newest values (Gauss-Seidel inside the slab, Robot2 part outer, Robot1 part
inner), so a sweep's result does not depend on how many workers share the slabs or when each
runs. Start from saturated values (descending): zero-cost cycles through reverse states exist
(Fig. 6.28), and from V = 0 such a cycle keeps its 0 although it never reaches a final state;
from above, the sweeps end at the greatest fixed point, where a cycle without an exit stays
saturated (tested on a hand-made cycle).

The kernel reads the other slabs through a window: ``window[row[s]]`` is slab s's previous
values (all slabs in one process; only the up to ten a slab needs in a distributed task),
and the same values reordered Robot1 part innermost (``robot1_inner``: j2, k2, r, phi, k1,
j1), made once a sweep, in which each (Robot2 row, ball row) term of E is one contiguous
run of a Robot2 part's ny nt values: the sums over Robot2's and the ball's successors and
then over Robot1's rows run vectorised across the Robot1 parts (4-5 times faster a slab on
the thesis's grid than a state at a time, ``benchmarks/bench_scoring_sweep_kernel.py``).
The bit-for-bit contract is the order of every sum: E over Robot2's rows, inside them the
ball's, from 0; a cost 100 + Robot1's rows in table order; no fused multiply-add (numba
without fastmath), so each value and code is that of the scalar sums in this order.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ..mdp.factored import SATURATED, allowed_blocks
from . import scoring as ts

STEP_UNITS = 100   # -1 step on the 16-bit values (Sec. 6.4.6)


@dataclass
class Sweep8:
    """The arrays the 8-D backup reads, from a scoring tables store (``experiments.scoring``).
    Robot rows are regrouped per theta interval: Robot1's successor poses q = (Delta i,
    Delta j, theta') of its 7 walks are listed once (``q_*``) and each walk's rows point into
    that list."""

    shape5: tuple
    # Robot1: per theta1 k the candidate successor poses, and per (walk, k) rows into them
    q_ptr: np.ndarray
    q_di: np.ndarray
    q_dj: np.ndarray
    q_k: np.ndarray
    r1_ptr: np.ndarray
    r1_q: np.ndarray
    r1_p: np.ndarray
    r1_di_min: np.ndarray
    r1_di_max: np.ndarray
    r1_dj_min: np.ndarray
    r1_dj_max: np.ndarray
    # Robot2: rows per (walk, k)
    r2_ptr: np.ndarray
    r2_di: np.ndarray
    r2_dj: np.ndarray
    r2_k: np.ndarray
    r2_p: np.ndarray
    r2_di_min: np.ndarray
    r2_di_max: np.ndarray
    r2_dj_min: np.ndarray
    r2_dj_max: np.ndarray
    # the ball under Robot2's walks, per (walk, h, l); ball_ok: no "out" row
    b_ptr: np.ndarray
    b_h: np.ndarray
    b_l: np.ndarray
    b_p: np.ndarray
    ball_ok: np.ndarray
    kick_zone: np.ndarray     # (n_r * n_phi,) bool
    kick_cells: np.ndarray    # (3, 2)
    final5: np.ndarray
    teleport5: np.ndarray     # int8, -1: not ball-out
    reverse: np.ndarray       # per relative configuration
    rev_ptr: np.ndarray
    rev_cell: np.ndarray
    rev_count: np.ndarray
    rev_total: np.ndarray

    @classmethod
    def from_arrays(cls, grid: ts.ScoringGrid, arrays: dict) -> Sweep8:
        nt = grid.n_theta
        robot = tuple(arrays[n] for n in ("robot_ptr", "robot_di", "robot_dj", "robot_k",
                                          "robot_p"))

        def bounds(ptr, v):
            lo = np.array([v[a:b].min() if b > a else 0 for a, b in zip(ptr[:-1], ptr[1:])])
            hi = np.array([v[a:b].max() if b > a else 0 for a, b in zip(ptr[:-1], ptr[1:])])
            return lo.astype(np.int64), hi.astype(np.int64)

        p1, di1, dj1, k1, pr1 = ts.walk_rows(robot, ts.ROBOT1_ACTIONS.names, nt)
        q_ptr, q_di, q_dj, q_k, r1_q = [0], [], [], [], np.empty(p1[-1], np.int64)
        for k in range(nt):
            seen = {}
            for a in range(ts.N_ROBOT1):
                for r in range(p1[a * nt + k], p1[a * nt + k + 1]):
                    key = (di1[r], dj1[r], k1[r])
                    if key not in seen:
                        seen[key] = len(seen)
                    r1_q[r] = seen[key]
            for (a, b, c) in seen:
                q_di.append(a), q_dj.append(b), q_k.append(c)
            q_ptr.append(q_ptr[-1] + len(seen))
        p2, di2, dj2, k2, pr2 = ts.walk_rows(robot, ts.ROBOT2_WALKS.names, nt)
        bptr, bh, bl, bp = (arrays[n] for n in ("ball_ptr", "ball_h", "ball_l", "ball_p"))
        ball_ok = allowed_blocks(bptr, bh)
        return cls(grid.shape5, np.array(q_ptr, np.int64), np.array(q_di, np.int64),
                   np.array(q_dj, np.int64), np.array(q_k, np.int64), p1, r1_q, pr1,
                   *bounds(p1, di1), *bounds(p1, dj1), p2, di2, dj2, k2, pr2,
                   *bounds(p2, di2), *bounds(p2, dj2), np.asarray(bptr, np.int64),
                   np.asarray(bh, np.int64), np.asarray(bl, np.int64),
                   np.asarray(bp, np.float64), ball_ok, grid.kick_zone().ravel(),
                   np.asarray(arrays["kick_cells"], np.int64),
                   np.asarray(arrays["final5"], bool), np.asarray(arrays["teleport"], np.int8),
                   np.asarray(arrays["reverse"], bool), np.asarray(arrays["rev_ptr"], np.int64),
                   # P_rev as stored: int16 cells, uint8 counts (50 M rows: 150 MB, not 800)
                   np.asarray(arrays["rev_cell"], np.int16),
                   np.asarray(arrays["rev_count"], np.uint8),
                   np.asarray(arrays["rev_total"], np.uint8))

    @property
    def shape8(self) -> tuple:
        nx, ny, nt, nr, nph = self.shape5
        return (nx, nx, ny, ny, nt, nt, nr, nph)

    @property
    def n_slabs(self) -> int:
        return self.shape5[0] ** 2

    @property
    def slab_size(self) -> int:
        nx, ny, nt, nr, nph = self.shape5
        return ny * ny * nt * nt * nr * nph

    def neighbours(self, slab: int) -> list[int]:
        """The slabs whose previous values slab ``slab`` reads: its 3 x 3 neighbourhood in
        (x1, x2) and the swapped slab (x2, x1) of its reverse states."""
        nx = self.shape5[0]
        i1, i2 = divmod(slab, nx)
        out = {i2 * nx + i1}
        for a in (-1, 0, 1):
            for b in (-1, 0, 1):
                if 0 <= i1 + a < nx and 0 <= i2 + b < nx:
                    out.add((i1 + a) * nx + i2 + b)
        return sorted(out)

    def args(self):
        return (np.array(self.shape5, dtype=np.int64), self.q_ptr, self.q_di, self.q_dj,
                self.q_k, self.r1_ptr, self.r1_q, self.r1_p, self.r1_di_min, self.r1_di_max,
                self.r1_dj_min, self.r1_dj_max, self.r2_ptr, self.r2_di, self.r2_dj, self.r2_k,
                self.r2_p, self.r2_di_min, self.r2_di_max, self.r2_dj_min, self.r2_dj_max,
                self.b_ptr, self.b_h, self.b_l, self.b_p, self.ball_ok, self.kick_zone,
                self.kick_cells, self.final5, self.teleport5, self.reverse, self.rev_ptr,
                self.rev_cell, self.rev_count, self.rev_total)


@numba.njit(cache=True)
def _slab(slab, window, window_t, row, cur, policy, src, src_t, write_t, evaluate, shape5,
          q_ptr, q_di, q_dj, q_k, r1_ptr, r1_q, r1_p, r1_di_min, r1_di_max, r1_dj_min, r1_dj_max, r2_ptr,
          r2_di, r2_dj, r2_k, r2_p, r2_di_min, r2_di_max, r2_dj_min, r2_dj_max, b_ptr, b_h, b_l,
          b_p, ball_ok, kick_zone, kick_cells, final5, teleport5, reverse, rev_ptr, rev_cell,
          rev_count, rev_total):
    """Back up every state of one slab into ``cur`` (its values) and ``policy`` (its map
    codes), reading the slab's own values from ``src`` and ``src_t`` (the same values in the
    Robot1-inner order of ``robot1_inner``): ``cur`` and a copy written as it goes
    (``write_t``; Gauss-Seidel inside the slab) or its previous values (Jacobi). Returns
    (largest change, states changed). With ``evaluate`` an ordinary state is backed up by the
    action ``policy`` holds for it (an evaluation sweep, ``backup_slabs``) instead of the
    cheapest, its cost the same sums as the full backup's.

    A Robot2 part's states read no other state of the same part but themselves (a kick into
    the own cell, a reverse state of a diagonal slab swapped onto itself), so each part's
    Robot1 parts are backed up together, vectorised, before any of them is written."""
    nx, ny, nt, nr, nph = shape5[0], shape5[1], shape5[2], shape5[3], shape5[4]
    i1, i2 = slab // nx, slab % nx
    n_walk2 = (r2_ptr.size - 1) // nt
    n_cell = nr * nph
    p1 = ny * nt                       # Robot1 parts, q = k1 * ny + j1
    s_h, s_k2 = nph, nr * nph
    s_k1 = nt * s_k2
    s_j2 = nt * s_k1
    s_j1 = ny * s_j2
    n_walk1 = (r1_ptr.size - 1) // nt
    E = np.empty(3 * p1 * n_walk2)              # [Delta i1 + 1, k1', j1', a2]
    run = np.empty(p1)
    Q = np.empty(n_walk1 * p1 * n_walk2)        # [a1, k1, j1, a2]
    best_w = np.empty((2, p1 * n_walk2))        # per (q, a2): the cheapest Robot1 walk
    walk_w = np.empty((2, p1 * n_walk2), dtype=np.int64)
    turned_v = np.empty(p1 * n_walk2)           # the same per (a2, q)
    turned_a = np.empty(p1 * n_walk2, dtype=np.int64)
    best = np.empty((2, p1))                    # per q: the cheapest, its joint action (row 0)
    code = np.empty((2, p1), dtype=np.int64)
    max_terms = 0
    for key in range(r2_ptr.size - 1):
        max_terms = max(max_terms, r2_ptr[key + 1] - r2_ptr[key])
    rows_b = 0
    for key in range(b_ptr.size - 1):
        rows_b = max(rows_b, b_ptr[key + 1] - b_ptr[key])
    t_row = np.empty(max_terms * rows_b, dtype=np.int64)
    t_off = np.empty(max_terms * rows_b, dtype=np.int64)
    t_w = np.empty(max_terms * rows_b)
    delta, changed = 0, 0
    for j2 in range(ny):
        for k2 in range(nt):
            for h in range(nr):
                for l in range(nph):
                    s5 = (((i2 * ny + j2) * nt + k2) * nr + h) * nph + l
                    part = ((j2 * nt + k2) * nr + h) * nph + l
                    base2 = j2 * s_j2 + k2 * s_k2 + h * s_h + l   # offset of Robot1 part (0, 0)
                    cell = h * nph + l
                    final, tele = final5[s5], teleport5[s5]
                    if not final and tele < 0 and evaluate:
                        _policy_costs(i1, i2, j2, k2, h, l, base2, s_j1, s_k1, policy,
                                      kick_zone[cell], part - cell, window_t, row, src_t,
                                      shape5, q_ptr, q_di, q_dj, q_k, r1_ptr, r1_q, r1_p,
                                      r1_di_min, r1_di_max, r1_dj_min, r1_dj_max, r2_ptr, r2_di,
                                      r2_dj, r2_k, r2_p, r2_di_min, r2_di_max, r2_dj_min,
                                      r2_dj_max, b_ptr, b_h, b_l, b_p, ball_ok, kick_cells, E,
                                      run, t_row, t_off, t_w, best, code)
                    elif not final and tele < 0:
                        if kick_zone[cell]:
                            best[0, :] = np.inf
                            code[0, :] = 0
                            for kick_i in range(kick_cells.shape[0]):
                                kpart = part - cell + kick_cells[kick_i, 0] * nph \
                                    + kick_cells[kick_i, 1]
                                for q in range(p1):
                                    v = STEP_UNITS + float(src_t[kpart * p1 + q])
                                    if v < best[0, q]:
                                        best[0, q] = v
                                        code[0, q] = ts.FIRST_JOINT_KICK + kick_i
                        else:
                            _part_sums(i1, i2, j2, k2, h, l, window_t, row, src_t, shape5,
                                       r2_ptr, r2_di, r2_dj, r2_k, r2_p, r2_di_min, r2_di_max,
                                       r2_dj_min, r2_dj_max, b_ptr, b_h, b_l, b_p, ball_ok, E,
                                       run, t_row, t_off, t_w)
                            _part_costs(Q, E, i1, shape5, n_walk2, q_ptr, q_di, q_dj, q_k,
                                        r1_ptr, r1_q, r1_p, r1_di_min, r1_di_max, r1_dj_min,
                                        r1_dj_max)
                            _cheapest(Q, n_walk1, n_walk2, best_w, walk_w, turned_v,
                                      turned_a, best, code)
                    for k1 in range(nt):
                        for j1 in range(ny):
                            q = k1 * ny + j1
                            off = base2 + j1 * s_j1 + k1 * s_k1
                            old = int(src[off])
                            if final:
                                new, c_new = 0, ts.FINAL_CODE
                            elif tele >= 0:
                                new = int(src_t[(part + (tele - h) * s_h) * p1 + q])
                                c_new = ts.BALL_OUT_CODE
                            else:
                                c = (((((i1 - i2 + nx - 1) * (2 * ny - 1) + j1 - j2 + ny - 1)
                                       * nt + k1) * nt + k2) * nr + h) * nph + l
                                if reverse[c]:
                                    new = _reverse_value(c, i1, i2, j1, j2, k1, k2, window, row,
                                                         src, shape5, rev_ptr, rev_cell,
                                                         rev_count, rev_total)
                                    c_new = ts.REVERSE_CODE
                                else:
                                    new, c_new = _units(best[0, q]), code[0, q]
                            policy[off] = c_new
                            d = abs(new - old)
                            if d > 0:
                                changed += 1
                                delta = max(delta, d)
                            cur[off] = new
                            if write_t:
                                src_t[part * p1 + q] = new
    return delta, changed


@numba.njit(cache=True)
def _policy_costs(i1, i2, j2, k2, h, l, base2, s_j1, s_k1, policy, kicks, part0, window_t, row,
                  src_t, shape5, q_ptr, q_di, q_dj, q_k, r1_ptr, r1_q, r1_p, r1_di_min,
                  r1_di_max, r1_dj_min, r1_dj_max, r2_ptr, r2_di, r2_dj, r2_k, r2_p, r2_di_min,
                  r2_di_max, r2_dj_min, r2_dj_max, b_ptr, b_h, b_l, b_p, ball_ok, kick_cells, E,
                  run, t_row, t_off, t_w, best, code):
    """best[0, q], code[0, q]: the cost of the action ``policy`` holds at each Robot1 part q
    of a Robot2 part (base offset ``base2``), formed as the full backup forms it: a kick as
    in ``_slab``, a walk pair from ``_walk_sums`` (only the Robot2 walks the part's policy
    uses) and Robot1's rows in table order as ``_part_costs`` adds them, so an action's cost
    is bit for bit the one the full backup compares."""
    nx, ny, nt, nph = shape5[0], shape5[1], shape5[2], shape5[4]
    p1 = ny * nt
    n_walk2 = (r2_ptr.size - 1) // nt
    used = np.zeros((n_walk2, 3), dtype=np.bool_)     # per (a2, Delta i1 + 1)
    for q in range(p1):
        c = int(policy[base2 + (q % ny) * s_j1 + (q // ny) * s_k1])
        code[0, q] = c
        if c < ts.FIRST_JOINT_KICK and not kicks:
            key1 = (c // n_walk2) * nt + q // ny
            for r in range(r1_ptr[key1], r1_ptr[key1 + 1]):
                used[c % n_walk2, q_di[q_ptr[q // ny] + r1_q[r]] + 1] = True
    if not kicks:
        for a2 in range(n_walk2):
            if used[a2, 0] or used[a2, 1] or used[a2, 2]:
                _walk_sums(a2, used[a2], i1, i2, j2, k2, h, l, window_t, row, src_t, shape5,
                           r2_ptr, r2_di, r2_dj, r2_k, r2_p, r2_di_min, r2_di_max, r2_dj_min,
                           r2_dj_max, b_ptr, b_h, b_l, b_p, ball_ok, E, run, t_row, t_off, t_w)
    for q in range(p1):
        c = code[0, q]
        k1, j1 = q // ny, q % ny
        if kicks:   # the kick zone's backup compares kicks only (a stored walk: none yet)
            kick_i = c - ts.FIRST_JOINT_KICK
            if 0 <= kick_i < kick_cells.shape[0]:
                kpart = part0 + kick_cells[kick_i, 0] * nph + kick_cells[kick_i, 1]
                best[0, q] = STEP_UNITS + float(src_t[kpart * p1 + q])
            else:
                best[0, q] = np.inf
            continue
        if c >= ts.FIRST_JOINT_KICK:
            best[0, q] = np.inf
            continue
        a1, a2 = c // n_walk2, c % n_walk2
        key1 = a1 * nt + k1
        if (i1 + r1_di_min[key1] < 0 or i1 + r1_di_max[key1] >= nx
                or j1 + r1_dj_min[key1] < 0 or j1 + r1_dj_max[key1] >= ny):
            best[0, q] = np.inf
            continue
        cost = float(STEP_UNITS)
        for r in range(r1_ptr[key1], r1_ptr[key1 + 1]):
            e = q_ptr[k1] + r1_q[r]
            cost += r1_p[r] * E[((q_di[e] + 1) * p1 + q_k[e] * ny + j1 + q_dj[e]) * n_walk2
                                + a2]
        best[0, q] = cost


@numba.njit(cache=True)
def _part_sums(i1, i2, j2, k2, h, l, window_t, row, src_t, shape5, r2_ptr, r2_di, r2_dj, r2_k,
               r2_p, r2_di_min, r2_di_max, r2_dj_min, r2_dj_max, b_ptr, b_h, b_l, b_p, ball_ok,
               E, run, t_row, t_off, t_w):
    """E[((Delta i1 + 1) p1 + q) n_walk2 + a2] = sum over Robot2's rows and the ball's rows of
    p C(successor) for Robot2 walk a2 and each Robot1 pose q = k1' ny + j1' (inf: a2 not
    allowed here), every walk a2 (``_walk_sums``)."""
    rows_x = np.ones(3, dtype=np.bool_)
    for a2 in range((r2_ptr.size - 1) // shape5[2]):
        _walk_sums(a2, rows_x, i1, i2, j2, k2, h, l, window_t, row, src_t, shape5, r2_ptr,
                   r2_di, r2_dj, r2_k, r2_p, r2_di_min, r2_di_max, r2_dj_min, r2_dj_max, b_ptr,
                   b_h, b_l, b_p, ball_ok, E, run, t_row, t_off, t_w)


@numba.njit(cache=True)
def _walk_sums(a2, rows_x, i1, i2, j2, k2, h, l, window_t, row, src_t, shape5, r2_ptr, r2_di,
               r2_dj, r2_k, r2_p, r2_di_min, r2_di_max, r2_dj_min, r2_dj_max, b_ptr, b_h, b_l,
               b_p, ball_ok, E, run, t_row, t_off, t_w):
    """``_part_sums``'s E for one Robot2 walk a2 and the Robot1 x-offsets Delta i1 with
    ``rows_x[Delta i1 + 1]`` (the others are left as they are). Each (Robot2 row, ball row) term, Robot2's
    rows outer and the ball's inner, adds one contiguous run of the p1 = ny nt values of a
    Robot2 part to all q at once, from 0: each sum is the scalar sum in this order, bit for
    bit."""
    nx, ny, nt, nr, nph = shape5[0], shape5[1], shape5[2], shape5[3], shape5[4]
    p1 = ny * nt
    n_walk2 = (r2_ptr.size - 1) // nt
    own = i1 * nx + i2
    key2 = a2 * nt + k2
    bkey = (a2 * nr + h) * nph + l
    if not (ball_ok[bkey] and i2 + r2_di_min[key2] >= 0 and i2 + r2_di_max[key2] < nx
            and j2 + r2_dj_min[key2] >= 0 and j2 + r2_dj_max[key2] < ny):
        for x in range(3 * p1):
            E[x * n_walk2 + a2] = np.inf
        return
    n_terms = 0
    for r in range(r2_ptr[key2], r2_ptr[key2 + 1]):
        for b in range(b_ptr[bkey], b_ptr[bkey + 1]):
            t_row[n_terms] = r2_di[r]
            t_off[n_terms] = ((((j2 + r2_dj[r]) * nt + r2_k[r]) * nr + b_h[b]) * nph
                              + b_l[b]) * p1
            t_w[n_terms] = r2_p[r] * b_p[b]
            n_terms += 1
    for di1 in range(-1, 2):
        if not rows_x[di1 + 1]:
            continue
        ii = i1 + di1
        e0 = (di1 + 1) * p1 * n_walk2 + a2
        if ii < 0 or ii >= nx:
            for q in range(p1):
                E[e0 + q * n_walk2] = np.inf
            continue
        run[:] = 0.0
        for t in range(n_terms):
            slab = ii * nx + i2 + t_row[t]
            arr = src_t if slab == own else window_t[row[slab]]
            w, vals = t_w[t], arr[t_off[t]:t_off[t] + p1]
            for q in range(p1):
                run[q] += w * vals[q]
        for q in range(p1):
            E[e0 + q * n_walk2] = run[q]


@numba.njit(cache=True)
def _part_costs(Q, E, i1, shape5, n_walk2, q_ptr, q_di, q_dj, q_k, r1_ptr, r1_q, r1_p,
                r1_di_min, r1_di_max, r1_dj_min, r1_dj_max):
    """Q[((a1 nt + k1) ny + j1) n_walk2 + a2] = 100 + sum over Robot1's rows of
    p E[q(row), a2], the cost of walk pair (a1, a2) at every Robot1 part (k1, j1) of a Robot2
    part (inf: not allowed), Robot1's rows in table order (each cost the scalar sum in that
    order, bit for bit). A row adds one contiguous run of E to one of Q: its j1 and a2."""
    nx, ny, nt = shape5[0], shape5[1], shape5[2]
    p1 = ny * nt
    for a1 in range((r1_ptr.size - 1) // nt):
        for k1 in range(nt):
            key1 = a1 * nt + k1
            lo, hi = max(0, -r1_dj_min[key1]), min(ny, ny - r1_dj_max[key1])
            if i1 + r1_di_min[key1] < 0 or i1 + r1_di_max[key1] >= nx:
                hi = lo
            q0 = (a1 * nt + k1) * ny * n_walk2
            Q[q0:q0 + ny * n_walk2] = np.inf
            if hi <= lo:
                continue
            q_lo, n = q0 + lo * n_walk2, (hi - lo) * n_walk2
            Qs = Q[q_lo:q_lo + n]           # slices: the loops below vectorise
            Qs[:] = STEP_UNITS
            for r in range(r1_ptr[key1], r1_ptr[key1 + 1]):
                e = q_ptr[k1] + r1_q[r]
                e_lo = ((q_di[e] + 1) * p1 + q_k[e] * ny + lo + q_dj[e]) * n_walk2
                Es = E[e_lo:e_lo + n]
                p = r1_p[r]
                for x in range(n):
                    Qs[x] += p * Es[x]


@numba.njit(cache=True)
def _cheapest(Q, n_walk1, n_walk2, best_w, walk_w, turned_v, turned_a, best, code):
    """best[q], code[q]: the lowest of the walk pairs' costs Q (``_part_costs``) at each
    Robot1 part q and its joint action a1 n_walk2 + a2, ties to the lowest (as a scan of the
    70 in order): first per (q, a2) over a1, then, the (q, a2) table turned to (a2, q), per
    q over a2, both vectorised across their rows. Each step writes the other of two rows
    (``best_w``, ``walk_w``: (2, p1 n_walk2); ``best``, ``code``: (2, p1)) whole, not a
    masked store into its own (slow on some CPUs)."""
    m, p1 = best_w.shape[1], best.shape[1]
    best_w[0, :] = np.inf
    walk_w[0, :] = 0
    for a1 in range(n_walk1):
        Qa = Q[a1 * m:(a1 + 1) * m]
        b_in, w_in = best_w[a1 % 2], walk_w[a1 % 2]
        b_out, w_out = best_w[1 - a1 % 2], walk_w[1 - a1 % 2]
        for x in range(m):
            v, b, w = Qa[x], b_in[x], w_in[x]
            better = v < b
            b_out[x] = v if better else b
            w_out[x] = a1 if better else w
    # (q, a2) -> (a2, q), the joint action in place of the walk
    b_in, w_in = best_w[n_walk1 % 2], walk_w[n_walk1 % 2]
    for q in range(p1):
        for a2 in range(n_walk2):
            turned_v[a2 * p1 + q] = b_in[q * n_walk2 + a2]
            turned_a[a2 * p1 + q] = w_in[q * n_walk2 + a2] * n_walk2 + a2
    best[0, :] = np.inf
    code[0, :] = 0
    for a2 in range(n_walk2):
        vs, as_ = turned_v[a2 * p1:(a2 + 1) * p1], turned_a[a2 * p1:(a2 + 1) * p1]
        b_in, c_in = best[a2 % 2], code[a2 % 2]
        b_out, c_out = best[1 - a2 % 2], code[1 - a2 % 2]
        for q in range(p1):
            v, a, b, c = vs[q], as_[q], b_in[q], c_in[q]
            better = (v < b) | ((v == b) & (a < c))
            b_out[q] = v if better else b
            c_out[q] = a if better else c
    if n_walk2 % 2:
        best[0, :] = best[1]
        code[0, :] = code[1]


@numba.njit(cache=True, inline="always")
def _units(cost):
    """A cost rounded to the 16-bit fixed point as the backup stores it (inf: saturated)."""
    if cost == np.inf:
        return SATURATED
    return min(SATURATED, int(cost + 0.5))


@numba.njit(cache=True, inline="always")
def _value(window, row, src, slab, own, off):
    """A value of slab ``slab`` at offset ``off``: the own slab's from ``src``, another's of
    the previous sweep."""
    if slab == own:
        return float(src[off])
    return float(window[row[slab], off])


@numba.njit(cache=True)
def _reverse_value(c, i1, i2, j1, j2, k1, k2, window, row, src, shape5, rev_ptr, rev_cell,
                   rev_count, rev_total):
    """P_rev average of the swapped states (Eq. 6.18): Robot1 becomes Robot2."""
    nx, ny, nt, nr, nph = shape5[0], shape5[1], shape5[2], shape5[3], shape5[4]
    slab = i2 * nx + i1
    own = i1 * nx + i2
    base = ((j2 * ny + j1) * nt + k2) * nt * nr * nph + k1 * nr * nph
    acc = 0.0
    for e in range(rev_ptr[c], rev_ptr[c + 1]):
        acc += rev_count[e] * _value(window, row, src, slab, own, base + rev_cell[e])
    return min(SATURATED, int(acc / rev_total[c] + 0.5))


@numba.njit(cache=True, parallel=True)
def _slabs(slabs, window, window_t, row, cur, policy, shape5, q_ptr, q_di, q_dj, q_k, r1_ptr,
           r1_q, r1_p, r1_di_min, r1_di_max, r1_dj_min, r1_dj_max, r2_ptr, r2_di, r2_dj, r2_k,
           r2_p, r2_di_min, r2_di_max, r2_dj_min, r2_dj_max, b_ptr, b_h, b_l, b_p, ball_ok,
           kick_zone, kick_cells, final5, teleport5, reverse, rev_ptr, rev_cell, rev_count,
           rev_total, jacobi, evaluate):
    """``_slab`` for a batch of slabs at once, one thread each: ``cur[m]`` and ``policy[m]``
    belong to ``slabs[m]``; ``jacobi`` reads the own slab's previous values from the window
    (one application of the Bellman operator) instead of its newest."""
    deltas = np.zeros(slabs.size, dtype=np.int64)
    changed = np.zeros(slabs.size, dtype=np.int64)
    for m in numba.prange(slabs.size):
        if jacobi:
            src, src_t = window[row[slabs[m]]], window_t[row[slabs[m]]]
        else:   # the slab's values as given (its newest), in both orders
            src, src_t = cur[m], np.empty_like(cur[m])
            _robot1_inner_slab(src, src_t, shape5)
        deltas[m], changed[m] = _slab(
            slabs[m], window, window_t, row, cur[m], policy[m], src, src_t, not jacobi,
            evaluate, shape5,
            q_ptr, q_di, q_dj, q_k, r1_ptr, r1_q, r1_p, r1_di_min, r1_di_max, r1_dj_min,
            r1_dj_max, r2_ptr, r2_di, r2_dj, r2_k, r2_p, r2_di_min, r2_di_max, r2_dj_min,
            r2_dj_max, b_ptr, b_h, b_l, b_p, ball_ok, kick_zone, kick_cells, final5, teleport5,
            reverse, rev_ptr, rev_cell, rev_count, rev_total)
    return deltas, changed


@numba.njit(cache=True)
def _robot1_inner_slab(src, dst, shape5):
    """One slab's values from Eq. 6.20's order into the Robot1-inner one (``robot1_inner``)."""
    ny, nt, nr, nph = shape5[1], shape5[2], shape5[3], shape5[4]
    n_cell = nr * nph
    p1 = ny * nt
    for j1 in range(ny):
        for j2 in range(ny):
            for k1 in range(nt):
                for k2 in range(nt):
                    a = (((j1 * ny + j2) * nt + k1) * nt + k2) * n_cell
                    b = (j2 * nt + k2) * n_cell * p1 + k1 * ny + j1
                    for cell in range(n_cell):
                        dst[b + cell * p1] = src[a + cell]


@numba.njit(cache=True, parallel=True)
def _robot1_inner(window, out, shape5):
    for m in numba.prange(window.shape[0]):
        _robot1_inner_slab(window[m], out[m], shape5)


def robot1_inner(op: Sweep8, window) -> np.ndarray:
    """Slab values (rows of ``window``, Eq. 6.20's order j1, j2, k1, k2, r, phi) reordered
    Robot1 part innermost, (j2, k2, r, phi, k1, j1): the order the kernel's sums over Robot2's
    and the ball's successors read, each a contiguous run of a Robot2 part's ny nt values."""
    window = np.ascontiguousarray(window)
    out = np.empty_like(window)
    _robot1_inner(window, out, np.array(op.shape5, dtype=np.int64))
    return out


def backup_slabs(op: Sweep8, slabs, window, row, values, jacobi: bool = False,
                 window_t=None, policy=None):
    """Back up a batch of slabs in parallel: ``values[m]`` holds slab ``slabs[m]``'s values,
    updated in place; the other slabs' previous values are ``window[row[s]]`` (and with
    ``jacobi`` the own slab's too, so ``values`` gets one application of the Bellman operator
    to the window); ``window_t`` is ``robot1_inner(op, window)`` (made here when not given:
    a caller with many batches of one window makes it once). Returns (policy codes
    (len(slabs), slab_size) uint8, largest change per slab [units], states changed per
    slab).

    With ``policy`` (the codes of a full backup, (len(slabs), slab_size)) it is an evaluation
    sweep: every ordinary state is backed up by the action its code names, not the cheapest
    (modified policy iteration), and the codes are returned as given. Its cost is the one the
    full backup would compare for that action, bit for bit, so its value is never below the
    full backup's from the same values (``experiments.scoring_vi``: why the sweeps then end
    on the same fixed point)."""
    slabs = np.ascontiguousarray(slabs, dtype=np.int64)
    if window_t is None:
        window_t = robot1_inner(op, window)
    evaluate = policy is not None
    if evaluate:
        policy = np.array(policy, dtype=np.uint8, order="C", copy=True)
        if policy.shape != (slabs.size, op.slab_size):
            raise ValueError(f"policy must have shape {(slabs.size, op.slab_size)}, "
                             f"got {policy.shape}")
    else:
        policy = np.empty((slabs.size, op.slab_size), dtype=np.uint8)
    deltas, changed = _slabs(slabs, window, window_t, np.ascontiguousarray(row, dtype=np.int64),
                             values, policy, *op.args(), bool(jacobi), evaluate)
    return policy, deltas, changed


def initial_values(op: Sweep8, slabs=None) -> np.ndarray:
    """(len(slabs), slab_size) uint16 values of the descending start: saturated, final
    states 0 (all slabs when ``slabs`` is None)."""
    nx, ny, nt, nr, nph = op.shape5
    slabs = np.arange(op.n_slabs) if slabs is None else np.asarray(slabs)
    final = op.final5.reshape(nx, ny, nt, nr, nph)
    values = np.full((slabs.size, op.slab_size), SATURATED, dtype=np.uint16)
    for m, slab in enumerate(slabs):
        v = values[m].reshape(ny, ny, nt, nt, nr, nph)   # j1, j2, k1, k2, h, l
        mask = final[slab % nx][None, :, None, :, :, :]
        v[np.broadcast_to(mask, v.shape)] = 0
    return values


# ----------------------------------------------------------------------------- distortions
@numba.njit(cache=True, parallel=True)
def _vector_distortions(slab, j2, window, window_t, row, codes, out, n_runs, shape5, q_ptr,
                        q_di, q_dj, q_k, r1_ptr, r1_q, r1_p, r1_di_min, r1_di_max, r1_dj_min,
                        r1_dj_max, r2_ptr, r2_di, r2_dj, r2_k, r2_p, r2_di_min, r2_di_max,
                        r2_dj_min, r2_dj_max, b_ptr, b_h, b_l, b_p, ball_ok, kick_zone, kick_cells, final5,
                        teleport5, reverse, rev_ptr, rev_cell, rev_count, rev_total):
    """out[j1, e, a] = Q(s, a) - Q(s, codes(s)) in units (Eq. 3.22 as costs, each Q rounded
    as the backup rounds it, a not-allowed action saturated) for the states s of the ny
    vectors (slab, y1 = j1, y2 = j2); 0 for every action at final, ball-out and reverse
    states (Sec. 6.5.1). Each Robot2 part's walk-pair costs at all its Robot1 parts come from
    the sweep's own ``_part_sums`` and ``_part_costs`` (the same sums in the same order, so
    the same costs bit for bit); the parts are shared between threads in ``n_runs`` runs."""
    nx, ny, nt, nr, nph = shape5[0], shape5[1], shape5[2], shape5[3], shape5[4]
    i1, i2 = slab // nx, slab % nx
    src, src_t = window[row[slab]], window_t[row[slab]]
    n_walk2 = (r2_ptr.size - 1) // nt
    n_walk1 = (r1_ptr.size - 1) // nt
    p1 = ny * nt
    s_h, s_k2 = nph, nr * nph
    s_k1 = nt * s_k2
    s_j2 = nt * s_k1
    s_j1 = ny * s_j2
    max_terms, rows_b = 0, 0
    for key in range(r2_ptr.size - 1):
        max_terms = max(max_terms, r2_ptr[key + 1] - r2_ptr[key])
    for key in range(b_ptr.size - 1):
        rows_b = max(rows_b, b_ptr[key + 1] - b_ptr[key])
    n_parts = nt * nr * nph
    n_runs = min(n_parts, n_runs)
    for run_i in numba.prange(n_runs):
        E = np.empty(3 * p1 * n_walk2)
        run = np.empty(p1)
        Q = np.empty(n_walk1 * p1 * n_walk2)
        kicks = np.empty((kick_cells.shape[0], p1))
        t_row = np.empty(max_terms * rows_b, dtype=np.int64)
        t_off = np.empty(max_terms * rows_b, dtype=np.int64)
        t_w = np.empty(max_terms * rows_b)
        for part2 in range(run_i * n_parts // n_runs, (run_i + 1) * n_parts // n_runs):
            k2 = part2 // (nr * nph)
            h = (part2 // nph) % nr
            l = part2 % nph
            s5 = (((i2 * ny + j2) * nt + k2) * nr + h) * nph + l
            part = ((j2 * nt + k2) * nr + h) * nph + l       # in the Robot1-inner order
            base2 = j2 * s_j2 + k2 * s_k2 + h * s_h + l
            cell = h * nph + l
            if final5[s5] or teleport5[s5] >= 0:
                for j1 in range(ny):
                    for k1 in range(nt):
                        out[j1, k1 * s_k1 + k2 * s_k2 + h * s_h + l, :] = 0
                continue
            kick = kick_zone[cell]
            if kick:
                for kick_i in range(kick_cells.shape[0]):
                    kpart = part - cell + kick_cells[kick_i, 0] * nph + kick_cells[kick_i, 1]
                    for q in range(p1):
                        kicks[kick_i, q] = STEP_UNITS + float(src_t[kpart * p1 + q])
            else:
                _part_sums(i1, i2, j2, k2, h, l, window_t, row, src_t, shape5, r2_ptr, r2_di,
                           r2_dj, r2_k, r2_p, r2_di_min, r2_di_max, r2_dj_min, r2_dj_max,
                           b_ptr, b_h, b_l, b_p, ball_ok, E, run, t_row, t_off, t_w)
                _part_costs(Q, E, i1, shape5, n_walk2, q_ptr, q_di, q_dj, q_k, r1_ptr, r1_q,
                            r1_p, r1_di_min, r1_di_max, r1_dj_min, r1_dj_max)
            for j1 in range(ny):
                for k1 in range(nt):
                    e = k1 * s_k1 + k2 * s_k2 + h * s_h + l
                    c = (((((i1 - i2 + nx - 1) * (2 * ny - 1) + j1 - j2 + ny - 1) * nt + k1)
                          * nt + k2) * nr + h) * nph + l
                    o = out[j1, e]
                    if reverse[c]:
                        o[:] = 0
                        continue
                    q = k1 * ny + j1
                    if kick:
                        o[:ts.FIRST_JOINT_KICK] = SATURATED
                        for kick_i in range(kick_cells.shape[0]):
                            o[ts.FIRST_JOINT_KICK + kick_i] = _units(kicks[kick_i, q])
                    else:
                        for a1 in range(n_walk1):
                            q0 = ((a1 * nt + k1) * ny + j1) * n_walk2
                            for a2 in range(n_walk2):
                                o[a1 * n_walk2 + a2] = _units(Q[q0 + a2])
                        o[ts.FIRST_JOINT_KICK:] = SATURATED
                    chosen = codes[base2 + j1 * s_j1 + k1 * s_k1]
                    chosen_units = o[chosen] if chosen < ts.N_JOINT else SATURATED
                    for a in range(ts.N_JOINT):
                        o[a] -= chosen_units


def vector_distortions(op: Sweep8, slab: int, y2: int, window, row, codes, out=None,
                       window_t=None) -> np.ndarray:
    """The state-value distortions (int32 units, -1 step = 100) of the ny vectors of Eq. 6.21
    with (x1, x2) = ``slab`` and y2 = ``y2``, (ny, N_eps, 73) in Eq. 6.21's element order,
    from the values ``window[row[s]]`` of slab s and the map ``codes`` of ``slab``;
    ``window_t`` is ``robot1_inner(op, window)`` (made here when not given: a caller of many
    groups of one window makes it once)."""
    nx, ny, nt, nr, nph = op.shape5
    shape = (ny, nt * nt * nr * nph, ts.N_JOINT)
    out = np.empty(shape, dtype=np.int32) if out is None else out
    if out.shape != shape or out.dtype != np.int32:
        raise ValueError(f"out must be int32 {shape}, got {out.dtype} {out.shape}")
    if window_t is None:
        window_t = robot1_inner(op, window)
    _vector_distortions(int(slab), int(y2), window, window_t,
                        np.ascontiguousarray(row, dtype=np.int64),
                        np.ascontiguousarray(codes, dtype=np.uint8), out,
                        8 * numba.get_num_threads(), *op.args())
    return out
