"""MDPs whose successors are products of factor tables, formed on the fly (RoboCup, Eq. 6.11).

The state is (i, j, k, h, l): a pose cell (x interval i, y interval j, heading interval k) and
a relative cell (h, l) of something the robot sees (the ball's r and phi). Two factor tables
hold the transitions (``FactorTables``): pose rows (Delta i, Delta j, k', p_r) per (a, k),
translation-invariant in (i, j), and relative rows (h', l', p_b) per (a, h, l). For state
(i, j, k, h, l) and action a every pose row is paired with every relative row,
P = p_r p_b (Eq. 6.11); the N x M rows (765,450 x 38 for going to ball) are never stored.
``vqmdp.tasks.robocup`` builds the tables from any action table by Monte Carlo.

Values are fixed point, as the thesis records them (Sec. 6.2.1 and 6.4.6): the cost to go
-V in units of 0.01 step, unsigned 16 bit, saturating at 65,535 (655.35 steps). An action
with any successor outside S (after the 1 % cut) has reward -inf (Eq. 6.12) and is not
allowed; a state with no allowed action saturates, and saturated values then propagate as
large finite costs. Each backup is computed in floating point from the stored costs and
rounded to the nearest 0.01 step; sweeps run until no stored value changes (Delta = 0).

Sweep order: Gauss-Seidel within each x-slab (fixed i_x), slabs taken in colour classes
i_x mod (D + 1), where D = max |Delta i|: slabs of one class read no slab of the same class,
so the class is swept in parallel and the result equals the serial in-place sweep in the order
(class 0 slabs, class 1 slabs, ...), whatever the thread count.

Ascending sweeps (from V = 0, the thesis's start). The rounded backup is monotone, so from
zero every value only grows and the sweeps end at the least fixed point of the rounded
operator. Each sweep then keeps, per (state, action), the last backed-up cost or the partial
sum at which the action was dropped: a lower bound of that action's cost in every later sweep,
so an action whose bound exceeds the best cost so far is not evaluated at all. A stored value
is only ever raised (new = max(old, backup)): with that rule the sweeps stay monotone from any
start below the least fixed point and still end on it (a state no backup raises is a
super-solution, and the least fixed point is the least super-solution, Knaster-Tarski). Neither
device changes a value: the sweeps give the costs of plain Gauss-Seidel sweeps, sweep for sweep
(tested).

Options for tasks that penalise rather than forbid (the goalkeeper, App. C), all off by default
(then the arithmetic is the going-to-ball kernel's, bit for bit): final states with fixed
non-zero costs (``terminal_cost``); a successor outside S that ends the trial at ``out_cost``
instead of forbidding the action; and a block of "ball-invisible" states, one per pose cell
(i, j, k), stored after the grid's states at ``prod(shape) + (i ny + j) nt + k``: ball rows
``LOST`` lead there, at ``lost_cost`` plus ``invisible_cost`` of the successor's pose cell,
and an invisible state moves by the pose rows alone and pays ``invisible_cost`` each step. All
costs are >= 0, so the monotone devices above stay exact.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numba
import numpy as np
from ..lazy import pandas as pd

OUT = -1   # the relative row of a successor outside the state space
LOST = -2  # the relative row of a ball out of view: a ball-invisible state (FactoredMDP)


@dataclass
class FactorTables:
    """CSR tables: robot rows per (a, k) at ``robot_ptr[a * n_theta + k]``, ball rows per
    (a, h, l) at ``ball_ptr[(a * n_r + h) * n_phi + l]``."""

    shape: tuple
    robot_ptr: np.ndarray
    robot_di: np.ndarray
    robot_dj: np.ndarray
    robot_k: np.ndarray
    robot_p: np.ndarray
    ball_ptr: np.ndarray
    ball_h: np.ndarray
    ball_l: np.ndarray
    ball_p: np.ndarray

    @property
    def n_actions(self) -> int:
        return (self.robot_ptr.size - 1) // self.shape[2]

    def robot_frame(self) -> pd.DataFrame:
        """Table 6.3(a): action, k, Delta i, Delta j, k', P_robot."""
        nt = self.shape[2]
        key = np.repeat(np.arange(self.robot_ptr.size - 1), np.diff(self.robot_ptr))
        return pd.DataFrame({"action": key // nt, "theta_index": key % nt,
                             "delta_i": self.robot_di, "delta_j": self.robot_dj,
                             "theta_index_next": self.robot_k, "p_robot": self.robot_p})

    def ball_frame(self) -> pd.DataFrame:
        """Table 6.3(b): action, h, l, h', l' (-1, -1 for "out"), P_ball."""
        nr, nph = self.shape[3], self.shape[4]
        key = np.repeat(np.arange(self.ball_ptr.size - 1), np.diff(self.ball_ptr))
        return pd.DataFrame({"action": key // (nr * nph), "r_index": (key // nph) % nr,
                             "phi_index": key % nph, "r_index_next": self.ball_h,
                             "phi_index_next": self.ball_l, "p_ball": self.ball_p})

    def of_actions(self, sources) -> FactorTables:
        """The tables whose action a has the rows of action ``sources[a]`` (repeats of an
        action share its Monte Carlo rows)."""
        nt, n_ball = self.shape[2], self.shape[3] * self.shape[4]
        sources = np.asarray(sources, dtype=np.int64)
        robot = _select_blocks(self.robot_ptr, (self.robot_di, self.robot_dj, self.robot_k,
                                                self.robot_p), sources, nt)
        ball = _select_blocks(self.ball_ptr, (self.ball_h, self.ball_l, self.ball_p), sources,
                              n_ball)
        return FactorTables(self.shape, *robot, *ball)

    def ball_allowed(self) -> np.ndarray:
        """(M, n_r, n_phi): ``allowed_blocks`` of the ball table."""
        return allowed_blocks(self.ball_ptr, self.ball_h).reshape(
            self.n_actions, self.shape[3], self.shape[4])


