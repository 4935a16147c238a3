"""Modules imported at their first use, so that a job that writes no table does not pay for
pandas (0.35 s of CPU, a third of a job's start-up, in the 60-odd jobs of the default run
that only read and write stores)."""
from __future__ import annotations

import importlib


class LazyModule:
    """Stands for the module ``name``: the first attribute read imports it."""

    def __init__(self, name: str):
        self._name = name

    def __getattr__(self, attr):
        return getattr(importlib.import_module(self._name), attr)

    def __repr__(self):
        return f"<lazy module {self._name!r}>"


pandas = LazyModule("pandas")
