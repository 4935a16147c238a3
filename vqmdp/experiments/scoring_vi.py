"""The 8-D scoring value iteration (Sec. 6.4.6), out of core and resumable at any moment, in
one process or as Dask distributed tasks.

Work store (``<store_dir>/vi8.work.zarr``), one zarr chunk per (x1, x2) slab of 3,116,475
states (the thesis's 196 files), with the project's checksums:
- ``values_0``, ``values_1``: uint16 costs (-1 step = 100). Sweep n reads ``values_{(n-1) % 2}``
  and writes ``values_{n % 2}``, so the previous values stay whole while a sweep runs;
- ``map``: uint8 codes of the latest backup of each slab (actions 0-72, final 255, ball-out
  254, reverse 253);
- ``progress/sweep-NNNNN/slab-SSSS.json``: written (atomically) after the slab's chunks, with
  its largest change and states changed. A kill loses at most the slabs being computed: on
  restart the marked slabs are skipped and the others recomputed from the untouched previous
  values, so the run ends bitwise as an uninterrupted one;
- ``history.json``: Delta, states changed and seconds of every finished sweep, rewritten
  atomically when a sweep's last slab is marked.
The work store's attributes hold the fingerprint of what made it (the tables, the code, the
configuration), each part by name: a checkpoint of other tables, code or settings is refused
with a message naming the part, and the run starts afresh only with ``restart=True``. When the
sweeps end (Delta = 0, or the configured stop), the work store is renamed ``vi8.zarr`` in the
same folder and a small manifest (the workflow's output) points at it.

Sweeps start from saturated values (``tasks.scoring_sweep``: zero-cost reverse cycles) and
each slab reads the other slabs' previous values: slabs are independent within a sweep, so
a process computes a batch of them in parallel and Dask runs one task per slab group; either
way the values are the same bit for bit.
"""
from __future__ import annotations

import json
import logging
import os
import shutil
import time
from pathlib import Path

import numpy as np
import zarr

from .. import store
from ..checkpoint import fingerprint
from ..mdp.factored import COST_UNIT
from ..tasks import scoring as ts
from ..tasks import scoring_sweep as sw
from .scoring import load_tables

log = logging.getLogger(__name__)

WORK_NAME, FINAL_NAME = "vi8.work.zarr", "vi8.zarr"


class CheckpointMismatch(RuntimeError):
    """A work store made from other tables, code or settings than this run's."""


def _atomic_json(path: Path, obj):
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(json.dumps(obj, indent=1))
    os.replace(tmp, path)


def _mark(work: Path, sweep: int, slab: int) -> Path:
    return work / "progress" / f"sweep-{sweep:05d}" / f"slab-{slab:04d}.json"


def _group(work: Path, mode="r+"):
    return zarr.open_group(zarr.storage.LocalStore(str(work)), mode=mode)


