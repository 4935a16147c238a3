"""k-d tree maps: random-access policies that spend nodes where the map is intricate.

A ``KDTreeMap`` cuts the grid of a state-action map (any number of axes, state index in C
order, axis 0 slowest, as ``Blocking`` and ``Grid`` ravel) by axis-aligned cuts on cell
boundaries. It is coded as the project's learned trees are (``baselines.peers``): node records
of fixed width, one after another from the root (node 0):

    [axis: ceil(log2 d) bit][cut t: ceil(log2 max n_k) bit][far field][near field]

A state goes to the far field when its index along ``axis`` is >= t, else to the near one; a
field of ceil(log2(N_node + M)) bits holds an action (value < M) or a node (value - M). So a
lookup reads at most depth records of the bit string, and

    size = N_node (ceil(log2 d) + ceil(log2 max n_k) + 2 ceil(log2(N_node + M))) [bit],

on the puddle world's n x n grid exactly the size of ``peers.LearnedTreePolicy`` (1 axis bit,
ceil(log2 n) cut bits), so the CART peer and this map are sized alike.

Two trees are built into this format:

1. ``grow`` (ours, the adaptive map kind): best-first from the whole grid, the leaf whose best
   single cut lowers the summed state-value distortion d(s, a) = V(s) - Q(s, a) (Eq. 3.22)
   the most is cut, each leaf holding the action of least summed distortion (Eq. 3.26 over
   the leaf's cells). This is the thesis's own measure of what a map loses (Eq. 3.28), the one
   its VQ maps minimise, applied to an adaptive partition: a plain region of the map stays one
   leaf, an intricate one is cut down to single cells. The trees of every size are the
   prefixes of one growth (``GrownKDTree.tree(n_leaves)``).
2. ``cart`` (the peer): scikit-learn's CART fitted to (cell -> action) with VIPER's regret
   weights, as ``peers.decision_tree_policy`` does on the puddle world, on any grid.

Both are reduced before coding as Sec. 3.6.2 reduces its trees: a node whose two sides hold the
same action becomes a leaf, and identical sub-trees are stored once (a DAG).
"""
from __future__ import annotations

import heapq
from dataclasses import dataclass

import numba
import numpy as np

from .samap import bits_per_action, index_bits, read_field

FAR, NEAR = 0, 1


def axis_bits(ndim: int) -> int:
    return bits_per_action(max(int(ndim), 1)) if ndim > 1 else 0


def cut_bits(shape) -> int:
    """Bits of a cut position t in 1 .. n_k - 1 (stored as t), as ``peers.threshold_bits``."""
    return max(1, int(max(shape) - 1).bit_length())


def record_bits(shape, n_nodes: int, n_actions: int) -> int:
    return axis_bits(len(shape)) + cut_bits(shape) + 2 * bits_per_action(n_nodes + n_actions)


