"""Binary-tree policies: the tree-structured competitor of VQ maps (thesis Sec. 3.6.2).

A policy over the unit square is a binary tree (Fig. 3.14). Every node halves its area by a
fixed rule, so no split has to be stored; every leaf holds one action. The tree is

1. *grown* from a root node whose two branches cover 0 <= x < 1/2 and 1/2 <= x < 1: the leaf
   whose area carries the largest summed state-value distortion d(s, a) (Eq. 3.22) under its
   own action becomes a node, until the tree has N_node nodes; a leaf whose area is not
   larger than one cell of the value function's grid never splits;
2. *reduced*: a node whose two branches hold the same action becomes a leaf, repeatedly;
   then a node with the same contents as another is dropped and its branch reconnected to
   the other (Fig. 3.15), repeatedly, which turns the tree into a DAG;
3. *coded* as 2 N_node fields of ceil(log2(N_node + M)) bits: a field value i < M is a leaf
   with action a_i, i >= M points to node i - M, whose fields start at bit
   2 (i - M) ceil(log2(N_node + M)). A lookup descends from node 0 reading that bit string.

Readings of the thesis taken here (thesis.txt line numbers):

- Splitting rule (l. 1319-1322): a square area is cut by a line along the y-axis (x is
  halved; the root's branches are x < 1/2 and x >= 1/2, l. 1311), any other area
  perpendicular to its long edges. From the square root this alternates x, y, x, ...: a
  node at depth k (root 0) halves x when k is even and y when k is odd.
- Leaf action: not stated explicitly; each leaf holds the action that minimises the summed
  distortion over its area, the cluster rule of Eq. 3.25 / 3.26 applied to one area.
- "Sum of d(s, a) in the area" (l. 1317): the areas are dyadic and need not line up with the
  cells (400 is no power of two), so d is read as a field that is constant on each cell and
  summed over the area, each cell weighted by the fraction of it inside the area. On a grid
  whose cells an area covers whole, this is the plain sum over those cells. The other
  reading, a cell counts wholly in the area holding its centre, is ``weighting="centre"``.
- Which leaf splits (l. 1317): the leaf with the largest such sum under its own action;
  ties go to the leaf created first (the far half before the near one).
- "Not larger than the size of a discrete state" (l. 1317): a leaf of area 2^-k may split
  only while 2^-k > 1/N, N the number of cells of the value function.
- Growth stops early when no leaf may split; a leaf of zero summed distortion still splits
  when it is the largest (the thesis grows to the chosen N_node), and on a tie a child keeps
  its parent's action, so such splits change nothing and the first cut removes them.
- Node counts (l. 1328): "300 nodes before the cut ..., 276 nodes before the first cut" is
  read as 300 grown, 276 after the first cut (same-action nodes; a binary tree with 276
  nodes has the 277 leaves of Fig. 3.16(a)) and 172 after the second (reconnection).
- The root is never removed: the format needs a node at bit 0, so a policy that collapses
  to one action keeps one node whose two fields hold that action.
- Field order (l. 1345): the first field is the half farther from the origin (x >= mid or
  y >= mid), the second the nearer half. Fields are written MSB first, nodes breadth-first
  from the root (field order), and the bytes are the bit string zero-padded at the end, as
  in ``vqmdp.samap``.
- Memory breakdown, Table 3.2 (l. 1381-1393): "memory for actions" is ceil(log2 M) bits per
  leaf of the tree (2 bits x 277 leaves = 554 of 2,752 bits for N_node = 172); the rest is
  structure. This also reproduces "if the reconnection ... is not applied, the percentage of
  memory for representing tree-structure is roughly doubled" (l. 1401): 4,414 vs 2,198 bits.

The summed distortion of an area is O(M) from 2-D prefix sums of d per action: for a field
that is constant per cell the cumulative sum F(u, v) is exactly bilinear inside each cell,
so any rectangle, whole cells or not, is F(u1, v1) - F(u0, v1) - F(u1, v0) + F(u0, v0).
"""
from __future__ import annotations

from dataclasses import dataclass
from math import isqrt

import numba
import numpy as np
from numba import types
from numba.typed import Dict

from ..samap import (bits_per_action, index_bits, pack_indices, read_field,
                     unpack_indices)

