"""Going to ball (thesis Sec. 6.2): grids by name and the blockings of Eq. 6.14.

Pure functions of the grid, kept apart from the experiments so that checking a config and
planning the workflow (which names every blocking in its paths) need no store or solver.
"""
from __future__ import annotations

import dataclasses
import itertools

import numpy as np

from .ball import GRIDS, BallGrid

WIDTH_CHOICES = ((1, 3, 21), (1, 3, 15), (1, 3, 6), (1, 3, 9), (1, 3, 15))  # Sec. 6.2.3


def grid_from(spec, final_rule: str | None = None) -> BallGrid:
    """A named grid (tasks.ball.GRIDS) or a BallGrid dict; ``final_rule`` overrides its rule."""
    if isinstance(spec, str):
        if spec not in GRIDS:
            raise ValueError(f"unknown ball grid {spec!r}; known: {sorted(GRIDS)}")
        grid = GRIDS[spec]
    else:
        grid = BallGrid.from_dict(spec)
    return grid if final_rule is None else dataclasses.replace(grid, final_rule=final_rule)


def blockings(grid: BallGrid, n_parts: int = 3, min_elements: int = 100,
              max_elements: int = 5000, choices=WIDTH_CHOICES):
    """Eq. 6.14's blockings: widths from ``choices`` that divide the partition's axes and give
    min_elements <= N_eps <= max_elements (135 on the thesis's grid). Each choice is clipped
    to the axis length, so a coarse grid still gets its whole-axis width."""
    shape = list(grid.shape)
    shape[2] //= n_parts
    opts = [sorted({min(w, n) for w in ws if n % min(w, n) == 0}) for ws, n in zip(choices,
                                                                                  shape)]
    out = [w for w in itertools.product(*opts) if min_elements <= int(np.prod(w)) <= max_elements]
    return out


def xy_blocking(grid: BallGrid, n_parts: int) -> tuple[int, ...]:
    """The blocking in which each (x, y) cell of a partition is one vector (set B, Fig. 6.16)."""
    _, _, nt, nr, nph = grid.shape
    return (1, 1, nt // n_parts, nr, nph)


def blocking_name(widths) -> str:
    """``w1-3-6-9-15``: the blocking's widths as they appear in tables and paths."""
    return "w" + "-".join(str(int(w)) for w in widths)


def parse_blocking(name: str) -> tuple[int, ...]:
    return tuple(int(w) for w in name.removeprefix("w").split("-"))
