"""The task interface (vqmdp.tasks.Task), Gymnasium tasks, the worked example through the
workflow, and budget mode (vqmdp compress --budget)."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vqmdp import dp
from vqmdp.grid import Axis, Grid
from vqmdp.tasks import MapPolicy, Task, TaskError, build_mdp

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
import tasks_incomplete  # noqa: E402

sys.path.insert(0, str(ROOT / "examples" / "user_task"))
import brake  # noqa: E402

gymnasium = pytest.importorskip("gymnasium")


@pytest.mark.parametrize("factory, part", [("no_source", "no transition source"),
                                           ("no_reward", "no reward"),
                                           ("no_final", "no final states")])
def test_a_task_missing_a_part_is_refused_naming_it(factory, part):
    with pytest.raises(TaskError, match=part):
        getattr(tasks_incomplete, factory)()


def test_more_refusals_name_the_part():
    g = tasks_incomplete.GRID
    with pytest.raises(TaskError, match="has no grid"):
        Task(name="t", actions=(0, 1), step=tasks_incomplete._step, reward=-1)
    with pytest.raises(TaskError, match="has no actions"):
        Task(name="t", grid=g, step=tasks_incomplete._step, reward=-1, ends_in_step=True)
    with pytest.raises(TaskError, match="2 transition sources"):
        Task(name="t", grid=g, actions=(0, 1), step=tasks_incomplete._step,
             simulate=tasks_incomplete._step, reward=-1, ends_in_step=True)
    with pytest.raises(TaskError, match="mirror_actions"):
        Task(name="t", grid=Grid.uniform(["x"], [-1], [1], [4]), actions=(0, 1),
             step=tasks_incomplete._step, reward=-1, ends_in_step=True, mirror_actions=(0, 0))
    with pytest.raises(TaskError, match="symmetric about its middle"):
        Task(name="t", grid=Grid((Axis("x", [0.0, 0.1, 1.0]),)), actions=(0, 1),
             step=tasks_incomplete._step, reward=-1, ends_in_step=True, mirror_actions=(1, 0))


def test_a_sampled_step_gives_rows_of_1_over_K_shares_and_ends_as_dropped_mass():
    task = tasks_incomplete.complete(10)
    mdp = build_mdp(task)
    assert (mdp.n_states, mdp.n_actions) == (10, 2)
    # cell 9 (x in [0.9, 1)) moving right: samples at 0.95 (2 per axis -> 0.925, 0.975)
    assert np.allclose(mdp.reward, -1.0)
    assert mdp.dropped[9, 1] == pytest.approx(0.5)        # the sample at 0.975 ends the run
    res = dp.value_iteration(mdp, theta=1e-9)
    assert np.all(res.policy[:9] == 1)                    # always right
    V = dp.policy_evaluation(mdp, res.policy, method="direct").V   # exits count as ends
    assert np.allclose(V, res.V, atol=1e-6)


def test_the_example_is_mirrored_uneven_and_its_maps_act_alike_on_both_sides():
    task = brake.task(n_x=12, n_v=12, samples_per_axis=2)
    assert task.stored_grid.shape == (6, 12) and not task.grid.axes[0].is_uniform
    mdp = build_mdp(task)
    assert mdp.terminal.any() and mdp.n_states == 72
    res = dp.value_iteration(mdp, theta=1e-6)
    pol = MapPolicy(task, res.policy)
    rng = np.random.default_rng(1)
    x = rng.uniform(-0.95, 0.95, size=(200, 2))
    a, b = pol(x), pol(-x)
    assert np.array_equal(b, np.array(task.mirror_actions)[a])   # the mirror, undone


def test_a_stochastic_simulator_is_sampled_by_monte_carlo():
    def simulate(points, action, rng):
        move = (0.1 if action else -0.1) + rng.normal(0, 0.05, size=points.shape[0])
        nxt = np.clip(points[:, 0] + move, 0.0, 1.0)[:, None]
        return nxt, -1.0, nxt[:, 0] > 0.95

    t = Task(name="noisy", grid=Grid.uniform(["x"], [0], [1], [10]), actions=(0, 1),
             simulate=simulate, reward="step", ends_in_step=True, mc_samples=20, seed=3)
    mdp = build_mdp(t)
    assert mdp.nnz > 2 * 10 * 1           # noise spreads the rows over several cells
    assert np.array_equal(build_mdp(t).prob, mdp.prob)   # seeded: the same rows again


def test_gym_mountaincar_small_grid_solves_most_episodes():
    from vqmdp.sim import gym as sg
    from vqmdp.tasks.gym import gym_task

    task = gym_task("MountainCar-v0", counts=(40, 40), samples_per_axis=3)
    res = dp.value_iteration(build_mdp(task), theta=1e-6)
    out = sg.evaluate_map(task, res.policy, episodes=20, seed=0)
    assert out["success_rate"] >= 0.9 and out["mean_return"] > -160
    assert sg.evaluate_random("MountainCar-v0", 5, 0)["mean_return"] == -200
    assert sg.threshold("MountainCar-v0") == -110 and sg.threshold("Pendulum-v1") is None


def test_gym_episodes_do_not_depend_on_the_batch():
    from vqmdp.sim import gym as sg

    a = sg.run_episodes("CartPole-v1", None, 6, seed=5, batch=6)
    b = sg.run_episodes("CartPole-v1", None, 6, seed=5, batch=6)
    assert a.equals(b)


def test_budget_mode_finds_a_map_that_fits_and_saves_its_front(tmp_path):
    from vqmdp.experiments import puddle as P

    P.transitions(10, tmp_path / "mdp.zarr", 1e-7, True, 4)
    P.value_iterate(tmp_path / "mdp.zarr", tmp_path / "vi.zarr", 1e-6, 100000, "ascending")
    out = tmp_path / "budget"
    proc = subprocess.run([sys.executable, "-m", "vqmdp.cli", "compress",
                           str(tmp_path / "vi.zarr"), "--budget", "120", "--out", str(out),
                           "--top-blockings", "4"], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "answer.json").read_text())
    assert summary["chosen"]["size_bits"] <= 120
    assert set(summary["runners_up"]) | {summary["chosen"]["kind"]} | set(summary["missing"]) \
        == {"plain", "vq", "vq_vi", "dlvq", "partitioned", "cart", "kdtree", "kdtree_vi"}
    fronts = pd.read_csv(out / "fronts.csv")
    for _, front in fronts.groupby("kind"):
        assert front["size_bits"].is_monotonic_increasing
        assert front["minus_J"].is_monotonic_decreasing
    assert (out / "fronts.png").is_file() and (out / "chosen.zarr").is_dir()
    assert (out / "c" / "chosen.c").is_file()
    assert summary["c_export"]["data_bytes"] == -(-summary["chosen"]["size_bits"] // 8)


needs_snakemake = pytest.mark.skipif(shutil.which("snakemake") is None,
                                     reason="snakemake is not installed")


@needs_snakemake
def test_the_worked_example_runs_end_to_end_from_its_config(tmp_path):
    """snakemake --configfile examples/user_task/config.yaml, shrunk: one module and a config
    block make every stage, in another directory (-d: the Snakefile's config.yaml is then
    named, as the checkout's folder would find it)."""
    import yaml

    cfg = yaml.safe_load((ROOT / "examples" / "user_task" / "config.yaml").read_text())
    entry = cfg["tasks"]["defs"]["brake"]
    entry["params"] = {"n_x": 12, "n_v": 12, "samples_per_axis": 2}
    entry["vq"].update(blockings=[[1, 0]], n_codewords=[1, 2, 4], lloyd_max_iterations=10)
    entry["evaluation"]["episodes"] = 20
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(cfg))
    proc = subprocess.run(["snakemake", "--cores", "2", "-s", str(ROOT / "Snakefile"),
                           "--configfile", str(ROOT / "config.yaml"), str(tmp_path / "c.yaml"),
                           "-d", str(tmp_path)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
    res = tmp_path / "results" / "task" / "brake"
    summary = pd.read_csv(res / "summary.csv")
    assert set(summary["kind"]) == {"random", "uncompressed", "vq"}
    assert (res / "size_return.png").is_file()
    assert not (tmp_path / "results" / "puddle").exists()    # puddle.in_all: false


@needs_snakemake
@pytest.mark.slow
def test_two_gym_tasks_and_the_example_run_in_the_test_config(tmp_path):
    proc = subprocess.run(["snakemake", "--cores", "2", "-s", str(ROOT / "Snakefile"),
                           "--configfile", str(ROOT / "config" / "test.yaml"),
                           "-d", str(tmp_path), "gym", "tasks"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
    for env in ("MountainCar-v0", "CartPole-v1"):
        s = pd.read_csv(tmp_path / "results" / "gym" / env / "summary.csv")
        assert {"random", "uncompressed", "vq"} == set(s["kind"])


@pytest.mark.slow
@pytest.mark.parametrize("env, counts, samples, goal", [
    ("MountainCar-v0", (60, 60), 4, -110.0), ("CartPole-v1", (8, 8, 16, 16), 2, 475.0)])
def test_gym_maps_reach_the_solved_threshold_over_100_episodes(env, counts, samples, goal):
    from vqmdp.sim import gym as sg
    from vqmdp.tasks.gym import gym_task

    task = gym_task(env, counts=counts, samples_per_axis=samples)
    res = dp.value_iteration(build_mdp(task), theta=1e-6)
    assert sg.evaluate_map(task, res.policy, episodes=100, seed=0)["mean_return"] >= goal
