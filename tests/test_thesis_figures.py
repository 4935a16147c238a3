"""Fig. 3.19's choice of VQ maps and Fig. A.1's shares (the figures beyond the tasks' lists)."""
from __future__ import annotations

import numpy as np
import pandas as pd
from numpy.testing import assert_allclose

from vqmdp.experiments import puddle_figures
from vqmdp.tasks.puddle import wall_share


def test_fig3_19_keeps_the_horizontal_state_value_maps_better_than_the_map():
    plain = pd.DataFrame({"N": [100, 400], "minus_J_steps": [21.2, 20.84]})
    rows = [  # (N, w_x, w_y, distortion, N_c, size, -J)
        (400, 20, 1, "state_value", 2, 100, 22.0),
        (400, 20, 1, "state_value", 8, 380, 20.66),
        (400, 20, 1, "state_value", 4, 200, 20.80),
        (400, 20, 1, "state_value", 16, 700, 20.84),   # equal is not better
        (400, 1, 20, "state_value", 4, 200, 20.10),    # vertical blocking
        (400, 20, 1, "difference_count", 4, 200, 20.0),
        (100, 10, 1, "state_value", 4, 100, 19.0),     # another map
    ]
    vq_maps = pd.DataFrame(rows, columns=["N", "w_x", "w_y", "distortion", "n_codewords",
                                          "size_bits", "minus_J_steps"])
    better = puddle_figures.better_vq_maps(vq_maps, plain, 20)
    assert better["n_codewords"].tolist() == [4, 8]            # smallest first
    assert (better["uncompressed_minus_J_steps"] == 20.84).all()


def test_figA_1_draws_the_shares_the_transition_builder_uses(tmp_path):
    n, cell, successor = 10, (2, 8), (5, 10)
    c1, p1, c2, p2 = wall_share(n, *cell, *successor)
    # the line from (0.85, 0.25) to (1.05, 0.55) meets x = 1 at y = 0.475: the segment
    # [0.425, 0.525] lies 3/4 in row 4 and 1/4 in row 5 of the last column (Eq. A.5, A.6)
    assert (divmod(int(c1), n), divmod(int(c2), n)) == ((4, 9), (5, 9))
    assert_allclose([p1, p2], [0.75, 0.25])
    fig = puddle_figures.figA_1(n, cell, successor, tmp_path / "figA_1.png")
    texts = sorted(t.get_text() for t in fig.axes[0].texts if t.get_text().startswith("share"))
    assert texts == ["share 0.25", "share 0.75"]
    assert (tmp_path / "figA_1.png").stat().st_size > 10_000
    assert np.isclose(p1 + p2, 1.0)


def _trial(theta1, theta2, dtheta1, reached=False):
    t = np.arange(len(theta1)) * 0.02
    state = np.stack([theta1, theta2, dtheta1, np.zeros_like(t)], axis=1)
    y2 = np.where(np.arange(len(t)) == len(t) - 1, 2.0 if reached else 0.0, -1.0)
    return {"t_s": t, "state": state, "y2": y2}


def test_fig5_6_names_half_cycles_by_what_the_angles_do():
    from vqmdp.sim.acrobot import MOTION_KINDS, motion_segments

    k = np.arange(400)                      # 8 s: four half cycles of 2 s (dtheta1's sign)
    dtheta1 = np.where((k // 100) % 2 == 0, 1.0, -1.0)
    theta1 = np.where(k < 300, 0.3 * np.sin(k / 50.0), (k - 300) / 100 * 1.2 * np.pi)
    theta2 = np.zeros(400)                  # continuous, as the integrator's angles are
    theta2[100:200] = np.linspace(0, 1.2 * np.pi, 100)             # through pi: folds once
    theta2[200:300] = np.linspace(1.2 * np.pi, 5.3 * np.pi, 100)   # through 3 pi and 5 pi
    theta2[300:] = 5.3 * np.pi
    kinds = [s[0] for s in motion_segments(_trial(theta1, theta2, dtheta1))]
    assert kinds == [MOTION_KINDS[0], MOTION_KINDS[1], MOTION_KINDS[2], MOTION_KINDS[3]]
    # a trial that reaches h ends with the stretch, its last 1.2 s
    segments = motion_segments(_trial(theta1, theta2, dtheta1, reached=True))
    kind, first, last = segments[-1]
    assert kind == MOTION_KINDS[4] and last == 399 and abs((last - first) * 0.02 - 1.2) < 0.03