def _select_blocks(ptr, arrays, sources, per_action: int):
    """CSR (ptr, *arrays) with the row blocks of the actions ``sources``, in that order."""
    blocks = (sources[:, None] * per_action + np.arange(per_action)[None]).ravel()
    sizes = np.diff(ptr)[blocks]
    rows = np.concatenate([np.arange(ptr[b], ptr[b + 1]) for b in blocks]) if blocks.size \
        else np.zeros(0, dtype=np.int64)
    new_ptr = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    return (new_ptr, *(a[rows] for a in arrays))


def allowed_blocks(ptr, first_values) -> np.ndarray:
    """Per row block of a CSR factor table: it has rows and none is "out" (``OUT`` in
    ``first_values``). An empty block is an action the task does not offer there, as the
    scoring kick zone."""
    out = np.diff(ptr) == 0
    key = np.repeat(np.arange(ptr.size - 1), np.diff(ptr))
    out[key[np.asarray(first_values) == OUT]] = True
    return ~out


COST_UNIT = 0.01   # steps per fixed-point unit
SATURATED = 65535  # 655.35 steps
INITIAL_VALUES = ("zero", "saturated")


@dataclass
class FactoredMDP:
    """The factored Bellman operator: tables plus the final-state mask, and optionally the
    virtual "teleport" states of the scoring task (Sec. 6.4.4): ``teleport[s] = h' >= 0``
    makes state (i, j, k, h, l) take the value of (i, j, k, h', l) at no cost (-1: none);
    ``forbidden[s]`` makes every action that may enter s not allowed (R = -inf, as leaving S).

    The goalkeeper's options (module docstring): ``invisible`` adds the ball-invisible block
    (then ``n_states`` counts it and ``terminal``, ``terminal_cost`` cover it); costs are in
    fixed-point units (``COST_UNIT``); ``out_cost`` < 0 forbids actions that may leave S."""

    tables: FactorTables
    terminal: np.ndarray  # (N,) bool
    teleport: np.ndarray | None = None  # (prod(shape),) int8
    forbidden: np.ndarray | None = None  # (prod(shape),) bool: states no action may enter
    terminal_cost: np.ndarray | None = None  # (N,) uint16, the fixed costs of final states
    out_cost: int = -1
    invisible: bool = False
    lost_cost: int = 0
    invisible_cost: np.ndarray | None = None  # (nx ny nt,) uint16, per successor pose cell

    def __post_init__(self):
        t = self.tables
        self.shape = tuple(int(s) for s in t.shape)
        self.n_grid = int(np.prod(self.shape))
        n_poses = self.shape[0] * self.shape[1] * self.shape[2]
        self.n_states = self.n_grid + (n_poses if self.invisible else 0)
        if self.terminal.shape != (self.n_states,):
            raise ValueError(f"terminal mask must have {self.n_states} entries")
        if self.teleport is None:
            self.teleport = np.full(self.n_grid, -1, dtype=np.int8)
        self.teleport = np.ascontiguousarray(self.teleport, dtype=np.int8)
        if self.teleport.shape != (self.n_grid,):
            raise ValueError(f"teleport must have {self.n_grid} entries")
        if np.any(self.teleport >= self.shape[3]):
            raise ValueError("teleport targets must be r intervals of the grid")
        self.forbidden = (np.zeros(0, dtype=np.bool_) if self.forbidden is None
                          else np.ascontiguousarray(self.forbidden, dtype=np.bool_))
        if self.forbidden.size and self.forbidden.shape != (self.n_grid,):
            raise ValueError(f"forbidden must have {self.n_grid} entries")
        self.terminal_cost = _costs(self.terminal_cost, self.n_states, "terminal_cost")
        self.invisible_cost = _costs(self.invisible_cost, n_poses, "invisible_cost")
        self.n_actions = t.n_actions
        M, nt = self.n_actions, self.shape[2]
        keys = np.repeat(np.arange(M * nt), np.diff(t.robot_ptr))
        self.di_min = _group(np.minimum, t.robot_di, keys, M * nt, 1 << 20)
        self.di_max = _group(np.maximum, t.robot_di, keys, M * nt, -(1 << 20))
        self.dj_min = _group(np.minimum, t.robot_dj, keys, M * nt, 1 << 20)
        self.dj_max = _group(np.maximum, t.robot_dj, keys, M * nt, -(1 << 20))
        self._ball_rows(t)
        self.colours = int(np.max(np.abs(t.robot_di))) + 1
        # flat-index offsets: successor = index of (i, j, k, 0, 0) + robot offset + ball offset
        _, ny, nt, nr, nph = self.shape
        k = keys % nt
        block_offset = ((t.robot_di * ny + t.robot_dj) * nt + (t.robot_k - k)).astype(np.int64)
        self.robot_offset = block_offset * (nr * nph)
        # robot rows by falling probability inside each (a, k), so partial sums grow fast
        order = np.lexsort((-t.robot_p, keys))
        self.robot_offset, self.robot_p = self.robot_offset[order], t.robot_p[order]
        self.robot_block_offset = block_offset[order]  # of the pose cell (invisible block)
        self.robot_di = t.robot_di[order].astype(np.int64)
        self.robot_dj = t.robot_dj[order].astype(np.int64)
        self.hint = np.zeros(self.n_states, dtype=np.uint8)  # best action of the last sweep
        # per theta interval k, every (Delta i, Delta j, k') some action may reach
        nbr = [np.unique(np.column_stack([t.robot_di, t.robot_dj, t.robot_k])[keys % nt == kk],
                         axis=0) for kk in range(nt)]
        self.nbr_ptr = np.concatenate([[0], np.cumsum([len(n) for n in nbr])]).astype(np.int64)
        self.nbr_off = np.ascontiguousarray(np.concatenate(nbr).astype(np.int64))
        self.reset_stamps()

    def _ball_rows(self, t: FactorTables):
        """Ball rows with the in-S rows first in each block (a stable partition, so a block
        without OUT or LOST rows keeps its order), where they end, and per block the
        probability of OUT and of LOST; ``ball_ok``: the block may be used."""
        nph = self.shape[4]
        key = np.repeat(np.arange(t.ball_ptr.size - 1), np.diff(t.ball_ptr))
        lost = t.ball_h == LOST
        gone = (t.ball_h < 0) & ~lost if self.invisible else t.ball_h < 0
        order = np.lexsort((t.ball_h < 0, key))
        h, l = t.ball_h[order], t.ball_l[order]
        self.ball_p = np.ascontiguousarray(t.ball_p[order])
        self.ball_offset = np.where(h < 0, 0, h * nph + l).astype(np.int64)
        n_blocks = t.ball_ptr.size - 1
        self.ball_in_end = t.ball_ptr[:-1] + np.bincount(key, t.ball_h >= 0, n_blocks).astype(
            np.int64)
        self.ball_out_p = np.bincount(key, np.where(gone, t.ball_p, 0.0), n_blocks)
        self.ball_lost_p = np.bincount(key, np.where(lost & self.invisible, t.ball_p, 0.0),
                                       n_blocks)
        usable = np.diff(t.ball_ptr) > 0
        if self.out_cost < 0:
            usable &= ~np.bincount(key, gone, n_blocks).astype(bool)
        self.ball_ok = np.ascontiguousarray(usable)

    def reset_stamps(self):
        """Forget which robot blocks are settled and every action-cost bound: the next sweep
        backs up every state and evaluates every action."""
        n_blocks = self.shape[0] * self.shape[1] * self.shape[2]
        self.eval_stamp = np.full(n_blocks, -1, dtype=np.int64)
        self.change_stamp = np.full(n_blocks, -1, dtype=np.int64)
        self.sweeps_done = 0
        self.q_bound = None  # (N, M) float32, allocated by the first ascending sweep