FAR, NEAR = 0, 1          # field order of the coding (l. 1345)
MAX_DEPTH = 62            # areas 2^-k with k <= 62 keep cell coordinates exact in float64
TIE_RTOL = 1e-12          # sums closer than this x max_a sum_s |d(s, a)| count as equal
WEIGHTINGS = ("area", "centre")


# ----------------------------------------------------------------------------- area sums
@dataclass(frozen=True)
class AreaCosts:
    """2-D prefix sums of a distortion table on an n x n grid of the unit square.

    ``prefix[a, j, i]`` is the sum of d(s, a) over the cells (i_y < j, i_x < i), the flat
    state index being s = i_y n + i_x (Eq. 2.16). ``tol`` is the rounding level of a
    difference of prefix sums: sums that close are ties.
    """

    prefix: np.ndarray
    tol: float
    weighting: str = "area"

    @property
    def centre(self) -> bool:
        return self.weighting == "centre"

    @property
    def n(self) -> int:
        return int(self.prefix.shape[1] - 1)

    @property
    def n_actions(self) -> int:
        return int(self.prefix.shape[0])

    def sums(self, x0: float, x1: float, y0: float, y1: float) -> np.ndarray:
        """Summed d(s, a) per action over [x0, x1) x [y0, y1) of the unit square, each
        cell weighted by the fraction of it inside the rectangle (with "centre" weighting:
        the cells whose centre is inside); shape (M,)."""
        for v in (x0, x1, y0, y1):
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"rectangle corner {v} is outside the unit square")
        if x1 < x0 or y1 < y0:
            raise ValueError("need x0 <= x1 and y0 <= y1")
        out = np.empty(self.n_actions)
        n = self.n
        _rect_sums(self.prefix, n, *_snap(x0 * n, x1 * n, y0 * n, y1 * n, self.centre), out)
        return out


def area_costs(d, weighting: str = "area") -> AreaCosts:
    """Prefix tables of the (N, M) distortion table ``d`` (N = n^2 cells, axes (y, x)).

    ``weighting``: "area" (default) weights each cell by the fraction of it inside an area;
    "centre" counts a cell wholly in the area that holds its centre and not otherwise (the
    other reading of "the sum of d(s, a) in the area", l. 1317; an area holding no centre
    then sums to 0 for every action and keeps its parent's action)."""
    if weighting not in WEIGHTINGS:
        raise ValueError(f"weighting must be one of {WEIGHTINGS}, got {weighting!r}")
    d = np.asarray(d, dtype=np.float64)
    if d.ndim != 2 or d.shape[0] < 1 or d.shape[1] < 1:
        raise ValueError(f"d must be an (N, M) table, got shape {d.shape}")
    N, M = d.shape
    n = isqrt(N)
    if n * n != N:
        raise ValueError(f"d must cover an n x n grid, got N = {N} states")
    if not np.all(np.isfinite(d)):
        raise ValueError("d must be finite")
    prefix = np.zeros((M, n + 1, n + 1))
    prefix[:, 1:, 1:] = d.reshape(n, n, M).transpose(2, 0, 1).cumsum(axis=1).cumsum(axis=2)
    tol = TIE_RTOL * float(np.abs(d).sum(axis=0).max())
    return AreaCosts(np.ascontiguousarray(prefix), tol, weighting)


@numba.njit(cache=True, inline="always")
def _snap(u0, u1, v0, v1, centre):
    """With centre weighting, [u0, u1) holds the cells i with u0 <= i + 1/2 < u1."""
    if centre:
        return (float(np.ceil(u0 - 0.5)), float(np.ceil(u1 - 0.5)),
                float(np.ceil(v0 - 0.5)), float(np.ceil(v1 - 0.5)))
    return u0, u1, v0, v1


@numba.njit(cache=True, inline="always")
def _corner(P, a, u, v):
    """F(u, v) in cell units: bilinear in the cell, exact at integer points."""
    i = int(u)
    j = int(v)
    fu = u - i
    fv = v - j
    p00 = P[a, j, i]
    if fu == 0.0 and fv == 0.0:
        return p00
    if fv == 0.0:
        return p00 + fu * (P[a, j, i + 1] - p00)
    if fu == 0.0:
        return p00 + fv * (P[a, j + 1, i] - p00)
    p01 = P[a, j, i + 1]
    p10 = P[a, j + 1, i]
    p11 = P[a, j + 1, i + 1]
    return p00 + fu * (p01 - p00) + fv * (p10 - p00) + fu * fv * (p11 - p10 - p01 + p00)


