"""The 8-D scoring value iteration (Sec. 6.4.6), out of core and resumable at any moment, in
one process or as Dask distributed tasks.

Work folder ``<store_dir>/vi8.work/``: a zarr store ``store.zarr`` with one chunk per (x1, x2)
slab of 3,116,475 states (the thesis's 196 files) and the project's checksums, and beside it the
progress files:
- ``values_0``, ``values_1``: uint16 costs (-1 step = 100). Sweep n reads ``values_{(n-1) % 2}``
  and writes ``values_{n % 2}``, so the previous values stay whole while a sweep runs;
- ``map``: uint8 codes of the latest backup of each slab (actions 0-72, final 255, ball-out
  254, reverse 253);
- ``progress/sweep-NNNNN/slabs-FFFF-LLLL.json``: written (atomically) after the chunks of
  slabs FFFF..LLLL (a batch), with each slab's largest change and states changed. A kill loses
  at most the batch being computed: on restart the marked slabs are skipped and the others
  recomputed from the untouched previous values, so the run ends bitwise as an
  uninterrupted one;
- ``history.json``: Delta, states changed and seconds of every finished sweep, rewritten
  atomically when a sweep's last slab is marked.
The store's attributes hold the fingerprint of what made it (the tables, the code, the
configuration), each part by name: a checkpoint of other tables, code or settings is refused
with a message naming the part, and the run starts afresh only with ``restart=True``. When the
sweeps end (Delta = 0, or the configured stop), the work folder is renamed ``vi8`` in the same
folder and a small manifest (the workflow's output) points at it.

Sweeps start from saturated values (``tasks.scoring_sweep``: zero-cost reverse cycles) and
each slab reads the other slabs' previous values: slabs are independent within a sweep, so
a process computes a batch of them in parallel and Dask runs one task per slab group; either
way the values are the same bit for bit.

A slab whose inputs did not change is not backed up again: when none of the slabs it reads
(``Sweep8.neighbours``: itself, its 3 x 3 neighbourhood, the swapped slab) changed a value
in the previous sweep, its backup would read what the previous one read and give the same
values and codes, so they are carried over (values copied, map kept, marked ``skipped``).
Every sweep's values are those of the full sweep, bit for bit; the tail of a run, where
few slabs still change, costs less. The previous sweep's marks, kept until a sweep ends,
say which slabs changed, so a resumed sweep skips the same slabs.

Evaluation sweeps (modified policy iteration; ``evaluation_sweeps`` m > 0). After each full
sweep, up to m sweeps back up every ordinary state by the action the full sweep chose
(``scoring_sweep.backup_slabs(policy=...)``: its Robot2 walks only, about a third of a full
backup's work on the thesis's grid), ended early by one that changes no value; then a full
sweep again. The run ends, as without them, at a full sweep with Delta <= the stop, and with
Delta = 0 on the same values and codes as the plain sweeps, bit for bit:
- every backup is monotone in the values it reads (sums of non-negative weights, rounding
  and min are monotone in floating point), and an action's cost is formed as the full backup
  forms it, so a state's evaluation backup is never below its full backup from the same
  values; the full backup from the greatest fixed point V* (where the plain sweeps from
  saturated end) gives V*. So any sequence of full and evaluation backups from saturated
  stays >= V*, state by state;
- a full sweep that changes no value finds a fixed point, and no fixed point is above V*
  (the plain sweeps from saturated pass above each one). So it is V*, and its codes, the
  full backup's at V*, are those of the plain sweeps' last sweep.
How many evaluation sweeps follow a full one only decides how fast the run gets there, not
where: it is not part of the run's fingerprint and may change between resumes. A full sweep
right after an evaluation sweep backs up every slab (an evaluation's fixed point is not a
full backup's); otherwise slabs with unchanged inputs are carried over in both kinds.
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
import zarr

from .. import store
from ..checkpoint import fingerprint
from ..mdp.factored import COST_UNIT
from ..tasks import scoring as ts
from ..tasks import scoring_sweep as sw
from .scoring import load_tables

log = logging.getLogger(__name__)

WORK_NAME, FINAL_NAME, STORE_NAME = "vi8.work", "vi8", "store.zarr"
FULL, EVALUATION = "full", "evaluation"   # the kinds of sweep
BATCH_STATES = 4_000_000   # two slabs of the thesis's grid, all 36 of the coarse one
CHUNK_STATES = 65_536      # small slabs share a chunk (32 of the coarse grid's); big ones not


class CheckpointMismatch(RuntimeError):
    """A work store made from other tables, code or settings than this run's."""


