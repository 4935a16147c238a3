"""A user's own task: what the workflow needs to know of it, and its finite MDP.

A ``Task`` names

- ``grid``: a ``vqmdp.grid.Grid`` (axes slowest first; each axis uniform or with uneven
  edges, periodic for a wrapped angle). A point beyond a non-periodic axis's ends is read in
  the nearest cell (``Grid.index(clip=True)``), so velocity axes need not cover every speed;
- ``actions``: one label per action (``controls``, the actions' control vectors, (M, k), if
  the control-input distortion of Eq. 7.3 is wanted; defaults to the action index);
- one transition source:
  * ``transitions(task) -> SparseMDP``: the closed form (a model built outright, whose states
    are the stored cells in flat order and whose actions are ``actions``),
  * ``step(points, action) -> (next_points, reward, done)``: a deterministic step function,
    vectorised over points (n, d), sampled per cell at ``samples_per_axis``^d points of a
    lattice at the cell's centre of mass, as the Acrobot's Eq. 5.6 samples its cells,
  * ``simulate(points, action, rng) -> (next_points, reward, done)``: a stochastic
    simulator, sampled by Monte Carlo: ``mc_samples`` draws at each lattice point;
  each sample moving to a cell is a 1 / K share of the row (K samples per cell and action);
- ``reward``: ``"step"`` (the step function's own), a number per step, or
  ``reward(points, action, next_points) -> array``;
- final states and their values: ``final(points) -> bool`` with ``final_value(points)`` (a
  number or a function; 0 if not given). A cell whose centre is final is a final state of
  the MDP (its value fixed, Eq. 2.9); a sample that lands on a final point, or whose step
  reports ``done``, ends there: its share earns ``final_value`` and leaves the MDP (the
  row's ``dropped`` mass). At least one way of ending is required: ``final``, a step that
  reports ``done`` (``ends_in_step=True``), or ``discount`` below 1 (folded into the rows
  as a 1 - discount chance of ending each step, so the undiscounted solvers apply);
- ``symmetry`` (optional): ``mirror_actions``, a tuple: the task is symmetric under
  reflecting every axis (cell index k -> n_k - 1 - k, x -> low + high - x) with action a
  becoming ``mirror_actions[a]``; only the lower half of the first axis is stored (the
  Acrobot's halving, Sec. 5.3.1), a successor in the upper half is read as its mirror cell,
  and ``export.Quantiser`` writes the same rule in C;
- for evaluation in the continuous task (optional): ``start(rng, n) -> points``,
  ``max_steps`` and ``success(return, steps, terminated) -> bool``.

A Task missing a required part is refused with a ``TaskError`` naming it. ``build_mdp``
turns any Task into the ``SparseMDP`` that value iteration, the distortions, PNN/Lloyd, VQ
value iteration and DLVQ take; ``MapPolicy`` reads a stored map (plain, VQ or DLVQ) at a
continuous point.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..grid import Axis, Grid
from ..mdp import SparseMDP

log = logging.getLogger(__name__)

SOURCES = ("transitions", "step", "simulate")


class TaskError(ValueError):
    """A task that lacks, or misstates, a required part; the message names it."""


@dataclass
class Task:
    name: str
    grid: Grid | None = None
    actions: Sequence | None = None
    transitions: Callable | None = None
    step: Callable | None = None
    simulate: Callable | None = None
    reward: object = None
    final: Callable | None = None
    final_value: object = 0.0
    discount: float = 1.0
    ends_in_step: bool = False
    samples_per_axis: int = 2
    mc_samples: int = 8
    seed: int = 0
    mirror_actions: tuple | None = None
    controls: np.ndarray | None = None
    start: Callable | None = None
    max_steps: int = 1000
    success: Callable | None = None
    info: dict | None = None

    def __post_init__(self):
        check_task(self)

    # --------------------------------------------------------------------- the stored grid
    @property
    def n_actions(self) -> int:
        return len(self.actions)

    @property
    def stored_grid(self) -> Grid:
        """The cells the map stores: the whole grid, or with a mirror the lower half of the
        first axis."""
        if self.mirror_actions is None:
            return self.grid
        first = self.grid.axes[0]
        half = Axis(first.name, first.edges[: first.size // 2 + 1], False)
        return Grid((half,) + self.grid.axes[1:])

    @property
    def n_states(self) -> int:
        return self.stored_grid.n_states

    def state_index(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(stored state index, mirrored) of each point (..., d); points beyond an axis's
        ends are read in the nearest cell."""
        points = np.asarray(points, dtype=np.float64)
        multi = []
        for k, axis in enumerate(self.grid.axes):
            idx = axis.interval(points[..., k])
            multi.append(np.clip(idx, 0, axis.size - 1))
        multi = np.stack(multi, axis=-1)
        shape = np.array(self.grid.shape)
        mirrored = np.zeros(multi.shape[:-1], dtype=bool)
        if self.mirror_actions is not None:
            mirrored = multi[..., 0] >= shape[0] // 2
            multi = np.where(mirrored[..., None], shape - 1 - multi, multi)
        flat = multi @ self.stored_grid.strides
        return flat, mirrored

    def action_labels(self) -> list[str]:
        return [str(a) for a in self.actions]

    def control_vectors(self) -> np.ndarray:
        if self.controls is not None:
            return np.asarray(self.controls, dtype=np.float64).reshape(self.n_actions, -1)
        try:
            return np.asarray(self.actions, dtype=np.float64).reshape(self.n_actions, -1)
        except (TypeError, ValueError):
            return np.arange(self.n_actions, dtype=np.float64)[:, None]

    def is_final(self, points) -> np.ndarray:
        points = np.asarray(points, dtype=np.float64)
        if self.final is None:
            return np.zeros(points.shape[:-1], dtype=bool)
        return np.broadcast_to(np.asarray(self.final(points), dtype=bool), points.shape[:-1])

    def final_values(self, points) -> np.ndarray:
        points = np.asarray(points, dtype=np.float64)
        v = self.final_value(points) if callable(self.final_value) else self.final_value
        return np.broadcast_to(np.asarray(v, dtype=np.float64), points.shape[:-1]).copy()

    def rewards(self, points, action, next_points, step_reward) -> np.ndarray:
        if isinstance(self.reward, str):
            r = step_reward
        elif callable(self.reward):
            r = self.reward(points, action, next_points)
        else:
            r = self.reward
        return np.broadcast_to(np.asarray(r, dtype=np.float64), points.shape[:-1]).copy()

    def transition(self, points, action, rng=None):
        """(next points, reward, ended, final value earned) of one step from ``points``
        under ``action``: the step function's or simulator's, with the task's reward and
        final states applied."""
        points = np.asarray(points, dtype=np.float64)
        if self.step is not None:
            nxt, r, done = self.step(points, action)
        else:
            nxt, r, done = self.simulate(points, action, rng)
        nxt = np.asarray(nxt, dtype=np.float64).reshape(points.shape)
        r = self.rewards(points, action, nxt, r)
        done = np.zeros(points.shape[0], bool) if done is None else np.asarray(done, bool)
        done = np.broadcast_to(done, points.shape[:-1]) | self.is_final(nxt)
        value = np.where(done, self.final_values(nxt), 0.0)
        return nxt, r, done, value


