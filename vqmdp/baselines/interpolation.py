"""Interpolated state-value functions (Sec. 2.4.3, Fig. 2.16, 2.17).

The value at x is the weighted mean of the values of the cells around x, each weighted by the
area it shares with a square of one cell's size centred at x (Eq. 2.23):

    V(x) = sum_i v_i w_i / sum_i w_i.

With square cells of side w the square overlaps at most four cells and the overlaps are
(1 - t_x)(1 - t_y) w^2, t_x (1 - t_y) w^2, ... with t the position of x between the centres of
the cells around it: bilinear interpolation between cell centres. Near a wall part of the square
lies outside the world, where there are no cells; Eq. 2.23 divides by the weights of the cells
that exist, so within half a cell of a wall the value is constant across it, the wall cell's
(the same as clamping the cell indices). The interpolated function is stored as the table it is
computed from: its size is N z (line 889; the interpolation code itself is not counted, as the
thesis does not count it).
"""
from __future__ import annotations

import numpy as np

from .valuefn import ValueFunction, make_value_function


def interpolated(V, n: int, z: int | None = None) -> ValueFunction:
    """Eq. 2.23 over the n x n table V (Eq. 2.16 order), values recorded at z bits."""
    n = int(n)
    V = np.asarray(V, dtype=np.float64).ravel()
    if n < 1 or V.size != n * n:
        raise ValueError(f"V must hold n*n = {n * n} values, got {V.size}")
    return make_value_function(V, [0, n * n], [[0.0, 0.0]], [[n, n]], [float(n)], z, True, "interpolation")


def interpolate(V, n: int, points) -> np.ndarray:
    """V(x) of Eq. 2.23 at points (..., 2) given as (x, y), from the unquantised table V."""
    return interpolated(V, n)(points)


def overlap_weights(x: float, y: float, n: int) -> dict:
    """The weights w_i of Eq. 2.23 at (x, y): {cell index: overlap area / cell area}.

    Written out from the definition (square of side 1/n centred at the point against every
    cell of the n x n grid), for inspection and as the reference of the tests; the agent uses
    the bilinear form.
    """
    n = int(n)
    w = 1.0 / n
    lo_x, hi_x, lo_y, hi_y = x - w / 2, x + w / 2, y - w / 2, y + w / 2
    out = {}
    for iy in range(max(0, int(np.floor(lo_y * n))), min(n, int(np.floor(hi_y * n)) + 1)):
        oy = min(hi_y, (iy + 1) * w) - max(lo_y, iy * w)
        for ix in range(max(0, int(np.floor(lo_x * n))), min(n, int(np.floor(hi_x * n)) + 1)):
            ox = min(hi_x, (ix + 1) * w) - max(lo_x, ix * w)
            if ox > 0 and oy > 0:
                out[iy * n + ix] = ox * oy / (w * w)
    return out
