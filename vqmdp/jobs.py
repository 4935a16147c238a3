"""What every workflow script does first: log to the rule's log file and use its threads; on
request, record the paths under results/ the job touches without having declared them."""
from __future__ import annotations

import atexit
import logging
import os
import sys

AUDIT_ENV = "VQMDP_AUDIT_PATHS"


def setup(smk) -> logging.Logger:
    """Send logging and stderr to ``smk.log[0]``; let numba use ``smk.threads`` threads; with
    the environment variable VQMDP_AUDIT_PATHS set to a file, audit the job's paths into it
    (``audit_paths``)."""
    import numba

    if os.environ.get(AUDIT_ENV):
        audit_paths(smk, os.environ[AUDIT_ENV])
    handler = logging.FileHandler(smk.log[0], mode="w") if smk.log else logging.StreamHandler()
    handler.setFormatter(logging.Formatter("%(asctime)s %(name)s %(levelname)s %(message)s"))
    root = logging.getLogger()
    root.handlers[:] = [handler]
    root.setLevel(logging.INFO)
    if smk.log:
        sys.stderr = open(smk.log[0], "a", buffering=1)
    numba.set_num_threads(max(1, min(int(smk.threads), numba.config.NUMBA_NUM_THREADS)))
    return logging.getLogger(f"vqmdp.job.{smk.rule}")


def declared(path: str, paths, results: str) -> bool:
    """Whether a job that declared ``paths`` (its inputs, outputs and log, absolute) may touch
    ``path`` (absolute, under ``results``): inside one of them, inside a hidden sibling an
    output's writer keeps beside it (``.<name>.tmp-<pid>``, ``.<name>.checkpoint``,
    ``.<name>.partial``, vqmdp.store and vqmdp.checkpoint), or a folder above one of them
    (made or listed on the way)."""
    for p in paths:
        if path == p or path.startswith(p + os.sep):
            return True
        parent, name = os.path.split(p)
        hidden = os.path.join(parent, "." + name + ".")
        if path.startswith(hidden):
            return True
        if p.startswith(path + os.sep) and path.startswith(results):
            return True
    return False


def audit_paths(smk, report: str) -> None:
    """Record, at the job's exit, every file or folder under the workflow's results/ that the
    job opened, listed, renamed or removed and did not declare (``declared``), as lines
    ``undeclared <rule> <event> <path>`` appended to ``report``, then ``audited <rule> <n>``
    with the count of paths it touched there: the check that nothing in a job, the library
    code included, reads a path its rule does not name (a cluster node sees only those)."""
    results = os.path.abspath("results")
    paths = [os.path.abspath(str(p)) for p in (*smk.input, *smk.output, *smk.log)]
    events = {"open", "os.listdir", "os.scandir", "os.rename", "os.remove", "os.rmdir",
              "shutil.rmtree", "os.mkdir"}
    touched, undeclared = set(), []

    def hook(event, args):
        if event not in events or not args:
            return
        for arg in args[:2] if event == "os.rename" else args[:1]:
            if arg is None or isinstance(arg, int):
                continue
            try:
                path = os.path.abspath(os.fsdecode(arg))
            except (TypeError, ValueError):
                continue
            if path != results and not path.startswith(results + os.sep):
                continue
            touched.add(path)
            if not declared(path, paths, results):
                undeclared.append(f"undeclared {smk.rule} {event} {os.path.relpath(path)}")

    def write():
        lines = sorted(set(undeclared)) + [f"audited {smk.rule} {len(touched)}"]
        with open(report, "a") as f:
            f.write("".join(line + "\n" for line in lines))

    atexit.register(write)
    sys.addaudithook(hook)
