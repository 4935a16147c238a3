"""The workflow's warm-up: the package's bytecode written before the jobs start."""
from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import pytest

import vqmdp
from vqmdp.experiments.warmup import compile_bytecode

PACKAGE = Path(vqmdp.__file__).resolve().parent


@pytest.mark.skipif(not os.access(PACKAGE, os.W_OK), reason="the package folder is read-only")
def test_bytecode_is_written_for_every_module_even_when_python_would_not():
    module = PACKAGE / "grid.py"
    cached = Path(importlib.util.cache_from_source(str(module)))
    cached.unlink(missing_ok=True)
    assert compile_bytecode() >= 1          # grid.py had none
    assert cached.is_file()
    assert all(Path(importlib.util.cache_from_source(str(f))).is_file()
               for f in PACKAGE.rglob("*.py"))
    assert compile_bytecode() == 0          # nothing left to write
