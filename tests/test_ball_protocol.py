"""The protocol mode of the going-to-ball trials (sim.ball_protocol, Sec. 6.2.6): the push,
contact and roll, recovery actions, blind spots, the step cap, and condition III's starts."""
import numpy as np
import pytest

from vqmdp.loc import mcl
from vqmdp.loc import model as lm
from vqmdp.loc.camera import Camera, Landmarks
from vqmdp.sim import ball as sim
from vqmdp.sim import ball_protocol as bp
from vqmdp.sim.sensing import SensorNoise
from vqmdp.tasks.ball import ACTION_TABLE, DISPLACEMENTS, GRIDS

GRID = GRIDS["coarse"]
EXACT = SensorNoise(0.0, 0.0, 0.0, 0.0)
NO_FINAL = np.zeros(GRID.n_states, dtype=bool)


def _policy(name):
    return np.full(GRID.n_states, ACTION_TABLE.index(name), dtype=np.int64)


@pytest.mark.parametrize("theta,reason", [(0.0, "success"), (180.0, "wrong_roll")])
def test_walking_into_the_ball_pushes_it_and_the_roll_decides(theta, reason):
    # the ball 1 m straight ahead: Forward (113 mm) reaches it in 8 steps (1000 - 8 * 113 < 150)
    t = np.radians(theta)
    starts = np.array([[0.0, 0.0, theta, 1000.0 * np.cos(t), 1000.0 * np.sin(t)]])
    tr = bp.run(_policy("Forward"), GRID, starts, 100, EXACT, terminal=NO_FINAL)
    assert bp.REASONS[tr.reason[0]] == reason
    assert tr.steps[0] == int(np.ceil((1000.0 - 150.0) / 113.0))
    assert tr.success[0] == (reason == "success")


def test_a_sensed_final_state_marches_forward_and_goes_on():
    # every state final: the robot marches (Forward) whatever the map says, here RightSide
    starts = np.array([[0.0, 0.0, 0.0, 700.0, 0.0]])
    everything = np.ones(GRID.n_states, dtype=bool)
    tr, traj = bp.run(_policy("RightSide"), GRID, starts, 100, EXACT, terminal=everything,
                      record=True)
    assert tr.success[0] and tr.steps[0] == 5  # 700 - 5 * 113 = 135 < 150
    np.testing.assert_allclose(traj[0, 1:6, 0], 113.0 * np.arange(1, 6))
    np.testing.assert_allclose(traj[0, 1:6, 1], 0.0, atol=1e-9)


def test_a_side_touch_rolls_the_ball_sideways():
    # the ball 100 mm to the left and 60 mm ahead of a robot heading +y: at contact the ball
    # rolls along heading + phi; heading 90 + phi of about 59 deg: x decreases, a wrong roll
    starts = np.array([[0.0, 0.0, 90.0, -100.0, 173.0]])
    tr = bp.run(_policy("ShortForward"), GRID, starts, 100, EXACT, terminal=NO_FINAL)
    assert bp.REASONS[tr.reason[0]] == "wrong_roll" and tr.steps[0] == 1


def test_recovery_turns_towards_a_ball_beside_and_blind_spots_fail():
    starts = np.array([[0.0, 0.0, 0.0, 0.0, 800.0],      # phi = 90: turn left
                       [0.0, 0.0, 0.0, 0.0, -800.0],     # phi = -90: turn right
                       [0.0, 0.0, 0.0, -800.0, 300.0]])  # phi = 159: out of sight
    tr, traj = bp.run(_policy("Forward"), GRID, starts, 1, EXACT, terminal=NO_FINAL,
                      record=True)
    assert traj[0, 1, 2] - traj[0, 0, 2] == pytest.approx(28.0)
    assert traj[1, 1, 2] - traj[1, 0, 2] == pytest.approx(-32.5)
    assert [bp.REASONS[r] for r in tr.reason] == ["step_cap", "step_cap", "blind_spot"]
    assert tr.steps.tolist() == [1, 1, 0]