@numba.njit(cache=True)
def _rect_sums(P, n, u0, u1, v0, v1, out):
    for a in range(P.shape[0]):
        out[a] = ((_corner(P, a, u1, v1) - _corner(P, a, u0, v1))
                  - (_corner(P, a, u1, v0) - _corner(P, a, u0, v0)))


# ----------------------------------------------------------------------------- growth
@numba.njit(cache=True, inline="always")
def _child_area(depth, px, py, side):
    """Area of branch ``side`` of a node: x halves at even depth (square), y at odd."""
    far = 1 if side == FAR else 0
    if depth % 2 == 0:
        return depth + 1, 2 * px + far, py
    return depth + 1, px, 2 * py + far


@numba.njit(cache=True, inline="always")
def _area_sums(P, n, depth, px, py, centre, out):
    kx = (depth + 1) // 2
    ky = depth // 2
    sx = n / float(1 << kx)        # cells per area width (exact: power-of-two divisor)
    sy = n / float(1 << ky)
    u0, u1, v0, v1 = _snap(px * sx, (px + 1) * sx, py * sy, (py + 1) * sy, centre)
    _rect_sums(P, n, u0, u1, v0, v1, out)


@numba.njit(cache=True, inline="always")
def _before(c1, i1, c2, i2):
    return c1 > c2 or (c1 == c2 and i1 < i2)


@numba.njit(cache=True)
def _heap_push(hc, hi, size, c, i):
    pos = size
    hc[pos] = c
    hi[pos] = i
    while pos > 0:
        up = (pos - 1) // 2
        if not _before(hc[pos], hi[pos], hc[up], hi[up]):
            break
        hc[pos], hc[up] = hc[up], hc[pos]
        hi[pos], hi[up] = hi[up], hi[pos]
        pos = up
    return size + 1


@numba.njit(cache=True)
def _heap_pop(hc, hi, size):
    top = hi[0]
    size -= 1
    hc[0] = hc[size]
    hi[0] = hi[size]
    pos = 0
    while True:
        lft = 2 * pos + 1
        if lft >= size:
            break
        best = lft
        if lft + 1 < size and _before(hc[lft + 1], hi[lft + 1], hc[lft], hi[lft]):
            best = lft + 1
        if not _before(hc[best], hi[best], hc[pos], hi[pos]):
            break
        hc[pos], hc[best] = hc[best], hc[pos]
        hi[pos], hi[best] = hi[best], hi[pos]
        pos = best
    return top, size


@numba.njit(cache=True)
def _open_node(P, n, tol, centre, k, parent_action, depth, px, py, actions, costs, child,
               sums, hc, hi, hn):
    """Give node k its two leaves (Eq. 3.26 per area) and queue those that may split."""
    M = P.shape[0]
    for side in range(2):
        cd, cx, cy = _child_area(depth[k], px[k], py[k], side)
        _area_sums(P, n, cd, cx, cy, centre, sums)
        m = sums[0]
        for a in range(1, M):
            m = min(m, sums[a])
        if parent_action >= 0 and sums[parent_action] <= m + tol:
            best = parent_action           # a split that cannot lower the cost keeps the action
        else:
            best = 0
            while sums[best] > m + tol:
                best += 1
        c = sums[best]
        if abs(c) <= tol:
            c = 0.0
        actions[k, side] = best
        costs[k, side] = c
        child[k, side] = -1
        # Split only areas larger than one cell: 2^-depth > 1/n^2 (l. 1317).
        if cd < MAX_DEPTH and (1 << cd) < n * n:
            hn = _heap_push(hc, hi, hn, c, 2 * k + side)
    return hn


@numba.njit(cache=True)
def _grow(P, n, max_nodes, tol, centre, depth, px, py, actions, costs, child):
    M = P.shape[0]
    hc = np.empty(2 * max_nodes + 2)
    hi = np.empty(2 * max_nodes + 2, dtype=np.int64)
    sums = np.empty(M)
    depth[0] = 0
    px[0] = 0
    py[0] = 0
    hn = _open_node(P, n, tol, centre, 0, -1, depth, px, py, actions, costs, child, sums, hc, hi, 0)
    count = 1
    while count < max_nodes and hn > 0:
        b, hn = _heap_pop(hc, hi, hn)
        p = b // 2
        s = b % 2
        k = count
        depth[k], px[k], py[k] = _child_area(depth[p], px[p], py[p], s)
        child[p, s] = k
        hn = _open_node(P, n, tol, centre, k, actions[p, s], depth, px, py, actions, costs, child,
                        sums, hc, hi, hn)
        count += 1
    return count


