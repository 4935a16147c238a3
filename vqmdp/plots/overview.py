"""Fig. 1.14: a part of the state-action map of each task side by side, each in its own
colours (the puddle world's four actions, the Acrobot's three torques, the ball task's walks)."""
from __future__ import annotations

import numpy as np
from matplotlib.colors import ListedColormap

from . import acrobot as acrobot_plots
from . import ball as ball_plots
from . import puddle as puddle_plots
from .base import plt, save_figure


def task_map_slices(puddle, acrobot, ball, path):
    """``puddle`` (policy, n, terminal); ``acrobot`` (grid, policy, theta1_deg, theta2_deg), the
    slice over the velocities at that (theta1, theta2) cell; ``ball`` (grid, policy), the field
    with the ball at (0, -1200) mm seen straight ahead. A task given as None is left out."""
    panels = [p for p in (("puddle", puddle), ("acrobot", acrobot), ("ball", ball)) if p[1]]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.4), squeeze=False,
                             layout="constrained")
    for ax, (task, data) in zip(axes[0], panels):
        if task == "puddle":
            policy, n, terminal = data
            puddle_plots.map_image(ax, policy, n, terminal,
                                   f"Puddle world, N = {n}$^2$ (4 actions)")
        elif task == "acrobot":
            grid, policy, theta1_deg, theta2_deg = data
            i1 = int(theta1_deg // (360 / grid.n_theta1))
            i2 = int(theta2_deg // (360 / grid.n_theta2))
            image = acrobot_plots.torque_image(acrobot_plots.velocity_slice(grid, policy, i1, i2))
            ax.imshow(image, cmap="gray", vmin=0, vmax=1, origin="lower", aspect="auto",
                      extent=acrobot_plots.velocity_extent(grid), interpolation="nearest")
            ax.set_xlabel("θ̇2 [deg/s]")
            ax.set_ylabel("θ̇1 [deg/s]")
            ax.set_title(f"Acrobot, (θ1, θ2) = ({theta1_deg:g}, {theta2_deg:g}) deg\n"
                         "(black +1, grey 0, white −1 N m)", fontsize=9)
        else:
            grid, policy = data
            _, _, values = ball_plots.field_slice(grid, np.asarray(policy, dtype=float))
            cmap = ListedColormap(ball_plots.ACTION_COLOURS).with_extremes(bad="white")
            ax.imshow(np.ma.masked_invalid(values), origin="lower", extent=ball_plots.FIELD_EXTENT,
                      cmap=cmap, vmin=-0.5, vmax=len(ball_plots.ACTION_COLOURS) - 0.5,
                      interpolation="nearest", aspect="equal")
            ball_plots.field_frame(ax, goal=False)
            ball_plots.ball_and_goal_marks(ax, (0.0, -1200.0))
            present = len({int(a) for a in values[np.isfinite(values)]})
            ax.set_title(f"Going to ball, ball at (0, -1200) mm\n({present} walks appear)",
                         fontsize=9)
    fig.suptitle("A part of the state-action map of each task (Fig. 1.14)")
    return save_figure(fig, path)