@dataclass
class KDTreeMap:
    """A coded k-d tree map over a grid of ``shape``; lookups read the packed bit string."""

    shape: tuple
    n_actions: int
    axis: np.ndarray
    cut: np.ndarray
    fields: np.ndarray

    def __post_init__(self):
        self.shape = tuple(int(s) for s in self.shape)
        self.n_actions = int(self.n_actions)
        self.axis = np.ascontiguousarray(self.axis, dtype=np.int64)
        self.cut = np.ascontiguousarray(self.cut, dtype=np.int64)
        self.fields = np.ascontiguousarray(self.fields, dtype=np.int64)
        K, d = self.fields.shape[0], len(self.shape)
        if self.fields.shape != (K, 2) or K < 1 or self.axis.shape != (K,) or self.cut.shape != (K,):
            raise ValueError("need axis, cut (N_node,) and fields (N_node, 2) with N_node >= 1")
        if np.any((self.axis < 0) | (self.axis >= d)):
            raise ValueError(f"axis must be in 0 .. {d - 1}")
        n_axis = np.array(self.shape)[self.axis]
        if np.any((self.cut < 1) | (self.cut >= np.maximum(n_axis, 2))):
            raise ValueError("a cut must be a cell boundary 1 .. n_k - 1 of its axis")
        if np.any((self.fields < 0) | (self.fields >= K + self.n_actions)):
            raise ValueError(f"fields must be in 0 .. {K + self.n_actions - 1}")
        self._buf = np.packbits(self.to_bits())

    @property
    def n_nodes(self) -> int:
        return int(self.fields.shape[0])

    @property
    def n_states(self) -> int:
        return int(np.prod(self.shape))

    @property
    def axis_bits(self) -> int:
        return axis_bits(len(self.shape))

    @property
    def cut_bits(self) -> int:
        return cut_bits(self.shape)

    @property
    def field_bits(self) -> int:
        return bits_per_action(self.n_nodes + self.n_actions)

    @property
    def record_bits(self) -> int:
        return self.axis_bits + self.cut_bits + 2 * self.field_bits

    @property
    def size_bits(self) -> int:
        return self.n_nodes * self.record_bits

    @property
    def n_leaves(self) -> int:
        """Leaves of the tree the DAG stands for (a shared node counted each time it is used)."""
        return dag_leaves(self.fields, self.n_actions)

    def to_bits(self) -> np.ndarray:
        K, w = self.n_nodes, self.field_bits
        parts = [index_bits(self.cut, self.cut_bits).reshape(K, -1),
                 index_bits(self.fields.ravel(), w).reshape(K, 2 * w)]
        if self.axis_bits:
            parts.insert(0, index_bits(self.axis, self.axis_bits).reshape(K, -1))
        return np.concatenate(parts, axis=1).ravel()

    def tobytes(self) -> bytes:
        return self._buf.tobytes()

    def lookup(self, states) -> np.ndarray:
        """The action of flat state indices, read off the bit string."""
        s = np.asarray(states, dtype=np.int64)
        if s.size and (s.min() < 0 or s.max() >= self.n_states):
            raise ValueError(f"state indices must be in 0 .. {self.n_states - 1}")
        out = np.empty(s.size, dtype=np.int64)
        strides = np.cumprod((self.shape[1:] + (1,))[::-1])[::-1].astype(np.int64)
        _lookup(self._buf, np.array(self.shape, dtype=np.int64), strides, self.axis_bits,
                self.cut_bits, self.field_bits, self.n_actions, s.ravel(), out)
        return out.reshape(s.shape)

    def to_policy(self) -> np.ndarray:
        return self.lookup(np.arange(self.n_states))


def dag_leaves(fields, n_actions: int) -> int:
    """Leaves of the tree a coded DAG stands for: ``fields[i]`` the two children of node i,
    an action below ``n_actions``, else node ``f - n_actions``; a shared node counts each
    time it is used (post-order over the DAG)."""
    M, count = n_actions, {}
    stack = [0]
    while stack:
        i = stack[-1]
        pending = [f - M for f in fields[i] if f >= M and f - M not in count]
        if pending:
            stack += pending
            continue
        stack.pop()
        count[i] = sum(1 if f < M else count[f - M] for f in fields[i])
    return int(count[0])