class ScoringVI:
    """One 8-D value iteration: its tables, its work store and where it stands."""

    def __init__(self, tables_path, store_dir, parts: dict, restart: bool = False):
        self.tables_path = Path(tables_path)
        self.store_dir = Path(store_dir)
        self.work = self.store_dir / WORK_NAME
        self.final = self.store_dir / FINAL_NAME
        self.parts = {k: fingerprint(**{k: v}) for k, v in parts.items()}
        self.grid, arrays, _ = load_tables(tables_path)
        self.op = sw.Sweep8.from_arrays(self.grid, arrays)
        self._open(restart)

    # ------------------------------------------------------------------ the work store
    def _open(self, restart: bool):
        if self.work.exists():
            try:
                found = store.read_attrs(self.work).get("fingerprint", {})
            except store.StoreError:
                found = {}
            differ = sorted(k for k in set(found) | set(self.parts)
                            if found.get(k) != self.parts.get(k))
            if differ and not restart:
                raise CheckpointMismatch(
                    f"{self.work} was made with other {', '.join(differ)} than this run's; "
                    "to discard it and start afresh, run with restart (config: "
                    "scoring.vi8.restart: true) or delete it")
            if not differ:
                return
            log.info("restart: discarding %s (other %s)", self.work, ", ".join(differ))
            shutil.rmtree(self.work)
        self.store_dir.mkdir(parents=True, exist_ok=True)
        tmp = self.store_dir / f".{WORK_NAME}.tmp-{os.getpid()}"
        if tmp.exists():
            shutil.rmtree(tmp)
        group = _group(tmp, "w")
        shape, chunks = (self.op.n_slabs, self.op.slab_size), (1, self.op.slab_size)
        for name, dtype in (("values_0", np.uint16), ("values_1", np.uint16),
                            ("map", np.uint8)):
            group.create_array(name, shape=shape, dtype=dtype, chunks=chunks,
                               compressors=store.compressors(), fill_value=0)
        for slab in range(self.op.n_slabs):
            group["values_0"][slab] = sw.initial_values(self.op, [slab])[0]
        group.attrs.update(store.jsonable({
            "fingerprint": self.parts, "grid": self.grid.to_dict(), "kind": "scoring_vi8_work",
            "tables": str(self.tables_path), "slab_size": self.op.slab_size,
            "n_slabs": self.op.n_slabs}))
        (tmp / "progress").mkdir()
        _atomic_json(tmp / "history.json", [])
        os.replace(tmp, self.work)

    @property
    def history(self) -> list[dict]:
        return json.loads((self.work / "history.json").read_text())

    def pending(self, sweep: int) -> list[int]:
        return [s for s in range(self.op.n_slabs) if not _mark(self.work, sweep, s).exists()]

    # ------------------------------------------------------------------ sweeps
    def sweep(self, sweep: int, batch: int = 2, client=None, slabs_per_task: int = 1) -> dict:
        """Finish sweep ``sweep`` (its unmarked slabs), record it and return its entry."""
        t0 = time.perf_counter()
        todo = self.pending(sweep)
        marks = self.work / "progress" / f"sweep-{sweep:05d}"
        marks.mkdir(parents=True, exist_ok=True)
        if todo:
            log.info("sweep %d: %d of %d slabs to do", sweep, len(todo), self.op.n_slabs)
        if client is None:
            self._sweep_here(sweep, todo, batch, t0)
        else:
            self._sweep_dask(client, sweep, todo, slabs_per_task)
        done = [json.loads(_mark(self.work, sweep, s).read_text())
                for s in range(self.op.n_slabs)]
        entry = {"sweep": sweep, "delta_steps": max(d["delta"] for d in done) * COST_UNIT,
                 "states_changed": int(sum(d["changed"] for d in done)),
                 "seconds": float(sum(d["seconds"] for d in done))}
        history = [h for h in self.history if h["sweep"] < sweep] + [entry]
        _atomic_json(self.work / "history.json", history)
        old = self.work / "progress" / f"sweep-{sweep - 1:05d}"
        if old.exists():
            shutil.rmtree(old)
        return entry

    def _sweep_here(self, sweep, todo, batch, t0):
        group = _group(self.work)
        source, target = group[f"values_{(sweep - 1) % 2}"], group[f"values_{sweep % 2}"]
        window = np.empty((self.op.n_slabs, self.op.slab_size), dtype=np.uint16)
        for s in range(self.op.n_slabs):
            window[s] = store_chunk(source, s, self.work)
        row = np.arange(self.op.n_slabs)
        for n in range(0, len(todo), batch):
            slabs = np.array(todo[n:n + batch])
            t1 = time.perf_counter()
            values = window[slabs].copy()
            policy, deltas, changed = sw.backup_slabs(self.op, slabs, window, row, values)
            seconds = (time.perf_counter() - t1) / len(slabs)
            for m, slab in enumerate(slabs):
                _write_slab(group, target, self.work, sweep, int(slab), values[m], policy[m],
                            int(deltas[m]), int(changed[m]), seconds)
            done = self.op.n_slabs - len(todo) + n + len(slabs)
            elapsed = time.perf_counter() - t0
            log.info("sweep %d: %d/%d slabs, delta so far %.2f, %d states changed in this "
                     "batch, elapsed %.1f s, this sweep's remaining %.0f s", sweep, done,
                     self.op.n_slabs, deltas.max() * COST_UNIT, int(changed.sum()), elapsed,
                     elapsed / (n + len(slabs)) * (len(todo) - n - len(slabs)))

    def _sweep_dask(self, client, sweep, todo, slabs_per_task):
        groups = [todo[n:n + slabs_per_task] for n in range(0, len(todo), slabs_per_task)]
        futures = client.map(dask_slab_task, [str(self.work)] * len(groups),
                             [str(self.tables_path)] * len(groups), [sweep] * len(groups),
                             groups, pure=False)
        for future in futures:
            for slab, delta, changed in future.result():
                log.info("sweep %d: slab %d done on a worker (delta %.2f, %d changed)", sweep,
                         slab, delta * COST_UNIT, changed)

    def run(self, stop_delta_steps: float = 0.0, max_sweeps: int = 10_000, batch: int = 2,
            client=None, slabs_per_task: int = 1, sweeps_now: int | None = None) -> bool:
        """Sweep until Delta <= ``stop_delta_steps`` (0: no value changes); True when done.
        ``sweeps_now`` bounds the sweeps of this call (a session's share of a long run)."""
        done_now = 0
        while True:
            history = self.history
            if history and history[-1]["delta_steps"] <= stop_delta_steps:
                return True
            sweep = len(history) + 1
            if sweep > max_sweeps:
                raise RuntimeError(f"values still change after {max_sweeps} sweeps")
            if sweeps_now is not None and done_now >= sweeps_now:
                return False
            entry = self.sweep(sweep, batch, client, slabs_per_task)
            done_now += 1
            total = sum(h["seconds"] for h in self.history)
            log.info("sweep %d: delta %.2f steps, %d states changed, %.1f s (all sweeps "
                     "%.0f s)", sweep, entry["delta_steps"], entry["states_changed"],
                     entry["seconds"], total)

    def finish(self) -> Path:
        """Rename the work store ``vi8.zarr`` (its final values named in its attributes)."""
        history = self.history
        group = _group(self.work)
        group.attrs.update({"kind": "scoring_vi8", "final_values": f"values_{len(history) % 2}",
                            "sweeps": len(history),
                            "delta_steps": history[-1]["delta_steps"] if history else None})
        if self.final.exists():
            shutil.rmtree(self.final)
        os.replace(self.work, self.final)
        return self.final


