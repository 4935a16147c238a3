"""``vqmdp export``: a map store of the workflow as C (vqmdp.export) with its task's quantiser.

Stores read: value iteration of the puddle world, the Acrobot and the ball (the plain map,
Eq. 2.2), the puddle world's and the Acrobot's VQ map stores (Fig. 3.6, one N_c of them) and
the puddle world's DLVQ stores (Eq. 4.8; the tuned one of Table 4.3 too), the ball task's chosen partitioned map (Eq. 4.14),
which the workflow keeps as chosen.json and rebuilds by PNN from the tables and value
iteration beside it, and the 8-D scoring VQ map (Eq. 6.21-6.23) as the workflow keeps it,
vq8_map.json with its bit-packed vq8_map.bin beside it, refused above the 10 MB limit of
Sec. 6.5.1.

``check_export`` compiles the written C with gcc and tcc and checks it against the store's
map on every state or a random sample, and on random observations against the quantiser
(and, for the scoring map, the simulator's own ``continuous_index8``).
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from .. import export, store
from ..samap import StateActionMap
from ..tasks import ball as tb
from ..tasks import puddle
from ..tasks import scoring as ts
from ..tasks.acrobot import TORQUES
from ..vq import multilayer
from ..vq.vqmap import VQMap
from ..grid import Grid
from . import acrobot_vq, puddle_vq, task_vq
from .acrobot import grid_from as acrobot_grid_from

KINDS = ("value_iteration", "vq_maps", "acrobot_vqmaps", "dlvq", "tuned_dlvq",
         "task_value_iteration", "task_vqmaps")
# the 8-D scoring map's own check (issue 33): a million random states, and as many random
# observations as the C reads in a few seconds
CHECK_STATES, CHECK_POINTS = 1_000_000, 100_000


def task_quantiser(attrs) -> export.Quantiser:
    """A Task's quantiser (``tasks.task.Task.state_index``): every axis clipped to its end
    cells, angles wrapped, the mirror of the first axis where the task has one."""
    grid = Grid.from_dict(attrs["full_grid"])
    mirror = attrs.get("mirror_actions")
    return export.Quantiser(grid, (export.CLIP,) * grid.ndim,
                            mirror_actions=None if mirror is None else tuple(mirror))


def _pick(maps: dict, n_codewords, path):
    if n_codewords is None:
        if len(maps) != 1:
            raise ValueError(f"{path} holds maps of N_c {sorted(maps)}: choose one with "
                             f"--n-codewords")
        n_codewords = next(iter(maps))
    if int(n_codewords) not in maps:
        raise ValueError(f"{path} has no map of N_c = {n_codewords}; it has {sorted(maps)}")
    return int(n_codewords), maps[int(n_codewords)]


def load_chosen_ball_map(path, n_parts: int = 3):
    """The going-to-ball map that ``ball_vq.chosen`` picked (chosen.json), rebuilt by the same
    PNN from tables.zarr and vi.zarr beside it (the workflow keeps no store of it)."""
    from pathlib import Path

    from ..tasks.ball_blockings import parse_blocking
    from .ball_vq import vq_map

    path = Path(path)
    chosen = json.loads(path.read_text())
    tables, vi = path.parent / "tables.zarr", path.parent / "vi.zarr"
    for p in (tables, vi):
        if not p.is_dir():
            raise ValueError(f"{path}: the chosen map is rebuilt from {p}, which is absent")
    samap = vq_map(tables, vi, parse_blocking(chosen["blocking"]), int(chosen["n_codewords"]),
                   n_parts)
    if samap.size_bits != int(chosen["size_bits"]):
        raise ValueError(f"{path}: the rebuilt map has {samap.size_bits} bit, the choice "
                         f"{chosen['size_bits']} (other tables or code?)")
    grid = tb.BallGrid.from_dict(store.read_attrs(vi)["grid"])
    return (samap, export.ball_quantiser(grid),
            f"going to ball, partitioned VQ map {chosen['blocking']}, N_c = "
            f"{chosen['n_codewords']}, {n_parts} partitions", None)


def scoring_vq8_info(path) -> dict | None:
    """The description of an exported 8-D scoring VQ map (``scoring_vq_eval.export_chosen``'s
    vq8_map.json: the scoring grid and the blocking), or None for another JSON file."""
    info = json.loads(Path(path).read_text())
    if isinstance(info.get("grid"), dict) and "n_theta" in info["grid"] and "blocking" in info:
        return info
    return None


def load_scoring_vq8_map(path):
    """The 8-D VQ map of vq8_map.json from the bit-packed vq8_map.bin beside it (Eq. 6.22),
    checked against the JSON's length and SHA-256."""
    from .scoring_vq import blocking8

    path = Path(path)
    info = scoring_vq8_info(path)
    data_path = path.with_suffix(".bin")
    if not data_path.is_file():
        raise ValueError(f"{path}: its map is read from {data_path}, which is absent")
    data = data_path.read_bytes()
    if len(data) != int(info["size_bytes"]) or \
            hashlib.sha256(data).hexdigest() != info["sha256"]:
        raise ValueError(f"{data_path}: {len(data)} bytes of SHA-256 "
                         f"{hashlib.sha256(data).hexdigest()[:12]}..., {path} describes "
                         f"{info['size_bytes']} of {info['sha256'][:12]}...")
    grid = ts.ScoringGrid.from_dict(info["grid"])
    blocking = blocking8(grid)
    if blocking.to_dict() != info["blocking"]:
        raise ValueError(f"{path}: blocking {info['blocking']} is not Eq. 6.21's "
                         f"{blocking.to_dict()} of its grid")
    vq = VQMap.frombytes(data, blocking, int(info["n_codewords"]), ts.N_JOINT)
    description = (
        f"two-robot scoring, 8-D VQ map (Eq. 6.21), grid {grid.shape8}, N_c = "
        f"{vq.n_codewords}, {info['measure']} distortion, {info['start']} start, half-step "
        f"{info['half_step']} ({info['half_step_kind']} {info['iteration']}); sha256 of the "
        f"packed map {info['sha256']}.\n"
        "The robots' names come first, as the simulator gives them (Sec. 6.4.1, reverse "
        "detection (b)): Robot2 is the robot that sees the ball (150 <= r < 3150 mm, -95 <= "
        "phi < 95 deg) with the smaller r, Robot1 the other; the shot decision (a) is taken "
        "before the map.\nThe map holds actions only: joint action a < 70 is Robot1's walk "
        "a / 10 and Robot2's walk a % 10, a = 70 + k Robot1 Stay and Robot2's kick k.")
    return vq, export.scoring_quantiser(grid), description, ts.joint_action_names()


