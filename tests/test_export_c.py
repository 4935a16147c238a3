"""vqmdp.export: the C export compiled as a robot would build it, under gcc and tcc.

A small driver prints the action of every state and, for random float observations read from
stdin, the state index, the mirror flag and the action decided; each is compared with Python's
own ``lookup`` of the map and with ``Grid.index`` (and ``acrobot_grid.cell_of`` /
``torque_index`` for the Acrobot). The maps are small ones built by the project's functions.
"""
from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest

from vqmdp import dp
from vqmdp import export as ex
from vqmdp.grid import Grid
from vqmdp.mdp import fanout
from vqmdp.samap import StateActionMap
from vqmdp.tasks import acrobot_grid as ag
from vqmdp.tasks import puddle
from vqmdp.tasks.acrobot import TORQUES
from vqmdp.tasks.ball_blockings import grid_from, xy_blocking
from vqmdp.vq import distortion as vqd
from vqmdp.vq.blocking import Blocking
from vqmdp.vq.lloyd import lloyd
from vqmdp.vq.multilayer import QuantisedTable, layered_vqmap
from vqmdp.vq.partition import PartitionedMap
from vqmdp.vq.pnn import pnn
from vqmdp.vq.vqmap import VQMap

STRICT = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")
COMPILERS = {"gcc": ["gcc", *STRICT], "tcc": ["tcc", "-Wall", "-Werror"]}
N_POINTS = 3000

DRIVER = r"""
#include <stdio.h>
#include "{p}.h"
int main(void)
{{
    uint32_t i;
    float x[{P}_N_DIMS];
    for (i = 0; i < {P}_N_STATES; i++) printf("%d\n", {p}_action(i));
    printf("%d\n", {p}_action({P}_N_STATES));
    for (;;) {{
        int k, mirrored;
        long s;
        for (k = 0; k < {P}_N_DIMS; k++)
            if (scanf("%f", &x[k]) != 1) return 0;
        s = (long){p}_state_index(x, &mirrored);
        printf("%ld %d %d\n", s, mirrored, {p}_decide(x));
    }}
}}
"""


def compiler(name):
    if shutil.which(name) is None:
        pytest.skip(f"{name} is not installed (.ci/run installs it with apt-get where it can)")
    return COMPILERS[name]


def run_export(tmp_path, samap, quantiser, prefix, cc, points):
    """Export, compile with ``cc``, run the driver; (actions of every state, rows per point)."""
    exp = ex.export_c(samap, quantiser, tmp_path, prefix)
    (tmp_path / "driver.c").write_text(DRIVER.format(p=prefix, P=prefix.upper()))
    binary = tmp_path / f"driver_{cc[0]}"
    done = subprocess.run([*cc, "-I", str(tmp_path), str(tmp_path / "driver.c"), str(exp.source),
                           "-o", str(binary), "-lm"], capture_output=True, text=True)
    assert done.returncode == 0 and not done.stderr, done.stderr
    stdin = "\n".join(" ".join(float(v).hex() for v in p) for p in points) + "\n"
    out = subprocess.run([str(binary)], input=stdin, capture_output=True, text=True, check=True)
    lines = out.stdout.split("\n")
    n = exp.n_states
    actions = np.array(lines[:n + 1], dtype=np.int64)
    assert actions[-1] == -1                         # an index past the map
    rows = np.array([r.split() for r in lines[n + 1:] if r], dtype=np.int64).reshape(-1, 3)
    return exp, actions[:-1], rows


def random_points(quantiser, rng, n=N_POINTS):
    """float32 points over each axis and 10 % beyond (several turns on periodic axes), with
    every edge itself among them."""
    cols = []
    for axis in quantiser.grid.axes:
        span = axis.high - axis.low
        margin = 2 * span if axis.periodic else 0.1 * span
        c = rng.uniform(axis.low - margin, axis.high + margin, n)
        c[: axis.edges.size] = axis.edges[: n]
        cols.append(rng.permutation(c))
    return np.stack(cols, axis=1).astype(np.float32)


