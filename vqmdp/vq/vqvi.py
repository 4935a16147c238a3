"""Value iteration for VQ maps (Sec. 4.1.2): re-choose the codebook under a fixed clustering.

Element i_eps of codeword i_c stands for the states I = {mu(i_nu, i_eps) : omega(i_nu) = i_c}.
A sweep visits every (i_c, i_eps), picks the action with the largest summed backup over I
(Fig. 4.4 line 7) and writes it into the codebook.

- ``free`` (Fig. 4.4): the states' values are set to their backups under the new action.
  The iteration need not converge, so it is bounded by ``max_sweeps``, and of the distinct
  codebooks it passed through (the given one and the last ``max_evaluations``) the one whose
  map has the largest sum of its own values (policy evaluation) is kept. The sum of V during
  the sweeps is no map's value: from V* it only falls, and would always pick the first sweep.
- ``monotone`` (Fig. 4.5): starts from the VQ map's own values (policy evaluation), and takes
  a new action only if no state of I loses value (beyond MONOTONE_TOLERANCE, rounding);
  values never decrease, so it converges. As Fig. 4.5 reads, a rejected group keeps its
  values too, so V is a lower bound of the map's values.

Backups are exact: CSR rows for a ``SparseMDP``; on a ``SeparableGridMDP``, the y-kernel over
H, the x-convolution of V per action, which each value change updates in place (states are
visited in cluster order, so rows cannot be cached as plain value iteration does).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from .. import dp
from ..mdp import SeparableGridMDP, SparseMDP
from ..mdp.separable import x_convolved
from .vqmap import VQMap

METHODS = ("free", "monotone")


@dataclass
class VQVIResult:
    vqmap: VQMap            # the codebook kept (best value sum for ``free``; the last for ``monotone``)
    V: np.ndarray           # its values (for ``free``, the kept map's own policy values)
    sweeps: int
    residuals: np.ndarray   # largest change of a state's value per sweep
    value_sums: np.ndarray  # sum of V after each sweep
    converged: bool
    kept_sweep: int = 0     # the sweep whose codebook was kept (0: the map as given)


@numba.njit(cache=True)
def _q_sparse(s, a, V, indptr, succ, prob, reward):
    M = reward.shape[1]
    r = s * M + a
    q = reward[s, a]
    for j in range(indptr[r], indptr[r + 1]):
        q += prob[j] * V[succ[j]]
    return q


@numba.njit(cache=True)
def _q_separable(s, a, V, H, nx, ny, kyo, kyw, bptr, bsucc, bprob, reward):
    """Backup of (s, a) from H, the x-convolution of V per action (kept current by _set)."""
    M = reward.shape[1]
    iy, ix = s // nx, s % nx
    q = reward[s, a]
    for jy in range(kyw.shape[1]):
        ty = iy + kyo[a] + jy
        if 0 <= ty < ny:
            q += kyw[a, jy] * H[a, ty, ix]
    r = s * M + a
    for k in range(bptr[r], bptr[r + 1]):
        q += bprob[k] * V[bsucc[k]]
    return q


@numba.njit(cache=True)
def _set(s, v, V, H, separable, nx, kxo, kxw):
    """V[s] = v, and on a separable grid the entries of H that read V[s]."""
    if separable:
        change = v - V[s]
        iy, ix = s // nx, s % nx
        for a in range(kxo.size):
            for jx in range(kxw.shape[1]):
                t = ix - kxo[a] - jx
                if 0 <= t < nx:
                    H[a, iy, t] += kxw[a, jx] * change
    V[s] = v


@numba.njit(cache=True)
def _q(s, a, V, H, separable, sp, sep, reward):
    if separable:
        nx, ny, kxo, kxw, kyo, kyw, bptr, bsucc, bprob = sep
        return _q_separable(s, a, V, H, nx, ny, kyo, kyw, bptr, bsucc, bprob, reward)
    indptr, succ, prob = sp
    return _q_sparse(s, a, V, indptr, succ, prob, reward)


# Fig. 4.5 line 10 compares backups with values; a loss below this is rounding (the sum order
# of a backup differs between MDP kinds), not a loss: the change is accepted, the value kept.
MONOTONE_TOLERANCE = 1e-9


@numba.njit(cache=True)
def _sweep(V, H, codebook, group_ptr, group_states, monotone, separable, sp, sep, reward):
    """One sweep over (i_c, i_eps) in order; returns the largest change of a value.

    Values change in place (Gauss-Seidel, as Fig. 4.4 lines 9-11 read); on a separable grid
    each change is pushed into H, so a backup costs one kernel length, not its square.
    """
    Nc, Ne = codebook.shape
    M = reward.shape[1]
    nx, kxo, kxw = sep[0], sep[2], sep[3]
    delta = 0.0
    for g in range(Nc * Ne):
        lo, hi = group_ptr[g], group_ptr[g + 1]
        if lo == hi:
            continue
        best, arg = -np.inf, 0
        for a in range(M):
            acc = 0.0
            for k in range(lo, hi):
                acc += _q(group_states[k], a, V, H, separable, sp, sep, reward)
            if acc > best:
                best, arg = acc, a
        if monotone:
            ok = True
            for k in range(lo, hi):
                s = group_states[k]
                if _q(s, arg, V, H, separable, sp, sep, reward) < V[s] - MONOTONE_TOLERANCE:
                    ok = False
                    break
            if not ok:
                continue
        codebook[g // Ne, g % Ne] = arg
        for k in range(lo, hi):
            s = group_states[k]
            v = _q(s, arg, V, H, separable, sp, sep, reward)
            if monotone and v < V[s]:
                v = V[s]              # a rounding-level loss accepted above: keep V monotone
            d = abs(v - V[s])
            if d > delta:
                delta = d
            _set(s, v, V, H, separable, nx, kxo, kxw)
    return delta


def element_groups(vqmap: VQMap, terminal) -> tuple[np.ndarray, np.ndarray]:
    """CSR over g = i_c * N_eps + i_eps of the non-final states that element stands for."""
    table = vqmap.blocking.state_table()                       # (N_nu, N_eps)
    groups = (vqmap.omega[:, None] * vqmap.blocking.n_elements
              + np.arange(vqmap.blocking.n_elements)[None, :])  # (N_nu, N_eps)
    keep = ~np.asarray(terminal, bool)[table]
    states, groups = table[keep], groups[keep]
    order = np.argsort(groups, kind="stable")
    counts = np.bincount(groups, minlength=vqmap.n_codewords * vqmap.blocking.n_elements)
    return np.concatenate([[0], np.cumsum(counts)]).astype(np.int64), states[order].astype(np.int64)


# Above this many states the sparse solve (and its reachability check) costs more than sweeps.
DIRECT_EVALUATION_MAX_STATES = 20_000


def _map_values(mdp, policy, V0, theta, sweeps):
    """V of a map: a linear solve on small maps that reach the goal from everywhere; otherwise
    Fig. 4.5 line 2's policy evaluation "for a fixed times" from V0 (values of trapped states
    stay finite but low)."""
    if mdp.n_states <= DIRECT_EVALUATION_MAX_STATES:
        try:
            return dp.policy_evaluation(mdp, policy, method="direct").V.copy()
        except ValueError:
            pass
    return dp.policy_evaluation(mdp, policy, theta=theta, max_sweeps=sweeps, V0=V0).V.copy()


# Candidates are ranked by a linear solve up to this many states (exact, and it marks stranded
# states); above it by sweeps warm-started from the last V, far cheaper than a solve per candidate.
CANDIDATE_DIRECT_MAX_STATES = 2_500
CANDIDATE_SWEEPS = 200


def _score(values):
    """A map's value sum, extended to maps that strand states (value -inf): more states with
    a finite value first, then the sum of the finite values."""
    finite = np.isfinite(values)
    return int(finite.sum()), float(values[finite].sum())


def _best_codebook(mdp, vqmap, candidates, V, theta, evaluation_sweeps, max_evaluations):
    """Of (sweep, codebook) candidates, the one whose map has the best value sum (Fig. 4.4 kept
    bounded). The given map and the last ``max_evaluations`` distinct codebooks are evaluated:
    a run that does not settle passes through many, each a policy evaluation."""
    candidates = sorted(candidates, key=lambda sc: sc[0])
    chosen = candidates[:1] + candidates[1:][-max_evaluations:]
    direct = mdp.n_states <= CANDIDATE_DIRECT_MAX_STATES
    rows = mdp.to_sparse() if direct and isinstance(mdp, SeparableGridMDP) else mdp
    best = None
    for sweep, cb in chosen:
        policy = VQMap(vqmap.omega, cb, vqmap.blocking, vqmap.n_actions).to_policy()
        if direct:
            values = dp.policy_evaluation(rows, policy, method="direct", traps="inf").V
        else:
            # warm-started from the last sweep's V; a few hundred sweeps rank a map that
            # strands agents (its values keep falling) below one that does not
            values = dp.policy_evaluation(mdp, policy, theta=theta, V0=V,
                                          max_sweeps=min(evaluation_sweeps, CANDIDATE_SWEEPS)).V
        score = _score(values)
        if best is None or score >= best[0]:          # ties go to the later sweep
            best = (score, sweep, cb, values)
    return best[1], best[2], best[3]


def vq_value_iteration(mdp, vqmap: VQMap, V0=None, method: str = "monotone",
                       theta: float = 1e-6, max_sweeps: int = 200,
                       evaluation_sweeps: int = 1000, max_evaluations: int = 4,
                       resume: dict | None = None, callback=None) -> VQVIResult:
    """Fig. 4.4 (``free``) or Fig. 4.5 (``monotone``) on ``vqmap``, clustering fixed.

    ``V0`` is where ``free`` starts (the uncompressed map's V*, line 1 of Fig. 4.4); without
    it, and always for ``monotone``, the VQ map's own values are computed first.

    ``callback(sweep, state)`` is called after every sweep; ``state()`` gives the arrays a
    checkpoint needs, and passing them back as ``resume`` continues after that sweep with the
    same numbers as a run never stopped (``experiments.puddle_vqvi`` saves them).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if vqmap.n_states != mdp.n_states or vqmap.n_actions != mdp.n_actions:
        raise ValueError("the VQ map and the MDP differ in states or actions")
    if resume is not None:
        V = np.array(resume["V"], dtype=np.float64, copy=True)
    elif method == "monotone" or V0 is None:
        V = _map_values(mdp, vqmap.to_policy(), V0, theta, evaluation_sweeps)
    else:
        V = np.array(V0, dtype=np.float64, copy=True)
        V[mdp.terminal] = mdp.terminal_value[mdp.terminal]   # final values are fixed (Eq. 2.9)
    group_ptr, group_states = element_groups(vqmap, mdp.terminal)
    codebook = vqmap.codebook.copy()
    if isinstance(mdp, SeparableGridMDP):
        sep = (mdp.shape[1], mdp.shape[0], mdp.kx_offsets, mdp.kx_weights, mdp.ky_offsets,
               mdp.ky_weights, mdp.boundary_indptr, mdp.boundary_succ, mdp.boundary_prob)
        sp = (np.zeros(1, np.int64), np.zeros(1, np.int32), np.zeros(1))
        separable = True
    elif isinstance(mdp, SparseMDP):
        sp = (mdp.indptr, mdp.succ, mdp.prob)
        sep = (1, 1, np.zeros(1, np.int64), np.zeros((1, 1)), np.zeros(1, np.int64),
               np.zeros((1, 1)), np.zeros(1, np.int64), np.zeros(1, np.int32), np.zeros(1))
        separable = False
    else:
        raise TypeError(f"not an MDP: {type(mdp).__name__}")
    residuals, sums = [], []
    # ``free``: the distinct codebooks met, to be compared by their maps' own values at the end
    # (V during the sweeps mixes old and new actions, so its sum is not any map's value)
    seen = {codebook.tobytes(): (0, codebook.copy())}
    converged = False
    if resume is not None:
        codebook = np.array(resume["codebook"], dtype=codebook.dtype, copy=True)
        residuals, sums = [float(r) for r in resume["residuals"]], [float(x) for x in resume["sums"]]
        seen = {cb.tobytes(): (int(sw), cb.copy()) for sw, cb in
                zip(resume["seen_sweeps"], np.asarray(resume["seen_codebooks"], dtype=codebook.dtype))}
        converged = bool(residuals) and residuals[-1] < theta

    def state():
        return {"V": V, "codebook": codebook, "residuals": np.array(residuals, dtype=np.float64),
                "sums": np.array(sums, dtype=np.float64),
                "seen_sweeps": np.array([sw for sw, _ in seen.values()], dtype=np.int64),
                "seen_codebooks": np.stack([cb for _, cb in seen.values()])}

    for sweep in range(len(residuals) + 1, max_sweeps + 1):
        if converged:
            break
        # H afresh each sweep, so the incremental updates do not accumulate rounding
        H = x_convolved(mdp, V) if separable else np.zeros((1, 1, 1))
        delta = _sweep(V, H, codebook, group_ptr, group_states, method == "monotone", separable,
                       sp, sep, mdp.reward)
        residuals.append(delta)
        sums.append(float(V.sum()))
        if method == "free":
            seen.pop(codebook.tobytes(), None)        # keep the latest sweep of a repeat
            seen[codebook.tobytes()] = (sweep, codebook.copy())
        converged = delta < theta
        if callback is not None:
            callback(sweep, state)
    if method == "monotone":
        kept_sweep, kept_codebook, kept_V = len(residuals), codebook, V
    else:
        kept_sweep, kept_codebook, kept_V = _best_codebook(
            mdp, vqmap, list(seen.values()), V, theta, evaluation_sweeps, max_evaluations)
    kept = VQMap(vqmap.omega, kept_codebook, vqmap.blocking, vqmap.n_actions)
    return VQVIResult(kept, kept_V, len(residuals), np.array(residuals), np.array(sums),
                      converged, kept_sweep)