def check_task(task: Task) -> None:
    """Raise TaskError naming the first required part a task lacks or misstates."""
    name = getattr(task, "name", None) or "?"
    where = f"task {name!r}"
    if not isinstance(task.grid, Grid):
        raise TaskError(f"{where} has no grid: give grid = vqmdp.grid.Grid(...) (axes slowest "
                        f"first; uneven edges and periodic axes allowed)")
    if task.actions is None or len(task.actions) < 1:
        raise TaskError(f"{where} has no actions: give actions = a list of action labels")
    given = [s for s in SOURCES if getattr(task, s) is not None]
    if not given:
        raise TaskError(f"{where} has no transition source: give one of transitions "
                        f"(closed form), step (a deterministic step function) or simulate "
                        f"(a stochastic simulator, sampled by Monte Carlo)")
    if len(given) > 1:
        raise TaskError(f"{where} has {len(given)} transition sources {given}: give one")
    if task.transitions is None:
        if task.reward is None:
            raise TaskError(f"{where} has no reward: give reward = 'step' (the step "
                            f"function's own), a number per step, or a function "
                            f"reward(points, action, next_points)")
        if isinstance(task.reward, str) and task.reward != "step":
            raise TaskError(f"{where}: reward {task.reward!r} is not 'step', a number or a "
                            f"function")
        if task.final is None and not task.ends_in_step and not task.discount < 1:
            raise TaskError(f"{where} has no final states: give final(points) (and "
                            f"final_value), a step whose done flags end runs "
                            f"(ends_in_step=True), or a discount below 1")
        if int(task.samples_per_axis) < 1:
            raise TaskError(f"{where}: samples_per_axis must be at least 1")
        if task.simulate is not None and int(task.mc_samples) < 1:
            raise TaskError(f"{where}: mc_samples must be at least 1")
    if not 0 < float(task.discount) <= 1:
        raise TaskError(f"{where}: discount must be in (0, 1], got {task.discount}")
    if task.mirror_actions is not None:
        m = tuple(int(a) for a in task.mirror_actions)
        if sorted(m) != list(range(len(task.actions))):
            raise TaskError(f"{where}: mirror_actions {m} is not a permutation of the "
                            f"{len(task.actions)} actions")
        if task.grid.shape[0] % 2:
            raise TaskError(f"{where}: a mirror needs an even number of cells on the first "
                            f"axis, got {task.grid.shape[0]}")
        for axis in task.grid.axes:
            if not np.allclose(axis.edges + axis.edges[::-1], axis.low + axis.high,
                               rtol=0, atol=1e-9 * max(1.0, abs(axis.high - axis.low))):
                raise TaskError(f"{where}: a mirror needs every axis's edges symmetric about "
                                f"its middle; axis {axis.name!r} is not")
        task.mirror_actions = m


