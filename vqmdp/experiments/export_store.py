"""``vqmdp export``: a map store of the workflow as C (vqmdp.export) with its task's quantiser.

Stores read: value iteration of the puddle world, the Acrobot and the ball (the plain map,
Eq. 2.2), the puddle world's and the Acrobot's VQ map stores (Fig. 3.6, one N_c of them) and
the puddle world's DLVQ stores (Eq. 4.8; the tuned one of Table 4.3 too), and the ball task's chosen partitioned map (Eq. 4.14),
which the workflow keeps as chosen.json and rebuilds by PNN from the tables and value
iteration beside it.
"""
from __future__ import annotations

import json

import numpy as np

from .. import export, store
from ..samap import StateActionMap
from ..tasks import ball as tb
from ..tasks import puddle
from ..tasks.acrobot import TORQUES
from ..vq import multilayer
from ..grid import Grid
from . import acrobot_vq, puddle_vq, task_vq
from .acrobot import grid_from as acrobot_grid_from

KINDS = ("value_iteration", "vq_maps", "acrobot_vqmaps", "dlvq", "tuned_dlvq",
         "task_value_iteration", "task_vqmaps")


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


def load_map(path, n_codewords=None, n_parts: int = 3):
    """(map, quantiser, description, action names) of a store, or of the ball task's
    chosen.json."""
    if str(path).endswith(".json"):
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


def export_store(path, out_dir, prefix: str = "vqmap", n_codewords=None, n_parts: int = 3) -> dict:
    """Write the C files; the data bytes (the packed array) and, where gcc and size are
    installed, the code bytes (.text of ``gcc -std=c99 -Os -c``)."""
    samap, quantiser, description, names = load_map(path, n_codewords, n_parts)
    out = export.export_c(samap, quantiser, out_dir, prefix, description, names)
    sizes = export.object_sizes(out.source)
    return {"header": str(out.header), "source": str(out.source), "size_bits": out.size_bits,
            "data_bytes": out.data_bytes, "table_bytes": out.table_bytes,
            "n_states": out.n_states, "n_actions": out.n_actions,
            **(sizes or {"code_bytes": None, "rodata_bytes": None})}

