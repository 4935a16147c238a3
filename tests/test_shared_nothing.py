"""What a job may rely on when it runs on another machine than its neighbours (README "Running
on a cluster"): it touches only the paths its rule declares (the audit of vqmdp.jobs, which
tests/test_workflow_cluster.py runs on every job of its runs; the library names no results/
path of its own), and numba's on-disk cache stays whole when two processes compile the same
kernel into one cache folder at once."""
from __future__ import annotations

import ast
import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_library_names_no_results_path():
    """Library code gets every path from its caller (a workflow script passes snakemake.input
    and .output), so no module may build one under results/ itself; the command line's help
    texts may name examples."""
    found = []
    for module in sorted((ROOT / "vqmdp").rglob("*.py")):
        tree = ast.parse(module.read_text())
        helps = {id(kw.value) for node in ast.walk(tree) if isinstance(node, ast.Call)
                 for kw in node.keywords if kw.arg == "help"}
        for node in ast.walk(tree):
            if (isinstance(node, ast.Constant) and isinstance(node.value, str)
                    and "results/" in node.value and id(node) not in helps
                    and not (isinstance(node, ast.Constant) and _is_docstring(tree, node))):
                found.append(f"{module.relative_to(ROOT)}:{node.lineno}: {node.value[:60]!r}")
    assert not found, "\n".join(found)


def _is_docstring(tree, const):
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and body[0].value is const:
                return True
    return False


AUDITED_JOB = textwrap.dedent("""
    import os, sys
    from types import SimpleNamespace
    from vqmdp.jobs import audit_paths
    os.makedirs("results/in", exist_ok=True)
    for name in ("results/in/a.txt", "results/in/b.txt"):
        open(name, "w").write("x")
    smk = SimpleNamespace(input=["results/in/a.txt"], output=["results/out/m.zarr"],
                          log=["results/logs/m.log"], rule="r")
    audit_paths(smk, sys.argv[1])
    open("results/in/a.txt").read()                       # declared input
    os.makedirs("results/out/.m.zarr.tmp-1", exist_ok=True)   # a store's temporary name
    open("results/out/.m.zarr.tmp-1/zarr.json", "w").write("{}")
    os.rename("results/out/.m.zarr.tmp-1", "results/out/m.zarr")
    open("results/in/b.txt").read()                       # not declared
    os.listdir("results/in")                              # a folder above a declared input
    open("elsewhere.txt", "w").write("x")                 # outside results/: not audited
""")


def test_audit_reports_an_undeclared_read(tmp_path):
    report = tmp_path / "audit.txt"
    subprocess.run([sys.executable, "-c", AUDITED_JOB, str(report)], cwd=tmp_path, check=True,
                   env={**os.environ, "PYTHONPATH": str(ROOT)})
    lines = report.read_text().splitlines()
    assert lines[:-1] == ["undeclared r open results/in/b.txt"], lines
    assert lines[-1] == "audited r 7", lines    # a, the temporary folder, its file, m.zarr, b, in/


KERNEL = textwrap.dedent("""
    import numba
    import numpy as np

    @numba.njit(cache=True)
    def weighted(x, w):
        s = 0.0
        for i in range(x.size):
            s += x[i] * w[i]
        return s
""")
RUN = textwrap.dedent("""
    import sys, time
    import numpy as np
    sys.path.insert(0, sys.argv[1])
    while time.time() < float(sys.argv[2]):   # start compiling together
        time.sleep(0.001)
    from kernel import weighted
    x = np.arange(1000, dtype=np.float64)
    print(weighted(x, x[::-1].copy()), weighted.stats.cache_hits.get(weighted.signatures[0], 0))
""")


def test_numba_cache_survives_two_processes_compiling_at_once(tmp_path):
    """Two jobs on two nodes compile the same kernel into one NUMBA_CACHE_DIR at the same
    moment: numba writes its index and data files under unique temporary names and renames
    them into place, so both get the right result and a third process loads the kernel from the
    cache instead of compiling it (the same signature on the same CPU; README "Running on a
    cluster" says what to do when nodes differ)."""
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "kernel.py").write_text(KERNEL)
    cache = tmp_path / "cache"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    import time
    start = str(time.time() + 3.0)
    procs = [subprocess.Popen([sys.executable, "-c", RUN, str(tmp_path / "src"), start],
                              stdout=subprocess.PIPE, text=True, env=env) for _ in range(2)]
    outs = [p.communicate(timeout=120)[0].split() for p in procs]
    assert all(p.returncode == 0 for p in procs)
    expected = float(sum(i * (999 - i) for i in range(1000)))
    assert [float(o[0]) for o in outs] == [expected, expected]
    data = sorted(p.name for p in cache.rglob("*.nb*"))
    assert len([n for n in data if n.endswith(".nbi")]) == 1, data
    assert not [p for p in cache.rglob("*.tmp.*")], "a temporary file left behind"
    third = subprocess.run([sys.executable, "-c", RUN, str(tmp_path / "src"), "0"],
                           capture_output=True, text=True, env=env, check=True).stdout.split()
    assert float(third[0]) == expected and int(third[1]) == 1, third   # loaded, not compiled
