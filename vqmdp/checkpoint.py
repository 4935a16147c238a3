"""Checkpoints of long jobs, kept beside their output so that Snakemake leaves them alone.

Snakemake deletes a job's declared outputs before it runs it and removes directory outputs
of failed jobs, so a job's progress lives in ``.<output name>.checkpoint/`` next to the
output. It holds two slots and a pointer file: a save writes the slot the pointer does not
name, then replaces the pointer in one rename, so a kill during a save leaves the previous
checkpoint whole. Every checkpoint carries a fingerprint of the job's inputs, parameters and
code; a checkpoint with another fingerprint is discarded, and the job starts afresh.

``ResumableSweeps`` is the loop every value iteration runs in (checkpoint, resume, one log
line per sweep); ``resumable_steps`` runs a list of independent steps, each saved when done.
"""
from __future__ import annotations

import hashlib
import json
import logging
import os
import shutil
import time
from pathlib import Path

import numba
import numpy as np

from . import store

log = logging.getLogger(__name__)

_SLOTS = ("a", "b")
_POINTER = "latest"


def fingerprint(**parts) -> str:
    """SHA-256 of the JSON of ``parts`` (inputs' provenance, parameters, code hashes)."""
    text = json.dumps(store.jsonable(parts), sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


class Checkpoint:
    """Progress of one job: ``load()`` at the start, ``maybe_save()`` as it goes, ``clear()``
    once the output is written.

    ``every_steps`` and ``every_seconds`` space the saves (a save happens when either is
    reached; both None saves at every step).
    """

    def __init__(self, output, fingerprint: str, every_steps: int | None = None,
                 every_seconds: float | None = None):
        output = Path(output)
        self.dir = output.with_name(f".{output.name}.checkpoint")
        self.fingerprint = fingerprint
        self.every_steps = every_steps
        self.every_seconds = every_seconds
        self._last_step = None
        self._last_time = time.monotonic()
        self.saves = 0

    def _pointer(self) -> Path:
        return self.dir / _POINTER

    def _current_slot(self) -> str | None:
        try:
            slot = self._pointer().read_text().strip()
        except FileNotFoundError:
            return None
        return slot if slot in _SLOTS else None

    def load(self) -> tuple[dict, dict] | None:
        """(arrays, progress) of the last checkpoint whose fingerprint matches, else None.

        A checkpoint with another fingerprint, or one that cannot be read, is removed.
        """
        slot = self._current_slot()
        if slot is None:
            if self.dir.exists():
                shutil.rmtree(self.dir)
            return None
        try:
            arrays, attrs = store.read_store(self.dir / slot)
        except store.StoreError:
            shutil.rmtree(self.dir)
            return None
        if attrs.get("fingerprint") != self.fingerprint:
            shutil.rmtree(self.dir)
            return None
        self._last_step = attrs["progress"].get("step")
        return arrays, attrs["progress"]

    def due(self, step: int) -> bool:
        if self.every_steps is None and self.every_seconds is None:
            return True
        if self.every_steps is not None and (self._last_step is None
                                             or step - self._last_step >= self.every_steps):
            return True
        return (self.every_seconds is not None
                and time.monotonic() - self._last_time >= self.every_seconds)

    def save(self, step: int, arrays: dict, progress: dict | None = None) -> None:
        """Write a checkpoint of ``arrays`` at ``step``, atomically."""
        self.dir.mkdir(parents=True, exist_ok=True)
        current = self._current_slot()
        slot = _SLOTS[1] if current == _SLOTS[0] else _SLOTS[0]
        target = self.dir / slot
        if target.exists():
            shutil.rmtree(target)
        store.write_store(target, arrays, {"fingerprint": self.fingerprint,
                                           "progress": {**(progress or {}), "step": step}})
        tmp = self.dir / f".{_POINTER}.tmp-{os.getpid()}"
        with open(tmp, "w") as fh:
            fh.write(slot)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, self._pointer())
        self._last_step, self._last_time = step, time.monotonic()
        self.saves += 1

    def maybe_save(self, step: int, arrays_fn, progress: dict | None = None) -> bool:
        """Save ``arrays_fn()`` if a save is due at ``step``."""
        if not self.due(step):
            return False
        self.save(step, arrays_fn(), progress)
        return True

    def clear(self) -> None:
        if self.dir.exists():
            shutil.rmtree(self.dir)