def _costs(values, n: int, name: str) -> np.ndarray:
    out = np.zeros(n, dtype=np.uint16) if values is None else np.ascontiguousarray(
        values, dtype=np.uint16)
    if out.shape != (n,):
        raise ValueError(f"{name} must have {n} entries")
    return out


def _group(ufunc, values, keys, n, init):
    out = np.full(n, init, dtype=np.int64)
    ufunc.at(out, keys, values)
    return out


@numba.njit(cache=True, inline="always")
def _store(C, s, new, ascending):
    """Write a backed-up cost (only ever raised in an ascending sweep); returns the change."""
    if ascending:
        new = max(new, int(C[s]))
    d = abs(new - int(C[s]))
    C[s] = new
    return d


@numba.njit(cache=True)
def _backup(C, s, s_block, blk, i, j, k, h, l, visible, terminal, shape, n_grid, rptr, roff,
            rblk, rdi, rdj, rp, bptr, bend, boff, bp, bout, blost, ball_ok, di_min, di_max,
            dj_min, dj_max, step_units, out_cost, lost_cost, invisible_cost, forbidden, saturated,
            Q, hint, q_bound, fill_q, ascending):
    """Back up one state over every action (or fill its row of Q when ``fill_q``): the state
    of pose block ``blk`` (index of (i, j, k, 0, 0): ``s_block``) and ball cell (h, l), or
    that block's ball-invisible state when not ``visible``. Returns the change of its cost.
    A non-empty ``forbidden`` (n_grid,) marks states no action may enter: an action with such
    a successor costs inf."""
    nx, ny, nt, nr, nph = shape[0], shape[1], shape[2], shape[3], shape[4]
    M = (rptr.size - 1) // nt
    check = forbidden.size > 0
    if terminal[s]:
        if fill_q:
            Q[s, :] = 0.0
        return 0
    best = np.inf
    arg = hint[s]
    # the previous sweep's best action first: with every term >= 0 a partial sum above the
    # best so far can stop early, and the minimum is unchanged
    for t in range(M):
        a = arg if t == 0 else (t - 1 if t - 1 < arg else t)
        if ascending and q_bound[s, a] > best:
            continue
        bkey = (a * nr + h) * nph + l
        rkey = a * nt + k
        q = np.inf
        whole = False
        if visible and not ball_ok[bkey]:
            pass
        elif (i + di_min[rkey] >= 0 and i + di_max[rkey] < nx and j + dj_min[rkey] >= 0
              and j + dj_max[rkey] < ny):
            whole = True
        if whole or (out_cost >= 0.0 and (ball_ok[bkey] or not visible)):
            b0, b1 = bptr[bkey], bend[bkey]
            p_out, p_lost = bout[bkey], blost[bkey]
            q = step_units
            if visible and whole and p_out == 0.0 and p_lost == 0.0:
                for rr in range(rptr[rkey], rptr[rkey + 1]):
                    base = s_block + roff[rr]
                    acc = 0.0
                    for bb in range(b0, b1):
                        if check and forbidden[base + boff[bb]]:
                            acc = np.inf
                            break
                        acc += bp[bb] * C[base + boff[bb]]
                    q += rp[rr] * acc
                    if q > best and not fill_q:
                        break
            else:  # the goalkeeper's options: leaving S, losing the ball, invisible states
                for rr in range(rptr[rkey], rptr[rkey + 1]):
                    if not whole:
                        i2, j2 = i + rdi[rr], j + rdj[rr]
                        if i2 < 0 or i2 >= nx or j2 < 0 or j2 >= ny:
                            q += rp[rr] * out_cost  # the pose leaves S: the trial ends
                            if q > best and not fill_q:
                                break
                            continue
                    b2 = blk + rblk[rr]
                    if visible:
                        base = s_block + roff[rr]
                        acc = 0.0
                        for bb in range(b0, b1):
                            if check and forbidden[base + boff[bb]]:
                                acc = np.inf
                                break
                            acc += bp[bb] * C[base + boff[bb]]
                        acc += p_out * out_cost
                        if p_lost > 0.0:
                            acc += p_lost * (lost_cost + invisible_cost[b2] + C[n_grid + b2])
                        q += rp[rr] * acc
                    else:
                        q += rp[rr] * (invisible_cost[b2] + C[n_grid + b2])
                    if q > best and not fill_q:
                        break
        if fill_q:
            Q[s, a] = q
            continue
        if ascending:
            # float32 rounds to nearest: shrink so the bound stays below q
            q_bound[s, a] = np.float32(q * (1.0 - 1e-6))
        if q < best:
            best = q
            hint[s] = a
    if fill_q:
        return 0
    new = saturated
    if best < np.inf:
        new = min(saturated, int(best + 0.5))
    return _store(C, s, new, ascending)


