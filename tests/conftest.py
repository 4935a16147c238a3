"""Shared fixtures and independent reference implementations for the vqmdp tests.

Everything here is written from the thesis (Ueda, ch. 2 and App. A), not from the library's
code, so that tests compare the library against a second implementation.
"""
from __future__ import annotations

import fcntl
import os
import shutil

import numpy as np
import pytest

from vqmdp import dp
from vqmdp.experiments.warmup import compile_bytecode
from vqmdp.mdp.stored import save_mdp
from vqmdp.tasks import puddle

# numba's parallel kernels run on OpenMP threads, which by default spin between parallel
# regions. The suite calls small kernels thousands of times (a sweep each), so on a busy
# machine the waiting thread burned two to three times the CPU of the work itself (and took
# it from the other jobs): test_scoring_sweep's tiny-grid tests took 72 s of CPU spinning,
# 22 s passive, at load 8. Waiting threads sleep instead; the same numbers either way. Set
# before numba starts its thread pool (at the first parallel kernel, not at import), and
# inherited by every Snakemake run and job process a test starts.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
# the package's bytecode written once: this machine sets PYTHONDONTWRITEBYTECODE, so every
# Snakemake run and job a test starts would compile every module again
compile_bytecode()

MAX_WORKERS = 4          # the suite's files are few and uneven: more workers wait on the longest
WORKER_GIB = 4           # a worker's peak (the default suite's largest: 2 GiB), room for -m slow


