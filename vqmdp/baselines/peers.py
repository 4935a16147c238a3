"""What a user would pick instead of a VQ map: three peers on the same size-efficiency axes.

1. ``decision_tree_policy``: a CART tree learned by scikit-learn from (cell centre -> action)
   of a state-action map, each cell weighted by its regret max_a Q - min_a Q as VIPER does
   (Bastani et al. 2018, "Verifiable reinforcement learning via policy extraction"). With the
   state-value distortion d(s, a) = V(s) - Q(s, a) of Eq. 3.22 and V = max_a Q this regret is
   max_a d(s, a), so it is read off the distortion table that the VQ maps use.
   The learned tree is reduced as the binary trees of Sec. 3.6.2 are (nodes with one action on
   both branches become leaves, identical sub-trees are shared) and coded with the same
   fields: two ceil(log2(N_node + M))-bit fields per node (i < M an action, i >= M node i - M,
   far side first). A learned split is not fixed by a rule, so each node also stores its axis
   (1 bit) and its threshold as a cell boundary t / n (ceil(log2 n) bits): CART thresholds lie
   midway between cell centres, i.e. on boundaries, so the tree is constant on every cell.
2. ``kmeans_vqmap``: a VQ map whose codebook comes from Euclidean k-means over one-hot action
   vectors (scikit-learn ``KMeans``), in place of the state-value distortion; each cluster's
   centroid is turned back into actions element by element (the members' most frequent action,
   the lowest on ties). Same blocking and same size (Eq. 3.18) as the VQ maps.
3. ``compressed_sizes``: the packed map (2 bits a state, ``samap``) through zlib, lzma and
   zstandard at their strongest settings. No random access: a size floor, not a policy.
"""
from __future__ import annotations

import lzma
import zlib
from dataclasses import dataclass

import numba
import numpy as np

from ..kdtree import dag_leaves
from ..samap import StateActionMap, bits_per_action, index_bits, read_field
from ..vq.blocking import Blocking
from ..vq.vqmap import VQMap

FAR, NEAR = 0, 1          # field order, as in ``tree``: the side x >= t / n (or y) first
AXIS_X, AXIS_Y = 0, 1


# ----------------------------------------------------------------------------- decision tree
def regret_weights(distortion) -> np.ndarray:
    """VIPER's weight max_a Q(s, a) - min_a Q(s, a) of every state from d(s, a) = V - Q (N, M)."""
    d = np.asarray(distortion, dtype=np.float64)
    if d.ndim != 2:
        raise ValueError(f"distortion must be (N, M), got {d.shape}")
    return d.max(axis=1) - d.min(axis=1)


def cell_centres(n: int) -> np.ndarray:
    """(x, y) of the n x n cells in Eq. 2.16 order (i_y n + i_x)."""
    c = (np.arange(n) + 0.5) / n
    xx, yy = np.meshgrid(c, c, indexing="xy")
    return np.stack([xx.ravel(), yy.ravel()], axis=1)


def threshold_bits(n: int) -> int:
    """Bits of a split position t in 1 .. n - 1 (stored as t)."""
    return max(1, int(n - 1).bit_length())