# ----------------------------------------------------------------------------- slabs
def store_chunk(array, slab: int, path) -> np.ndarray:
    """One slab's chunk; a damaged chunk raises ``store.StoreError`` naming it."""
    try:
        return array[slab]
    except ValueError as err:   # zarr's checksum error does not say where
        raise store.StoreError(f"{path}: array {array.basename!r}, slab {slab}: {err}") from err


def _write_slab(group, target, work, sweep, slab, values, policy, delta, changed, seconds):
    target[slab] = values
    group["map"][slab] = policy
    _atomic_json(_mark(work, sweep, slab), {"delta": delta, "changed": changed,
                                            "seconds": seconds})


_TABLES = {}   # per worker process: tables path -> operator


def dask_slab_task(work, tables_path, sweep: int, slabs) -> list[tuple[int, int, int]]:
    """One Dask task: back up ``slabs`` of ``sweep`` from the chunks they read, write their
    chunks and marks. Returns (slab, largest change [units], states changed) each."""
    work = Path(work)
    if tables_path not in _TABLES:
        grid, arrays, _ = load_tables(tables_path)
        _TABLES[tables_path] = sw.Sweep8.from_arrays(grid, arrays)
    op = _TABLES[tables_path]
    group = _group(work)
    source, target = group[f"values_{(sweep - 1) % 2}"], group[f"values_{sweep % 2}"]
    out = []
    for slab in slabs:
        if _mark(work, sweep, slab).exists():
            continue
        t0 = time.perf_counter()
        needed = op.neighbours(slab)
        window = np.stack([store_chunk(source, s, work) for s in needed])
        row = np.full(op.n_slabs, -1, dtype=np.int64)
        row[needed] = np.arange(len(needed))
        values = window[[row[slab]]].copy()
        policy, deltas, changed = sw.backup_slabs(op, [slab], window, row, values)
        _write_slab(group, target, work, sweep, slab, values[0], policy[0], int(deltas[0]),
                    int(changed[0]), time.perf_counter() - t0)
        out.append((slab, int(deltas[0]), int(changed[0])))
    return out