@numba.njit(cache=True)
def _slab(C, terminal, teleport, shape, i, n_grid, rptr, roff, rblk, rdi, rdj, rp, bptr, bend,
          boff, bp, bout, blost, ball_ok, di_min, di_max, dj_min, dj_max, step_units, out_cost,
          lost_cost, invisible_cost, forbidden, saturated, Q, hint, nbr_ptr, nbr_off, stamp0,
          eval_stamp, change_stamp, q_bound):
    """Back up every state of the x-slab i in index order, each pose block's ball-invisible
    state (when the operator has them) after its visible states. With an empty ``Q`` the new
    costs are written in place (Gauss-Seidel) and the largest change is returned; otherwise
    Q[s, a] gets the backed-up cost of each action [units] (inf: not allowed) and C is left
    alone. A non-empty ``q_bound`` (N, M) selects the ascending sweep (module docstring)."""
    nx, ny, nt, nr, nph = shape[0], shape[1], shape[2], shape[3], shape[4]
    invisible = C.size > n_grid
    fill_q = Q.shape[0] > 0
    ascending = q_bound.shape[0] > 0 and not fill_q
    delta = 0
    s = i * ny * nt * nr * nph
    for j in range(ny):
        for k in range(nt):
            s_block = s  # index of (i, j, k, 0, 0); a successor is s_block + roff + boff
            blk = (i * ny + j) * nt + k
            stamp = stamp0 + j * nt + k
            if not fill_q:
                # skip a robot block none of whose successor blocks changed since its last
                # backup: every value would come out as it is (exact, not an approximation)
                # the block's own states count too: a teleport reads one of them
                stale = eval_stamp[blk] < 0 or change_stamp[blk] >= eval_stamp[blk]
                for e in range(nbr_ptr[k], nbr_ptr[k + 1]):
                    i2, j2 = i + nbr_off[e, 0], j + nbr_off[e, 1]
                    if (0 <= i2 < nx and 0 <= j2 < ny and change_stamp[
                            (i2 * ny + j2) * nt + nbr_off[e, 2]] >= eval_stamp[blk]):
                        stale = True
                        break
                if not stale:
                    s += nr * nph
                    continue
                eval_stamp[blk] = stamp
            for h in range(nr):
                for l in range(nph):
                    if teleport[s] >= 0 and not terminal[s] and not fill_q:
                        # virtual transition: the value of the inner cell, no reward
                        d = _store(C, s, int(C[s + (teleport[s] - h) * nph]), ascending)
                    else:
                        d = _backup(C, s, s_block, blk, i, j, k, h, l, True, terminal, shape,
                                    n_grid, rptr, roff, rblk, rdi, rdj, rp, bptr, bend, boff,
                                    bp, bout, blost, ball_ok, di_min, di_max, dj_min, dj_max,
                                    step_units, out_cost, lost_cost, invisible_cost, forbidden,
                                    saturated, Q, hint, q_bound, fill_q, ascending)
                    if d > 0:
                        change_stamp[blk] = stamp
                        delta = max(delta, d)
                    s += 1
            if invisible:
                d = _backup(C, n_grid + blk, s_block, blk, i, j, k, 0, 0, False, terminal,
                            shape, n_grid, rptr, roff, rblk, rdi, rdj, rp, bptr, bend, boff, bp,
                            bout, blost, ball_ok, di_min, di_max, dj_min, dj_max, step_units,
                            out_cost, lost_cost, invisible_cost, forbidden, saturated, Q, hint,
                            q_bound, fill_q, ascending)
                if d > 0:
                    change_stamp[blk] = stamp
                    delta = max(delta, d)
    return delta