def scoring_vq8_stored(path) -> tuple[VQMap, str] | None:
    """The half-step map that vq8_map.json was exported from, as the Lloyd run stored it
    (omega and codebook arrays, not the packed bits), found through the Lloyd manifest
    vq8_<measure>_<start>.json beside it; None when the manifest or the store is absent."""
    from .scoring_vq import blocking8
    from .scoring_vq_eval import path_of

    path = Path(path)
    info = scoring_vq8_info(path)
    manifest = path.parent / f"vq8_{info['measure']}_{info['start']}.json"
    if not manifest.is_file():
        return None
    try:
        stored = Path(path_of(manifest, info["half_step"]))
    except StopIteration:
        return None
    if not stored.is_dir():
        return None
    grid = ts.ScoringGrid.from_dict(info["grid"])
    arrays, _ = store.read_store(stored)
    vq = VQMap(arrays["omega"], arrays["codebook"], blocking8(grid), ts.N_JOINT)
    return vq, str(stored)


def load_map(path, n_codewords=None, n_parts: int = 3):
    """(map, quantiser, description, action names) of a store, of the ball task's
    chosen.json or of the 8-D scoring VQ map's vq8_map.json."""
    if str(path).endswith(".json"):
        if scoring_vq8_info(path) is not None:
            return load_scoring_vq8_map(path)
        return load_chosen_ball_map(path, n_parts)
    attrs = store.read_attrs(path)
    kind, task = attrs.get("kind"), attrs.get("task")
    if kind == "value_iteration":
        policy = store.read_array(path, "policy").astype(np.int64)
        if task == "puddle":
            return (StateActionMap(policy, len(puddle.ACTIONS)),
                    export.puddle_quantiser(int(attrs["n"])),
                    f"puddle world, N = {int(attrs['n'])}^2", puddle.ACTIONS)
        if task == "acrobot":
            grid = acrobot_grid_from(attrs["grid"])
            return (StateActionMap(policy, len(TORQUES)), export.acrobot_quantiser(grid),
                    f"Acrobot, grid {grid.shape} stored", [f"tau = {t:g} N m" for t in TORQUES])
        if task == "ball":
            grid = tb.BallGrid.from_dict(attrs["grid"])
            return (StateActionMap(policy, len(tb.ACTIONS)), export.ball_quantiser(grid),
                    f"going to ball, grid {grid.shape}", None)
        raise ValueError(f"{path}: no quantiser for the value iteration of task {task!r}")
    if kind == "vq_maps":
        c, vq = _pick(puddle_vq.load_vqmaps(path), n_codewords, path)
        return (vq, export.puddle_quantiser(int(attrs["n"])),
                f"puddle world VQ map, N = {int(attrs['n'])}^2, N_c = {c}", puddle.ACTIONS)
    if kind == "acrobot_vqmaps":
        grid, maps = acrobot_vq.load_vqmaps(path)
        c, vq = _pick(maps, n_codewords, path)
        return (vq, export.acrobot_quantiser(grid), f"Acrobot VQ map, N_c = {c}",
                [f"tau = {t:g} N m" for t in TORQUES])
    if kind == "dlvq":
        structures = attrs["structures"]
        maps = {int(c): s for c, s in structures.items()}
        c, structure = _pick(maps, n_codewords, path)
        table = multilayer.frombytes(store.read_array(path, f"bits_{c}").tobytes(), structure)
        return (table, export.puddle_quantiser(int(attrs["n"])),
                f"puddle world DLVQ map, N = {int(attrs['n'])}^2, N_c = {c}", puddle.ACTIONS)
    if kind == "tuned_dlvq":    # Table 4.3's map: the finer map's DLVQ map tuned to a coarser
        if attrs.get("selected") is None:
            raise ValueError(f"{path}: no N_c met the target, so no map was selected")
        table = multilayer.frombytes(store.read_array(path, "dlvq_bits").tobytes(),
                                     attrs["structure"])
        return (table, export.puddle_quantiser(int(attrs["n"])),
                f"puddle world tuned DLVQ map (Table 4.3), N = {int(attrs['n'])}^2, N_c = "
                f"{attrs['selected']}, no worse than the N = {attrs['target']} map",
                puddle.ACTIONS)
    if kind == "task_value_iteration":
        policy = store.read_array(path, "policy").astype(np.int64)
        return (StateActionMap(policy, len(attrs["actions"])), task_quantiser(attrs),
                f"task {attrs['task']}, grid {tuple(Grid.from_dict(attrs['full_grid']).shape)}",
                list(attrs["actions"]))
    if kind == "task_vqmaps":
        c, vq = _pick(task_vq.load_vqmaps(path), n_codewords, path)
        return (vq, task_quantiser(attrs), f"task {attrs['task']} VQ map, N_c = {c}",
                list(attrs["actions"]))
    raise ValueError(f"{path}: cannot export a store of kind {kind!r}; exportable: {KINDS}")