def _atomic_json(path: Path, obj):
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(json.dumps(obj, indent=1))
    os.replace(tmp, path)


def part_fingerprints(parts: dict) -> dict:
    """Each part of what made a run (tables, code, config) fingerprinted on its own, so that
    a mismatch can say which."""
    return {k: fingerprint(**{k: v}) for k, v in parts.items()}


def _marks(work: Path, sweep: int) -> Path:
    return work / "progress" / f"sweep-{sweep:05d}"


def _marked(work: Path, sweep: int) -> dict[int, dict]:
    """Slab -> its record, over the marks of one sweep."""
    out = {}
    folder = _marks(work, sweep)
    if folder.exists():
        for path in folder.glob("slabs-*.json"):
            for rec in json.loads(path.read_text()):
                out[rec["slab"]] = rec
    return out


def unchanged_inputs(op, work: Path, sweep: int) -> set[int]:
    """The slabs of sweep ``sweep`` whose inputs are those of their previous backup: every
    slab they read changed no value in sweep ``sweep - 1`` (none before sweep 2)."""
    if sweep < 2:
        return set()
    previous = _marked(work, sweep - 1)
    if len(previous) < op.n_slabs:
        return set()
    still = {s for s, rec in previous.items() if rec["changed"] == 0}
    return {s for s in range(op.n_slabs) if still.issuperset(op.neighbours(s))}


def _group(work: Path, mode="r+"):
    return zarr.open_group(zarr.storage.LocalStore(str(Path(work) / STORE_NAME)), mode=mode)