# one parallel kernel only: numba names a cache entry by function and line, so a serial and a
# parallel compilation of the same function share the entry and one silently replaces the other
@numba.njit(cache=True, parallel=True)
def _sweep_kernel(C, terminal, teleport, shape, colours, n_grid, rptr, roff, rblk, rdi, rdj, rp,
                  bptr, bend, boff, bp, bout, blost, ball_ok, di_min, di_max, dj_min, dj_max,
                  step_units, out_cost, lost_cost, invisible_cost, forbidden, saturated, Q, hint,
                  nbr_ptr, nbr_off, sweep_no, eval_stamp, change_stamp, q_bound):
    nx = shape[0]
    per_slab = shape[1] * shape[2]
    deltas = np.zeros(nx, dtype=np.int64)
    for c in range(colours):
        n_slabs = (nx - c + colours - 1) // colours
        # stamps order block backups as they happen: by sweep, colour class, place in slab
        stamp0 = (sweep_no * colours + c) * per_slab
        for m in numba.prange(n_slabs):
            i = c + m * colours
            deltas[i] = _slab(C, terminal, teleport, shape, i, n_grid, rptr, roff, rblk, rdi,
                              rdj, rp, bptr, bend, boff, bp, bout, blost, ball_ok, di_min,
                              di_max, dj_min, dj_max, step_units, out_cost, lost_cost,
                              invisible_cost, forbidden, saturated, Q, hint, nbr_ptr, nbr_off,
                              stamp0, eval_stamp, change_stamp, q_bound)
    return deltas.max()


_NO_Q = np.empty((0, 1), dtype=np.float32)


def _args(op: FactoredMDP):
    t = op.tables
    return (np.array(op.shape, dtype=np.int64), op.colours, op.n_grid, t.robot_ptr,
            op.robot_offset, op.robot_block_offset, op.robot_di, op.robot_dj, op.robot_p,
            t.ball_ptr, op.ball_in_end, op.ball_offset, op.ball_p, op.ball_out_p,
            op.ball_lost_p, op.ball_ok, op.di_min, op.di_max, op.dj_min, op.dj_max,
            float(round(1.0 / COST_UNIT)), float(op.out_cost), float(op.lost_cost),
            op.invisible_cost, op.forbidden)


def initial_costs(op: FactoredMDP, initial: str = "zero") -> np.ndarray:
    """Fixed-point costs before the first sweep; final states cost 0."""
    if initial not in INITIAL_VALUES:
        raise ValueError(f"initial values must be one of {INITIAL_VALUES}, got {initial!r}")
    C = np.full(op.n_states, 0 if initial == "zero" else SATURATED, dtype=np.uint16)
    C[op.terminal] = op.terminal_cost[op.terminal]
    return C


@dataclass
class FactoredResult:
    costs: np.ndarray        # (N,) uint16, cost to go in 0.01 steps (V = -costs / 100)
    deltas: np.ndarray       # max change per sweep [steps]
    seconds: np.ndarray      # wall time per sweep
    converged: bool


def sweep(op: FactoredMDP, C: np.ndarray, continuing: bool = False,
          ascending: bool = False) -> float:
    """One in-place sweep; returns Delta, the largest change [steps]. ``continuing`` says C is
    the array of the operator's previous sweep, so settled robot blocks may be skipped and
    action-cost bounds reused. ``ascending`` promises C is at most the least fixed point (as
    from V = 0) and selects the ascending sweep of the module docstring."""
    if not continuing:
        op.reset_stamps()
    q_bound = _NO_Q
    if ascending:
        if op.q_bound is None:
            op.q_bound = np.zeros((op.n_states, op.n_actions), dtype=np.float32)
        q_bound = op.q_bound
    d = _sweep_kernel(C, op.terminal, op.teleport, *_args(op), SATURATED, _NO_Q, op.hint,
                      op.nbr_ptr, op.nbr_off, op.sweeps_done, op.eval_stamp, op.change_stamp,
                      q_bound)
    op.sweeps_done += 1
    return d * COST_UNIT


def value_iteration(op: FactoredMDP, initial: str = "zero", max_sweeps: int = 2000, C0=None,
                    callback=None) -> FactoredResult:
    """Sweeps until no value changes (Fig. 2.5 with Delta = 0 on the fixed-point values).

    ``C0`` resumes from saved costs of a run from the same ``initial``;
    ``callback(sweep_number, C, deltas, seconds)`` runs after every sweep (checkpoints)."""
    C = initial_costs(op, initial) if C0 is None else np.array(C0, dtype=np.uint16)
    deltas, seconds = [], []
    converged = False
    for n in range(max_sweeps):
        t0 = time.perf_counter()
        d = sweep(op, C, continuing=n > 0, ascending=initial == "zero")
        seconds.append(time.perf_counter() - t0)
        deltas.append(d)
        if callback is not None:
            callback(n + 1, C, deltas, seconds)
        if d == 0:
            converged = True
            break
    return FactoredResult(C, np.array(deltas), np.array(seconds), converged)


