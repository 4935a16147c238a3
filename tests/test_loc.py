"""Monte Carlo localisation (vqmdp.loc): the sensor model's tables, collapse with a noiseless
sensor, the resetting rules (Eq. B.6-B.8) and recovery after a kidnap."""
import numpy as np
import pytest

from vqmdp.loc import mcl
from vqmdp.loc import model as lm
from vqmdp.loc.camera import Camera, Landmarks, landmark_range_bearing, observe_frame
from vqmdp.loc.runs import run_track
from vqmdp.tasks.ball import DISPLACEMENTS

LANDMARKS = Landmarks.from_config()


@pytest.fixture(scope="module")
def camera():
    return Camera(phi_sigma_deg=3.0, h_sigma_px=1.0, frames_per_step=3)


@pytest.fixture(scope="module")
def model(camera):
    return lm.tabulate(LANDMARKS, camera, DISPLACEMENTS, 20_000, seed=0, eps_max=30.5)


@pytest.fixture(scope="module")
def exact():
    cam = Camera(frames_per_step=3).noiseless()
    return cam, lm.tabulate(LANDMARKS, cam, DISPLACEMENTS, 20_000, seed=1, eps_max=30.5)


def test_tables_are_distributions_and_match_the_camera(model, camera):
    assert model.p_eps.sum() == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(model.p_h.sum(axis=2), 1.0, atol=1e-12)
    np.testing.assert_allclose(model.p_r.sum(axis=2), 1.0, atol=1e-12)
    # 1 deg bins of a N(0, 3^2) direction error: mean about 0, deviation about 3 (+ bin width)
    centres = -model.eps_max + model.eps_bin * (np.arange(model.p_eps.size) + 0.5)
    mean = (centres * model.p_eps).sum()
    sd = np.sqrt(((centres - mean) ** 2 * model.p_eps).sum())
    assert abs(mean) < 0.1 and sd == pytest.approx(np.hypot(3.0, 1 / np.sqrt(12)), rel=0.05)
    # h given r: a pole at 2,000-2,100 mm is f 103 / r px wide, the mode of its row
    k, b = 1, int((2000 - model.r_lo) / model.r_bin)
    c = int(np.argmax(model.p_h[k, b]))
    h_true = camera.focal_px * 103.0 / 2050.0
    assert c * model.h_bin <= h_true + 1.5 and h_true - 1.5 < (c + 1) * model.h_bin
    assert model.n_measurements == 20_000


def test_the_camera_sees_what_lies_in_its_view():
    cam = Camera().noiseless()
    ids, hs, phis = np.empty(8, dtype=np.int64), np.empty(8), np.empty(8)
    # at the centre facing +x: the sky-blue goal (2100, 0) dead ahead, 2.1 m away
    n = observe_frame(0.0, 0.0, 0.0, 0.0, LANDMARKS.positions, LANDMARKS.widths, cam.params(),
                      ids, hs, phis)
    seen = dict(zip(ids[:n], zip(hs[:n], phis[:n])))
    goal = 6
    assert goal in seen and seen[goal][1] == pytest.approx(0.0, abs=1e-9)
    assert seen[goal][0] == np.floor(cam.focal_px * 600.0 / 2100.0 + 0.5)
    for k in seen:  # everything seen lies within the half field of view
        _, phi = landmark_range_bearing(0.0, 0.0, 0.0, *LANDMARKS.positions[k])
        assert abs(phi) < cam.fov_deg / 2


@pytest.mark.parametrize("variant", ["blend", "sensor", "uniform"])
def test_noiseless_sensor_and_motion_collapse_on_the_true_pose(exact, variant):
    """From particles spread over the whole field (the uniform MCL, which has no sensor
    resetting, from a box of 1 m around the pose), a standing robot's particles gather within
    the tables' resolution (1 deg bins: 35 mm at 2 m; 100 mm distance bins) of the pose."""
    cam, model = exact
    settings = mcl.FilterSettings(variant=variant, motion_rel=0.0, motion_xy_mm=1.0,
                                  motion_theta_deg=0.2)
    for seed, start in enumerate([(400.0, -300.0, 20.0), (-1500.0, 800.0, -120.0)]):
        f = mcl.ParticleFilter(model, LANDMARKS, settings, seed=seed)
        if variant == "uniform":
            f.x[:] = start[0] + np.random.default_rng(seed).uniform(-500, 500, f.x.size)
            f.y[:] = start[1] + np.random.default_rng(seed + 1).uniform(-500, 500, f.x.size)
            f.theta[:] = start[2] + np.random.default_rng(seed + 2).uniform(-20, 20, f.x.size)
        ids, hs, phis = np.empty(8, dtype=np.int64), np.empty(8), np.empty(8)
        for frame in range(120):
            f.predict()
            n = observe_frame(*start, cam.pans[frame % 3], LANDMARKS.positions,
                              LANDMARKS.widths, cam.params(), ids, hs, phis)
            for j in range(n):
                f.correct(ids[j], hs[j], phis[j])
        x, y, th, sx, sy, st = f.estimate()
        assert np.hypot(x - start[0], y - start[1]) < 60.0 and abs(th - start[2]) < 1.5
        spread = np.hypot(f.x - start[0], f.y - start[1])
        assert np.median(spread) < 80.0 and sx < 60.0 and sy < 60.0 and st < 1.5