def limit_bits_of(path) -> int | None:
    """The robot's memory for the map: the 10 MB of Sec. 6.5.1 for the 8-D scoring map."""
    from .scoring_vq import MEMORY_LIMIT_BITS

    if str(path).endswith(".json") and scoring_vq8_info(path) is not None:
        return MEMORY_LIMIT_BITS
    return None


def export_store(path, out_dir, prefix: str = "vqmap", n_codewords=None, n_parts: int = 3) -> dict:
    """Write the C files; the data bytes (the packed array) and, where gcc and size are
    installed, the code bytes (.text of ``gcc -std=c99 -Os -c``)."""
    samap, quantiser, description, names = load_map(path, n_codewords, n_parts)
    out = export.export_c(samap, quantiser, out_dir, prefix, description, names,
                          limit_bits_of(path))
    sizes = export.object_sizes(out.source)
    return {"header": str(out.header), "source": str(out.source), "size_bits": out.size_bits,
            "data_bytes": out.data_bytes, "table_bytes": out.table_bytes,
            "n_states": out.n_states, "n_actions": out.n_actions,
            "limit_bits": out.limit_bits,
            **(sizes or {"code_bytes": None, "rodata_bytes": None})}


def check_export(path, out_dir, prefix: str = "vqmap", n_codewords=None, n_parts: int = 3,
                 states=CHECK_STATES, n_points: int = CHECK_POINTS, seed: int = 0,
                 compilers=("gcc", "tcc")) -> dict:
    """The C that ``export_store`` wrote to ``out_dir`` against the store's map: ``states``
    ("all", or how many random indices, each state at most once) and ``n_points`` random
    observations (``export.random_observations``), under each compiler (``export.check_c``).
    The reference is the map as Python reads the store; for vq8_map.json the Lloyd run's own
    half-step store where it is found beside it (omega and codebook, not the packed bits
    the C was made from), else the packed map. Returns the report, with ``ok``."""
    samap, quantiser, _, _ = load_map(path, n_codewords, n_parts)
    reference, simulator_index = samap, None
    source = Path(out_dir) / f"{prefix}.c"
    if not source.is_file():
        raise ValueError(f"{source} is absent: export the map first")
    reference_name = str(path)
    if str(path).endswith(".json") and scoring_vq8_info(path) is not None:
        stored = scoring_vq8_stored(path)
        if stored is not None:
            reference, reference_name = stored
        grid = ts.ScoringGrid.from_dict(scoring_vq8_info(path)["grid"])

        def simulator_index(points, grid=grid):
            return ts.continuous_indices8(grid, points)
    rng = np.random.default_rng(seed)
    n_states = quantiser.n_states
    if states != "all":
        states = int(states)
        if states >= n_states:
            states = "all"
        else:
            states = np.sort(rng.choice(n_states, states, replace=False))
    points = export.random_observations(quantiser, int(n_points), seed)
    by_compiler = export.check_c(source, prefix, reference.lookup, quantiser, states=states,
                                 points=points, simulator_index=simulator_index,
                                 compilers=compilers)
    present = [r for r in by_compiler.values() if not r["missing"]]
    return {"map": str(path), "reference": reference_name, "source": str(source),
            "n_states": n_states, "states": "all" if isinstance(states, str) else int(states.size),
            "points": int(n_points), "seed": seed, "compilers": by_compiler,
            "ok": bool(present) and all(r["ok"] for r in present)}



def export_and_check(path, out_dir, report_path, prefix: str = "vqmap", states="all",
                     n_points: int = CHECK_POINTS, seed: int = 0,
                     compilers=("gcc", "tcc")) -> dict:
    """The workflow's job: ``export_store`` into ``out_dir``, then ``check_export`` (every
    state by default); both reports in one JSON file. Raises when the check fails, after
    writing the report."""
    exported = export_store(path, out_dir, prefix)
    check = check_export(path, out_dir, prefix, states=states, n_points=n_points, seed=seed,
                         compilers=compilers)
    limit = exported["limit_bits"]
    report = {"export": {**exported, "fits_limit": None if limit is None
                         else exported["size_bits"] <= limit}, "check": check}
    Path(report_path).write_text(json.dumps(store.jsonable(report), indent=1))
    if not check["ok"]:
        raise RuntimeError(f"the C export of {path} differs from the map or did not compile "
                           f"under any of {list(compilers)}: see {report_path}")
    return report
