"""vqmdp.export: the C export compiled as a robot would build it, under gcc and tcc.

The library's driver (``export.build_probe``) gives the action of every state and, for random
float observations, the state index, the mirror flag and the action decided; each is compared
with Python's own ``lookup`` of the map and with ``Grid.index`` (and ``acrobot_grid.cell_of`` /
``torque_index`` for the Acrobot, ``continuous_index8`` for the scoring map). The maps are small ones built by the project's functions.
"""
from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from conftest import scoring_coarse_vi8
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

def compiler(name):
    if shutil.which(name) is None:
        pytest.skip(f"{name} is not installed (.ci/run installs it with apt-get where it can)")
    return COMPILERS[name]


def run_export(tmp_path, samap, quantiser, prefix, cc, points):
    """Export, compile with ``cc`` (``export.build_probe``: no warning allowed), run it;
    (actions of every state, rows (index, mirrored, decided) per point)."""
    exp = ex.export_c(samap, quantiser, tmp_path, prefix)
    probe = ex.build_probe(exp.source, prefix, cc, tmp_path)
    n = exp.n_states
    actions = probe.action_range(0, n + 1).astype(np.int64)
    assert actions[-1] == -1                         # an index past the map
    rows = np.stack(probe.points(points), axis=1).astype(np.int64)
    return exp, actions[:-1], rows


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
    points = ex.random_observations(quantiser, N_POINTS, seed)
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


# ----------------------------------------------------------------------------- the 8-D scoring map
@pytest.fixture(scope="module")
def scoring_vq8(tmp_path_factory):
    """The coarse grid's 8-D map (sweeps to Delta <= 5 steps) compressed by the workflow's
    Lloyd job (N_c = 4, partition start), its half-steps evaluated from 20 starts and the
    chosen one exported as the workflow names it (vq8_map.json and .bin, the Lloyd manifest
    beside them)."""
    from vqmdp.experiments import scoring_vq as sv
    from vqmdp.experiments import scoring_vq_eval as ev

    d = tmp_path_factory.mktemp("scoring_vq8")
    tables, vi8 = scoring_coarse_vi8(tmp_path_factory)   # shared: read only
    manifest = d / "vq8_state_value_partition.json"
    sv.compress8(vi8, tables, d / "vq", manifest, n_codewords=4, start="partition",
                 max_iterations=3, checkpoint_seconds=1e9)
    ev.half_step_table(tables, vi8, manifest, d / "half_steps.csv", 20, 0, 60)
    info = ev.export_chosen(manifest, d / "half_steps.csv", d / "vq8_map.bin",
                            d / "vq8_map.json")
    return d, info


def eq_6_21_actions(grid, omega, codebook, states):
    """c[omega[nu], epsilon] with nu over (x1, x2, y1, y2) and epsilon over (theta1, theta2,
    r, phi), from the state's eight interval indices (Eq. 6.20, 6.21)."""
    from vqmdp.tasks import scoring as ts

    nx, ny, nt, nr, nph = grid.shape5
    x1, x2, y1, y2, t1, t2, r, phi = ts.unravel(grid, states).T
    nu = ((x1 * nx + x2) * ny + y1) * ny + y2
    eps = ((t1 * nt + t2) * nr + r) * nph + phi
    return codebook[omega[nu], eps]


def scoring_observations(grid, n, seed):
    """Random observations (``export.random_observations``) and, on every axis, each edge
    and its float32 neighbours below and above with the other coordinates mid-field."""
    q = ex.scoring_quantiser(grid)
    rows = [ex.random_observations(q, n, seed)]
    middle = np.array([0.5 * (a.low + a.high) for a in q.observed_axes], dtype=np.float32)
    for j, axis in enumerate(q.observed_axes):
        e = axis.edges.astype(np.float32)
        for v in np.concatenate([e, np.nextafter(e, np.float32(-np.inf)),
                                 np.nextafter(e, np.float32(np.inf))]):
            p = middle.copy()
            p[j] = v
            rows.append(p[None])
    return np.concatenate(rows)


def test_scoring_quantiser_is_the_simulators_8d_lookup():
    """On float observations (random, and at every edge and its neighbours) the quantiser's
    cells are ``continuous_index8``'s, for every grid; uniform x, y, theta are searched as
    the simulator does: floor((x - low) * cells / span) puts some points just below an edge
    in the upper cell."""
    from vqmdp.tasks import scoring as ts

    for name, grid in ts.GRIDS.items():
        q = ex.scoring_quantiser(grid)
        assert q.grid.shape == grid.shape8 and q.n_states == grid.n_states
        points = scoring_observations(grid, 20_000, 5).astype(np.float64)
        index, mirrored = q.index(points)
        np.testing.assert_array_equal(index, ts.continuous_indices8(grid, points))
        assert not mirrored.any() and (index >= 0).sum() > 1000
        # observation order (x1, y1, theta1, x2, ...) against the map's (x1, x2, y1, ...)
        cells = ts.unravel(grid, index[index >= 0])
        inside = points[index >= 0]
        ex_, ey = grid.edges5()[:2]
        np.testing.assert_array_equal(cells[:, 0], np.searchsorted(ex_, inside[:, 0], "right") - 1)
        np.testing.assert_array_equal(cells[:, 3], np.searchsorted(ey, inside[:, 4], "right") - 1)
    # a float just below the edge x = 0: (x + 2100) * 14 / 4200 rounds up to 7, floor reads
    # the upper cell; the search (and the simulator) the lower one, where x lies
    x = ex.scoring_quantiser(ts.GRIDS["thesis"]).grid.axes[0]
    below = np.array([np.nextafter(np.float32(0), np.float32(-1))], dtype=np.float64)
    assert x.interval(below)[0] == 7 and x.interval(below, True)[0] == 6
    assert ts.continuous_indices8(ts.GRIDS["thesis"], np.array([[*below, 0, 0, 0, 0, 0, 200,
                                                                 0]]))[0] // 43_630_650 == 6


