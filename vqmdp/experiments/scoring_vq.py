"""Compression of the 8-D scoring map (thesis Sec. 6.5, 7.2.4): Lloyd out of core on
distortions recomputed per vector from the value function, resumable at any moment.

Readings (NOTES.md style):
- **Blocking** (Eq. 6.21): nu over (x1, x2, y1, y2), epsilon over (theta1, theta2, r, phi), so
  vector nu is states nu N_eps .. (nu + 1) N_eps - 1 and every vector lies in one (x1, x2)
  slab of the value iteration's store.
- **Distortions** (Sec. 6.5.1): the state-value distortion of Eq. 3.22 as costs in the 16-bit
  unit of the values (-1 step = 100), d(s, a) = Q(s, a) - Q(s, pi(s)) with each Q rounded as
  the backup rounds it and a not-allowed action's Q saturated (65,535): integers, as the
  thesis's 2-byte files. They are not stored (610,829,100 x 73 values are 89 GB at 2 bytes):
  each Lloyd pass recomputes them, nine vectors (one slab, one y2) at a time, by the sweep's
  own kernel; a pass costs about one sweep. Virtual (ball-out, reverse) and final states
  carry zero distortion for every action, so a VQ map holds only actions 0-72 and acts with
  the shot decision (a) and reverse detection (b). The difference count (Eq. 7.5) is 1 where
  a differs from the map's action at an ordinary state, from the map alone.
- **Starts** (the thesis does not say how its Lloyd run began; its Fig. 6.30 starts with a
  computation of representative vectors, i.e. from a partition):
  ``split``: the doubling of the Acrobot work (N_c = 1, 2, 4, ..., each Lloyd run started
  from the previous codebook repeated; the empty copies are filled by the empty-cluster rule);
  ``partition``: N_c runs of consecutive vectors (nu N_c // N_nu), first half-step a
  computation; ``sample``: the codewords of N_c vectors spread evenly over nu (each vector's
  own best actions).
- **Stop**: when the total distortion stops decreasing (exact, the sums being integers), or
  after ``max_iterations``; the thesis ran 40 compositions without a stop condition.

Work folder ``<store_dir>/vq8-<measure>-<start>-<N_c>.work/``: ``lloyd`` checkpoints (the
accumulators, the assignment so far) and ``halfsteps/NNNN-<kind>.zarr``, the VQ map after each
half-step of the last stage (omega, codebook, and the bit-packed map of Eq. 6.22). Finished, it
is renamed without ``.work`` and a manifest (the workflow's output) lists the maps.
"""
from __future__ import annotations

import json
import logging
import os
import shutil
import time
from pathlib import Path

import numpy as np

from .. import store
from ..checkpoint import Checkpoint, fingerprint
from ..mdp.factored import COST_UNIT, SATURATED
from ..tasks import scoring as ts
from ..tasks import scoring_sweep as sw
from ..vq.blocking import Blocking
from ..vq.streaming import COMPUTATION, StreamingLloyd
from ..vq.vqmap import VQMap, max_codewords, vq_size_bits
from .scoring import load_tables, open_result, run_history
from .scoring_vi import CheckpointMismatch, part_fingerprints

log = logging.getLogger(__name__)

MEASURES = ("state_value", "difference_count")
STARTS = ("split", "partition", "sample")
MEMORY_LIMIT_BITS = 8 * 10 * 2 ** 20     # 10 MB on the ERS-210 (Sec. 6.5.1)
THESIS_N_CODEWORDS = 256
THESIS_SIZE_BITS = {256: 69_074_208, 310: 83_633_634}   # Eq. 6.22, 6.23


def blocking8(grid: ts.ScoringGrid) -> Blocking:
    """Eq. 6.21: one vector per (x1, x2, y1, y2)."""
    nt, nr, nph = grid.n_theta, grid.shape5[3], grid.shape5[4]
    return Blocking(grid.shape8, (1, 1, 1, 1, nt, nt, nr, nph))


