"""Multi-layered VQ maps (Sec. 4.3.1-4.3.2): lossless VQ of a VQ map's own tables.

A table of symbols (the state-action map, a quantisation table, a codebook) is either stored
plainly or decomposed into four transforms (Fig. 4.14): nu and epsilon (a ``Blocking`` over the
table's shape, code rather than data), a quantisation table omega and a codebook c. omega and
c are tables again, so the type is recursive; entry i of a decomposed table is

    c[omega[nu(i)], epsilon(i)],

the composition of Eq. 4.8 when unrolled. A VQ map is one layer over the state-action map; a
double layered (DLVQ) map decomposes the VQ map's omega and c once more, omega cut uniformly
(Eq. 4.12, every vector length tried) and c cut into its columns (Eq. 4.13), each kept plain
when decomposing it does not make it smaller.

Size (Eq. 4.9-4.11): only the plain tables at the leaves are data, each entry at
ceil(log2 K) bits for a table of K symbols. Eq. 4.9 as printed charges ceil(log2 N_nu) bits
per entry of omega's codebook; those entries are codeword indices 0 ... N_c - 1, so we charge
ceil(log2 N_c), which is what the bits written need (and what the table's own size would be).
Lossless VQ keeps every distinct vector, in order of first appearance.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Union

import numpy as np

from ..samap import bits_per_action, bits_to_indices, index_bits
from .blocking import Blocking
from .vqmap import VQMap


@dataclass
class PlainTable:
    """Symbols 0 ... n_symbols - 1 stored one after another at ceil(log2 n_symbols) bits."""

    values: np.ndarray
    n_symbols: int

    def __post_init__(self):
        self.values = np.ascontiguousarray(self.values, dtype=np.int64)
        self.n_symbols = int(self.n_symbols)
        if self.values.size and (self.values.min() < 0 or self.values.max() >= self.n_symbols):
            i = int(np.flatnonzero((self.values.ravel() < 0)
                                   | (self.values.ravel() >= self.n_symbols))[0])
            raise ValueError(f"entry {i} = {self.values.ravel()[i]} is not a symbol "
                             f"0..{self.n_symbols - 1}")

    @property
    def shape(self) -> tuple[int, ...]:
        return self.values.shape

    @property
    def n_layers(self) -> int:
        return 0

    @property
    def size_bits(self) -> int:
        return self.values.size * bits_per_action(self.n_symbols)

    def lookup(self, i):
        return self.values.reshape(-1)[i]

    def to_array(self) -> np.ndarray:
        return self.values

    def leaves(self) -> list["PlainTable"]:
        return [self]

    def to_dict(self) -> dict:
        return {"kind": "plain", "shape": list(self.shape), "n_symbols": self.n_symbols}


@dataclass
class QuantisedTable:
    """A table decomposed by a blocking into a quantisation table and a codebook (Fig. 4.14).

    ``omega`` has shape (N_nu,) and symbols 0 ... N_c - 1; ``codebook`` has shape (N_c, N_eps)
    and the symbols of the table it stands for.
    """

    blocking: Blocking
    omega: "Table"
    codebook: "Table"

    def __post_init__(self):
        b = self.blocking
        if self.omega.shape != (b.n_vectors,):
            raise ValueError(f"omega must have N_nu = {b.n_vectors} entries, got {self.omega.shape}")
        if len(self.codebook.shape) != 2 or self.codebook.shape[1] != b.n_elements:
            raise ValueError(f"codebook must be (N_c, N_eps = {b.n_elements}), "
                             f"got {self.codebook.shape}")
        if self.omega.n_symbols != self.codebook.shape[0]:
            raise ValueError(f"omega indexes {self.omega.n_symbols} codewords but the codebook "
                             f"has {self.codebook.shape[0]}")

    @property
    def shape(self) -> tuple[int, ...]:
        return self.blocking.shape

    @property
    def n_symbols(self) -> int:
        return self.codebook.n_symbols

    @property
    def n_codewords(self) -> int:
        return int(self.codebook.shape[0])

    @property
    def n_layers(self) -> int:
        return 1 + max(self.omega.n_layers, self.codebook.n_layers)

    @property
    def size_bits(self) -> int:
        """Eq. 4.11 (Eq. 3.18 for one layer): the leaves' bits; nu and epsilon are code."""
        return self.omega.size_bits + self.codebook.size_bits

    def lookup(self, i):
        """Entry i (flat index into ``shape``): c(omega(nu(i)), epsilon(i)), Eq. 4.5-4.8."""
        codeword = self.omega.lookup(self.blocking.nu(i))
        return self.codebook.lookup(codeword * self.blocking.n_elements + self.blocking.epsilon(i))

    def to_array(self) -> np.ndarray:
        codebook = self.codebook.to_array().reshape(self.n_codewords, self.blocking.n_elements)
        flat = self.blocking.unblock(codebook[self.omega.to_array().reshape(-1)])
        return flat.reshape(self.shape)

    def leaves(self) -> list[PlainTable]:
        return self.omega.leaves() + self.codebook.leaves()

    def to_dict(self) -> dict:
        return {"kind": "quantised", "blocking": self.blocking.to_dict(),
                "omega": self.omega.to_dict(), "codebook": self.codebook.to_dict()}