# ----------------------------------------------------------------------------- the maps
@pytest.fixture(scope="module")
def puddle_maps():
    """The N = 20^2 map, its VQ map (horizontal blocking, PNN + Lloyd, N_c = 4), its DLVQ map."""
    n = 20
    model = puddle.build_model(n)
    res = dp.value_iteration(model, theta=1e-6)
    d = vqd.state_value_distortion(model, res.V, res.policy)
    blocking = Blocking.horizontal((n, n))
    table = blocking.vectors(d)
    refined = lloyd(table, pnn(table, [4])[4].codebook, max_iterations=50)
    vq = VQMap.from_clustering(refined.clustering, blocking, 4)
    return {"plain": StateActionMap(res.policy, 4), "vq": vq, "dlvq": layered_vqmap(vq, 2)}, n


@pytest.fixture(scope="module")
def acrobot_map():
    """A coarse Acrobot grid solved by the fan-out value iteration, its (theta1, theta2)
    slices clustered by Lloyd into 4 codewords (Sec. 5.4)."""
    from vqmdp.experiments.acrobot_vq import distortion_table, doubling_codebooks, slice_blocking

    g = ag.AcrobotGrid(12, 12, 4, 6, final_rule="centre")
    mdp = ag.build_mdp(g)
    res = fanout.value_iteration(mdp, theta=1e-5, max_sweeps=5000, tie_order=ag.TIE_ORDER)
    table = distortion_table(mdp, res.V, res.policy.astype(np.int64), g)
    (clustered, _), = doubling_codebooks(table, [4], 50).values()
    return g, VQMap.from_clustering(clustered.clustering, slice_blocking(g), len(TORQUES))


@pytest.fixture(scope="module")
def ball_maps(tmp_path_factory):
    """The coarse ball grid's partitioned VQ map (3 slabs along theta, each (x, y) cell one
    vector, N_c = 6, PNN as Sec. 6.2.3) and the same with each slab double layered."""
    from vqmdp.experiments import ball as eb
    from vqmdp.experiments.ball_vq import vq_map

    d = tmp_path_factory.mktemp("ball")
    grid = grid_from("coarse")
    eb.build_tables(grid.to_dict(), d / "tables.zarr", d / "a.csv", d / "b.csv", 3000, 1500,
                    0.01, 0)
    eb.value_iterate(d / "tables.zarr", d / "vi.zarr", "zero", 3000)
    vq = vq_map(d / "tables.zarr", d / "vi.zarr", xy_blocking(grid, 3), 6, 3)
    dlvq = PartitionedMap(vq.partition, [layered_vqmap(s, 2) for s in vq.submaps])
    return grid, {"vq": vq, "dlvq": dlvq}, d


# ----------------------------------------------------------------------------- checks
def non_finite_points(quantiser):
    """A NaN on each axis, and +-inf on each axis: NaN is outside everywhere, an infinite
    angle too; an infinite coordinate of another axis is beyond its ends."""
    middle = np.array([0.5 * (a.low + a.high) for a in quantiser.grid.axes])
    out = []
    for k in range(quantiser.grid.ndim):
        for v in (np.nan, np.inf, -np.inf):
            p = middle.copy()
            p[k] = v
            out.append(p)
    return np.array(out, dtype=np.float32)


