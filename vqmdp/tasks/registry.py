"""Tasks by name: the spec a config gives (a Gymnasium id, or a user's module and factory)
turned into a ``Task``, without loading any experiment (config checks use it)."""
from __future__ import annotations

import importlib
import importlib.util
import os
from pathlib import Path

from . import gym as tg
from .task import Task, TaskError

# folders (os.pathsep-separated) where a relative task module path is looked for after the
# working directory; the workflow sets it to the Snakefile's folder, so `snakemake -d ELSEWHERE`
# still finds examples/…
SEARCH_PATH_VARIABLE = "VQMDP_TASK_PATH"


def module_path(name: str) -> Path:
    """A task module's file: as given (relative to the working directory), else under a
    folder of $VQMDP_TASK_PATH."""
    path = Path(name)
    if path.is_file() or path.is_absolute():
        return path
    for folder in os.environ.get(SEARCH_PATH_VARIABLE, "").split(os.pathsep):
        if folder and (Path(folder) / path).is_file():
            return Path(folder) / path
    return path


def _load_module(name: str):
    if name.endswith(".py") or "/" in name:
        path = module_path(name)
        if not path.is_file():
            raise TaskError(f"task module {name!r}: no such file")
        mod_name = "vqmdp_user_task_" + path.stem
        spec = importlib.util.spec_from_file_location(mod_name, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module
    return importlib.import_module(name)


def load_task(spec: dict, name: str | None = None) -> Task:
    """The Task a config spec names (``gym`` or ``module``, with ``params``)."""
    params = dict(spec.get("params") or {})
    if "gym" in spec:
        return tg.gym_task(spec["gym"], **params)
    if "module" not in spec:
        raise TaskError(f"task {name!r}: give gym (a Gymnasium id) or module (a file or "
                        f"module with the task's factory)")
    module = _load_module(spec["module"])
    factory = spec.get("factory", "task")
    fn = getattr(module, factory, None)
    if fn is None:
        raise TaskError(f"task {name!r}: module {spec['module']!r} has no {factory!r}")
    task = fn(**params) if callable(fn) else fn
    if not isinstance(task, Task):
        raise TaskError(f"task {name!r}: {spec['module']}:{factory} gave a "
                        f"{type(task).__name__}, not a vqmdp.tasks.Task")
    return task