# ----------------------------------------------------------------------------- results
def open_result(manifest_or_store) -> tuple[ts.ScoringGrid, Path, dict]:
    """(grid, store path, attributes) of a finished 8-D value iteration, from its manifest
    (the workflow's output) or the store itself."""
    path = Path(manifest_or_store)
    if path.suffix == ".json":
        path = Path(json.loads(path.read_text())["store"])
    attrs = store.read_attrs(path)
    return ts.ScoringGrid.from_dict(attrs["grid"]), path, attrs


def read_map(path) -> np.ndarray:
    """The 8-D map (uint8 codes) as one flat array."""
    _, path, _ = open_result(path)
    return store.read_array(path, "map").ravel()


def read_values(path) -> np.ndarray:
    _, path, attrs = open_result(path)
    return store.read_array(path, attrs["final_values"]).ravel()


def value_iterate8(tables_path, store_dir, manifest_path, parts: dict,
                   stop_delta_steps: float = 0.0, max_sweeps: int = 10_000, batch: int = 2,
                   restart: bool = False, scheduler: str | None = None,
                   slabs_per_task: int = 1) -> dict:
    """The workflow's job: resume or start the work store, sweep to the end, finish, and
    write the manifest. ``scheduler``: None (this process), ``local:N`` (a Dask LocalCluster
    of N worker processes) or a scheduler's address (``tcp://host:8786``)."""
    store_dir = Path(store_dir)
    final = store_dir / FINAL_NAME
    parts_fp = {k: fingerprint(**{k: v}) for k, v in parts.items()}
    if final.exists() and not (store_dir / WORK_NAME).exists():
        attrs = store.read_attrs(final)
        if attrs.get("fingerprint") == parts_fp:
            log.info("%s is this run's finished value iteration: nothing to sweep", final)
            return _manifest(manifest_path, final, attrs)
    run = ScoringVI(tables_path, store_dir, parts, restart)
    client, cluster = _client(scheduler)
    try:
        run.run(stop_delta_steps, max_sweeps, batch, client, slabs_per_task)
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    path = run.finish()
    return _manifest(manifest_path, path, store.read_attrs(path))


def _client(scheduler):
    if scheduler is None:
        return None, None
    from distributed import Client, LocalCluster

    if scheduler.startswith("local:"):
        cluster = LocalCluster(n_workers=int(scheduler.split(":", 1)[1]), threads_per_worker=1,
                               processes=True)
        return Client(cluster), cluster
    return Client(scheduler), None


def _manifest(path, final, attrs) -> dict:
    history = json.loads((Path(final) / "history.json").read_text())
    out = {"store": str(Path(final).resolve()), "sweeps": attrs["sweeps"],
           "delta_steps": attrs["delta_steps"], "final_values": attrs["final_values"],
           "fingerprint": attrs["fingerprint"],
           "seconds": float(sum(h["seconds"] for h in history))}
    Path(path).write_text(json.dumps(out, indent=1))
    return out