# ----------------------------------------------------------------------------- the MDP
def cell_points(grid: Grid, per_axis: int) -> np.ndarray:
    """per_axis^d points in every cell of ``grid``, (N, K, d): the lattice at the centres of
    the per_axis^d equal sub-cells."""
    offsets = (np.arange(per_axis) + 0.5) / per_axis
    lattice = np.stack(np.meshgrid(*[offsets] * grid.ndim, indexing="ij"), axis=-1)
    lattice = lattice.reshape(-1, grid.ndim)                                  # (K, d)
    lo, hi = grid.bounds(np.arange(grid.n_states))                            # (N, d)
    return lo[:, None, :] + lattice[None, :, :] * (hi - lo)[:, None, :]


def build_mdp(task: Task, log_every: float = 10.0) -> SparseMDP:
    """The task's finite MDP over its stored cells (the closed form, or the step function or
    simulator sampled per cell)."""
    if task.transitions is not None:
        mdp = task.transitions(task)
        if not isinstance(mdp, SparseMDP):
            raise TaskError(f"task {task.name!r}: transitions must return a SparseMDP, got "
                            f"{type(mdp).__name__}")
        if mdp.n_states != task.n_states or mdp.n_actions != task.n_actions:
            raise TaskError(f"task {task.name!r}: transitions gave {mdp.n_states} states x "
                            f"{mdp.n_actions} actions, the grid and actions say "
                            f"{task.n_states} x {task.n_actions}")
        return mdp
    grid = task.stored_grid
    N, M = grid.n_states, task.n_actions
    points = cell_points(grid, int(task.samples_per_axis))                    # (N, K, d)
    K = points.shape[1]
    rng = np.random.default_rng(task.seed)
    if task.simulate is not None:
        points = np.repeat(points, int(task.mc_samples), axis=1)
        K = points.shape[1]
    flat = points.reshape(N * K, grid.ndim)
    terminal = task.is_final(grid.centers())
    rows_s, rows_succ, rows_w = [], [], []
    reward = np.zeros((N, M))
    t0, last = time.perf_counter(), time.perf_counter()
    for a in range(M):
        nxt, r, done, value = task.transition(flat, a, rng)
        r = (r + value).reshape(N, K)
        done = done.reshape(N, K)
        reward[:, a] = r.mean(axis=1)
        succ, _ = task.state_index(nxt)
        succ = succ.reshape(N, K)
        keep = ~done
        s_idx = np.broadcast_to(np.arange(N)[:, None], (N, K))[keep]
        rows_s.append(s_idx * M + a)
        rows_succ.append(succ[keep])
        rows_w.append(np.full(s_idx.size, task.discount / K))
        if time.perf_counter() - last > log_every:
            log.info("task %s: action %d of %d sampled (%.0f s)", task.name, a + 1, M,
                     time.perf_counter() - t0)
            last = time.perf_counter()
    row = np.concatenate(rows_s)
    succ = np.concatenate(rows_succ).astype(np.int64)
    key = row * N + succ
    uniq, inverse = np.unique(key, return_inverse=True)
    prob = np.bincount(inverse, weights=np.concatenate(rows_w))
    urow, usucc = uniq // N, uniq % N
    indptr = np.concatenate([[0], np.cumsum(np.bincount(urow, minlength=N * M))])
    # final cells are absorbing with fixed values: their rows are left empty
    live = ~terminal[urow // M]
    if terminal.any():
        urow, usucc, prob = urow[live], usucc[live], prob[live]
        indptr = np.concatenate([[0], np.cumsum(np.bincount(urow, minlength=N * M))])
        reward[terminal] = 0.0
    # each row is a sum of 1/K shares: recompute the left-over mass from the stored entries
    sums = np.bincount(urow, weights=prob, minlength=N * M).reshape(N, M)
    dropped = np.where(terminal[:, None], 0.0, 1.0 - sums)
    dropped[np.abs(dropped) < 1e-12] = 0.0
    return SparseMDP(N, M, indptr, usucc.astype(np.int32), prob, reward, terminal,
                     task.final_values(grid.centers()) * terminal, dropped=dropped)


# ----------------------------------------------------------------------------- maps at points
class MapPolicy:
    """points -> actions of a stored map (a policy array over the stored cells, or any map
    with ``to_policy()``: a VQ map, a DLVQ table), the mirror undone."""

    def __init__(self, task: Task, policy):
        self.task = task
        if hasattr(policy, "to_policy"):
            policy = policy.to_policy()
        elif hasattr(policy, "to_array"):
            policy = policy.to_array()
        self.policy = np.asarray(policy, dtype=np.int64).ravel()
        if self.policy.shape != (task.n_states,):
            raise ValueError(f"a map of task {task.name!r} needs {task.n_states} entries, "
                             f"got {self.policy.shape}")
        self.unmirror = (np.arange(task.n_actions) if task.mirror_actions is None
                         else np.asarray(task.mirror_actions))

    def __call__(self, points) -> np.ndarray:
        idx, mirrored = self.task.state_index(points)
        a = self.policy[idx]
        return np.where(mirrored, self.unmirror[a], a)