def size_table(grid: ts.ScoringGrid, n_codewords=(64, 128, 256, 310, 311, 512)) -> list[dict]:
    """Eq. 6.22 for some N_c, and the largest N_c within the 10 MB limit."""
    blocking = blocking8(grid)
    limit = max_codewords(blocking, ts.N_JOINT, MEMORY_LIMIT_BITS)
    rows = []
    for c in sorted(set(int(c) for c in n_codewords if c <= blocking.n_vectors) | {limit}):
        bits = vq_size_bits(blocking, c, ts.N_JOINT)
        rows.append({"n_codewords": c, "n_vectors": blocking.n_vectors,
                     "n_elements": blocking.n_elements, "size_bits": bits,
                     "size_bytes": -(-bits // 8), "size_mb": bits / 8 / 2 ** 20,
                     "ratio": bits / grid.size_bits(),
                     "fits_10mb": bits <= MEMORY_LIMIT_BITS, "largest_fitting": c == limit,
                     "thesis_size_bits": THESIS_SIZE_BITS.get(c)
                     if grid.n_states == 610_829_100 else None})
    return rows


# ----------------------------------------------------------------------------- distortions
class ScoringDistortions:
    """The distortions of an 8-D map's vectors, nine at a time (one slab, one y2), recomputed
    from its values (state-value) or read off its codes (difference count)."""

    def __init__(self, op: sw.Sweep8, values, codes, measure: str = "state_value"):
        if measure not in MEASURES:
            raise ValueError(f"distortion measure must be one of {MEASURES}, got {measure!r}")
        nx, ny, nt, nr, nph = op.shape5
        self.op, self.measure = op, measure
        self.values = np.asarray(values, dtype=np.uint16).reshape(op.n_slabs, -1)
        self.codes = np.asarray(codes, dtype=np.uint8).reshape(op.n_slabs, op.slab_size)
        self.ny = ny
        self.n_vectors = op.n_slabs * ny * ny
        self.n_elements = nt * nt * nr * nph
        self.n_actions = ts.N_JOINT
        self.bound = SATURATED if measure == "state_value" else 1
        self._row = np.arange(op.n_slabs)
        # the values Robot1 part innermost, as the sweep's kernel reads them (made once)
        self._values_t = sw.robot1_inner(op, self.values) if measure == "state_value" \
            else None
        self._buffer = np.empty((ny, self.n_elements, ts.N_JOINT), dtype=np.int32)

    @property
    def n_groups(self) -> int:
        return self.op.n_slabs * self.ny

    def group_vectors(self, group: int) -> np.ndarray:
        slab, y2 = divmod(group, self.ny)
        return slab * self.ny * self.ny + np.arange(self.ny) * self.ny + y2

    def distortions(self, group: int) -> np.ndarray:
        slab, y2 = divmod(group, self.ny)
        if self.measure == "state_value":
            return sw.vector_distortions(self.op, slab, y2, self.values, self._row,
                                         self.codes[slab], self._buffer, self._values_t)
        codes = self.codes[slab].reshape(self.ny, self.ny, self.n_elements)[:, y2]
        ordinary = codes < ts.N_JOINT
        out = self._buffer
        np.not_equal(np.arange(ts.N_JOINT)[None, None, :], codes[..., None], out=out,
                     casting="unsafe")
        out *= ordinary[..., None]
        return out

    def vector(self, v: int) -> np.ndarray:
        slab, rest = divmod(int(v), self.ny * self.ny)
        y1, y2 = divmod(rest, self.ny)
        return self.distortions(slab * self.ny + y2)[y1].copy()

    def own_codewords(self, vectors) -> np.ndarray:
        """Each vector's best codeword (the argmin of its distortions per element)."""
        return np.stack([np.argmin(self.vector(v), axis=1) for v in vectors])


def open_source(vi8, tables_path, measure: str) -> tuple[ts.ScoringGrid, ScoringDistortions]:
    grid, arrays, _ = load_tables(tables_path)
    op = sw.Sweep8.from_arrays(grid, arrays)
    _, path, attrs = open_result(vi8)
    if measure == "state_value":
        name = attrs.get("final_values") or f"values_{len(run_history(path.parent)) % 2}"
        values = store.read_array(path, name)
    else:   # the count reads the codes only
        values = np.zeros((op.n_slabs, 1), np.uint16)
    return grid, ScoringDistortions(op, values, store.read_array(path, "map"), measure)


# ----------------------------------------------------------------------------- the job
def _stage_sizes(start: str, n_codewords: int) -> list[int]:
    if start != "split":
        return [n_codewords]
    sizes, c = [], 1
    while c < n_codewords:
        sizes.append(c)
        c *= 2
    return sizes + [n_codewords]


def _map_store(path, vq: VQMap, kind: str, iteration: int, total: int, stage: int):
    store.write_store(path, {
        "omega": vq.omega.astype(np.uint16 if vq.n_codewords > 256 else np.uint8),
        "codebook": vq.codebook.astype(np.uint8),
        "packed": np.frombuffer(vq.tobytes(), dtype=np.uint8)},
        store.provenance(kind="scoring_vq8_map", half_step=kind, iteration=iteration,
                         total_distortion=int(total), n_codewords=stage,
                         size_bits=vq.size_bits, blocking=vq.blocking.to_dict()))


def read_vqmap(path, grid: ts.ScoringGrid) -> VQMap:
    """A stored half-step map, from its bit-packed bytes (Eq. 6.22)."""
    arrays, attrs = store.read_store(path)
    vq = VQMap.frombytes(arrays["packed"].tobytes(), blocking8(grid), attrs["n_codewords"],
                         ts.N_JOINT)
    return vq


def compress8(vi8, tables_path, store_dir, manifest_path, measure: str = "state_value",
              start: str = "split", n_codewords: int = THESIS_N_CODEWORDS,
              max_iterations: int = 60, checkpoint_seconds: float = 300.0,
              parts: dict | None = None, restart: bool = False) -> dict:
    """The workflow's job: Lloyd (Fig. 3.9) on the 8-D map of ``vi8`` (manifest or run
    folder), every half-step's map of the last stage kept, resumed from its checkpoints. A
    work folder made from another map, other settings or other ``parts`` (the code) is
    refused, naming which, unless ``restart``."""
    if measure not in MEASURES:
        raise ValueError(f"distortion measure must be one of {MEASURES}, got {measure!r}")
    if start not in STARTS:
        raise ValueError(f"Lloyd start must be one of {STARTS}, got {start!r}")
    grid, source = open_source(vi8, tables_path, measure)
    blocking = blocking8(grid)
    if not 1 <= n_codewords <= blocking.n_vectors:
        raise ValueError(f"n_codewords must be 1..{blocking.n_vectors} (the vectors of this "
                         f"grid), got {n_codewords}")
    name = f"vq8-{measure}-{start}-{n_codewords}"
    store_dir = Path(store_dir)
    work, final = store_dir / f"{name}.work", store_dir / name
    fp = part_fingerprints({
        "map": store.read_attrs(open_result(vi8)[1]).get("fingerprint"),
        "settings": {"measure": measure, "start": start, "n_codewords": n_codewords,
                     "max_iterations": max_iterations}, **(parts or {})})
    if final.exists() and not work.exists():
        done = json.loads((final / "run.json").read_text())
        if done["fingerprint"] == fp:
            log.info("%s is this run's finished compression", final)
            return _manifest(manifest_path, final, done)
        # a finished run of other settings stays until this one replaces it
    if work.exists():
        try:
            found = json.loads((work / "run.json").read_text())["fingerprint"]
        except (FileNotFoundError, KeyError, ValueError):
            found = {}
        found = found if isinstance(found, dict) else {}
        differ = sorted(k for k in set(found) | set(fp) if found.get(k) != fp.get(k))
        if differ and not restart:
            raise CheckpointMismatch(
                f"{work} was made with other {', '.join(differ)} than this run's; to discard "
                "it and start afresh, run with restart (config: scoring.vq8.restart: true) "
                "or delete it")
        if differ:
            log.info("restart: discarding %s (other %s)", work, ", ".join(differ))
            shutil.rmtree(work)
    (work / "halfsteps").mkdir(parents=True, exist_ok=True)
    run = {"fingerprint": fp, "measure": measure, "start": start, "n_codewords": n_codewords,
           "grid": grid.to_dict(), "stages": []}
    if (work / "run.json").exists():
        run = json.loads((work / "run.json").read_text())
    _atomic_json(work / "run.json", run)
    sizes = _stage_sizes(start, n_codewords)
    codebook = None
    for k, size in enumerate(sizes):
        last = k == len(sizes) - 1
        done = next((s for s in run["stages"] if s["n_codewords"] == size), None)
        if done is not None:
            codebook = store.read_array(work / f"stage-{size:04d}.zarr", "codebook")
            continue
        t0 = time.perf_counter()
        kwargs = {}
        if start == "split":
            kwargs["codebook"] = (source.own_codewords([0]) if codebook is None else
                                  np.concatenate([codebook] * (-(-size // len(codebook))))[:size])
        elif start == "sample":
            kwargs["codebook"] = source.own_codewords(
                np.arange(size) * blocking.n_vectors // size)
        else:
            kwargs["assignment"] = np.arange(blocking.n_vectors) * size // blocking.n_vectors
        passes = []

        def on_half_step(kind, iteration, assignment, cb, total, size=size, last=last):
            passes.append({"iteration": iteration, "kind": kind, "total": int(total),
                           "t": time.perf_counter()})
            if last:
                _map_store(work / "halfsteps" / f"{iteration:04d}-{kind}.zarr",
                           VQMap(assignment, cb, blocking, ts.N_JOINT), kind, iteration,
                           total, size)

        checkpoint = _checkpoint(work, size, fp, checkpoint_seconds)
        result = StreamingLloyd(source, size, max_iterations=max_iterations,
                                checkpoint=checkpoint, on_half_step=on_half_step,
                                **kwargs).run()
        codebook = result.clustering.codebook
        store.write_store(work / f"stage-{size:04d}.zarr", {
            "codebook": codebook.astype(np.uint8),
            "assignment": result.clustering.assignment.astype(np.uint16),
            "history": result.history}, {"n_codewords": size})
        seconds = time.perf_counter() - t0
        ends = [p["t"] for p in passes if p["kind"] == COMPUTATION]
        run["stages"].append({"n_codewords": size, "iterations": result.iterations,
                              "total": int(result.clustering.total), "seconds": seconds,
                              "pass_seconds": np.diff([t0] + ends).tolist(),
                              "history": result.history.tolist()})
        _atomic_json(work / "run.json", run)
        checkpoint.clear()
        log.info("N_c = %d: %d Lloyd iterations, total %d, %.0f s", size, result.iterations,
                 result.clustering.total, seconds)
    if final.exists():
        shutil.rmtree(final)
    os.replace(work, final)
    return _manifest(manifest_path, final, run)


def _checkpoint(work: Path, size: int, fp, every_seconds: float = 0.0) -> Checkpoint:
    """The Lloyd checkpoint of stage ``size`` (``.lloyd-NNNN.checkpoint/`` in the folder)."""
    return Checkpoint(work / f"lloyd-{size:04d}", fingerprint(run=fp, stage=size),
                      every_seconds=every_seconds)


def _atomic_json(path: Path, obj):
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(json.dumps(store.jsonable(obj), indent=1))
    os.replace(tmp, path)


def progress(folder) -> dict:
    """A Lloyd folder's finished stages and, from its checkpoint, where the current one is."""
    folder = Path(folder)
    run = json.loads((folder / "run.json").read_text())
    done = {s["n_codewords"] for s in run["stages"]}
    current = None
    for size in _stage_sizes(run["start"], run["n_codewords"]):
        ck = _checkpoint(folder, size, "")
        if size in done or not ck.dir.exists():
            continue
        found = store.read_attrs(ck.dir / (ck.dir / "latest").read_text().strip())
        grid = ts.ScoringGrid.from_dict(run["grid"])
        current = {"n_codewords": size, **{k: found["progress"][k] for k in
                                           ("iteration", "groups_done")},
                   "n_groups": grid.shape5[0] ** 2 * grid.shape5[1]}
    return {"measure": run["measure"], "start": run["start"],
            "n_codewords": run["n_codewords"], "stages": run["stages"], "current": current,
            "finished": not folder.name.endswith(".work"),
            "half_step_maps": len(list((folder / "halfsteps").glob("*.zarr")))}


def half_step_maps(folder) -> list[dict]:
    """(half-step index, iteration, kind, path) of the stored maps, in order."""
    out = []
    for path in sorted(Path(folder, "halfsteps").glob("*.zarr")):
        iteration, kind = path.stem.split("-")
        out.append({"iteration": int(iteration), "kind": kind, "path": str(path)})
    order = {"composition": 0, COMPUTATION: 1}
    out.sort(key=lambda r: (r["iteration"], order[r["kind"]]))
    for n, r in enumerate(out, 1):
        r["half_step"] = n
    return out


def _manifest(path, final, run) -> dict:
    last = run["stages"][-1]
    out = {"store": str(Path(final).resolve()), "grid": run["grid"], "measure": run["measure"],
           "start": run["start"], "n_codewords": run["n_codewords"],
           "iterations": last["iterations"], "total_distortion": last["total"],
           "total_distortion_steps": last["total"] * COST_UNIT
           if run["measure"] == "state_value" else last["total"],
           "seconds": float(sum(s["seconds"] for s in run["stages"])),
           "stages": [{k: s[k] for k in ("n_codewords", "iterations", "total", "seconds")}
                      for s in run["stages"]],
           "fingerprint": run["fingerprint"], "maps": half_step_maps(final)}
    Path(path).write_text(json.dumps(store.jsonable(out), indent=1))
    return out
