"""vqmdp.codehash: the module closure a job imports and the hash over its source."""
from __future__ import annotations

import ast
import hashlib
import shutil

import pytest

from vqmdp import codehash


@pytest.fixture
def package_copy(tmp_path, monkeypatch):
    """A private copy of the vqmdp sources with codehash pointed at it."""
    root = tmp_path / "vqmdp"
    shutil.copytree(codehash._ROOT, root, ignore=shutil.ignore_patterns("__pycache__", "*.nb?"))
    monkeypatch.setattr(codehash, "_ROOT", root)
    codehash.code_hash.cache_clear()
    yield root
    codehash.code_hash.cache_clear()


def test_closure_of_the_simulator():
    mods = codehash.module_closure("vqmdp.sim.puddle")
    assert "vqmdp.sim.puddle" in mods
    assert "vqmdp.tasks.puddle" in mods      # from ..tasks.puddle import ...
    assert "vqmdp.grid" in mods and "vqmdp.mdp" in mods   # imported by tasks.puddle
    assert "vqmdp.dp" not in mods and "vqmdp.samap" not in mods
    assert mods == sorted(mods)


def test_closure_follows_function_level_and_package_imports():
    mods = codehash.module_closure("vqmdp.mdp.fanout")
    assert "vqmdp.mdp.sparse" in mods   # imported inside to_sparse
    assert "vqmdp.mdp.base" in mods
    assert "vqmdp" in codehash.module_closure("vqmdp.store")   # from . import __version__
    # ``from .mdp import sparse`` names the package and its module; the package's
    # __init__ brings its own imports
    assert codehash.module_closure("vqmdp.dp") == [
        "vqmdp.dp", "vqmdp.lazy", "vqmdp.mdp", "vqmdp.mdp.base", "vqmdp.mdp.factored",
        "vqmdp.mdp.fanout", "vqmdp.mdp.separable", "vqmdp.mdp.sparse"]


def test_unknown_module():
    with pytest.raises(ValueError, match="no module 'vqmdp.nope'"):
        codehash.module_closure("vqmdp.nope")


def test_hash_is_sha256_over_the_closure(package_copy):
    h = hashlib.sha256()
    for name in codehash.module_closure("vqmdp.sim.puddle"):
        rel = name.split(".")[1:]
        path = package_copy.joinpath(*rel).with_suffix(".py")
        if not path.is_file():   # a package
            path = package_copy.joinpath(*rel, "__init__.py")
        h.update(name.encode())
        h.update(path.read_bytes())
    assert codehash.code_hash("vqmdp.sim.puddle") == h.hexdigest()[:16]


def test_hash_changes_with_the_code(package_copy):
    before = codehash.code_hash("vqmdp.sim.puddle")
    assert len(before) == 16 and int(before, 16) >= 0
    # a module outside the closure does not matter
    (package_copy / "samap.py").write_text((package_copy / "samap.py").read_text() + "\n# x\n")
    codehash.code_hash.cache_clear()
    assert codehash.code_hash("vqmdp.sim.puddle") == before
    # a module the simulator imports indirectly (tasks.puddle -> grid) does
    (package_copy / "grid.py").write_text((package_copy / "grid.py").read_text() + "\n# x\n")
    assert codehash.code_hash("vqmdp.sim.puddle") == before     # cached until cleared
    codehash.code_hash.cache_clear()
    after = codehash.code_hash("vqmdp.sim.puddle")
    assert after != before
    # a new import adds a module to the closure
    sim = package_copy / "sim" / "puddle.py"
    sim.write_text(sim.read_text() + "\nfrom .. import samap  # noqa\n")
    assert "vqmdp.samap" in codehash.module_closure("vqmdp.sim.puddle")
    codehash.code_hash.cache_clear()
    assert codehash.code_hash("vqmdp.sim.puddle") not in (before, after)


def test_source_hash_covers_exactly_the_named_files(package_copy):
    names = ("vqmdp.tasks.scoring_sweep", "vqmdp.experiments.scoring_vi")
    h = hashlib.sha256()
    for name in sorted(names):
        rel = name.split(".")[1:]
        h.update(name.encode())
        h.update(package_copy.joinpath(*rel).with_suffix(".py").read_bytes())
    before = codehash.source_hash(*names)
    assert before == h.hexdigest()[:16] == codehash.source_hash(*reversed(names))
    # an edit to a module they import (the simulator, through experiments.scoring) does not
    # count; an edit to a named file does
    sim = package_copy / "sim" / "scoring.py"
    sim.write_text(sim.read_text() + "\n# x\n")
    assert codehash.source_hash(*names) == before
    sweep = package_copy / "tasks" / "scoring_sweep.py"
    sweep.write_text(sweep.read_text() + "\n# x\n")
    assert codehash.source_hash(*names) != before
    with pytest.raises(ValueError, match="no module 'vqmdp.nope'"):
        codehash.source_hash("vqmdp.nope")


def test_the_line_scan_finds_what_a_full_parse_finds_in_every_module():
    """The closure reads only the lines that may be imports; on every module of the package
    that gives the imports of a full parse of the module."""
    files = sorted(codehash._ROOT.rglob("*.py"))
    assert len(files) > 50
    for path in files:
        rel = path.relative_to(codehash._ROOT).with_suffix("").parts
        name = ".".join((codehash.PACKAGE,) + tuple(p for p in rel if p != "__init__"))
        args = (name, str(path), 0, 0)
        assert codehash._imports_of_version(*args) == codehash._imports_of_version(
            *args, nodes=codehash._import_nodes_full), name


def test_the_line_scan_reads_continued_and_indented_imports():
    source = '''"""A docstring:
from the start (of it
import nothing here
"""
import os, vqmdp.dp  # a comment (with a bracket
from .grid import (Grid,   # another )
                   cells)
def f():
    from vqmdp.sim import \\
        puddle
    x = "import vqmdp.store"
'''
    full = sorted(ast.dump(n) for n in codehash._import_nodes_full(source))
    assert sorted(ast.dump(n) for n in codehash._import_nodes(source)) == full
    assert len(full) == 3