def check(tmp_path, samap, quantiser, prefix, cc, seed=0):
    """Every state's action and the random points' rows against Python; the non-finite
    points' rows against ``Quantiser.index`` (Grid's rule with NaN outside). Returns the
    random points and their rows."""
    rng = np.random.default_rng(seed)
    points = random_points(quantiser, rng)
    odd = non_finite_points(quantiser)
    exp, actions, rows = run_export(tmp_path, samap, quantiser, prefix, cc,
                                    np.concatenate([points, odd]))
    rows, odd_rows = rows[:len(points)], rows[len(points):]
    odd_index, odd_mirrored = quantiser.index(odd.astype(np.float64))
    np.testing.assert_array_equal(odd_rows[:, 0], odd_index)
    np.testing.assert_array_equal(odd_rows[:, 1], odd_mirrored)
    nan_rows = odd_rows[0::3]
    assert (nan_rows[:, 0] == -1).all() and (nan_rows[:, 2] == -1).all()
    everything = np.arange(exp.n_states)
    np.testing.assert_array_equal(actions, samap.lookup(everything))     # every state
    assert exp.data_bytes == -(-samap.size_bits // 8)
    index, mirrored = quantiser.index(points.astype(np.float64))
    np.testing.assert_array_equal(rows[:, 0], index)
    np.testing.assert_array_equal(rows[:, 1], mirrored)
    assert (index >= 0).sum() > N_POINTS // 3
    return points, rows


@pytest.mark.parametrize("cc", sorted(COMPILERS))
@pytest.mark.parametrize("kind", ["plain", "vq", "dlvq"])
def test_puddle_maps_read_the_same_in_c(tmp_path, puddle_maps, cc, kind):
    maps, n = puddle_maps
    if kind == "dlvq":
        assert isinstance(maps[kind], QuantisedTable) and maps[kind].n_layers == 2
    q = ex.puddle_quantiser(n)
    points, rows = check(tmp_path, maps[kind], q, f"puddle_{kind}", compiler(cc))
    # Grid.index(clip=True), as the simulator reads a point on a wall: no point is outside
    np.testing.assert_array_equal(rows[:, 0], q.grid.index(points.astype(float), clip=True))
    np.testing.assert_array_equal(rows[:, 2], maps[kind].lookup(rows[:, 0]))


@pytest.mark.parametrize("cc", sorted(COMPILERS))
def test_acrobot_vq_map_reads_the_same_in_c_under_the_mirror(tmp_path, acrobot_map, cc):
    g, vq = acrobot_map
    q = ex.acrobot_quantiser(g)
    points, rows = check(tmp_path, vq, q, "acrobot", compiler(cc))
    index, mirrored = ag.cell_of(g, points.astype(np.float64))
    np.testing.assert_array_equal(rows[:, 0], index)                     # the simulator's cells
    np.testing.assert_array_equal(rows[index >= 0, 1], mirrored[index >= 0])
    assert rows[:, 1].any() and not rows[rows[:, 1] == 1, 0].min() < 0
    policy = vq.to_policy()
    np.testing.assert_array_equal(rows[:, 2], ag.torque_index(g, policy, points.astype(float)))


@pytest.mark.parametrize("cc", sorted(COMPILERS))
@pytest.mark.parametrize("kind", ["vq", "dlvq"])
def test_ball_partitioned_maps_read_the_same_in_c(tmp_path, ball_maps, cc, kind):
    grid, maps, _ = ball_maps
    samap = maps[kind]
    assert samap.partition.n_parts == 3
    q = ex.ball_quantiser(grid)
    assert not q.grid.axes[3].is_uniform and q.grid.axes[2].periodic      # r uneven, theta wraps
    points, rows = check(tmp_path, samap, q, f"ball_{kind}", compiler(cc))
    assert (rows[:, 0] < 0).any()
    np.testing.assert_array_equal(rows[:, 0], grid.grid.index(points.astype(np.float64)))
    expect = np.where(rows[:, 0] >= 0, samap.lookup(np.maximum(rows[:, 0], 0)), -1)
    np.testing.assert_array_equal(rows[:, 2], expect)


def test_data_is_the_maps_own_bytes(tmp_path, puddle_maps):
    """The exported array is tobytes() of the map: Eq. 2.2, Eq. 3.18 and Eq. 4.11 sizes."""
    from vqmdp.vq.multilayer import tobytes

    maps, n = puddle_maps
    for kind, own in (("plain", maps["plain"].tobytes()), ("vq", maps["vq"].tobytes()),
                      ("dlvq", tobytes(maps["dlvq"]))):
        exp = ex.export_c(maps[kind], ex.puddle_quantiser(n), tmp_path, kind)
        assert exp.data_bytes == len(own) == -(-maps[kind].size_bits // 8)
        assert bytes(np.packbits(ex.map_bits(maps[kind]))) == own
    assert maps["plain"].size_bits == 2 * n * n


def test_one_codeword_map_has_no_omega_bits(tmp_path):
    """N_c = 1: omega takes 0 bits (Eq. 3.18), the codebook alone is the data."""
    blocking = Blocking((4, 6), (1, 6))
    vq = VQMap(np.zeros(4, dtype=np.int64), np.array([[0, 1, 2, 3, 2, 1]]), blocking, 4)
    q = ex.Quantiser(Grid.uniform(("y", "x"), (0, 0), (1, 1), (4, 6)))
    _, actions, rows = run_export(tmp_path, vq, q, "one", compiler("gcc"),
                                  np.array([[0.1, 0.99], [1.0, 0.5]], dtype=np.float32))
    np.testing.assert_array_equal(actions, vq.to_policy())
    assert ex.export_c(vq, q, tmp_path, "one").data_bytes == 2               # 12 bit
    np.testing.assert_array_equal(rows, [[5, 0, 1], [-1, 0, -1]])             # [1.0 is outside


def test_mismatched_grid_and_bad_prefix_are_refused(tmp_path, puddle_maps):
    maps, n = puddle_maps
    with pytest.raises(ValueError, match="400 states"):
        ex.export_c(maps["vq"], ex.puddle_quantiser(n + 1), tmp_path)
    with pytest.raises(ValueError, match="C identifier"):
        ex.export_c(maps["vq"], ex.puddle_quantiser(n), tmp_path, "9lives")


def test_object_sizes_reads_code_and_map(tmp_path, puddle_maps):
    if shutil.which("gcc") is None:
        pytest.skip("gcc is not installed")
    maps, n = puddle_maps
    exp = ex.export_c(maps["vq"], ex.puddle_quantiser(n), tmp_path, "vq")
    sizes = ex.object_sizes(exp.source)
    assert sizes["rodata_bytes"] >= exp.data_bytes and 0 < sizes["code_bytes"] < 4096


def test_cli_exports_a_vq_store_and_prints_data_and_code_bytes(tmp_path, capsys):
    """`vqmdp export STORE --format c --out DIR` on the workflow's own puddle stores."""
    from vqmdp.cli import main
    from vqmdp.experiments import puddle as ep
    from vqmdp.experiments import puddle_vq

    n = 10
    ep.discretise(n, tmp_path / "grid.json")
    ep.transitions(n, tmp_path / "mdp.zarr", 1e-7, True, 10)
    ep.value_iterate(tmp_path / "mdp.zarr", tmp_path / "vi.zarr", 1e-6, 10_000, "ascending")
    puddle_vq.distortions(tmp_path / "mdp.zarr", tmp_path / "vi.zarr", tmp_path / "d.zarr",
                          "state_value", n, 1)
    puddle_vq.cluster(tmp_path / "d.zarr", tmp_path / "vq.zarr", [2, 3], 20)
    out = tmp_path / "c"
    assert main(["export", str(tmp_path / "vq.zarr"), "--out", str(out)]) == 2   # which N_c?
    assert "--n-codewords" in capsys.readouterr().err
    assert main(["export", str(tmp_path / "vq.zarr"), "--format", "c", "--out", str(out),
                 "--prefix", "pw", "--n-codewords", "3"]) == 0
    printed = capsys.readouterr().out
    vq = puddle_vq.load_vqmaps(tmp_path / "vq.zarr")[3]
    assert vq.size_bits == 10 * 2 + 10 * 3 * 2                              # Eq. 3.18
    assert f"data bytes: {-(-vq.size_bits // 8)} " in printed
    assert "code bytes: " in printed and (out / "pw.h").is_file() and (out / "pw.c").is_file()
    assert main(["export", str(tmp_path / "vi.zarr"), "--out", str(out), "--prefix", "plain"]) == 0
    assert f"data bytes: {-(-2 * n * n // 8)} " in capsys.readouterr().out  # Eq. 2.2


def test_cli_exports_the_chosen_ball_map(tmp_path, ball_maps, capsys):
    """chosen.json is rebuilt from the tables and values beside it, as ball_vq.chosen made it."""
    from vqmdp.cli import main
    from vqmdp.tasks.ball_blockings import blocking_name

    grid, maps, d = ball_maps
    vq = maps["vq"]
    (d / "chosen.json").write_text(json.dumps(
        {"rule": "fewest failures", "blocking": blocking_name(xy_blocking(grid, 3)),
         "n_codewords": 6, "size_bits": int(vq.size_bits)}))
    assert main(["export", str(d / "chosen.json"), "--out", str(tmp_path), "--prefix", "ball"]) == 0
    assert f"data bytes: {-(-vq.size_bits // 8)} " in capsys.readouterr().out
    own = ex.export_c(vq, ex.ball_quantiser(grid), tmp_path / "own", "ball")
    assert (tmp_path / "ball.c").read_text().split("*/", 1)[1] == own.source.read_text().split(
        "*/", 1)[1]                       # the same C but for the header comment


def test_cli_exports_a_tuned_dlvq_store(tmp_path, puddle_maps, capsys):
    """Table 4.3's map (kind tuned_dlvq: the DLVQ bits and their structure, as
    puddle_layered.tune writes them) is Table 7.1's puddle map; its C reads as Python does."""
    from vqmdp import store
    from vqmdp.cli import main
    from vqmdp.vq import multilayer

    maps, n = puddle_maps
    dlvq = maps["dlvq"]
    store.write_store(tmp_path / "tuned.zarr",
                      {"dlvq_bits": np.frombuffer(multilayer.tobytes(dlvq), dtype=np.uint8)},
                      {"kind": "tuned_dlvq", "task": "puddle", "n": n, "target": 100,
                       "selected": 4, "structure": dlvq.to_dict()})
    assert main(["export", str(tmp_path / "tuned.zarr"), "--out", str(tmp_path / "c"),
                 "--prefix", "tuned"]) == 0
    assert f"data bytes: {-(-dlvq.size_bits // 8)} " in capsys.readouterr().out
    own = ex.export_c(dlvq, ex.puddle_quantiser(n), tmp_path / "own", "tuned")
    assert (tmp_path / "c" / "tuned.c").read_text() == own.source.read_text()


@pytest.mark.parametrize("cc", sorted(COMPILERS))
def test_a_user_task_map_reads_the_same_in_c_as_the_task_reads_its_cells(tmp_path, cc):
    """The worked example's grid (uneven, mirrored): the exported quantiser is the Task's own
    state_index (every axis clipped, the mirror side read flipped) on random points."""
    import sys
    from pathlib import Path

    from vqmdp.experiments.export_store import task_quantiser
    from vqmdp.experiments.task_vq import task_attrs

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "examples" / "user_task"))
    import brake

    task = brake.task(n_x=12, n_v=12, samples_per_axis=2)
    q = task_quantiser(task_attrs(task))
    assert q.mirror_actions is not None and q.n_states == task.stored_grid.n_states
    policy = np.random.default_rng(3).integers(0, len(task.actions), q.n_states)
    samap = StateActionMap(policy, len(task.actions))
    points, rows = check(tmp_path, samap, q, "brake", compiler(cc))
    index, mirrored = task.state_index(points.astype(np.float64))
    inside = rows[:, 0] >= 0
    np.testing.assert_array_equal(rows[inside, 0], index[inside])
    np.testing.assert_array_equal(rows[inside, 1], mirrored[inside])
    assert inside.all() and rows[:, 1].any()          # clipped: no point is outside