Table = Union[PlainTable, QuantisedTable]


def quantise_losslessly(values, n_symbols: int, blocking: Blocking) -> QuantisedTable:
    """One layer of lossless VQ: every distinct vector becomes a codeword."""
    values = np.asarray(values, dtype=np.int64)
    if values.shape != blocking.shape:
        raise ValueError(f"table of shape {values.shape} does not fit blocking {blocking.shape}")
    vectors = blocking.vectors(values.reshape(-1))
    _, first, omega = np.unique(vectors, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)                      # codewords in order of first appearance
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    omega = rank[omega.reshape(-1)]
    codebook = vectors[first[order]]
    return QuantisedTable(blocking, PlainTable(omega, order.size),
                          PlainTable(codebook, n_symbols))


def from_vqmap(vqmap: VQMap) -> QuantisedTable:
    """A VQ map as a one-layer table over the state-action map."""
    return QuantisedTable(vqmap.blocking, PlainTable(vqmap.omega, vqmap.n_codewords),
                          PlainTable(vqmap.codebook, vqmap.n_actions))


def quantisation_table_blockings(length: int) -> list[Blocking]:
    """Eq. 4.12: the table cut uniformly into vectors of every length that divides it."""
    return [Blocking((length,), (w,)) for w in range(1, length + 1) if length % w == 0]


def codebook_blocking(n_codewords: int, n_elements: int) -> Blocking:
    """Eq. 4.13: nu_c(i_c, i_eps) = i_eps, eps_c = i_c -- each column of c is a vector."""
    return Blocking((n_codewords, n_elements), (n_codewords, 1))


def compress_table(table: Table, role: str, depth: int) -> Table:
    """The smallest of ``table`` and its lossless VQ with up to ``depth`` more layers.

    ``role`` is 'quantisation' (a 1-D table, cut by Eq. 4.12) or 'codebook' (a 2-D table, cut
    by Eq. 4.13). A decomposed table's own omega and codebook are compressed recursively with
    depth - 1. Ties keep the plainer table.
    """
    if role not in ("quantisation", "codebook"):
        raise ValueError(f"role must be 'quantisation' or 'codebook', got {role!r}")
    if depth <= 0:
        return table
    values = table.to_array()
    if role == "quantisation":
        values = values.reshape(-1)
        blockings = quantisation_table_blockings(values.size)
    else:
        if values.ndim != 2:
            raise ValueError(f"a codebook is a 2-D table, got shape {values.shape}")
        blockings = [codebook_blocking(*values.shape)]
    best = table
    for blocking in blockings:
        q = quantise_losslessly(values, table.n_symbols, blocking)
        q = QuantisedTable(blocking, compress_table(q.omega, "quantisation", depth - 1),
                           compress_table(q.codebook, "codebook", depth - 1))
        if q.size_bits < best.size_bits:
            best = q
    return best


def layered_vqmap(vqmap: VQMap, n_layers: int = 2) -> QuantisedTable:
    """An n-layered VQ map from a VQ map (n_layers = 2: the DLVQ map of Sec. 4.3.1)."""
    if n_layers < 1:
        raise ValueError(f"n_layers must be at least 1, got {n_layers}")
    top = from_vqmap(vqmap)
    return QuantisedTable(top.blocking, compress_table(top.omega, "quantisation", n_layers - 1),
                          compress_table(top.codebook, "codebook", n_layers - 1))


def to_bits(table: Table) -> np.ndarray:
    """The leaves' entries, one bit per element, leaves in pre-order (omega before codebook)."""
    parts = [index_bits(leaf.values.reshape(-1), bits_per_action(leaf.n_symbols))
             for leaf in table.leaves()]
    return np.concatenate(parts) if parts else np.zeros(0, dtype=np.uint8)


def tobytes(table: Table) -> bytes:
    return np.packbits(to_bits(table)).tobytes()


def frombytes(data: bytes, structure: dict) -> Table:
    """Rebuild a table from ``tobytes`` output and its ``to_dict()`` structure."""
    flat = np.unpackbits(np.frombuffer(data, dtype=np.uint8))
    pos = 0

    def build(node):
        nonlocal pos
        if node["kind"] == "plain":
            shape = tuple(node["shape"])
            count = int(np.prod(shape))
            bits = bits_per_action(node["n_symbols"])
            if pos + count * bits > flat.size:
                raise ValueError(f"{len(data)} bytes end inside a table of shape {shape}")
            values = bits_to_indices(flat[pos:pos + count * bits], count, bits).reshape(shape)
            pos += count * bits
            return PlainTable(values, node["n_symbols"])
        if node["kind"] != "quantised":
            raise ValueError(f"unknown table kind {node['kind']!r}")
        blocking = Blocking(tuple(node["blocking"]["shape"]), tuple(node["blocking"]["widths"]))
        omega = build(node["omega"])
        return QuantisedTable(blocking, omega, build(node["codebook"]))

    table = build(structure)
    if (pos + 7) // 8 != len(data):
        raise ValueError(f"a table of {pos} bits takes {(pos + 7) // 8} bytes, got {len(data)}")
    return table