def max_tree_nodes(n: int) -> int:
    """Nodes of the full tree on an n x n value function: every area larger than a cell."""
    k = 0
    while k < MAX_DEPTH and (1 << k) < n * n:
        k += 1
    return (1 << k) - 1          # depths 0..k-1 split, 2^k - 1 nodes


@dataclass
class GrownTree:
    """A tree grown to ``n_nodes`` nodes, nodes in the order they were added (root 0).

    Node i covers the area of depth ``depth[i]`` at position (``px[i]``, ``py[i]``):
    [px 2^-kx, (px + 1) 2^-kx) x [py 2^-ky, (py + 1) 2^-ky), kx = ceil(k/2), ky = floor(k/2).
    ``actions[i, s]`` and ``costs[i, s]`` are the action and summed distortion of branch s
    (FAR, NEAR) as a leaf; ``child[i, s]`` the node it became, or -1. Since the tree only
    ever grows, its first k nodes are the tree grown to k nodes (``fields(k)``).
    """

    depth: np.ndarray
    px: np.ndarray
    py: np.ndarray
    actions: np.ndarray
    costs: np.ndarray
    child: np.ndarray
    n: int
    n_actions: int
    n_requested: int

    @property
    def n_nodes(self) -> int:
        return int(self.depth.size)

    def _check(self, k):
        k = self.n_nodes if k is None else int(k)
        if not 1 <= k <= self.n_nodes:
            raise ValueError(f"k must lie in 1..{self.n_nodes}, got {k}")
        return k

    def fields(self, k: int | None = None) -> np.ndarray:
        """The coding fields (k, 2) of the tree of the first k nodes, before reduction."""
        k = self._check(k)
        ch = self.child[:k]
        f = self.actions[:k].copy()
        node = (ch >= 0) & (ch < k)
        f[node] = self.n_actions + ch[node]
        return f

    def distortion(self, k: int | None = None) -> float:
        """Summed distortion of the leaves of the first-k-node tree (Eq. 3.27 over areas)."""
        k = self._check(k)
        ch = self.child[:k]
        return float(self.costs[:k][(ch < 0) | (ch >= k)].sum())


def grow(d, n_nodes: int, weighting: str = "area") -> GrownTree:
    """Grow a tree of up to ``n_nodes`` nodes from a distortion table (N, M) or its
    ``AreaCosts`` (then ``weighting`` is theirs); fewer when every leaf is down to one cell
    (see ``max_tree_nodes``)."""
    costs = d if isinstance(d, AreaCosts) else area_costs(d, weighting)
    if int(n_nodes) != n_nodes or n_nodes < 1:
        raise ValueError(f"n_nodes must be a positive integer, got {n_nodes!r}")
    n, M = costs.n, costs.n_actions
    cap = min(int(n_nodes), max(1, max_tree_nodes(n)))
    depth = np.empty(cap, dtype=np.int64)
    px = np.empty(cap, dtype=np.int64)
    py = np.empty(cap, dtype=np.int64)
    actions = np.empty((cap, 2), dtype=np.int64)
    cst = np.empty((cap, 2))
    child = np.empty((cap, 2), dtype=np.int64)
    k = _grow(costs.prefix, n, cap, costs.tol, costs.centre, depth, px, py, actions, cst, child)
    return GrownTree(depth[:k], px[:k], py[:k], actions[:k], cst[:k], child[:k], n, M,
                     int(n_nodes))