# ----------------------------------------------------------------------------- k-d trees
@pytest.fixture(scope="module")
def puddle_trees(puddle_maps):
    """The N = 20^2 map's k-d tree pruned for the distortion (ours, 12 leaves), its CART
    k-d tree (VIPER weights) and the peers' CART tree of the same fit."""
    from vqmdp import kdtree
    from vqmdp.baselines import peers

    maps, n = puddle_maps
    model = puddle.build_model(n)
    res = dp.value_iteration(model, theta=1e-6)
    d = vqd.state_value_distortion(model, res.V, res.policy)
    w = peers.regret_weights(d)
    return {"ours": kdtree.grow(d, (n, n), res.policy).tree(12),
            "cart": kdtree.cart(res.policy, (n, n), 4, w, max_leaf_nodes=12),
            "peer": peers.decision_tree_policy(res.policy, n, 4, w, max_leaf_nodes=12)}, n


@pytest.mark.parametrize("cc", sorted(COMPILERS))
@pytest.mark.parametrize("kind", ["ours", "cart"])
def test_puddle_kdtrees_read_the_same_in_c(tmp_path, puddle_trees, cc, kind):
    trees, n = puddle_trees
    t = trees[kind]
    assert t.n_nodes > 3 and len(np.unique(t.to_policy())) > 1
    q = ex.puddle_quantiser(n)
    points, rows = check(tmp_path, t, q, f"kd_{kind}", compiler(cc))
    np.testing.assert_array_equal(rows[:, 2], t.lookup(rows[:, 0]))


