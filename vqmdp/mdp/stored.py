"""Sparse and separable MDPs in a zarr store (``vqmdp.store``), with their kind and shape."""
from __future__ import annotations

from ..store import StoreError, read_store, write_store
from .separable import SeparableGridMDP
from .sparse import SparseMDP

MDP_FIELDS = {
    "SparseMDP": ("indptr", "succ", "prob", "reward", "terminal", "terminal_value", "dropped"),
    "SeparableGridMDP": ("kx_offsets", "kx_weights", "ky_offsets", "ky_weights",
                         "boundary_indptr", "boundary_succ", "boundary_prob", "reward",
                         "terminal", "terminal_value", "dropped"),
}


def save_mdp(path, mdp, attrs: dict | None = None):
    """Store a SparseMDP or SeparableGridMDP with its kind and shape in the attributes."""
    kind = type(mdp).__name__
    if kind not in MDP_FIELDS:
        raise TypeError(f"cannot store a {kind}")
    arrays = {f: getattr(mdp, f) for f in MDP_FIELDS[kind] if getattr(mdp, f) is not None}
    meta = {"kind": kind, "n_states": mdp.n_states, "n_actions": mdp.n_actions}
    if isinstance(mdp, SeparableGridMDP):
        meta["shape"] = list(mdp.shape)
    return write_store(path, arrays, {**(attrs or {}), **meta})


def load_mdp(path):
    """The MDP that ``save_mdp`` stored."""
    arrays, attrs = read_store(path)
    kind = attrs.get("kind")
    if kind == "SparseMDP":
        return SparseMDP(attrs["n_states"], attrs["n_actions"], **arrays)
    if kind == "SeparableGridMDP":
        return SeparableGridMDP(tuple(attrs["shape"]), **arrays)
    raise StoreError(f"{path}: holds {kind!r}, not an MDP")
