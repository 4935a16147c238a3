"""Run or resume the workflow after any kill: ``vqmdp run <snakemake arguments>``.

A Snakemake process killed by SIGKILL (a power cut, the out-of-memory killer) leaves its locks
in ``.snakemake/locks/`` and refuses to start again until ``snakemake --unlock``. Removing them
is safe only when no Snakemake process still works in that directory, so this module decides
that first, from the process table:

* a process counts as Snakemake when its command line runs the ``snakemake`` program
  (``snakemake ...``, ``python -m snakemake ...``, the ``--target-jobs`` job processes of the
  cluster executors) or one of the job scripts Snakemake writes to ``.snakemake/scripts/``;
* it works in the directory when its current directory is the workflow's directory (``-d`` /
  ``--directory``, else the current one) or below it: Snakemake changes into that directory
  and its jobs run there;
* zombies (dead, not yet reaped) do not count; nor do this process and its parents; nor
  processes whose current directory cannot be read (another user's).

When such a process is alive and the locks are there, :func:`prepare` refuses (:class:`Busy`).
Otherwise it removes stale locks with ``snakemake --unlock`` (the same arguments, so the same
workflow and config) and returns the command to run: the arguments with ``--rerun-incomplete``,
which reruns the jobs the kill cut short; they resume from their checkpoints.

Two ``vqmdp run`` started at once take turns (:func:`one_at_a_time`) from the check to the
moment Snakemake replaces them, so one cannot remove the lock of the run the other started.
"""
from __future__ import annotations

import contextlib
import fcntl
import os
import subprocess
import sys
from pathlib import Path

RERUN_INCOMPLETE = ("--rerun-incomplete", "--ri")


class Busy(RuntimeError):
    """A live Snakemake process works in the directory: its locks are not stale."""


def snakemake_command() -> list[str]:
    """Snakemake of this Python environment (the one vqmdp is installed in)."""
    return [sys.executable, "-m", "snakemake"]


def options(args) -> list[str]:
    """The arguments before ``--``: after it Snakemake reads only targets."""
    args = list(args)
    return args[:args.index("--")] if "--" in args else args


def with_flags(args, *flags) -> list[str]:
    """``args`` with ``flags`` put first. Appended, they would land after a ``--`` and
    Snakemake would read them as targets ("No rule to produce --rerun-incomplete"); first,
    they are options whatever the order the user typed: a target first, ``--configfile A B
    -- TARGET``, ``-n``."""
    return [*flags, *args]


def workflow_directory(args) -> Path:
    """The directory Snakemake will work in: ``-d DIR`` / ``--directory DIR`` (or ``=DIR``),
    else the current one."""
    args = options(args)
    for k, a in enumerate(args):
        if a in ("-d", "--directory") and k + 1 < len(args):
            return Path(args[k + 1]).resolve()
        if a.startswith("--directory="):
            return Path(a.split("=", 1)[1]).resolve()
    return Path.cwd().resolve()


def lock_files(directory) -> list[Path]:
    """Snakemake's lock files in ``directory`` (its default file-based persistence)."""
    locks = Path(directory) / ".snakemake" / "locks"
    return sorted(locks.glob("*.lock")) if locks.is_dir() else []


def is_snakemake(cmdline) -> bool:
    """Whether a command line runs Snakemake or one of the job scripts it writes."""
    cmdline = list(cmdline)
    if any(Path(a).name == "snakemake" for a in cmdline[:2]):
        return True
    if any(a == "-m" and b == "snakemake" for a, b in zip(cmdline, cmdline[1:])):
        return True
    return any(f".snakemake{os.sep}scripts{os.sep}" in a for a in cmdline)


def live_snakemake(directory) -> list[tuple[int, str]]:
    """(pid, command line) of every live Snakemake process working in ``directory``."""
    import psutil

    directory = Path(directory).resolve()
    me = psutil.Process()
    skip = {me.pid, *(p.pid for p in me.parents())}
    found = []
    for proc in psutil.process_iter(["pid", "cmdline", "cwd", "status"]):
        info = proc.info
        if info["pid"] in skip or info["status"] == psutil.STATUS_ZOMBIE:
            continue
        if not info["cmdline"] or not info["cwd"] or not is_snakemake(info["cmdline"]):
            continue
        cwd = Path(info["cwd"]).resolve()
        if cwd == directory or directory in cwd.parents:
            found.append((info["pid"], " ".join(info["cmdline"])))
    return found


@contextlib.contextmanager
def one_at_a_time(directory):
    """Hold an exclusive lock on ``.snakemake/vqmdp_run.flock`` of ``directory``. The file is
    opened close-on-exec, so an ``exec`` of Snakemake inside the block releases it: by then
    the process is Snakemake and :func:`live_snakemake` sees it."""
    path = Path(directory) / ".snakemake" / "vqmdp_run.flock"
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        yield


def prepare(args, snakemake=None) -> list[str]:
    """The command that runs or resumes the workflow with Snakemake arguments ``args``; stale
    locks are removed first. Raises :class:`Busy` when Snakemake still works there."""
    snakemake = list(snakemake or snakemake_command())
    args = list(args)
    directory = workflow_directory(args)
    if lock_files(directory):
        live = live_snakemake(directory)
        if live:
            listed = "\n".join(f"  pid {pid}: {cmd}" for pid, cmd in live)
            raise Busy(f"Snakemake is still running in {directory}, so its locks are not "
                       f"stale:\n{listed}\nWait for it to finish (or stop it: kill PID) and "
                       f"run this command again.")
        # no live process: the locks were left by a kill; Snakemake removes them itself
        done = subprocess.run([*snakemake, *with_flags(args, "--unlock")], capture_output=True,
                              text=True)
        if done.returncode != 0:
            raise RuntimeError(f"snakemake --unlock failed:\n{done.stdout}{done.stderr}")
    if not any(a in RERUN_INCOMPLETE for a in options(args)):
        args = with_flags(args, "--rerun-incomplete")
    return [*snakemake, *args]