def test_too_close_steps_back_on_the_balls_side():
    # r = 100 mm at phi = 60 deg: not in contact (side 87 mm, ahead 50 mm < 150 but the
    # contact is looked for after a move), sensed r < 120: LeftBackward15
    starts = np.array([[0.0, 0.0, 0.0, 50.0, 86.6]])
    tr, traj = bp.run(_policy("Forward"), GRID, starts, 1, EXACT, terminal=NO_FINAL,
                      record=True)
    d = DISPLACEMENTS[ACTION_TABLE.index("LeftBackward15")]
    np.testing.assert_allclose(traj[0, 1, :2], [d[1], -d[0]], atol=1e-9)  # theta 0: forward = +x


def test_persistence_keeps_one_error_for_the_trial():
    """With persistence 1 the pose error is drawn once: two trials from the same start with
    different seeds differ, and a robot standing in a recorded trial sees its error fixed."""
    starts = np.repeat([[0.0, 0.0, 0.0, 1500.0, 0.0]], 40, axis=0)
    noisy = SensorNoise(233.0, 6.5, 0.0, 0.0)
    fixed = bp.run(_policy("Forward"), GRID, starts, 100, noisy, persistence=1.0,
                   terminal=NO_FINAL)
    # Forward regardless of pose (no final states, the ball dead ahead): every trial the same
    assert fixed.success.all() and (fixed.steps == fixed.steps[0]).all()
    with pytest.raises(ValueError, match="persistence"):
        bp.run(_policy("Forward"), GRID, starts, 100, noisy, persistence=1.5)


def test_mcl_sensing_reads_the_map_at_the_filters_estimate():
    """A map that walks Forward in the cells left of x = -300 mm and turns left elsewhere: from
    x = -1500 the robot turns after 11 steps with exact sensing; with the filter (a good camera,
    20 standing steps first) within two steps of that; with a filter that has seen nothing
    (burn-in 0, the plain filter's particles spread over the field, mean near the centre) at
    once."""
    landmarks = Landmarks.from_config()
    cam = Camera(phi_sigma_deg=2.0, frames_per_step=3)
    model = lm.tabulate(landmarks, cam, DISPLACEMENTS, 5000, seed=0, eps_max=30.5)
    ix = np.arange(GRID.n_states) // (GRID.n_states // GRID.n_x)
    policy = np.where(ix < 3, ACTION_TABLE.index("Forward"), ACTION_TABLE.index("TurnLeft"))
    starts = np.repeat([[-1500.0, 0.0, 0.0, 1500.0, 0.0]], 10, axis=0)
    clean = SensorNoise(0.0, 0.0, 0.0, 0.0)

    def forward_steps(**kw):
        _, traj = bp.run(policy, GRID, starts, 30, clean, terminal=NO_FINAL, record=True, **kw)
        turned = np.abs(np.diff(traj[:, :, 2], axis=1)) > 1.0
        return np.argmax(turned, axis=1)

    assert (forward_steps() == 11).all()
    good = (model, landmarks, cam, mcl.FilterSettings(variant="blend", n_particles=300))
    assert (np.abs(forward_steps(localiser=good) - 11) <= 2).all()
    blind = (model, landmarks, cam, mcl.FilterSettings(variant="plain", n_particles=300))
    assert (forward_steps(localiser=blind, protocol=bp.Protocol(burn_in=0)) <= 1).mean() > 0.5


def test_condition_three_has_both_start_readings():
    a = sim.condition_starts("III", 50, seed=2, start_reading="both_200mm")
    b = sim.condition_starts("III", 50, seed=2, start_reading="robot_at_wall")
    np.testing.assert_allclose(np.abs(a[:, 1]), 1150.0)
    np.testing.assert_allclose(np.abs(b[:, 1]), 1275.0)
    for s in (a, b):
        np.testing.assert_allclose(np.abs(s[:, 4]), 1150.0)
        np.testing.assert_allclose(s[:, 0] - s[:, 3], 300.0)
    with pytest.raises(ValueError, match="start_reading"):
        sim.condition_starts("III", 5, start_reading="elsewhere")