# ----------------------------------------------------------------------------- DAG kernels
@numba.njit(cache=True)
def _postorder(fields, M):
    """Nodes reachable from node 0, children before parents; raises on a cycle."""
    K = fields.shape[0]
    color = np.zeros(K, dtype=np.int8)
    stack = np.empty(K, dtype=np.int64)
    side = np.empty(K, dtype=np.int64)
    order = np.empty(K, dtype=np.int64)
    cnt = 0
    sp = 1
    stack[0] = 0
    side[0] = 0
    color[0] = 1
    while sp > 0:
        i = stack[sp - 1]
        s = side[sp - 1]
        if s < 2:
            side[sp - 1] = s + 1
            v = fields[i, s]
            if v >= M:
                c = v - M
                if color[c] == 1:
                    raise ValueError("the tree has a cycle")
                if color[c] == 0:
                    color[c] = 1
                    stack[sp] = c
                    side[sp] = 0
                    sp += 1
        else:
            color[i] = 2
            order[cnt] = i
            cnt += 1
            sp -= 1
    return order[:cnt]


@numba.njit(cache=True)
def _reduce_pass(fields, M, merge, reconnect):
    """One bottom-up pass of the node reductions of Sec. 3.6.2 (l. 1326).

    merge: a node whose branches are leaves of one action becomes that leaf (not the root);
    reconnect: a node with the same two fields as a node already kept is replaced by it
    (Fig. 3.15). Bottom-up, both act on the already reduced children, so cascades finish in
    one pass. Returns the kept nodes' fields (new ids in post-order) and the root's id.
    """
    K = fields.shape[0]
    W = K + M
    order = _postorder(fields, M)
    newval = np.full(K, -1, dtype=np.int64)
    out = np.empty((K, 2), dtype=np.int64)
    table = Dict.empty(key_type=types.int64, value_type=types.int64)
    count = 0
    for i in order:
        f0 = fields[i, 0]
        f1 = fields[i, 1]
        if f0 >= M:
            f0 = newval[f0 - M]
        if f1 >= M:
            f1 = newval[f1 - M]
        if merge and i != 0 and f0 < M and f0 == f1:
            newval[i] = f0
            continue
        key = f0 * W + f1
        if reconnect and key in table:
            newval[i] = table[key]
            continue
        out[count, 0] = f0
        out[count, 1] = f1
        newval[i] = M + count
        if reconnect:
            table[key] = M + count
        count += 1
    return out[:count], newval[0] - M


@numba.njit(cache=True)
def _bfs_renumber(fields, root, M):
    """Number nodes breadth-first from ``root`` (field order) so the root is node 0."""
    K = fields.shape[0]
    new = np.full(K, -1, dtype=np.int64)
    queue = np.empty(K, dtype=np.int64)
    queue[0] = root
    new[root] = 0
    head = 0
    tail = 1
    while head < tail:
        i = queue[head]
        head += 1
        for s in range(2):
            v = fields[i, s]
            if v >= M and new[v - M] < 0:
                new[v - M] = tail
                queue[tail] = v - M
                tail += 1
    out = np.empty((tail, 2), dtype=np.int64)
    for t in range(tail):
        i = queue[t]
        for s in range(2):
            v = fields[i, s]
            out[t, s] = v if v < M else M + new[v - M]
    return out


@numba.njit(cache=True)
def _stats(fields, M):
    """(leaves of the expanded tree, deepest leaf's depth, leaf fields, reachable nodes)."""
    order = _postorder(fields, M)
    K = fields.shape[0]
    leaves = np.zeros(K, dtype=np.int64)
    height = np.zeros(K, dtype=np.int64)
    leaf_fields = 0
    for i in order:
        for s in range(2):
            v = fields[i, s]
            if v < M:
                leaves[i] += 1
                height[i] = max(height[i], 1)
                leaf_fields += 1
            else:
                leaves[i] += leaves[v - M]
                height[i] = max(height[i], 1 + height[v - M])
    return leaves[0], height[0], leaf_fields, order.size


