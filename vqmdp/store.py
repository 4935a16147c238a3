"""zarr v3 stores with checksummed chunks and provenance.

Every array is written with ``[ZstdCodec, Crc32cCodec]``. zarr reports a damaged chunk as a
bare ``ValueError`` about checksums; reads here go chunk by chunk so the error names the
store, the array and the chunk. A store is written under a temporary name beside its
destination and renamed onto it when complete, so a killed job never leaves a half store
under the final name.
"""
from __future__ import annotations

import datetime as _dt
import itertools
import os
import shutil
import warnings
from pathlib import Path

import numpy as np
import zarr
from zarr.codecs import Crc32cCodec, ZstdCodec

from . import __version__

_CHUNK_ELEMENTS = 1 << 20
# Snakemake leaves a .snakemake_timestamp file inside directory outputs; zarr ignores it
# but warns when it lists a group.
warnings.filterwarnings("ignore", message=r"Object at \.snakemake_timestamp")


class StoreError(ValueError):
    """A store, array or chunk that cannot be read, with where it is."""


def compressors():
    """The codecs of every chunk: Zstd, then a CRC32C checksum."""
    return [ZstdCodec(level=3), Crc32cCodec()]


def _default_chunks(shape):
    if not shape:
        return ()
    inner = int(np.prod(shape[1:])) if len(shape) > 1 else 1
    lead = max(1, min(shape[0], _CHUNK_ELEMENTS // max(1, inner)))
    return (lead,) + tuple(shape[1:])


def provenance(module: str | None = None, **fields) -> dict:
    """Attributes every store carries: package version, time, and what the caller adds
    (task, grid, parameters); with ``module``, the hash of the code that wrote the store."""
    out = {"vqmdp_version": __version__,
           "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")}
    if module is not None:
        from .codehash import code_hash

        out["code_hash"] = code_hash(module)
    return {**out, **fields}


def write_store(path, arrays: dict, attrs: dict | None = None, chunks: dict | None = None):
    """Write ``arrays`` (name -> ndarray) and ``attrs`` as a zarr group at ``path``, atomically."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    if tmp.exists():
        shutil.rmtree(tmp)
    group = zarr.open_group(zarr.storage.LocalStore(str(tmp)), mode="w")
    for name, value in arrays.items():
        value = np.asarray(value)
        if value.ndim:
            value = np.ascontiguousarray(value)
        arr = group.create_array(
            name, shape=value.shape, dtype=value.dtype, compressors=compressors(),
            chunks=(chunks or {}).get(name, _default_chunks(value.shape)))
        arr[...] = value
    group.attrs.update(jsonable(attrs or {}))
    if path.exists():
        shutil.rmtree(path) if path.is_dir() else path.unlink()
    os.replace(tmp, path)
    return path


def jsonable(obj):
    """``obj`` with numpy scalars and arrays, tuples and paths made JSON-ready."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    return obj


def open_store(path):
    path = Path(path)
    if not path.exists():
        raise StoreError(f"{path}: no such store")
    try:
        return zarr.open_group(zarr.storage.LocalStore(str(path)), mode="r")
    except Exception as err:  # zarr raises several types for a broken group
        raise StoreError(f"{path}: not a readable zarr group ({err})") from err


def _chunk_slices(arr):
    grid = [range(0, max(1, s), max(1, c)) for s, c in zip(arr.shape, arr.chunks)]
    for starts in itertools.product(*grid):
        key = tuple(st // max(1, c) for st, c in zip(starts, arr.chunks))
        yield key, tuple(slice(st, st + c) for st, c in zip(starts, arr.chunks))


def read_array(path, name: str) -> np.ndarray:
    """Read one array fully, chunk by chunk; a bad chunk raises StoreError naming it."""
    group = open_store(path)
    if name not in group:
        raise StoreError(f"{path}: no array {name!r} (has {sorted(group.array_keys())})")
    arr = group[name]
    if arr.shape == ():
        try:
            return np.asarray(arr[...])
        except Exception as err:
            raise StoreError(f"{path}: array {name!r}: {err}") from err
    out = np.empty(arr.shape, dtype=arr.dtype)
    for key, sl in _chunk_slices(arr):
        try:
            out[sl] = arr[sl]
        except Exception as err:
            raise StoreError(f"{path}: array {name!r}, chunk {'.'.join(map(str, key))}: {err}") from err
    return out


def read_store(path) -> tuple[dict, dict]:
    """All arrays and the attributes of a store."""
    group = open_store(path)
    return {name: read_array(path, name) for name in sorted(group.array_keys())}, dict(group.attrs)


def read_attrs(path) -> dict:
    return dict(open_store(path).attrs)


def verify_store(path) -> list[tuple[str, str, str]]:
    """(array, chunk, 'ok' or the error) for every chunk of every array."""
    group = open_store(path)
    report = []
    for name in sorted(group.array_keys()):
        arr = group[name]
        for key, sl in _chunk_slices(arr):
            try:
                arr[sl]
                status = "ok"
            except Exception as err:
                status = f"damaged: {err}"
            report.append((name, ".".join(map(str, key)), status))
    return report