class ScoringVI:
    """One 8-D value iteration: its tables, its work store and where it stands."""

    def __init__(self, tables_path, store_dir, parts: dict, restart: bool = False):
        self.tables_path = Path(tables_path)
        self.store_dir = Path(store_dir)
        self.work = self.store_dir / WORK_NAME
        self.final = self.store_dir / FINAL_NAME
        self.parts = part_fingerprints(parts)
        self.grid, arrays, _ = load_tables(tables_path)
        self.op = sw.Sweep8.from_arrays(self.grid, arrays)
        self._open(restart)

    # ------------------------------------------------------------------ the work store
    def _open(self, restart: bool):
        if self.work.exists():
            try:
                found = store.read_attrs(self.work / STORE_NAME).get("fingerprint", {})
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
                group = _group(self.work)
                if group.attrs.get("kind") != "scoring_vi8_work":   # a finished run goes on
                    group.attrs.update({"kind": "scoring_vi8_work", "final_values": None})
                return
            log.info("restart: discarding %s (other %s)", self.work, ", ".join(differ))
            shutil.rmtree(self.work)
        self.store_dir.mkdir(parents=True, exist_ok=True)
        tmp = self.store_dir / f".{WORK_NAME}.tmp-{os.getpid()}"
        if tmp.exists():
            shutil.rmtree(tmp)
        group = _group(tmp, "w")
        shape, chunks = (self.op.n_slabs, self.op.slab_size), (self.chunk_slabs,
                                                               self.op.slab_size)
        for name, dtype in (("values_0", np.uint16), ("values_1", np.uint16),
                            ("map", np.uint8)):
            group.create_array(name, shape=shape, dtype=dtype, chunks=chunks,
                               compressors=store.compressors(), fill_value=0)
        for run in _runs(range(self.op.n_slabs), self.chunk_slabs, self.chunk_slabs):
            group["values_0"][run[0]:run[-1] + 1] = sw.initial_values(self.op, run)
        group.attrs.update(store.jsonable({
            "fingerprint": self.parts, "grid": self.grid.to_dict(), "kind": "scoring_vi8_work",
            "tables": str(self.tables_path), "slab_size": self.op.slab_size,
            "n_slabs": self.op.n_slabs}))
        (tmp / "progress").mkdir()
        _atomic_json(tmp / "history.json", [])
        os.replace(tmp, self.work)

    @property
    def chunk_slabs(self) -> int:
        """Slabs a chunk holds: one on the thesis's grid (3,116,475 states)."""
        return max(1, min(self.op.n_slabs, CHUNK_STATES // self.op.slab_size))

    @property
    def history(self) -> list[dict]:
        return json.loads((self.work / "history.json").read_text())

    def pending(self, sweep: int) -> list[int]:
        done = _marked(self.work, sweep)
        return [s for s in range(self.op.n_slabs) if s not in done]

    # ------------------------------------------------------------------ sweeps
    def batch_size(self) -> int:
        """Slabs computed together in this process: one a thread, and at least
        ``BATCH_STATES`` states (a kill loses at most one batch)."""
        threads = numba.get_num_threads()
        slabs = max(threads, -(-BATCH_STATES // self.op.slab_size), self.chunk_slabs)
        return min(self.op.n_slabs, -(-slabs // self.chunk_slabs) * self.chunk_slabs)

    def sweep(self, sweep: int, batch: int | None = None, client=None,
              slabs_per_task: int = 1, skip_unchanged: bool = True,
              kind: str = FULL) -> dict:
        """Finish sweep ``sweep`` of ``kind`` (FULL or EVALUATION: its unmarked slabs,
        ``batch`` at a time in this process or ``slabs_per_task`` a Dask task; with
        ``skip_unchanged`` those whose inputs did not change carried over), record it and
        return its entry."""
        if kind not in (FULL, EVALUATION):
            raise ValueError(f"kind must be {FULL!r} or {EVALUATION!r}, got {kind!r}")
        t0 = time.perf_counter()
        todo = self.pending(sweep)
        _marks(self.work, sweep).mkdir(parents=True, exist_ok=True)
        previous = self.history[-1].get("kind", FULL) if sweep > 1 else FULL
        skip_unchanged &= not (kind == FULL and previous == EVALUATION)
        skip = unchanged_inputs(self.op, self.work, sweep) if skip_unchanged else set()
        evaluate = kind == EVALUATION
        if todo:
            log.info("sweep %d (%s): %d of %d slabs to do (%d with unchanged inputs)", sweep,
                     kind, len(todo), self.op.n_slabs, len(skip.intersection(todo)))
        if client is None:
            self._sweep_here(sweep, todo, batch or self.batch_size(), t0, skip, evaluate)
        else:
            self._sweep_dask(client, sweep, todo, slabs_per_task, skip_unchanged, evaluate)
        marked = _marked(self.work, sweep)
        done = [marked[s] for s in range(self.op.n_slabs)]
        entry = {"sweep": sweep, "kind": kind,
                 "delta_steps": max(d["delta"] for d in done) * COST_UNIT,
                 "states_changed": int(sum(d["changed"] for d in done)),
                 "seconds": float(sum(d["seconds"] for d in done)),
                 "slabs_skipped": int(sum(bool(d.get("skipped")) for d in done))}
        history = [h for h in self.history if h["sweep"] < sweep] + [entry]
        _atomic_json(self.work / "history.json", history)
        old = _marks(self.work, sweep - 1)
        if old.exists():
            shutil.rmtree(old)
        return entry

    def _sweep_here(self, sweep, todo, batch, t0, skip=frozenset(), evaluate=False):
        group = _group(self.work)
        source, target = group[f"values_{(sweep - 1) % 2}"], group[f"values_{sweep % 2}"]
        window = read_slabs(source, 0, self.op.n_slabs, self.work)
        row = np.arange(self.op.n_slabs)
        # once a sweep, for every batch (none when every slab to do is carried over)
        window_t = sw.robot1_inner(self.op, window) if set(todo) - set(skip) else None
        for slabs in _runs(todo, batch, self.chunk_slabs):
            t1 = time.perf_counter()
            values = window[slabs].copy()
            policy, deltas, changed, skipped = _backup_or_carry(
                self.op, group, slabs, window, row, values, skip, window_t, evaluate)
            _write_slabs(group, target, self.work, sweep, slabs, values, policy, deltas,
                         changed, time.perf_counter() - t1, skipped)
            n = todo.index(int(slabs[0]))
            done = self.op.n_slabs - len(todo) + n + len(slabs)
            elapsed = time.perf_counter() - t0
            log.info("sweep %d: %d/%d slabs done; this batch: delta %.2f, %d states changed; "
                     "elapsed %.1f s, this sweep's remaining %.0f s", sweep, done,
                     self.op.n_slabs, deltas.max() * COST_UNIT, int(changed.sum()), elapsed,
                     elapsed / (n + len(slabs)) * (len(todo) - n - len(slabs)))

    def _sweep_dask(self, client, sweep, todo, slabs_per_task, skip_unchanged=True,
                    evaluate=False):
        size = -(-slabs_per_task // self.chunk_slabs) * self.chunk_slabs
        groups = [list(map(int, g)) for g in _runs(todo, size, self.chunk_slabs)]
        futures = client.map(dask_slab_task, [str(self.work)] * len(groups),
                             [str(self.tables_path)] * len(groups), [sweep] * len(groups),
                             groups, [skip_unchanged] * len(groups),
                             [evaluate] * len(groups), pure=False)
        for future in futures:
            for slab, delta, changed in future.result():
                log.info("sweep %d: slab %d done on a worker (delta %.2f, %d changed)", sweep,
                         slab, delta * COST_UNIT, changed)

    def run(self, stop_delta_steps: float = 0.0, max_sweeps: int = 10_000,
            batch: int | None = None,
            client=None, slabs_per_task: int = 1, sweeps_now: int | None = None,
            skip_unchanged: bool = True, evaluation_sweeps: int = 0) -> bool:
        """Sweep until a full sweep's Delta <= ``stop_delta_steps`` (0: no value changes);
        True when done. ``evaluation_sweeps``: up to this many evaluation sweeps after each
        full one (``next_kind``); ``sweeps_now`` bounds the sweeps of this call (a session's
        share of a long run); ``skip_unchanged=False`` backs up every slab every sweep (the
        same values)."""
        done_now = 0
        while True:
            history = self.history
            if done(history, stop_delta_steps):
                return True
            sweep = len(history) + 1
            if sweep > max_sweeps:
                raise RuntimeError(f"values still change after {max_sweeps} sweeps")
            if sweeps_now is not None and done_now >= sweeps_now:
                return False
            kind = next_kind(history, evaluation_sweeps)
            entry = self.sweep(sweep, batch, client, slabs_per_task, skip_unchanged, kind)
            done_now += 1
            total = sum(h["seconds"] for h in self.history)
            log.info("sweep %d (%s): delta %.2f steps, %d states changed, %.1f s (all sweeps "
                     "%.0f s)", sweep, kind, entry["delta_steps"], entry["states_changed"],
                     entry["seconds"], total)

    def finish(self) -> Path:
        """Rename the work store ``vi8.zarr`` (its final values named in its attributes)."""
        history = self.history
        group = _group(self.work)
        group.attrs.update({"kind": "scoring_vi8", "final_values": f"values_{len(history) % 2}",
                            "sweeps": len(history),
                            "full_sweeps": sum(h.get("kind", FULL) == FULL for h in history),
                            "delta_steps": history[-1]["delta_steps"] if history else None})
        if self.final.exists():
            shutil.rmtree(self.final)
        os.replace(self.work, self.final)
        return self.final


def done(history: list[dict], stop_delta_steps: float) -> bool:
    """Whether the sweeps have ended: the last is a full sweep (histories without kinds are
    all full) with Delta <= the stop."""
    return bool(history) and history[-1].get("kind", FULL) == FULL \
        and history[-1]["delta_steps"] <= stop_delta_steps


def next_kind(history: list[dict], evaluation_sweeps: int) -> str:
    """The kind of the sweep after ``history``: a full sweep first, after
    ``evaluation_sweeps`` evaluation sweeps in a row and after an evaluation sweep that
    changed no value; an evaluation sweep otherwise (none with ``evaluation_sweeps`` 0).
    Decided by the finished sweeps only, so a resumed sweep is of the kind it was begun as."""
    if not history or evaluation_sweeps <= 0:
        return FULL
    last = history[-1]
    if last.get("kind", FULL) == FULL:
        return EVALUATION
    if last["states_changed"] == 0:
        return FULL
    in_a_row = 0
    for h in reversed(history):
        if h.get("kind", FULL) != EVALUATION:
            break
        in_a_row += 1
    return FULL if in_a_row >= evaluation_sweeps else EVALUATION


# ----------------------------------------------------------------------------- slabs
def _runs(slabs, size: int, align: int):
    """``slabs`` (sorted) cut into runs of consecutive slabs, at most ``size`` each (a
    multiple of ``align``), each starting on a multiple of ``align``: a run's chunks are
    its own, so writers never share a chunk."""
    out, run = [], []
    for s in slabs:
        if run and (s != run[-1] + 1 or len(run) >= size or s % align == 0
                    and len(run) + align > size):
            out.append(np.array(run))
            run = []
        run.append(s)
    if run:
        out.append(np.array(run))
    return out


def read_slabs(array, first: int, stop: int, path) -> np.ndarray:
    """Slabs first..stop-1 in one read; a damaged chunk raises ``store.StoreError`` naming
    the slabs (zarr's checksum error does not say where)."""
    try:
        return array[first:stop]
    except ValueError as err:
        raise store.StoreError(f"{path}: array {array.basename!r}, slabs {first}..{stop - 1}: "
                               f"{err}") from err


def _write_slabs(group, target, work, sweep, slabs, values, policy, deltas, changed, seconds,
                 skipped=None):
    """A run of consecutive slabs' chunks in one write each (the map's only where a slab
    was backed up), then their mark."""
    a, b = int(slabs[0]), int(slabs[-1]) + 1
    skipped = np.zeros(len(slabs), dtype=bool) if skipped is None else np.asarray(skipped)
    target[a:b] = values
    if not skipped.all():
        group["map"][a:b] = policy
    _atomic_json(_marks(work, sweep) / f"slabs-{a:04d}-{b - 1:04d}.json",
                 [{"slab": int(s), "delta": int(d), "changed": int(c),
                   "seconds": seconds / len(slabs), "skipped": bool(k)}
                  for s, d, c, k in zip(slabs, deltas, changed, skipped)])


def _backup_or_carry(op, group, slabs, window, row, values, skip, window_t=None,
                     evaluate=False):
    """Back up the slabs of a run that are not in ``skip`` (with ``evaluate`` by the codes the
    map holds: an evaluation sweep); those in it keep their values (``values`` holds their
    previous ones) and their map codes. Returns (policy, deltas, changed, skipped) over the
    run."""
    skipped = np.array([int(s) in skip for s in slabs])
    deltas = np.zeros(len(slabs), dtype=np.int64)
    changed = np.zeros(len(slabs), dtype=np.int64)
    if skipped.any() or evaluate:
        policy = group["map"][int(slabs[0]):int(slabs[-1]) + 1]
    else:
        policy = None
    work = np.flatnonzero(~skipped)
    if work.size:
        part = values[work] if skipped.any() else values
        pol, d, c = sw.backup_slabs(op, slabs[work], window, row, part, window_t=window_t,
                                    policy=policy[work] if evaluate else None)
        if skipped.any():
            values[work], policy[work] = part, pol
        else:
            policy = pol
        deltas[work], changed[work] = d, c
    return policy, deltas, changed, skipped


_TABLES = {}   # per worker process: tables path -> operator


def dask_slab_task(work, tables_path, sweep: int, slabs, skip_unchanged: bool = True,
                   evaluate: bool = False) -> list[tuple[int, int, int]]:
    """One Dask task: back up ``slabs`` of ``sweep`` (with ``evaluate``, an evaluation
    sweep's) from the chunks they read (carry over those whose inputs did not change), write
    their chunks and marks. Returns (slab, largest change [units], states changed) each."""
    work = Path(work)
    if tables_path not in _TABLES:
        grid, arrays, _ = load_tables(tables_path)
        _TABLES[tables_path] = sw.Sweep8.from_arrays(grid, arrays)
    op = _TABLES[tables_path]
    group = _group(work)
    source, target = group[f"values_{(sweep - 1) % 2}"], group[f"values_{sweep % 2}"]
    done = _marked(work, sweep)
    slabs = np.array([s for s in slabs if s not in done], dtype=np.int64)
    if slabs.size == 0:
        return []
    t0 = time.perf_counter()
    needed = sorted(set().union(*(op.neighbours(int(s)) for s in slabs)))
    window = np.stack([read_slabs(source, s, s + 1, work)[0] for s in needed])
    row = np.full(op.n_slabs, -1, dtype=np.int64)
    row[needed] = np.arange(len(needed))
    values = window[row[slabs]].copy()
    skip = unchanged_inputs(op, work, sweep) if skip_unchanged else set()
    policy, deltas, changed, skipped = _backup_or_carry(op, group, slabs, window, row, values,
                                                        skip, evaluate=evaluate)
    _write_slabs(group, target, work, sweep, slabs, values, policy, deltas, changed,
                 time.perf_counter() - t0, skipped)
    return [(int(s), int(d), int(c)) for s, d, c in zip(slabs, deltas, changed)]


# ----------------------------------------------------------------------------- the job
def operator_identity(tables_path) -> dict:
    """What decides the sweeps' values besides the kernel's own code: the arrays the backup
    reads (``Sweep8`` as the run builds it from the tables) and the codes and units it
    writes, hashed, with the tables' grid and parameters beside for a reader. Tables rebuilt
    with the same content, or code elsewhere in the package refactored, leave it unchanged:
    a run of days resumes across such edits, and no other."""
    grid, arrays, attrs = load_tables(tables_path)
    op = sw.Sweep8.from_arrays(grid, arrays)
    digest = hashlib.sha256()
    for a in op.args():
        a = np.ascontiguousarray(a)
        digest.update(f"{a.dtype.str}:{a.shape}".encode())
        digest.update(a.tobytes())
    constants = {"n_joint": ts.N_JOINT, "first_joint_kick": ts.FIRST_JOINT_KICK,
                 "codes": [ts.FINAL_CODE, ts.BALL_OUT_CODE, ts.REVERSE_CODE],
                 "step_units": sw.STEP_UNITS, "saturated": int(sw.SATURATED)}
    params = {k: attrs[k] for k in ("grid_name", "robot_samples", "ball_samples", "cutoff",
                                    "seed", "zeta", "reverse_test") if k in attrs}
    return {"grid": attrs["grid"], "tables": params, "constants": constants,
            "operator_sha256": digest.hexdigest()}


def value_iterate8(tables_path, store_dir, manifest_path, parts: dict,
                   stop_delta_steps: float = 0.0, max_sweeps: int = 10_000,
                   batch: int | None = None,
                   restart: bool = False, scheduler: str | None = None,
                   slabs_per_task: int = 1, evaluation_sweeps: int = 0) -> dict:
    """The workflow's job: resume or start the work store, sweep to the end, finish, and
    write the manifest. ``scheduler``: None (this process), ``local:N`` (a Dask LocalCluster
    of N worker processes) or a scheduler's address (``tcp://host:8786``)."""
    store_dir = Path(store_dir)
    final = store_dir / FINAL_NAME
    parts_fp = part_fingerprints(parts)
    if final.exists() and not (store_dir / WORK_NAME).exists():
        attrs = store.read_attrs(final / STORE_NAME)
        if attrs.get("fingerprint") == parts_fp:
            if attrs["delta_steps"] is not None and attrs["delta_steps"] <= stop_delta_steps:
                log.info("%s is this run's finished value iteration: nothing to sweep", final)
                return _manifest(manifest_path, final, attrs)
            # the same sweeps, stopped earlier than now asked: go on from where they ended
            log.info("%s stopped at delta %s steps: sweeping on to %s", final,
                     attrs["delta_steps"], stop_delta_steps)
            os.replace(final, store_dir / WORK_NAME)
    run = ScoringVI(tables_path, store_dir, parts, restart)
    client, cluster = _client(scheduler)
    try:
        run.run(stop_delta_steps, max_sweeps, batch, client, slabs_per_task,
                evaluation_sweeps=evaluation_sweeps)
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    path = run.finish()
    return _manifest(manifest_path, path, store.read_attrs(path / STORE_NAME))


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
