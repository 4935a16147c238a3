"""vqmdp.tasks.ball_blockings: the ball task's grids by name and the blockings of Eq. 6.14."""
import dataclasses

import numpy as np
import pytest

from vqmdp.tasks.ball import GRIDS
from vqmdp.tasks.ball_blockings import (blocking_name, blockings, grid_from, parse_blocking,
                                        xy_blocking)


def test_thesis_grid_has_the_135_blockings_of_sec_6_2_3():
    grid = GRIDS["thesis"]
    found = blockings(grid, n_parts=3, min_elements=100, max_elements=5000)
    assert len(found) == 135 and len(set(found)) == 135
    part = list(grid.shape)
    part[2] //= 3
    for widths in found:
        assert all(n % w == 0 for w, n in zip(widths, part))
        assert 100 <= np.prod(widths) <= 5000


def test_names_round_trip():
    for widths in blockings(GRIDS["coarse"], 3, 20, 200):
        name = blocking_name(widths)
        assert name.startswith("w") and parse_blocking(name) == tuple(widths)
    assert blocking_name((1, 3, 6, 9, 15)) == "w1-3-6-9-15"


def test_xy_blocking_makes_each_cell_of_a_partition_one_vector():
    grid = GRIDS["coarse"]
    widths = xy_blocking(grid, 3)
    assert widths[:2] == (1, 1) and widths[2] * 3 == grid.shape[2]
    assert widths[3:] == grid.shape[3:]


def test_grid_from_names_and_dicts():
    assert grid_from("coarse") is GRIDS["coarse"]
    assert grid_from(GRIDS["coarse"].to_dict()) == GRIDS["coarse"]
    other = "intersection" if GRIDS["coarse"].final_rule != "intersection" else "union"
    assert grid_from("coarse", other) == dataclasses.replace(GRIDS["coarse"], final_rule=other)
    with pytest.raises(ValueError, match="unknown ball grid 'fine'"):
        grid_from("fine")