@dataclass
class LearnedTreePolicy:
    """A reduced, coded axis-aligned tree on the n x n grid.

    ``axis[i]``, ``split[i]``: node i sends x (axis 0) or y (axis 1) >= split / n to its far
    field ``fields[i, 0]``, the rest to ``fields[i, 1]``; field values as in ``tree``.
    Lookups read the packed bit string, not these arrays.
    """

    axis: np.ndarray
    split: np.ndarray
    fields: np.ndarray
    n: int
    n_actions: int

    def __post_init__(self):
        self.axis = np.ascontiguousarray(self.axis, dtype=np.int64)
        self.split = np.ascontiguousarray(self.split, dtype=np.int64)
        self.fields = np.ascontiguousarray(self.fields, dtype=np.int64)
        self.n, self.n_actions = int(self.n), int(self.n_actions)
        K = self.fields.shape[0]
        if self.fields.shape != (K, 2) or K < 1 or self.axis.shape != (K,) or self.split.shape != (K,):
            raise ValueError("need axis, split (N_node,) and fields (N_node, 2) with N_node >= 1")
        if np.any((self.axis < 0) | (self.axis > 1)):
            raise ValueError("axis must be 0 (x) or 1 (y)")
        if np.any((self.split < 1) | (self.split >= max(self.n, 2))):
            raise ValueError(f"split must be a cell boundary 1 .. {self.n - 1}")
        if np.any((self.fields < 0) | (self.fields >= K + self.n_actions)):
            raise ValueError(f"fields must be in 0 .. {K + self.n_actions - 1}")
        self._bits = self._encode()
        self._buf = np.packbits(self._bits)

    @property
    def n_nodes(self) -> int:
        return int(self.fields.shape[0])

    @property
    def field_bits(self) -> int:
        return bits_per_action(self.n_nodes + self.n_actions)

    @property
    def record_bits(self) -> int:
        return 1 + threshold_bits(self.n) + 2 * self.field_bits

    @property
    def size_bits(self) -> int:
        """N_node (1 + ceil(log2 n) + 2 ceil(log2(N_node + M))) [bit]."""
        return self.n_nodes * self.record_bits

    @property
    def n_leaves(self) -> int:
        """Leaves of the tree the shared DAG stands for."""
        return dag_leaves(self.fields, self.n_actions)

    def _encode(self) -> np.ndarray:
        K, w, tb = self.n_nodes, self.field_bits, threshold_bits(self.n)
        return np.concatenate([index_bits(self.axis, 1).reshape(K, 1),
                               index_bits(self.split, tb).reshape(K, tb),
                               index_bits(self.fields.ravel(), w).reshape(K, 2 * w)],
                              axis=1).ravel()

    def to_bits(self) -> np.ndarray:
        return self._bits.copy()

    def tobytes(self) -> bytes:
        return self._buf.tobytes()

    def lookup(self, x, y) -> np.ndarray:
        """The action at points (x, y) of the unit square, read off the bit string."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        out = np.empty(x.size, dtype=np.int64)
        _learned_lookup(self._buf, self.n, threshold_bits(self.n), self.field_bits,
                        self.n_actions, np.ascontiguousarray(x.ravel()),
                        np.ascontiguousarray(y.ravel()), out)
        return out.reshape(x.shape)

    def to_policy(self) -> np.ndarray:
        """Action of every cell (read at its centre; exact, splits lie on cell boundaries)."""
        c = cell_centres(self.n)
        return self.lookup(c[:, 0], c[:, 1])


@numba.njit(cache=True)
def _learned_lookup(buf, n, tb, w, M, xs, ys, out):
    rec = 1 + tb + 2 * w
    for k in range(xs.size):
        # compare cell indices, not floats, so a point on a boundary goes where its cell does
        ix = min(max(int(np.floor(xs[k] * n)), 0), n - 1)
        iy = min(max(int(np.floor(ys[k] * n)), 0), n - 1)
        node = 0
        while True:
            pos = node * rec
            axis = read_field(buf, pos, 1)
            split = read_field(buf, pos + 1, tb)
            far = (ix if axis == 0 else iy) >= split
            v = read_field(buf, pos + 1 + tb + (0 if far else 1) * w, w)
            if v < M:
                out[k] = v
                break
            node = v - M


def _reduce_sklearn(tree, n: int, n_actions: int, classes):
    """Reduced (axis, split, fields) of a fitted sklearn tree: same-action nodes become leaves,
    identical sub-trees are shared (hash-consing), nodes renumbered breadth-first."""
    left, right = tree.children_left, tree.children_right
    feature, threshold = tree.feature, tree.threshold
    leaf_action = classes[np.argmax(tree.value[:, 0, :], axis=1)]
    memo: dict = {}                # (axis, split, far, near) -> node id
    nodes: list = []

    def build(i):
        # returns ("leaf", a) or ("node", id); post-order, iterative over an explicit stack
        stack, result = [(i, False)], {}
        while stack:
            j, expanded = stack.pop()
            if left[j] == -1:
                result[j] = ("leaf", int(leaf_action[j]))
                continue
            if not expanded:
                stack += [(j, True), (left[j], False), (right[j], False)]
                continue
            axis = int(feature[j])
            # sklearn: x <= threshold goes left; thresholds lie between centres (t - 0.5)/n
            # and (t + 0.5)/n, so the boundary index is round(threshold * n)
            split = int(round(threshold[j] * n))
            near, far = result.pop(left[j]), result.pop(right[j])
            if near == far and near[0] == "leaf":
                result[j] = near
                continue
            key = (axis, split, far, near)
            if key not in memo:
                memo[key] = len(nodes)
                nodes.append(key)
            result[j] = ("node", memo[key])
        return result[i]

    root = build(0)
    if root[0] == "leaf":
        a = root[1]
        return (np.array([AXIS_X]), np.array([max(1, n // 2)]), np.array([[a, a]]))
    # breadth-first renumbering from the root, so children follow their parents
    order, index, queue = [], {root[1]: 0}, [root[1]]
    while queue:
        k = queue.pop(0)
        order.append(k)
        for child in nodes[k][2:]:
            if child[0] == "node" and child[1] not in index:
                index[child[1]] = len(index)
                queue.append(child[1])
    axis = np.array([nodes[k][0] for k in order])
    split = np.array([nodes[k][1] for k in order])
    fields = np.array([[c[1] if c[0] == "leaf" else n_actions + index[c[1]]
                        for c in nodes[k][2:]] for k in order])
    return axis, split, fields


def decision_tree_policy(policy, n: int, n_actions: int, weights=None, max_leaf_nodes=None,
                         random_state: int = 0) -> LearnedTreePolicy:
    """Fit a CART classifier from cell centres to ``policy`` (Eq. 2.16 order), weighted by
    ``weights`` (e.g. ``regret_weights``), grown best-first to ``max_leaf_nodes`` leaves."""
    from sklearn.tree import DecisionTreeClassifier

    n = int(n)
    policy = np.asarray(policy, dtype=np.int64).ravel()
    if policy.size != n * n:
        raise ValueError(f"policy must hold n*n = {n * n} actions, got {policy.size}")
    X = cell_centres(n)
    w = None if weights is None else np.asarray(weights, dtype=np.float64).ravel()
    if w is not None and (w.size != n * n or np.any(w < 0) or not np.any(w > 0)):
        raise ValueError("weights must be n*n non-negative values, not all zero")
    clf = DecisionTreeClassifier(max_leaf_nodes=max_leaf_nodes, random_state=random_state)
    clf.fit(X, policy, sample_weight=w)
    axis, split, fields = _reduce_sklearn(clf.tree_, n, n_actions, clf.classes_)
    return LearnedTreePolicy(axis, split, fields, n, n_actions)


# ----------------------------------------------------------------------------- k-means VQ
def kmeans_vqmap(policy, blocking: Blocking, n_actions: int, n_codewords: int,
                 random_state: int = 0, n_init: int = 4) -> VQMap:
    """A VQ map from Euclidean k-means over one-hot action vectors (N_nu, N_eps * M)."""
    from sklearn.cluster import KMeans

    policy = np.asarray(policy, dtype=np.int64).ravel()
    vectors = blocking.vectors(policy)                       # (N_nu, N_eps)
    onehot = np.eye(n_actions)[vectors].reshape(blocking.n_vectors, -1)
    distinct = np.unique(vectors, axis=0)
    k = int(n_codewords)
    if not 1 <= k <= blocking.n_vectors:
        raise ValueError(f"n_codewords must be in 1 .. {blocking.n_vectors}, got {n_codewords}")
    if k >= distinct.shape[0]:                               # lossless: every vector its own code
        codebook = distinct
        omega = np.array([np.flatnonzero((distinct == v).all(axis=1))[0] for v in vectors])
        return VQMap(omega, codebook, blocking, n_actions)
    km = KMeans(n_clusters=k, n_init=n_init, random_state=random_state).fit(onehot)
    # the centroid of each final cluster (sklearn's centres are one update behind its labels)
    centres = km.cluster_centers_.copy()
    for c in range(k):
        members = km.labels_ == c
        if members.any():
            centres[c] = onehot[members].mean(axis=0)
    centres = centres.reshape(k, blocking.n_elements, n_actions)
    return VQMap(km.labels_, np.argmax(centres, axis=2), blocking, n_actions)


# ----------------------------------------------------------------------------- compressors
def _zstd(data: bytes) -> bytes:
    import zstandard

    return zstandard.ZstdCompressor(level=22).compress(data)


COMPRESSORS = {
    "zlib": lambda data: zlib.compress(data, 9),
    "lzma": lambda data: lzma.compress(data, preset=9 | lzma.PRESET_EXTREME),
    "zstd": _zstd,
}


def compressed_sizes(policy, n_actions: int, names=tuple(COMPRESSORS)) -> dict:
    """Bits of the packed map (``StateActionMap.tobytes``) after each lossless compressor."""
    data = StateActionMap(np.asarray(policy, dtype=np.int64), n_actions).tobytes()
    unknown = set(names) - set(COMPRESSORS)
    if unknown:
        raise ValueError(f"unknown compressors {sorted(unknown)}; known: {sorted(COMPRESSORS)}")
    return {name: 8 * len(COMPRESSORS[name](data)) for name in names}


def decompress(name: str, blob: bytes) -> bytes:
    if name == "zlib":
        return zlib.decompress(blob)
    if name == "lzma":
        return lzma.decompress(blob)
    if name == "zstd":
        import zstandard

        return zstandard.ZstdDecompressor().decompress(blob)
    raise ValueError(f"unknown compressor {name!r}")
