"""Fingerprints of the library code a job runs, so Snakemake reruns a job when it changes.

Snakemake tracks a rule's script file, not the package the script imports. A rule passes
``code_hash("vqmdp.dp", ...)`` as a param: the hash covers those modules and every vqmdp
module they import, found by reading their import statements.
"""
from __future__ import annotations

import ast
import hashlib
import importlib.util
import re
from functools import lru_cache
from pathlib import Path

PACKAGE = "vqmdp"
_ROOT = Path(__file__).resolve().parent


def _module_file(name: str) -> Path | None:
    rel = name.split(".")[1:]
    base = _ROOT.joinpath(*rel)
    for cand in (base.with_suffix(".py"), base / "__init__.py"):
        if cand.is_file():
            return cand
    return None


def _imports(name: str, path: Path) -> set[str]:
    """The vqmdp modules ``name`` imports. A workflow asks for the closures of dozens of
    rules, which share most modules: each file is read once per version (its path, size and
    mtime), not once per rule (that made a Snakefile's parse 10 s of CPU)."""
    st = path.stat()
    return set(_imports_of_version(name, str(path), st.st_size, st.st_mtime_ns))


# where an import statement starts: a line's first word (the package's style: one statement a
# line, no "if x: import y")
_IMPORT_START = re.compile(r"^[ \t]*(?:import|from)[ \t]", re.M)


def _import_statements(source: str):
    """The text of each line that may be an import statement, with its continuation lines
    (inside brackets or after a backslash), dedented. A Snakefile's parse asks for ~100
    modules' imports and every job's provenance for ~20: parsing these few lines instead of
    whole modules takes a tenth of the time. Lines that only look like one (in a docstring)
    are dropped where they do not parse; tests/test_codehash.py checks that every module of
    the package gives what a full parse gives."""
    for m in _IMPORT_START.finditer(source):
        i, depth, n = m.end(), 0, len(source)
        while i < n:
            ch = source[i]
            if ch in "([{":
                depth += 1
            elif ch in ")]}":
                depth -= 1
            elif ch == "#":
                i = source.find("\n", i)
                i = n if i < 0 else i
                if depth <= 0:
                    break
                continue
            elif ch == "\\" and source.startswith("\n", i + 1):
                i += 2
                continue
            elif ch == "\n" and depth <= 0:
                break
            i += 1
        yield source[m.start():i].strip()


def _import_nodes(source: str):
    for text in _import_statements(source):
        try:
            tree = ast.parse(text)
        except SyntaxError:
            continue
        for node in tree.body:
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                yield node


def _import_nodes_full(source: str):
    """Every import statement of a full parse (the reference of the line scan above)."""
    return (node for node in ast.walk(ast.parse(source))
            if isinstance(node, (ast.Import, ast.ImportFrom)))


@lru_cache(maxsize=None)
def _imports_of_version(name: str, path: str, _size: int, _mtime_ns: int,
                        nodes=_import_nodes) -> frozenset[str]:
    path = Path(path)
    is_pkg = path.name == "__init__.py"
    package = name if is_pkg else name.rpartition(".")[0]
    found = set()
    for node in nodes(path.read_text(encoding="utf-8")):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == PACKAGE)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = importlib.util.resolve_name("." * node.level + (node.module or ""), package)
            elif node.module and node.module.split(".")[0] == PACKAGE:
                base = node.module
            else:
                continue
            found.add(base)
            found.update(f"{base}.{a.name}" for a in node.names)
    return frozenset(m for m in found if _module_file(m) is not None)


def module_closure(*names: str) -> list[str]:
    """The named vqmdp modules and every vqmdp module they import, transitively."""
    seen, todo = set(), [n for n in names]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        path = _module_file(name)
        if path is None:
            raise ValueError(f"no module {name!r} in {PACKAGE}")
        seen.add(name)
        todo.extend(_imports(name, path) - seen)
    return sorted(seen)


@lru_cache(maxsize=None)
def code_hash(*names: str) -> str:
    """SHA-256 (first 16 hex digits) over the source of ``module_closure(*names)``."""
    h = hashlib.sha256()
    for name in module_closure(*names):
        h.update(name.encode())
        h.update(_module_file(name).read_bytes())
    return h.hexdigest()[:16]


def source_hash(*names: str) -> str:
    """SHA-256 (first 16 hex digits) over the source of exactly the modules ``names``, not of
    what they import: for a job of days whose checkpoint must survive edits elsewhere in the
    package (the 8-D sweeps, the Lloyd passes), named by the files that decide its values."""
    h = hashlib.sha256()
    for name in sorted(set(names)):
        path = _module_file(name)
        if path is None:
            raise ValueError(f"no module {name!r} in {PACKAGE}")
        h.update(name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]