def q_costs(op: FactoredMDP, C: np.ndarray) -> np.ndarray:
    """Q as expected cost [steps] of each (state, action), float32 (N, M); inf = not allowed,
    0 in final states."""
    out = np.empty((op.n_states, op.n_actions), dtype=np.float32)
    _sweep_kernel(C, op.terminal, op.teleport, *_args(op), SATURATED, out, op.hint.copy(),
                  op.nbr_ptr, op.nbr_off, 0, op.eval_stamp.copy(), op.change_stamp.copy(),
                  _NO_Q)
    out *= COST_UNIT
    return out


def greedy(Q: np.ndarray, terminal: np.ndarray) -> np.ndarray:
    """argmin of the expected cost, ties to the lowest action index; 0 in final states and
    where no action is allowed."""
    policy = np.argmin(Q, axis=1).astype(np.int64)
    policy[terminal | ~np.isfinite(Q).any(axis=1)] = 0
    return policy


# ----------------------------------------------------------------------------- a fixed policy
@numba.njit(cache=True)
def _policy_sweep(C, policy, held, teleport, shape, rptr, roff, rp, bptr, bend, boff, bp,
                  ball_ok, di_min, di_max, dj_min, dj_max, step_units, forbidden, saturated,
                  rounded):
    """One serial Gauss-Seidel sweep in state order of a fixed policy's costs ``C`` [units,
    float64]: ``_backup``'s sum for the one action ``policy[s]`` in place of the min over
    every action (not allowed: inf, stored as ``saturated``); ``rounded``: each backup
    rounded to the unit, as value iteration stores it. ``held`` states (the final ones and
    any other) keep their cost. Returns the largest change [units]."""
    nx, ny, nt, nr, nph = shape[0], shape[1], shape[2], shape[3], shape[4]
    check = forbidden.size > 0
    delta = 0.0
    s = 0
    for i in range(nx):
        for j in range(ny):
            for k in range(nt):
                s_block = s  # index of (i, j, k, 0, 0); a successor is s_block + roff + boff
                for h in range(nr):
                    for l in range(nph):
                        if held[s]:
                            s += 1
                            continue
                        if teleport[s] >= 0:
                            new = C[s + (teleport[s] - h) * nph]
                        else:
                            a = policy[s]
                            bkey = (a * nr + h) * nph + l
                            rkey = a * nt + k
                            q = np.inf
                            if (ball_ok[bkey] and i + di_min[rkey] >= 0
                                    and i + di_max[rkey] < nx and j + dj_min[rkey] >= 0
                                    and j + dj_max[rkey] < ny):
                                q = step_units
                                for rr in range(rptr[rkey], rptr[rkey + 1]):
                                    base = s_block + roff[rr]
                                    acc = 0.0
                                    for bb in range(bptr[bkey], bend[bkey]):
                                        if check and forbidden[base + boff[bb]]:
                                            acc = np.inf
                                            break
                                        acc += bp[bb] * C[base + boff[bb]]
                                    q += rp[rr] * acc
                            if q >= saturated:
                                new = saturated
                            elif rounded:
                                new = np.floor(q + 0.5)
                            else:
                                new = q
                        delta = max(delta, abs(new - C[s]))
                        C[s] = new
                        s += 1
    return delta


@dataclass
class PolicyCosts:
    costs: np.ndarray   # (N,) float64, the policy's expected cost to go [steps]
    sweeps: int
    converged: bool


def policy_costs(op: FactoredMDP, policy, rounded: bool = False, theta: float = 1e-9,
                 max_sweeps: int = 100_000, C0=None, held=None) -> PolicyCosts:
    """The costs to go [steps] of a fixed ``policy`` (any map's, (N,) actions): Gauss-Seidel
    sweeps from 0 (or ``C0``) of the one action per state, until the largest change is at
    most ``theta`` [steps] (``rounded``: until none changes). ``held`` (N,) bool: states
    that keep their cost of ``C0`` whatever the policy does there (the final ones always). A state whose action is not
    allowed, or from which the policy never ends, costs the saturation (655.35 steps), as in
    value iteration: its costs climb to it (every backup adds a step) and stop there.

    ``rounded`` rounds each backup to 0.01 step as the stored values are: from 0 the sweeps
    then end on the least fixed point of the rounded policy operator, which for value
    iteration's greedy policy is value iteration's own costs (its min is that action's sum).
    Going to ball's operator only (no ball-invisible states, no penalised exits)."""
    if op.invisible or op.out_cost >= 0:
        raise ValueError("policy_costs covers operators without ball-invisible states and "
                         "with forbidden exits (out_cost < 0)")
    policy = np.ascontiguousarray(policy, dtype=np.int64)
    if policy.shape != (op.n_states,):
        raise ValueError(f"policy must have {op.n_states} entries, got {policy.shape}")
    if policy.size and (policy.min() < 0 or policy.max() >= op.n_actions):
        raise ValueError(f"policy actions must be in 0..{op.n_actions - 1}")
    C = np.zeros(op.n_states) if C0 is None else np.array(C0, dtype=np.float64) / COST_UNIT
    C[op.terminal] = op.terminal_cost[op.terminal]
    keep = op.terminal.copy()
    if held is not None:
        if C0 is None:
            raise ValueError("held states keep the costs of C0: give C0")
        keep |= np.asarray(held, dtype=bool)
    args = (policy, keep, op.teleport, np.array(op.shape, dtype=np.int64),
            op.tables.robot_ptr, op.robot_offset, op.robot_p, op.tables.ball_ptr,
            op.ball_in_end, op.ball_offset, op.ball_p, op.ball_ok, op.di_min, op.di_max,
            op.dj_min, op.dj_max, float(round(1.0 / COST_UNIT)), op.forbidden,
            float(SATURATED), bool(rounded))
    limit = 0.0 if rounded else theta / COST_UNIT
    for n in range(1, max_sweeps + 1):
        d = _policy_sweep(C, *args)
        if d <= limit:
            return PolicyCosts(C * COST_UNIT, n, True)
    return PolicyCosts(C * COST_UNIT, max_sweeps, False)