@pytest.mark.parametrize("cc", sorted(COMPILERS))
def test_scoring_vq8_map_reads_the_same_in_c(tmp_path, scoring_vq8, cc):
    """Every state of the coarse grid: the C's action is the Lloyd run's stored half-step map
    (omega and codebook, read by Eq. 6.21, not the packed bits the C was written from); on
    random observations and at every edge the C's state is ``continuous_index8``'s and its
    decision the map's action there."""
    from vqmdp import store
    from vqmdp.experiments import export_store as xs
    from vqmdp.experiments import scoring_vq_eval as ev
    from vqmdp.tasks import scoring as ts

    d, info = scoring_vq8
    grid = ts.GRIDS["coarse"]
    out = xs.export_store(d / "vq8_map.json", tmp_path, "vq8")
    assert out["data_bytes"] == info["size_bytes"] == -(-out["size_bits"] // 8)
    assert out["size_bits"] == 324 * 2 + 225 * 4 * 7                # Eq. 6.22 on the coarse grid
    assert out["limit_bits"] == 83_886_080 and out["n_actions"] == ts.N_JOINT
    probe = ex.build_probe(out["source"], "vq8", compiler(cc), tmp_path)
    arrays, _ = store.read_store(ev.path_of(d / "vq8_state_value_partition.json",
                                            info["half_step"]))
    every = np.arange(grid.n_states)
    want = eq_6_21_actions(grid, arrays["omega"].astype(np.int64),
                           arrays["codebook"].astype(np.int64), every)
    assert len(np.unique(want)) > 4
    np.testing.assert_array_equal(probe.action_range(0, grid.n_states + 1), np.append(want, -1))
    np.testing.assert_array_equal(probe.actions(every[::-7]), want[::-7])
    points = scoring_observations(grid, 20_000, 1)
    s, mirrored, decided = probe.points(points)
    sim = ts.continuous_indices8(grid, points.astype(np.float64))
    np.testing.assert_array_equal(s, sim)
    assert not mirrored.any() and (sim >= 0).sum() > 5000 and (sim < 0).sum() > 5000
    np.testing.assert_array_equal(decided, np.where(sim >= 0, want[np.maximum(sim, 0)], -1))


def test_cli_exports_and_checks_the_scoring_vq8_map(tmp_path, scoring_vq8, capsys):
    """`vqmdp export vq8_map.json --check`: the sizes against the 10 MB limit, both compilers,
    every state and random observations against the stored map and the simulator."""
    from vqmdp.cli import main

    compiler("gcc")
    d, info = scoring_vq8
    out, report = tmp_path / "c", tmp_path / "check.json"
    assert main(["export", str(d / "vq8_map.json"), "--out", str(out), "--prefix", "vq8",
                 "--check", "--check-states", "all", "--check-points", "5000",
                 "--report", str(report)]) == 0
    printed = capsys.readouterr().out
    assert f"data bytes: {info['size_bytes']:,} " in printed
    assert "limit: 83,886,080 bit (10,485,760 bytes)" in printed and "check: ok" in printed
    r = json.loads(report.read_text())
    assert r["ok"] and r["states"] == "all" and r["n_states"] == 72_900
    assert r["reference"].endswith(".zarr")                 # the Lloyd run's own store
    for name in ("gcc", "tcc"):
        c = r["compilers"][name]
        if c["missing"]:
            continue
        assert c["states"] == 72_900 and c["action_mismatches"] == 0 and c["past_the_end"] == -1
        assert c["points"] == 5000 and c["simulator_index_mismatches"] == 0
    header = (out / "vq8.h").read_text()
    assert "Robot2 is the robot that sees the ball" in header and "72900 states" in header
    assert "Stay+KickForward" in header
    # a random sample, each state at most once
    assert main(["export", str(d / "vq8_map.json"), "--out", str(out), "--prefix", "vq8",
                 "--check", "--check-states", "1000", "--check-points", "100",
                 "--compilers", "gcc", "--report", str(report)]) == 0
    r = json.loads(report.read_text())
    assert r["states"] == 1000 and r["compilers"]["gcc"]["states"] == 1000


def test_the_check_finds_a_wrong_byte_and_a_wrong_map(tmp_path, scoring_vq8):
    """One byte of the map's data changed in the C fails the check; without the Lloyd
    manifest the reference is the packed map itself; a .bin that is not the JSON's is
    refused."""
    import re
    import shutil as sh

    from vqmdp.experiments import export_store as xs

    compiler("gcc")
    d, info = scoring_vq8
    out = xs.export_store(d / "vq8_map.json", tmp_path, "vq8")
    source = tmp_path / "vq8.c"
    text = source.read_text()
    m = re.search(r"vq8_data\[\d+\] = \{\n    (\d+)", text)
    first = int(m.group(1))
    source.write_text(text[:m.start(1)] + str(first ^ 0x80) + text[m.end(1):])
    r = xs.check_export(d / "vq8_map.json", tmp_path, "vq8", states="all", n_points=200,
                        compilers=["gcc"])
    # the byte's first bit is omega[0]'s high bit: vector 0 reads codeword omega[0] ^ 2
    vq = xs.load_map(d / "vq8_map.json")[0]
    c0 = vq.omega[0]
    differ = int((vq.codebook[c0] != vq.codebook[c0 ^ 2]).sum())
    assert differ > 0 and not r["ok"]
    assert r["compilers"]["gcc"]["action_mismatches"] == differ
    assert all(m["at"] < 225 for m in r["compilers"]["gcc"]["first_action_mismatches"])
    alone = tmp_path / "alone"
    alone.mkdir()
    for name in ("vq8_map.json", "vq8_map.bin"):
        sh.copy(d / name, alone / name)
    xs.export_store(alone / "vq8_map.json", tmp_path / "c2", "vq8")
    r = xs.check_export(alone / "vq8_map.json", tmp_path / "c2", "vq8", states=500,
                        n_points=200, compilers=["gcc"])
    assert r["ok"] and r["reference"] == str(alone / "vq8_map.json") and r["states"] == 500
    data = (d / "vq8_map.bin").read_bytes()
    (alone / "vq8_map.bin").write_bytes(bytes([data[0] ^ 0xFF]) + data[1:])
    with pytest.raises(ValueError, match="SHA-256"):
        xs.export_store(alone / "vq8_map.json", tmp_path / "c3", "vq8")
    assert out["data_bytes"] == info["size_bytes"]


def test_a_scoring_map_over_the_10_mb_limit_is_refused(tmp_path):
    """Eq. 6.22 at N_c = 311 on the thesis grid is 83,902,959 bit > 83,886,080 (Sec. 6.5.1):
    refused before anything is written."""
    from vqmdp.experiments import scoring_vq as sv
    from vqmdp.tasks import scoring as ts

    grid = ts.GRIDS["thesis"]
    blocking = sv.blocking8(grid)
    vq = VQMap(np.zeros(blocking.n_vectors, dtype=np.int64),
               np.zeros((311, blocking.n_elements), dtype=np.int64), blocking, ts.N_JOINT)
    assert vq.size_bits == 15_876 * 9 + 38_475 * 311 * 7 > sv.MEMORY_LIMIT_BITS
    with pytest.raises(ValueError, match="over the limit of 83,886,080 bit"):
        ex.export_c(vq, ex.scoring_quantiser(grid), tmp_path / "c", "vq8",
                    limit_bits=sv.MEMORY_LIMIT_BITS)
    assert not (tmp_path / "c").exists()


@pytest.mark.slow
def test_a_thesis_size_scoring_map_compiles_and_reads_the_same_in_c(tmp_path):
    """A random map of the thesis's size (N_c = 256, Eq. 6.23: 69,074,208 bit, 8,634,276
    bytes) through gcc and tcc, checked on 10^6 random states and 10^5 observations."""
    from vqmdp.experiments import scoring_vq as sv
    from vqmdp.tasks import scoring as ts

    grid = ts.GRIDS["thesis"]
    blocking = sv.blocking8(grid)
    rng = np.random.default_rng(0)
    vq = VQMap(rng.integers(0, 256, blocking.n_vectors),
               rng.integers(0, ts.N_JOINT, (256, blocking.n_elements)), blocking, ts.N_JOINT)
    q = ex.scoring_quantiser(grid)
    exp = ex.export_c(vq, q, tmp_path, "vq8", limit_bits=sv.MEMORY_LIMIT_BITS)
    assert exp.size_bits == 69_074_208 and exp.data_bytes == 8_634_276
    states = np.sort(rng.choice(grid.n_states, 1_000_000, replace=False))
    report = ex.check_c(exp.source, "vq8", vq.lookup, q, states=states,
                        points=scoring_observations(grid, 100_000, 2),
                        simulator_index=lambda p: ts.continuous_indices8(grid, p),
                        compilers=[compiler(cc) for cc in ("gcc", "tcc")])
    for r in report.values():
        assert r["ok"] and r["states"] == 1_000_000, r