def test_a_pose_drawn_for_sensor_resetting_explains_the_observation(exact):
    cam, model = exact
    lm.draw_pose(0, 10.0, 5.0, LANDMARKS.positions, model.p_eps, model.p_r, model.params())
    k, h, phi_hat = 2, 9.0, 12.0
    for _ in range(50):
        found, x, y, th = lm.draw_pose(k, h, phi_hat, LANDMARKS.positions, model.p_eps,
                                       model.p_r, model.params())
        assert found
        assert lm.likelihood(x, y, th, k, h, phi_hat, LANDMARKS.positions, model.p_eps,
                             model.p_h, model.params()) > 0


def _prior_box(f):
    mx, my, mt, sx, sy, st = f.estimate()
    return (mx, my, mt), (max(6 * sx, 300.0), max(6 * sy, 300.0), max(6 * st, 60.0))


@pytest.mark.parametrize("variant", ["expansion", "blend", "sensor", "plain", "uniform"])
def test_resetting_fires_exactly_when_beta_is_positive(model, variant):
    rng = np.random.default_rng(3)
    f = mcl.ParticleFilter(model, LANDMARKS, mcl.FilterSettings(variant=variant), seed=5,
                           start=(300.0, 200.0, 30.0))
    f.predict()
    fired = 0
    for n in range(60):
        k = int(rng.integers(LANDMARKS.n))
        r, phi = landmark_range_bearing(300.0, 200.0, 30.0, *LANDMARKS.positions[k])
        if n % 3 == 2:  # a wrong observation every third time
            phi += rng.uniform(20.0, 60.0)
        h = np.floor(Camera().focal_px * LANDMARKS.widths[k] / r + 0.5)
        centre, box = _prior_box(f)
        sx, sy, st = f.estimate()[3:]
        did, alpha, beta = f.correct(k, h, phi)
        assert beta == pytest.approx(1 - alpha / f.settings.params()[0])
        resets = variant != "plain"
        assert (did in (mcl.DID_SENSOR_RESET, mcl.DID_EXPANSION_RESET)) == (beta > 0 and resets)
        if did == mcl.DID_EXPANSION_RESET:
            fired += 1
            assert variant in ("expansion", "blend", "uniform")
            if variant == "blend":
                assert not (sx > 300 or sy > 300 or 6 * st > 60)
            for v, c, w in zip((f.x, f.y), centre[:2], box[:2]):
                inside = np.abs(v - c) <= w / 2 + 1e-9
                clipped = (np.abs(v) >= 1350.0 - 1e-9) | (np.abs(v) >= 2100.0 - 1e-9)
                assert np.all(inside | clipped)
            dt = (f.theta - centre[2] + 180.0) % 360.0 - 180.0
            assert np.all(np.abs(dt) <= box[2] / 2 + 1e-9)
            # the box is filled: its extent is close to the edges
            assert np.ptp(dt) > 0.9 * min(box[2], 360.0)
        if did == mcl.DID_SENSOR_RESET:
            fired += 1
            assert variant in ("sensor", "blend")
        f.predict()
    assert fired > 0 or variant == "plain"


# re-found within this many steps (3 frames a step, 1-2 landmarks a frame): sensor resetting
# and the blend at once, expansion resetting of the table filter within 20 (9, 12, 0), the
# uniform MCL (expansion only, from particles that merely survive) within 250 (136, 0, 161)
KIDNAP_STEPS = {"uniform": 250, "expansion": 20, "sensor": 10, "blend": 10}


@pytest.mark.parametrize("variant", sorted(KIDNAP_STEPS))
def test_a_kidnapped_robot_is_found_again(model, camera, variant):
    settings = mcl.FilterSettings(variant=variant)
    T, kidnap = 300 if variant == "uniform" else 80, 30
    found = []
    for seed in range(3):
        out = run_track(model, LANDMARKS, camera, settings, (-800.0, 500.0, 45.0), -np.ones(T),
                        DISPLACEMENTS, known_start=True, kidnap_step=kidnap,
                        kidnap_pose=(1200.0, -600.0, -135.0), seed=seed)
        err = out["errors"]
        assert err[kidnap - 1, 0] < 300.0  # it knew where it was
        ok = (err[kidnap:, 0] < 300.0) & (err[kidnap:, 1] < 20.0)
        # found: from this step on within 300 mm and 20 deg in at least 80 % of the steps
        later = [ok[i:].mean() >= 0.8 for i in range(ok.size)]
        found.append(int(np.argmax(later)) if any(later) else T)
    assert max(found) <= KIDNAP_STEPS[variant], found
    # without resetting the filter does not find it in the same time
    if variant == "blend":
        out = run_track(model, LANDMARKS, camera, mcl.FilterSettings(variant="plain"),
                        (-800.0, 500.0, 45.0), -np.ones(T), DISPLACEMENTS, known_start=True,
                        kidnap_step=kidnap, kidnap_pose=(1200.0, -600.0, -135.0), seed=0)
        assert out["errors"][kidnap:kidnap + KIDNAP_STEPS[variant], 0].min() > 300.0