@numba.njit(cache=True)
def _lookup(buf, shape, strides, ab, tb, w, M, states, out):
    rec = ab + tb + 2 * w
    for k in range(states.size):
        s = states[k]
        node = 0
        while True:
            pos = node * rec
            ax = read_field(buf, pos, ab) if ab else 0
            t = read_field(buf, pos + ab, tb)
            coord = (s // strides[ax]) % shape[ax]
            side = 0 if coord >= t else 1
            v = read_field(buf, pos + ab + tb + side * w, w)
            if v < M:
                out[k] = v
                break
            node = v - M


# ----------------------------------------------------------------------------- reduction
def _code(root, n_actions: int, shape) -> KDTreeMap:
    """Reduce and code a nested tree: leaves ("leaf", a), nodes ("node", axis, cut, far,
    near). Same-action siblings merge, identical sub-trees are shared, nodes numbered
    breadth-first from the root."""
    memo, nodes = {}, []

    def build(t):
        stack, result = [(t, False)], {}
        while stack:
            u, expanded = stack.pop()
            if u[0] == "leaf":
                result[id(u)] = ("leaf", int(u[1]))
                continue
            if not expanded:
                stack += [(u, True), (u[3], False), (u[4], False)]
                continue
            far, near = result.pop(id(u[3])), result.pop(id(u[4]))
            if far == near and far[0] == "leaf":
                result[id(u)] = far
                continue
            key = (int(u[1]), int(u[2]), far, near)
            if key not in memo:
                memo[key] = len(nodes)
                nodes.append(key)
            result[id(u)] = ("node", memo[key])
        return result[id(t)]

    top = build(root)
    if top[0] == "leaf":
        a = top[1]
        ax = int(np.argmax(shape))
        return KDTreeMap(shape, n_actions, [ax], [max(1, shape[ax] // 2)], [[a, a]])
    order, index, queue = [], {top[1]: 0}, [top[1]]
    while queue:
        k = queue.pop(0)
        order.append(k)
        for child in nodes[k][2:]:
            if child[0] == "node" and child[1] not in index:
                index[child[1]] = len(index)
                queue.append(child[1])
    fields = [[c[1] if c[0] == "leaf" else n_actions + index[c[1]] for c in nodes[k][2:]]
              for k in order]
    return KDTreeMap(shape, n_actions, [nodes[k][0] for k in order],
                     [nodes[k][1] for k in order], fields)


# ----------------------------------------------------------------------------- ours
@dataclass
class PrunedKDTree:
    """A full tree (sklearn arrays: ``left``/``right`` children, -1 at a leaf; ``axis``,
    ``cut``; ``cost[j, a]`` the summed distortion of node j's cells under action a) and its
    weakest-link pruning sequence under that distortion: ``pruned[k]`` is the node made a
    leaf at step k, ``leaves_after[k]`` the tree's leaves then (``full_leaves`` before)."""

    shape: tuple
    n_actions: int
    left: np.ndarray
    right: np.ndarray
    axis: np.ndarray
    cut: np.ndarray
    cost: np.ndarray
    state_leaf: np.ndarray          # the full tree's leaf of every state
    pruned: list
    leaves_after: list
    full_leaves: int

    def _steps(self, n_leaves: int) -> int:
        """The fewest prunes that bring the tree to at most ``n_leaves`` leaves."""
        if n_leaves >= self.full_leaves:
            return 0
        for k, n in enumerate(self.leaves_after):
            if n <= n_leaves:
                return k + 1
        return len(self.pruned)

    def _is_leaf(self, n_leaves: int) -> np.ndarray:
        leaf = self.left < 0
        for j in self.pruned[: self._steps(n_leaves)]:
            leaf[j] = True
        return leaf

    def leaf_actions(self) -> np.ndarray:
        """Every node's action as a leaf: least summed distortion (Eq. 3.26), lowest on ties."""
        m = self.cost.min(axis=1, keepdims=True)
        tol = 1e-12 * float(np.abs(self.cost[0]).max() or 1.0)
        return np.argmax(self.cost <= m + tol, axis=1)

    def leaves(self, n_leaves: int) -> tuple[np.ndarray, np.ndarray]:
        """(leaf node of every state, the leaves) of the pruned tree of ``n_leaves``."""
        is_leaf = self._is_leaf(n_leaves)
        rep = np.arange(self.left.size)
        for j in range(self.left.size):     # sklearn numbers parents before children
            if self.left[j] >= 0:
                r = rep[j] if is_leaf[rep[j]] else None
                for c in (self.left[j], self.right[j]):
                    rep[c] = r if r is not None else c
        label = rep[self.state_leaf]
        return label, np.unique(label)

    def tree(self, n_leaves: int, leaf_action=None) -> KDTreeMap:
        is_leaf = self._is_leaf(n_leaves)
        acts = self.leaf_actions() if leaf_action is None else np.asarray(leaf_action)

        def nested(i):
            stack, done = [i], {}
            while stack:
                j = stack[-1]
                if is_leaf[j]:
                    done[j] = ("leaf", int(acts[j]))
                    stack.pop()
                    continue
                kids = [self.right[j], self.left[j]]          # far (>= cut) first
                pending = [k for k in kids if k not in done]
                if pending:
                    stack += pending
                    continue
                stack.pop()
                done[j] = ("node", int(self.axis[j]), int(self.cut[j]), done[kids[0]],
                           done[kids[1]])
            return done[i]

        return _code(nested(0), self.n_actions, self.shape)

    def value_iterated(self, mdp, n_leaves: int, V0=None, max_sweeps: int = 20) -> KDTreeMap:
        """The tree of ``n_leaves`` with its leaves' actions re-chosen by VQ value iteration
        (Fig. 4.5, monotone) on ``mdp``: each leaf a codeword of one element standing for the
        leaf's cells, so a leaf takes a new action only if none of its cells loses value."""
        from .vq.blocking import Blocking
        from .vq.vqmap import VQMap
        from .vq.vqvi import vq_value_iteration

        label, ids = self.leaves(n_leaves)
        acts = self.leaf_actions()
        vq = VQMap(np.searchsorted(ids, label), acts[ids].reshape(-1, 1),
                   Blocking(self.shape, (1,) * len(self.shape)), self.n_actions)
        res = vq_value_iteration(mdp, vq, V0=V0, method="monotone", max_sweeps=max_sweeps)
        acts[ids] = res.vqmap.codebook[:, 0]
        return self.tree(n_leaves, acts)


def _fit_cart(policy, shape, weights, max_leaf_nodes, random_state=0):
    """scikit-learn's CART from cell indices (C order) to ``policy``; (tree_, X, classes)."""
    from sklearn.tree import DecisionTreeClassifier

    policy = np.asarray(policy, dtype=np.int64).ravel()
    X = np.indices(shape).reshape(len(shape), -1).T.astype(np.float64)
    clf = DecisionTreeClassifier(max_leaf_nodes=max_leaf_nodes, random_state=random_state)
    clf.fit(X, policy, sample_weight=weights)
    return clf.tree_, X, clf.classes_


def _cuts(t):
    """Cut positions of sklearn thresholds (midway between cell indices): x <= thr goes left
    (the near side), the first index on the far side is floor(thr) + 1."""
    return np.where(t.children_left >= 0, np.floor(t.threshold).astype(np.int64) + 1, 1)


def grow(distortion, shape, policy=None, weights=None, occupancy=None) -> PrunedKDTree:
    """Ours: the tree of every cut the map needs, pruned for the state-value distortion.

    The cuts: CART grown until every leaf holds one action of the map (VIPER's regret
    weights, ``regret_weights(distortion)``, by default), the structure the peer also finds.
    The leaves: the action of least summed distortion d(s, a) = V(s) - Q(s, a) over the
    leaf's cells (Eq. 3.26). The sizes: minimal cost-complexity (weakest-link) pruning with
    that distortion as the risk -- the sub-tree that loses least value for its leaves, where
    CART's own ``max_leaf_nodes`` keeps the first cuts by weighted Gini impurity instead.

    ``occupancy`` (N,), when given, weights each cell's distortion by how often the task's
    runs visit it (``occupancy``): by the performance-difference lemma the return a policy
    loses is the sum of d(s, pi(s)) over the states its runs visit, so a cell that every run
    crosses counts more than one no run reaches (to first order, the map's own visits)."""
    shape = tuple(int(s) for s in shape)
    d = np.asarray(distortion, dtype=np.float64)
    N, M = d.shape
    if N != int(np.prod(shape)):
        raise ValueError(f"distortion has {N} states, the grid {shape} {int(np.prod(shape))}")
    policy = np.argmin(d, axis=1) if policy is None else np.asarray(policy).ravel()
    w = regret_weights(d) if weights is None else np.asarray(weights, dtype=np.float64)
    if not np.any(w > 0):
        w = np.ones(N)
    if occupancy is not None:
        rho = np.asarray(occupancy, dtype=np.float64).ravel()
        if rho.shape != (N,) or np.any(rho < 0):
            raise ValueError(f"occupancy must be {N} non-negative values")
        d = d * rho[:, None]
    t, X, _ = _fit_cart(policy, shape, w, None)
    left, right = t.children_left.astype(np.int64), t.children_right.astype(np.int64)
    K = left.size
    state_leaf = t.apply(X.astype(np.float32)).astype(np.int64)
    cost = np.zeros((K, M))
    np.add.at(cost, state_leaf, d)
    parent = np.full(K, -1, dtype=np.int64)
    for j in range(K - 1, -1, -1):           # children after parents: sums bottom-up
        if left[j] >= 0:
            parent[left[j]] = parent[right[j]] = j
            cost[j] = cost[left[j]] + cost[right[j]]
    R = cost.min(axis=1)
    sub_R = np.where(left < 0, R, 0.0)
    sub_n = np.where(left < 0, 1, 0).astype(np.int64)
    for j in range(K - 1, -1, -1):
        if left[j] >= 0:
            sub_R[j] = sub_R[left[j]] + sub_R[right[j]]
            sub_n[j] = sub_n[left[j]] + sub_n[right[j]]
    full = int(sub_n[0])
    version = np.zeros(K, dtype=np.int64)
    gone = np.zeros(K, dtype=bool)          # pruned, or below a pruned node
    heap = [((R[j] - sub_R[j]) / (sub_n[j] - 1), j, 0) for j in range(K) if left[j] >= 0]
    heapq.heapify(heap)
    pruned, after, leaves_now = [], [], full
    while heap:
        g, j, v = heapq.heappop(heap)
        if v != version[j] or gone[j]:
            continue
        u, dead = parent[j], False
        while u >= 0:
            if gone[u]:
                dead = True
                break
            u = parent[u]
        if dead:
            continue
        gone[j] = True
        dR, dn = R[j] - sub_R[j], sub_n[j] - 1
        leaves_now -= dn
        pruned.append(int(j))
        after.append(int(leaves_now))
        u = parent[j]
        while u >= 0:
            sub_R[u] += dR
            sub_n[u] -= dn
            version[u] += 1
            heapq.heappush(heap, ((R[u] - sub_R[u]) / (sub_n[u] - 1), int(u), int(version[u])))
            u = parent[u]
    return PrunedKDTree(shape, M, left, right, t.feature.astype(np.int64), _cuts(t), cost,
                        state_leaf, pruned, after, full)


def occupancy(mdp, policy, start=None, tol: float = 1e-9, max_steps: int = 20_000) -> np.ndarray:
    """Expected visits of every state by runs of ``policy`` from ``start`` (default: uniform
    over the non-final states), on the model: rho = start + P_pi^T rho, final states absorb.
    Needs the MDP's rows (a ``SparseMDP``, or ``to_sparse()``)."""
    import scipy.sparse as sp

    S = mdp if hasattr(mdp, "indptr") else mdp.to_sparse()
    N, M = S.n_states, S.n_actions
    policy = np.asarray(policy, dtype=np.int64).ravel()
    rows = np.arange(N) * M + policy
    lens = S.indptr[rows + 1] - S.indptr[rows]
    idx = np.repeat(S.indptr[rows] - np.cumsum(np.r_[0, lens[:-1]]), lens) + np.arange(lens.sum())
    src = np.repeat(np.arange(N), lens)
    live = ~np.asarray(S.terminal, dtype=bool)
    PT = sp.csr_matrix((S.prob[idx] * live[src], (S.succ[idx], src)), shape=(N, N))
    mu = live / max(live.sum(), 1) if start is None else np.asarray(start, dtype=np.float64)
    rho, x = mu.copy(), mu.copy()
    for _ in range(max_steps):
        x = PT @ x
        rho += x
        if x.sum() < tol:
            break
    return rho


# ----------------------------------------------------------------------------- the CART peer
def regret_weights(distortion) -> np.ndarray:
    """VIPER's max_a Q - min_a Q from d = V - Q (as ``peers.regret_weights``)."""
    d = np.asarray(distortion, dtype=np.float64)
    return d.max(axis=1) - d.min(axis=1)


def cart(policy, shape, n_actions: int, weights=None, max_leaf_nodes=None,
         random_state: int = 0) -> KDTreeMap:
    """CART (scikit-learn) from cell indices to ``policy``, VIPER-weighted, on any grid,
    grown best-first to ``max_leaf_nodes`` as ``peers.decision_tree_policy`` does."""
    shape = tuple(int(s) for s in shape)
    t, _, classes = _fit_cart(policy, shape, weights, max_leaf_nodes, random_state)
    act = classes[np.argmax(t.value[:, 0, :], axis=1)]
    cuts = _cuts(t)

    def nested(i):
        stack, done = [i], {}
        while stack:
            j = stack[-1]
            if t.children_left[j] == -1:
                done[j] = ("leaf", int(act[j]))
                stack.pop()
                continue
            kids = [t.children_right[j], t.children_left[j]]
            pending = [c for c in kids if c not in done]
            if pending:
                stack += pending
                continue
            stack.pop()
            done[j] = ("node", int(t.feature[j]), int(cuts[j]), done[kids[0]], done[kids[1]])
        return done[i]

    return _code(nested(0), n_actions, shape)


def from_learned(tree) -> KDTreeMap:
    """A puddle ``peers.LearnedTreePolicy`` (axis 0 = x) on the grid (y, x) of Eq. 2.16:
    the same nodes, fields and size, the axis bit flipped."""
    n = tree.n
    return KDTreeMap((n, n), tree.n_actions, 1 - tree.axis, tree.split, tree.fields)
