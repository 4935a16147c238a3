"""Fig. 1.14 from the tasks' value-iteration stores."""
from __future__ import annotations

from ..plots import overview
from . import acrobot, ball
from .puddle import load_solution


def fig1_14(puddle_vi, acrobot_vi, ball_vi, png, acrobot_slice_deg=(0.0, 0.0)):
    """One panel per store given (None leaves a task out): the puddle map, the Acrobot's
    velocity slice at ``acrobot_slice_deg`` = (theta1, theta2), the ball task's field slice."""
    puddle = acrobot_panel = ball_panel = None
    if puddle_vi:
        n, _, policy, terminal = load_solution(puddle_vi)
        puddle = (policy, n, terminal)
    if acrobot_vi:
        grid, policy = acrobot.load_policy(acrobot_vi)
        acrobot_panel = (grid, policy, *acrobot_slice_deg)
    if ball_vi:
        ball_panel = ball.load_policy(ball_vi)
    return overview.task_map_slices(puddle, acrobot_panel, ball_panel, png)