def pytest_xdist_auto_num_workers(config):
    """``-n auto`` (pyproject addopts): one worker a core this process may run on, at most
    ``MAX_WORKERS`` and one per ``WORKER_GIB`` of memory. Workers share numba's on-disk cache
    as the workflow's parallel jobs do: a kernel's index and data are each written under a
    temporary name and renamed, milliseconds apart, so two workers that compile the same
    kernel at once mostly do the work twice; two signatures of one kernel saved in the same
    milliseconds can be mixed up (index and data are separate files, the race numba#10128
    reports for gufuncs)."""
    cores = len(os.sched_getaffinity(0))
    try:
        memory_gib = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2 ** 30
    except (ValueError, OSError):
        memory_gib = WORKER_GIB * MAX_WORKERS
    return max(1, min(cores, MAX_WORKERS, int(memory_gib // WORKER_GIB)))


# The files that take longest (seconds summed over their tests, warm numba cache, measured on
# 22 Dec 2026 with --durations=0), handed to the workers first: longest first, so that the
# run does not end on one worker finishing a long file while the others wait. Only the
# order changes, not what runs; a file not listed keeps its place after these.
LONGEST_FILES = ("test_workflow_cluster.py", "test_ball_model.py", "test_kill_resume.py",
                 "test_scoring_vq.py", "test_report_browser.py", "test_scoring_sweep.py",
                 "test_resume.py", "test_kill_jobs.py", "test_scoring_kill.py",
                 "test_rerun.py", "test_tasks.py", "test_scoring_vi.py",
                 "test_ball_experiments.py", "test_acrobot_grid.py", "test_resources.py",
                 "test_export_c.py", "test_vq_streaming.py")


def pytest_collection_modifyitems(session, config, items):
    rank = {name: i for i, name in enumerate(LONGEST_FILES)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))   # stable: file order kept


# ----------------------------------------------------------------------------- shared builds
def built_once(tmp_path_factory, name, build):
    """The folder ``name``, made by ``build(folder)`` once per test run and shared by every
    xdist worker (their base temporary folders are siblings; the first to come builds under a
    lock, the others wait for it). Readers must not write into it: paths in it may be recorded
    in its files (a vi8.json names its store), so it is read where it is, not copied."""
    base = tmp_path_factory.getbasetemp()
    root = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    folder = root / f"shared-{name}"
    with open(root / f"shared-{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (folder / ".complete").exists():
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir()
            build(folder)
            (folder / ".complete").touch()
    return folder


def scoring_coarse_tables(tmp_path_factory):
    """The coarse scoring grid's tables (``experiments.scoring.build_tables`` as config/test.yaml
    builds them: 4,000 robot and 2,000 ball samples, cut-off 0.01, seed 0), with Table 6.13's
    and the state counts' CSVs beside them: 10 s of CPU that five test files share."""
    from vqmdp.experiments import scoring as es

    def build(folder):
        es.build_tables("coarse", folder / "tables.zarr", folder / "table6_13.csv",
                        folder / "states.csv", 4000, 2000, 0.01, 0, 100)
    return built_once(tmp_path_factory, "scoring-coarse-tables", build) / "tables.zarr"


def scoring_coarse_vi8(tmp_path_factory):
    """The coarse grid's 8-D map (``experiments.scoring_vi.value_iterate8`` from
    ``scoring_coarse_tables`` to Delta <= 5 steps, 33 s of CPU): (tables, vi8.json)."""
    from vqmdp.experiments import scoring_vi as vi

    tables = scoring_coarse_tables(tmp_path_factory)

    def build(folder):
        vi.value_iterate8(tables, folder / "store", folder / "vi8.json", {"test": 1},
                          stop_delta_steps=5.0)
    return tables, built_once(tmp_path_factory, "scoring-coarse-vi8", build) / "vi8.json"


# ----------------------------------------------------------------------------- puddle geometry
L1 = (0.45, 0.4, 0.45, 0.8)   # x0, y0, x1, y1 (Sec. 2.3.1)
L2 = (0.1, 0.75, 0.45, 0.75)


def _dist_to_segment(px, py, seg):
    x0, y0, x1, y1 = seg
    px, py = np.asarray(px, float), np.asarray(py, float)
    vx, vy = x1 - x0, y1 - y0
    t = np.clip(((px - x0) * vx + (py - y0) * vy) / (vx * vx + vy * vy), 0.0, 1.0)
    return np.hypot(px - (x0 + t * vx), py - (y0 + t * vy))


def ref_penalty(x, y):
    """400 max{0.1 - l(x), 0} of Eq. 2.14, l = distance to the centre segments L1, L2."""
    d = np.minimum(_dist_to_segment(x, y, L1), _dist_to_segment(x, y, L2))
    return 400.0 * np.maximum(0.1 - d, 0.0)


# ----------------------------------------------------------------------------- wall rule (App. A.2)
def ref_wall_share(n, iy, ix, ty, tx):
    """App. A.2 written out from the thesis.

    Returns a list of (state index, share) for the out-of-world cell (ty, tx) reached from
    (iy, ix) on the n x n grid (axes (y, x), index iy * n + ix). Steps 3-5 are computed as
    overlaps: the states nearest the points of the wall segment [p1, p2] are the wall cells
    whose extent along the wall (the first and last extended to infinity) contains them, so
    A.5 / A.6 give each wall cell n times the length of the segment it is nearest to.
    """
    w = 1.0 / n
    c = np.array([(ix + 0.5) * w, (iy + 0.5) * w])      # (x, y)
    t = np.array([(tx + 0.5) * w, (ty + 0.5) * w])
    assert not (0 <= tx < n and 0 <= ty < n), "target must be out of the world"
    crossings = []
    for k in (0, 1):
        if t[k] > 1.0:
            crossings.append(((1.0 - c[k]) / (t[k] - c[k]), k, 1.0))
        elif t[k] < 0.0:
            crossings.append(((0.0 - c[k]) / (t[k] - c[k]), k, 0.0))
    tau, k, wall = min(crossings)
    p0 = c + tau * (t - c)                                 # step 1: p0 on the wall
    along = 1 - k
    lo, hi = p0[along] - 0.5 * w, p0[along] + 0.5 * w      # step 2: p1, p2
    out = []
    for j in range(n):
        a = -np.inf if j == 0 else j * w
        b = np.inf if j == n - 1 else (j + 1) * w
        length = min(hi, b) - max(lo, a)
        if length > 0:
            fixed = n - 1 if wall == 1.0 else 0
            state = j * n + fixed if k == 0 else fixed * n + j
            out.append((state, n * length))
    return out


def ref_kernels(n, eta=1e-7, renormalise=True, sigma=puddle.SIGMA):
    """Per action: ({dx: px}, {dy: py}) from puddle.axis_kernel, optionally renormalised."""
    out = []
    for a in range(len(puddle.ACTIONS)):
        ux, uy = puddle.CONTROLS[a]
        pair = []
        for shift in (ux, uy):
            off, wts, _ = puddle.axis_kernel(n, shift, sigma, eta)
            if renormalise:
                wts = wts / wts.sum()
            pair.append({off + j: p for j, p in enumerate(wts) if p > 0})
        out.append(tuple(pair))
    return out


def ref_row(n, s, a, kernels):
    """Dense row P(. | s, a) with the wall rule applied by ref_wall_share."""
    iy, ix = divmod(s, n)
    kx, ky = kernels[a]
    row = np.zeros(n * n)
    for dy, py in ky.items():
        for dx, px in kx.items():
            ty, tx = iy + dy, ix + dx
            p = py * px
            if 0 <= ty < n and 0 <= tx < n:
                row[ty * n + tx] += p
            else:
                for cell, share in ref_wall_share(n, iy, ix, ty, tx):
                    row[cell] += share * p
    return row


def dense_row(mdp, s, a):
    """Row (s, a) of a SparseMDP as a dense vector."""
    r = s * mdp.n_actions + a
    lo, hi = mdp.indptr[r], mdp.indptr[r + 1]
    row = np.zeros(mdp.n_states)
    np.add.at(row, mdp.succ[lo:hi], mdp.prob[lo:hi])
    return row


def exact_policy_values(mdp, policy):
    """V^pi by assembling (I - P_pi) from the CSR arrays and a sparse direct solve."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    N, M = mdp.n_states, mdp.n_actions
    free = np.flatnonzero(~mdp.terminal)
    pos = -np.ones(N, dtype=np.int64)
    pos[free] = np.arange(free.size)
    rows, cols, vals = [], [], []
    b = np.empty(free.size)
    for i, s in enumerate(free):
        r = s * M + int(policy[s])
        lo, hi = mdp.indptr[r], mdp.indptr[r + 1]
        rhs = mdp.reward[s, policy[s]]
        for t, p in zip(mdp.succ[lo:hi], mdp.prob[lo:hi]):
            if mdp.terminal[t]:
                rhs += p * mdp.terminal_value[t]
            else:
                rows.append(i)
                cols.append(pos[t])
                vals.append(-p)
        b[i] = rhs
    A = sp.coo_matrix((vals, (rows, cols)), shape=(free.size, free.size)).tocsc()
    A = A + sp.identity(free.size, format="csc")
    V = mdp.terminal_value.astype(float).copy()
    V[free] = spla.spsolve(A, b)
    return V


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="session")
def model10():
    return puddle.build_model(10)


@pytest.fixture(scope="session")
def model20():
    return puddle.build_model(20)


@pytest.fixture(scope="session")
def vi10(model10):
    """Value iteration on the SeparableGridMDP and on its SparseMDP, n = 10."""
    return (dp.value_iteration(model10, theta=1e-10),
            dp.value_iteration(model10.to_sparse(), theta=1e-10))


@pytest.fixture(scope="session")
def vi20(model20):
    return (dp.value_iteration(model20, theta=1e-10),
            dp.value_iteration(model20.to_sparse(), theta=1e-10))


@pytest.fixture(scope="session")
def stores20(tmp_path_factory, model20, vi20):
    """mdp.zarr, vi.zarr and the state-value distortion store (horizontal blocking) of the
    n = 20 map, as the workflow writes them; read-only for the tests that share it."""
    from vqmdp import store
    from vqmdp.experiments import puddle_vq

    res = vi20[0]
    d = tmp_path_factory.mktemp("stores20")
    mdp_path, vi_path, dist_path = d / "mdp.zarr", d / "vi.zarr", d / "distortion.zarr"
    save_mdp(mdp_path, model20)
    store.write_store(vi_path, {"V": res.V, "policy": res.policy.astype(np.uint8),
                                "terminal": model20.terminal}, {"n": 20})
    table = puddle_vq.distortions(mdp_path, vi_path, dist_path, "state_value", 20, 1)
    return {"dir": d, "mdp": mdp_path, "vi": vi_path, "dist": dist_path, "table": table,
            "V": res.V, "policy": res.policy, "model": model20}