@numba.njit(cache=True)
def _leaf_areas(fields, M, n_leaves, height, x0, x1, y0, y1, act):
    """Every leaf of the expanded tree: its rectangle and action, in depth-first order."""
    cap = 2 * height + 2
    sn = np.empty(cap, dtype=np.int64)
    sd = np.empty(cap, dtype=np.int64)
    sx = np.empty(cap, dtype=np.int64)
    sy = np.empty(cap, dtype=np.int64)
    sp = 1
    sn[0] = 0
    sd[0] = 0
    sx[0] = 0
    sy[0] = 0
    k = 0
    while sp > 0:
        sp -= 1
        i, dp, ax, ay = sn[sp], sd[sp], sx[sp], sy[sp]
        for s in range(2):
            cd, cx, cy = _child_area(dp, ax, ay, s)
            v = fields[i, s]
            if v < M:
                wx = 1.0 / float(1 << ((cd + 1) // 2))
                wy = 1.0 / float(1 << (cd // 2))
                x0[k] = cx * wx
                x1[k] = (cx + 1) * wx
                y0[k] = cy * wy
                y1[k] = (cy + 1) * wy
                act[k] = v
                k += 1
            else:
                sn[sp], sd[sp], sx[sp], sy[sp] = v - M, cd, cx, cy
                sp += 1
    return k


# ----------------------------------------------------------------------------- lookup
@numba.njit(cache=True)
def _lookup(buf, w, M, xs, ys, out):
    """Descend from node 0 reading fields off the bit string (l. 1346-1350)."""
    for k in range(xs.size):
        x = min(max(xs[k], 0.0), 1.0)
        y = min(max(ys[k], 0.0), 1.0)
        node = 0
        depth = 0
        while True:
            # Scale the coordinate being halved by 2: exact in binary floating point.
            if depth % 2 == 0:
                x = 2.0 * x
                far = x >= 1.0
                if far:
                    x -= 1.0
            else:
                y = 2.0 * y
                far = y >= 1.0
                if far:
                    y -= 1.0
            v = read_field(buf, (2 * node + (0 if far else 1)) * w, w)
            if v < M:
                out[k] = v
                break
            node = v - M
            depth += 1


def field_bits(n_nodes: int, n_actions: int) -> int:
    """ceil(log2(N_node + M)) (l. 1344)."""
    return bits_per_action(int(n_nodes) + int(n_actions))


def coding_bits(n_nodes: int, n_actions: int) -> int:
    """2 N_node ceil(log2(N_node + M)) (l. 1346)."""
    return 2 * int(n_nodes) * field_bits(n_nodes, n_actions)


@dataclass
class BinaryTreePolicy:
    """A coded binary-tree policy: ``fields`` (N_node, 2) in the thesis's format.

    fields[i, 0] is the far half of node i's area, fields[i, 1] the near half; a value
    v < M is a leaf with action v, v >= M points to node v - M. Node 0 is the root. Every
    lookup reads the packed bit string (``tobytes``), not ``fields``.
    """

    fields: np.ndarray
    n_actions: int

    def __post_init__(self):
        self.fields = np.ascontiguousarray(self.fields, dtype=np.int64)
        self.n_actions = int(self.n_actions)
        if self.n_actions < 1:
            raise ValueError(f"n_actions must be positive, got {self.n_actions}")
        if self.fields.ndim != 2 or self.fields.shape[1] != 2 or self.fields.shape[0] < 1:
            raise ValueError(f"fields must be (N_node >= 1, 2), got {self.fields.shape}")
        top = self.n_nodes + self.n_actions
        bad = np.argwhere((self.fields < 0) | (self.fields >= top))
        if bad.size:
            i, s = map(int, bad[0])
            raise ValueError(f"fields[{i}, {s}] = {self.fields[i, s]} is not in 0..{top - 1}")
        leaves, height, leaf_fields, reached = _stats(self.fields, self.n_actions)
        if reached != self.n_nodes:
            raise ValueError(f"only {reached} of {self.n_nodes} nodes are reachable from node 0")
        self._n_leaves, self._height, self._leaf_fields = int(leaves), int(height), int(leaf_fields)
        self._bytes = pack_indices(self.fields.ravel(), self.field_bits)
        self._buf = np.frombuffer(self._bytes, dtype=np.uint8)

    # -- sizes
    @property
    def n_nodes(self) -> int:
        return int(self.fields.shape[0])

    @property
    def field_bits(self) -> int:
        return field_bits(self.n_nodes, self.n_actions)

    @property
    def size_bits(self) -> int:
        """2 N_node ceil(log2(N_node + M)) [bit] (l. 1346)."""
        return coding_bits(self.n_nodes, self.n_actions)

    @property
    def n_leaves(self) -> int:
        """Leaves of the tree the DAG stands for: its number of discrete states (Fig. 3.18(b))."""
        return self._n_leaves

    @property
    def leaf_fields(self) -> int:
        """Fields of the coding that hold an action (the rest are pointers)."""
        return self._leaf_fields

    @property
    def max_depth(self) -> int:
        """Depth of the deepest leaf (the root's branches are at depth 1)."""
        return self._height

    @property
    def exact_resolution(self) -> int:
        """The n of the n x n grid whose every cell lies inside one leaf: 2^ceil(depth/2).

        ``to_policy`` on it is the tree's policy exactly, wherever in a cell one looks."""
        return 1 << ((self._height + 1) // 2)

    # -- coding
    def to_bits(self) -> np.ndarray:
        """The bit string itself (uint8 0/1, ``size_bits`` long)."""
        return index_bits(self.fields.ravel(), self.field_bits)

    def tobytes(self) -> bytes:
        return self._bytes

    @classmethod
    def frombytes(cls, data: bytes, n_nodes: int, n_actions: int) -> "BinaryTreePolicy":
        f = unpack_indices(data, 2 * int(n_nodes), field_bits(n_nodes, n_actions))
        return cls(f.reshape(int(n_nodes), 2), n_actions)

    # -- lookup
    def lookup(self, x, y) -> np.ndarray:
        """The action at continuous points (x, y) of the unit square (clipped into it)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=np.float64),
                                   np.asarray(y, dtype=np.float64))
        shape = x.shape
        xs, ys = np.ascontiguousarray(x.ravel()), np.ascontiguousarray(y.ravel())
        if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(ys))):
            raise ValueError("lookup points must be finite")
        out = np.empty(xs.size, dtype=np.int64)
        _lookup(self._buf, self.field_bits, self.n_actions, xs, ys, out)
        return out.reshape(shape)

    def to_policy(self, n: int) -> np.ndarray:
        """Action of each cell of the n x n grid (flat i_y n + i_x), read at the cell centre.

        A leaf smaller than a cell is seen only if it holds the centre; use
        ``exact_resolution`` (or any multiple of it) for the tree's policy without loss."""
        n = int(n)
        if n < 1:
            raise ValueError(f"n must be positive, got {n}")
        c = (np.arange(n) + 0.5) / n
        return self.lookup(c[None, :], c[:, None]).ravel()

    def leaf_areas(self) -> dict:
        """Rectangles of all leaves (x0, x1, y0, y1, action), e.g. to draw Fig. 3.16."""
        L = self._n_leaves
        x0, x1, y0, y1 = (np.empty(L) for _ in range(4))
        act = np.empty(L, dtype=np.int64)
        _leaf_areas(self.fields, self.n_actions, L, self._height, x0, x1, y0, y1, act)
        return {"x0": x0, "x1": x1, "y0": y0, "y1": y1, "action": act}

    def memory(self) -> "TreeMemory":
        return memory_breakdown(self)


# ----------------------------------------------------------------------------- reduction
@dataclass
class Reduction:
    """A reduced tree and the node counts after each stage (l. 1326-1328)."""

    tree: BinaryTreePolicy
    n_before: int
    n_after_merge: int       # after the first cut (same-action nodes)
    n_after_reconnect: int   # after the second (identical sub-trees shared, Fig. 3.15)


def _pass(fields, M, merge, reconnect):
    out, root = _reduce_pass(np.ascontiguousarray(fields, dtype=np.int64), M, merge, reconnect)
    return _bfs_renumber(out, root, M)


def reduce_tree(fields, n_actions: int, reconnect: bool = True) -> Reduction:
    """The node cuts of Sec. 3.6.2: the first (same-action nodes) until a pass changes
    nothing, then both together until a pass changes nothing; ``reconnect=False`` stops
    after the first. Each pass works bottom-up, so one pass already reaches the fixpoint."""
    M = int(n_actions)
    f = BinaryTreePolicy(fields, M).fields            # validates
    n0 = f.shape[0]
    f = _fixpoint(f, M, True, False)
    n1 = f.shape[0]
    if reconnect:
        f = _fixpoint(f, M, True, True)
    return Reduction(BinaryTreePolicy(f, M), n0, n1, f.shape[0])


def _fixpoint(f, M, merge, reconnect):
    while True:
        g = _pass(f, M, merge, reconnect)
        if g.shape == f.shape and np.array_equal(g, f):
            return g
        f = g


# ----------------------------------------------------------------------------- memory
@dataclass(frozen=True)
class TreeMemory:
    """Table 3.2's breakdown: ceil(log2 M) bits per leaf for actions, the rest structure.

    ``leaf_fields`` / ``pointer_fields`` are the coding's own split of its 2 N_node fields
    (None when only counts were given)."""

    n_nodes: int
    n_leaves: int
    n_actions: int
    field_bits: int
    size_bits: int
    action_bits: int
    structure_bits: int
    leaf_fields: int | None = None
    pointer_fields: int | None = None

    @property
    def action_percent(self) -> float:
        return 100.0 * self.action_bits / self.size_bits if self.size_bits else 0.0

    def as_row(self) -> dict:
        return {"structure": "binary-tree", "n_nodes": self.n_nodes, "n_leaves": self.n_leaves,
                "size_bits": self.size_bits, "action_bits": self.action_bits,
                "action_percent": round(self.action_percent, 1),
                "structure_bits": self.structure_bits}


def thesis_memory(n_nodes: int, n_leaves: int, n_actions: int) -> TreeMemory:
    """Table 3.2 arithmetic from the counts alone."""
    size = coding_bits(n_nodes, n_actions)
    actions = int(n_leaves) * bits_per_action(n_actions)
    return TreeMemory(int(n_nodes), int(n_leaves), int(n_actions), field_bits(n_nodes, n_actions),
                      size, actions, size - actions)


def memory_breakdown(tree: BinaryTreePolicy) -> TreeMemory:
    """Table 3.2 for a coded tree, with the coding's leaf / pointer fields."""
    m = thesis_memory(tree.n_nodes, tree.n_leaves, tree.n_actions)
    return TreeMemory(m.n_nodes, m.n_leaves, m.n_actions, m.field_bits, m.size_bits,
                      m.action_bits, m.structure_bits, tree.leaf_fields,
                      2 * tree.n_nodes - tree.leaf_fields)


# ----------------------------------------------------------------------------- pipeline
@dataclass
class TreeResult:
    """One binary-tree policy of Fig. 3.17: grown to ``n_nodes_requested``, then reduced."""

    tree: BinaryTreePolicy
    n_nodes_requested: int
    n_nodes_grown: int       # < requested when every leaf reached one cell first
    n_nodes_merged: int      # after the first cut; n_leaves - 1
    n_nodes: int             # after reconnection: the N_node of the coding
    n_leaves: int
    distortion: float        # summed d over the leaves' areas; the cuts leave it unchanged
    n: int                   # cells per axis of the value function the distortion came from

    def as_row(self) -> dict:
        return {"N": self.n * self.n, "n_nodes_requested": self.n_nodes_requested,
                "n_nodes_grown": self.n_nodes_grown, "n_nodes_merged": self.n_nodes_merged,
                "n_nodes": self.n_nodes, "n_leaves": self.n_leaves,
                "size_bits": self.tree.size_bits, "distortion": self.distortion}


def tree_from_growth(grown: GrownTree, n_nodes: int, reconnect: bool = True) -> TreeResult:
    """The reduced tree of the first ``n_nodes`` grown nodes (all of them if fewer)."""
    k = min(int(n_nodes), grown.n_nodes)
    red = reduce_tree(grown.fields(k), grown.n_actions, reconnect=reconnect)
    return TreeResult(red.tree, int(n_nodes), k, red.n_after_merge, red.tree.n_nodes,
                      red.tree.n_leaves, grown.distortion(k), grown.n)


def build_tree(d, n_nodes: int, reconnect: bool = True, weighting: str = "area") -> TreeResult:
    """Grow to ``n_nodes`` (N_node before reduction) and reduce (Sec. 3.6.2)."""
    return tree_from_growth(grow(d, n_nodes, weighting), n_nodes, reconnect)


def build_trees(d, node_counts, reconnect: bool = True,
                weighting: str = "area") -> list[TreeResult]:
    """One tree per N_node of ``node_counts``, from a single growth to the largest."""
    counts = [int(c) for c in node_counts]
    if not counts:
        return []
    grown = grow(d, max(counts), weighting)
    return [tree_from_growth(grown, c, reconnect) for c in counts]


def thesis_node_counts(upper: int, lower: int = 1) -> list[int]:
    """N_node = n 10^m (n = 1..9, m = 0, 1, ...) between ``lower`` and ``upper`` (l. 1356)."""
    out, scale = [], 1
    while scale <= upper:
        out += [k * scale for k in range(1, 10) if lower <= k * scale <= upper]
        scale *= 10
    return out