# ----------------------------------------------------------------------------- any product
@dataclass
class Factor:
    """One factor of a product MDP: how the joint action moves some of the state's axes.

    ``axes`` are the state axes this factor moves; its rows are keyed by (factor action,
    the values of ``key_axes``, a subset of ``axes``, mixed radix in that order) at
    ``ptr[key]``; row r gives per axis of ``axes`` either an offset (``shift`` True: the move
    is the same in every cell, like Delta i of P_robot) or the new value (``OUT`` = leaves),
    in ``values[r]``, with probability ``p[r]``.
    """

    axes: tuple
    key_axes: tuple
    shift: tuple
    ptr: np.ndarray     # (n_factor_actions * prod(key sizes) + 1,) int64
    values: np.ndarray  # (rows, len(axes)) int64
    p: np.ndarray       # (rows,) float64

    def __post_init__(self):
        self.axes, self.key_axes = tuple(map(int, self.axes)), tuple(map(int, self.key_axes))
        self.shift = tuple(map(bool, self.shift))
        if not set(self.key_axes) <= set(self.axes) or len(self.shift) != len(self.axes):
            raise ValueError("key_axes must be among axes, and shift must name each axis")
        self.ptr = np.ascontiguousarray(self.ptr, dtype=np.int64)
        self.values = np.ascontiguousarray(self.values, dtype=np.int64).reshape(-1, len(self.axes))
        self.p = np.ascontiguousarray(self.p, dtype=np.float64)
        if self.values.shape[0] != self.p.size or self.ptr[-1] != self.p.size:
            raise ValueError("values, p and ptr disagree on the number of rows")


@dataclass
class ProductMDP:
    """An MDP on a grid of ``shape`` (flat index slowest axis first) whose transitions are the
    product of independent factors (Eq. 6.11 for going to ball; Eq. 6.16 for two robots and a
    ball: Robot1's pose, Robot2's pose and the ball seen by Robot2, each keyed by its own part
    of the joint action). ``action_map[a, f]`` is factor f's action under joint action a. An
    action with any successor outside the grid, or a factor without rows for it, is not
    allowed (cost inf, Eq. 6.12); each allowed action costs ``step_cost``; final states cost 0.

    This general form is the reference the fast task kernels (``FactoredMDP``) are tested
    against; it forms each successor on the fly as ``FactoredMDP`` does, for any number of
    factors, without that kernel's skipping devices.
    """

    shape: tuple
    factors: list
    action_map: np.ndarray  # (M, n_factors) int64
    terminal: np.ndarray    # (N,) bool
    step_cost: float = 1.0

    def __post_init__(self):
        self.shape = tuple(int(s) for s in self.shape)
        self.n_states = int(np.prod(self.shape))
        self.action_map = np.ascontiguousarray(self.action_map, dtype=np.int64)
        if self.action_map.ndim != 2 or self.action_map.shape[1] != len(self.factors):
            raise ValueError(f"action_map must be (M, {len(self.factors)})")
        self.n_actions = self.action_map.shape[0]
        self.terminal = np.ascontiguousarray(self.terminal, dtype=np.bool_)
        if self.terminal.shape != (self.n_states,):
            raise ValueError(f"terminal mask must have {self.n_states} entries")
        D = len(self.shape)
        self.strides = np.ones(D, dtype=np.int64)
        for d in range(D - 2, -1, -1):
            self.strides[d] = self.strides[d + 1] * self.shape[d + 1]
        # the factors concatenated, for the kernel: per factor its axes (-1 padded), shift
        # flags, key axes with their radix, and row offsets into the stacked rows
        F, width = len(self.factors), max(len(f.axes) for f in self.factors)
        self._axes = np.full((F, width), -1, dtype=np.int64)
        self._shift = np.zeros((F, width), dtype=np.bool_)
        self._keys = np.full((F, width), -1, dtype=np.int64)
        ptrs, values, ps, ptr_base, row_base = [], [], [], [0], [0]
        for k, f in enumerate(self.factors):
            self._axes[k, :len(f.axes)] = f.axes
            self._shift[k, :len(f.shift)] = f.shift
            self._keys[k, :len(f.key_axes)] = f.key_axes
            pad = np.zeros((f.values.shape[0], width), dtype=np.int64)
            pad[:, :len(f.axes)] = f.values
            ptrs.append(f.ptr + row_base[-1])
            values.append(pad)
            ps.append(f.p)
            ptr_base.append(ptr_base[-1] + f.ptr.size)
            row_base.append(row_base[-1] + f.p.size)
        self._ptr, self._ptr_base = np.concatenate(ptrs), np.array(ptr_base, dtype=np.int64)
        self._values, self._p = np.concatenate(values), np.concatenate(ps)

    @classmethod
    def from_factor_tables(cls, tables: FactorTables, terminal, step_cost: float = 1.0):
        """Going to ball (Eq. 6.11): the pose factor moves (x, y, theta) keyed by theta, the
        ball factor (r, phi) keyed by (r, phi); both follow the one action."""
        t = tables
        pose = Factor((0, 1, 2), (2,), (True, True, False), t.robot_ptr,
                      np.column_stack([t.robot_di, t.robot_dj, t.robot_k]), t.robot_p)
        ball = Factor((3, 4), (3, 4), (False, False), t.ball_ptr,
                      np.column_stack([t.ball_h, t.ball_l]), t.ball_p)
        M = t.n_actions
        return cls(t.shape, [pose, ball], np.column_stack([np.arange(M)] * 2), terminal,
                   step_cost)

    def _args(self):
        return (np.array(self.shape, dtype=np.int64), self.strides, self.action_map,
                self._axes, self._shift, self._keys, self._ptr, self._ptr_base,
                self._values, self._p, self.terminal, float(self.step_cost))