@pytest.mark.parametrize("cc", sorted(COMPILERS))
def test_the_cart_peer_exports_with_its_own_size(tmp_path, puddle_trees, cc):
    trees, n = puddle_trees
    peer = trees["peer"]
    exp, actions, _ = run_export(tmp_path, peer, ex.puddle_quantiser(n), "peer", compiler(cc),
                                 np.zeros((1, 2), dtype=np.float32))
    np.testing.assert_array_equal(actions, peer.to_policy())                # every cell
    assert exp.size_bits == peer.size_bits and exp.data_bytes == -(-peer.size_bits // 8)


@pytest.mark.parametrize("cc", sorted(COMPILERS))
def test_kdtrees_on_a_mirrored_4d_grid_and_as_slabs_read_the_same_in_c(tmp_path, acrobot_map, cc):
    """Ours on the Acrobot's 4-D stored grid (2 axis bits), and a partitioned map whose slabs
    are k-d trees of their own shape."""
    from vqmdp import kdtree

    g, vq = acrobot_map
    q = ex.acrobot_quantiser(g)
    rng = np.random.default_rng(1)
    d = rng.random((vq.n_states, len(TORQUES)))        # a map intricate along every axis
    policy = np.argmin(d, axis=1)
    t = kdtree.grow(d, q.stored_shape, policy).tree(40)
    assert t.axis_bits == 2 and len(np.unique(t.axis)) > 1
    check(tmp_path, t, q, "kd4", compiler(cc))
    from vqmdp.vq.partition import Partition

    partition = Partition(q.stored_shape, 1, (5,))
    slabs = []
    for j, (lo, hi) in enumerate([(0, 5), (5, q.stored_shape[1])]):
        sub = policy.reshape(q.stored_shape)[:, lo:hi]
        ds = d.reshape(q.stored_shape + (len(TORQUES),))[:, lo:hi].reshape(-1, len(TORQUES))
        slabs.append(kdtree.grow(ds, sub.shape, sub.ravel()).tree(10 + 10 * j))
    part = PartitionedMap(partition, slabs)
    check(tmp_path, part, q, "kdpart", compiler(cc))