class ResumableSweeps:
    """The checkpoint-and-resume loop of a value iteration, and its log.

    ``saved`` holds the arrays of the last matching checkpoint (None: start afresh). The
    caller passes the values before its first sweep to ``start``, then calls ``record``
    after every sweep: one log line (sweep, Delta, elapsed seconds, states whose value
    changed) and a checkpoint of ``arrays_fn()`` when one is due. ``finish`` removes the
    checkpoint once the output is written. Counting the changes keeps one copy of the values.
    """

    def __init__(self, output, fingerprint: str, every_sweeps: int | None = None,
                 every_seconds: float | None = 60.0, logger: logging.Logger | None = None):
        self.checkpoint = Checkpoint(output, fingerprint, every_sweeps, every_seconds)
        self.log = logger or log
        loaded = self.checkpoint.load()
        self.saved = None if loaded is None else loaded[0]
        self._previous = None
        self._t0 = time.monotonic()

    def start(self, values, sweeps_done: int = 0) -> None:
        self._previous = np.array(values, copy=True)
        self._t0 = time.monotonic()
        if self.saved is not None:
            self.log.info("resuming after sweep %d from %s", sweeps_done, self.checkpoint.dir)

    def record(self, sweep: int, delta: float, values, arrays_fn) -> None:
        changed = -1 if self._previous is None else count_and_copy(values, self._previous)
        self.log.info("sweep %d: delta %.6g, elapsed %.2f s, %d states changed", sweep,
                      float(delta), time.monotonic() - self._t0, changed)
        self.checkpoint.maybe_save(sweep, arrays_fn)

    def finish(self) -> None:
        self.checkpoint.clear()


@numba.njit(cache=True, parallel=True)
def count_and_copy(values, previous):
    """How many entries differ, copying them into ``previous``: one pass over both arrays
    (0.05 s for the Acrobot's 30 M values on 2 threads, against 1.2 s for a sweep)."""
    changed = 0
    for i in numba.prange(values.size):
        if values[i] != previous[i]:
            changed += 1
            previous[i] = values[i]
    return changed


def resumable_steps(output, fp: str, keys, compute):
    """rows, arrays and checkpoint of ``compute(key) -> (row, arrays)`` for every key, each
    saved as it is done, so a rerun after a kill computes only the keys still missing."""
    ckpt = Checkpoint(output, fp)
    saved = ckpt.load()
    arrays, rows = ({}, []) if saved is None else (dict(saved[0]), list(saved[1]["rows"]))
    done = {json.dumps(r["_key"]) for r in rows}
    if rows:
        log.info("resuming with %d of %d done", len(rows), len(keys))
    for key in keys:
        if json.dumps(key) in done:
            continue
        row, new = compute(key)
        rows.append({"_key": key, **row})
        arrays.update(new)
        ckpt.save(len(rows), dict(arrays), {"rows": rows})
    order = {json.dumps(k): i for i, k in enumerate(keys)}
    rows = sorted(rows, key=lambda r: order[json.dumps(r["_key"])])
    return [{k: v for k, v in r.items() if k != "_key"} for r in rows], arrays, ckpt


class ChunkedBuild:
    """One array computed block by block along its first axis, in a scratch store beside the
    output (``.<output name>.partial/``), so that a restarted job skips the blocks already
    written. A block counts as written once its marker file exists; the marker is written
    after the block, so a block torn by a kill is simply computed again. ``finish`` renames
    the scratch store onto the output.
    """

    def __init__(self, output, fingerprint: str, name: str, shape, rows_per_block: int,
                 dtype="float64"):
        import zarr

        self.output = Path(output)
        self.dir = self.output.with_name(f".{self.output.name}.partial")
        self.name = name
        self.shape = tuple(int(s) for s in shape)
        self.rows = max(1, min(int(rows_per_block), self.shape[0]))
        self.n_blocks = -(-self.shape[0] // self.rows)
        marks = self.dir / "blocks_done"
        try:
            attrs = store.read_attrs(self.dir) if self.dir.exists() else {}
        except store.StoreError:
            attrs = {}
        if attrs.get("fingerprint") != fingerprint or attrs.get("shape") != list(self.shape):
            if self.dir.exists():
                shutil.rmtree(self.dir)
            group = zarr.open_group(zarr.storage.LocalStore(str(self.dir)), mode="w")
            group.create_array(name, shape=self.shape, dtype=dtype,
                               chunks=(self.rows,) + self.shape[1:],
                               compressors=store.compressors())
            group.attrs.update({"fingerprint": fingerprint, "shape": list(self.shape)})
            marks.mkdir()
        self._marks = marks
        self._array = zarr.open_group(zarr.storage.LocalStore(str(self.dir)), mode="r+")[name]

    def pending(self) -> list[int]:
        return [k for k in range(self.n_blocks) if not (self._marks / str(k)).exists()]

    def rows_of(self, k: int) -> slice:
        return slice(k * self.rows, min(self.shape[0], (k + 1) * self.rows))

    def write(self, k: int, block) -> None:
        self._array[self.rows_of(k)] = block
        (self._marks / str(k)).write_text("done")

    def finish(self, attrs: dict) -> Path:
        import zarr

        missing = self.pending()
        if missing:
            raise RuntimeError(f"{self.dir}: blocks {missing[:5]} not written yet")
        shutil.rmtree(self._marks)
        group = zarr.open_group(zarr.storage.LocalStore(str(self.dir)), mode="r+")
        group.attrs.clear()
        group.attrs.update(store.jsonable(attrs))
        if self.output.exists():
            shutil.rmtree(self.output)
        os.replace(self.dir, self.output)
        return self.output