@numba.njit(cache=True)
def _product_q(s, a, C, shape, strides, action_map, axes, shift, keys, ptr,
               ptr_base, values, p, terminal, step_cost, lo, hi, pos):
    """Expected cost of action a in state s (inf: not allowed), C[successor] summed over the
    product of the factors' rows; lo, hi, pos are scratch of one entry per factor."""
    F = axes.shape[0]
    for f in range(F):
        key = action_map[a, f]
        for e in range(keys.shape[1]):
            ax = keys[f, e]
            if ax >= 0:
                key = key * shape[ax] + (s // strides[ax]) % shape[ax]
        lo[f] = ptr[ptr_base[f] + key]
        hi[f] = ptr[ptr_base[f] + key + 1]
        # allowed only if every row of the block stays on the grid
        for r in range(lo[f], hi[f]):
            for e in range(axes.shape[1]):
                ax = axes[f, e]
                if ax < 0:
                    continue
                v = values[r, e]
                if shift[f, e]:
                    v += (s // strides[ax]) % shape[ax]
                if v < 0 or v >= shape[ax]:   # off the grid, or OUT
                    return np.inf
        if hi[f] == lo[f]:
            return np.inf
        pos[f] = lo[f]
    q = 0.0
    while True:
        prob, t = 1.0, s
        for f in range(F):
            r = pos[f]
            prob *= p[r]
            for e in range(axes.shape[1]):
                ax = axes[f, e]
                if ax >= 0:
                    old = (s // strides[ax]) % shape[ax]
                    new = old + values[r, e] if shift[f, e] else values[r, e]
                    t += (new - old) * strides[ax]
        q += prob * C[t]
        f = F - 1   # the odometer over the factors' rows, last factor fastest
        while f >= 0:
            pos[f] += 1
            if pos[f] < hi[f]:
                break
            pos[f] = lo[f]
            f -= 1
        if f < 0:
            return step_cost + q


@numba.njit(cache=True)
def _product_sweep(C, shape, strides, action_map, axes, shift, keys, ptr, ptr_base,
                   values, p, terminal, step_cost, saturated, Q):
    """A Gauss-Seidel sweep in state order (or, with a non-empty Q, Q of every state and C
    untouched); returns the largest change."""
    F = axes.shape[0]
    lo, hi, pos = (np.empty(F, dtype=np.int64), np.empty(F, dtype=np.int64),
                   np.empty(F, dtype=np.int64))
    fill_q = Q.shape[0] > 0
    delta = 0.0
    for s in range(C.size):
        if terminal[s]:
            if fill_q:
                Q[s, :] = 0.0
            continue
        best = np.inf
        for a in range(action_map.shape[0]):
            q = _product_q(s, a, C, shape, strides, action_map, axes, shift, keys,
                           ptr, ptr_base, values, p, terminal, step_cost, lo, hi, pos)
            if fill_q:
                Q[s, a] = q
            best = min(best, q)
        if not fill_q:
            new = min(best, saturated)
            delta = max(delta, abs(new - C[s]))
            C[s] = new
    return delta


def product_q_costs(mdp: ProductMDP, C) -> np.ndarray:
    """Q as expected cost of every (state, action), (N, M); inf = not allowed, 0 at finals."""
    Q = np.empty((mdp.n_states, mdp.n_actions))
    _product_sweep(np.ascontiguousarray(C, dtype=np.float64), *mdp._args(), np.inf, Q)
    return Q


def product_value_iteration(mdp: ProductMDP, theta: float = 1e-9, max_sweeps: int = 10_000,
                            saturated: float = SATURATED * COST_UNIT, C0=None):
    """Gauss-Seidel sweeps of the costs to go [steps] in float64 from 0 (or ``C0``) until the
    largest change is below ``theta``; a state with no allowed action costs ``saturated``.
    Returns (costs, greedy policy, sweeps, converged)."""
    C = np.zeros(mdp.n_states) if C0 is None else np.array(C0, dtype=np.float64)
    C[mdp.terminal] = 0.0
    no_q = np.empty((0, 1))
    for n in range(1, max_sweeps + 1):
        if _product_sweep(C, *mdp._args(), saturated, no_q) < theta:
            return C, greedy(product_q_costs(mdp, C), mdp.terminal), n, True
    return C, greedy(product_q_costs(mdp, C), mdp.terminal), max_sweeps, False
