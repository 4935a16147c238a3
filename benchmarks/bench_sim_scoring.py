"""Two-robot scoring simulator (Sec. 6.4.8): trials per minute against the target of 10^4
two-robot trials of up to 180 decisions per minute on 2 cores.

Maps are made up: "chase" turns Robot2 towards the ball, walks Forward when it is ahead and
takes the best kick in the kick zone (Robot1 Stays; the 5-D policy is the same); "random" is
a uniform joint action per 8-D state (most trials run to the cap, the worst case). The thesis
grid's map is the full 610,829,100-entry uint8 array (0.6 GB). Prints one line per case.

    PYTHONPATH=. python benchmarks/bench_sim_scoring.py [n_trials] [--thesis]
"""
from __future__ import annotations

import sys
import time

import numba
import numpy as np

from vqmdp.sim import scoring as sim
from vqmdp.tasks import scoring as task


def chase_policy5(grid: task.ScoringGrid) -> np.ndarray:
    """(r, phi)-only 5-D policy: best kick in the kick zone, else turn towards the ball."""
    _, _, _, er, ep = grid.edges5()
    mid = 0.5 * (ep[:-1] + ep[1:])
    rphi = np.where(mid < -20.0, task.TURN_RIGHT,
                    np.where(mid > 20.0, task.TURN_LEFT, task.FORWARD))
    rphi = np.broadcast_to(rphi, (er.size - 1, ep.size - 1)).astype(np.uint8)
    rphi[grid.kick_zone()] = task.FINAL_CODE
    return rphi


def chase_maps(grid: task.ScoringGrid):
    rphi = chase_policy5(grid)
    policy5 = np.broadcast_to(rphi, grid.shape5).reshape(-1).copy()
    joint = np.where(rphi == task.FINAL_CODE, task.FINAL_CODE,
                     10 * task.STAY + rphi).astype(np.uint8)
    actions8 = np.broadcast_to(joint, grid.shape8).reshape(-1).copy()
    return actions8, policy5


def timed(mode, grid, starts, tables, **kw):
    sim.run(mode, grid, starts[:50], **tables, **kw)            # compile / warm up
    t0 = time.perf_counter()
    trials = sim.run(mode, grid, starts, **tables, **kw)
    dt = time.perf_counter() - t0
    n = starts.shape[0]
    return (f"{mode:7s} {n / dt * 60:12,.0f} trials/min  {trials.steps.sum() / dt:12,.0f} "
            f"decisions/s  mean decisions {trials.steps.mean():6.1f}  success "
            f"{trials.success_rate:.3f}  ({dt:.2f} s)")


def main(n: int, thesis: bool):
    print(f"numba threads: {numba.get_num_threads()}")
    starts = sim.random_starts(n, seed=0)
    names = ["coarse"] + (["thesis"] if thesis else [])
    for name in names:
        grid = task.GRIDS[name]
        t0 = time.perf_counter()
        tables = {"teleport5": task.teleport_targets(task.ball_out_cells(grid)),
                  "goal_counts": task.kick_goal_counts(grid, zeta=100)}
        actions8, policy5 = chase_maps(grid)
        print(f"[{name}] tables and chase maps in {time.perf_counter() - t0:.1f} s "
              f"({actions8.nbytes / 1e9:.2f} GB 8-D map)")
        print(f"[{name}] chase  " + timed("8d", grid, starts, tables, actions8=actions8))
        print(f"[{name}] chase  " + timed("5d_two", grid, starts, tables, policy5=policy5))
        print(f"[{name}] chase  " + timed("5d_one", grid, starts, tables, policy5=policy5))
        del actions8
        rng = np.random.default_rng(1)
        actions8 = rng.integers(0, task.N_JOINT, grid.n_states, dtype=np.uint8)
        print(f"[{name}] random " + timed("8d", grid, starts, tables, actions8=actions8))
        print(f"[{name}] random " + timed("8d", grid, starts, tables, actions8=actions8,
                                          collisions=True, reverse_detection=False))
        del actions8


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(int(args[0]) if args else 10_000, "--thesis" in sys.argv)
