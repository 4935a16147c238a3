"""A non-editable install validates configs: the schema is package data, read through
importlib.resources, so nothing outside the installed package is needed.

The install is laid out by setuptools' build_py, the step that puts a pure-Python wheel's files
in place (packages and package data, as pyproject.toml declares them); building the wheel
archive itself needs the `wheel` package, which the project's environments lack offline.
The copy is imported from a folder outside the checkout, with no PYTHONPATH to the checkout.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(site folder holding the built vqmdp, a working folder outside the checkout)."""
    tmp = tmp_path_factory.mktemp("install")
    src = tmp / "src"
    shutil.copytree(ROOT / "vqmdp", src / "vqmdp",
                    ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    site = tmp / "site"
    proc = subprocess.run([sys.executable, "-c", "from setuptools import setup; setup()", "-q",
                           "build_py", "--build-lib", str(site)], cwd=src, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    work = tmp / "work"
    work.mkdir()
    return site, work


def _run(installed, *code_lines):
    site, work = installed
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VQMDP_TASK_PATH")}
    env["PYTHONPATH"] = str(site)
    return subprocess.run([sys.executable, "-c", "\n".join(code_lines)], cwd=work, env=env,
                          capture_output=True, text=True, timeout=60)


def test_the_schema_is_built_into_the_package(installed):
    site, _ = installed
    schema = site / "vqmdp" / "schemas" / "config.schema.yaml"
    assert schema.is_file()
    assert schema.read_bytes() == (ROOT / "vqmdp" / "schemas" / "config.schema.yaml").read_bytes()


def test_installed_package_validates_configs(installed):
    site, _ = installed
    good = ROOT / "config.yaml"
    bad = ROOT / "tests" / "bad_configs" / "unknown_top_key.yaml"
    proc = _run(installed,
                "import sys, vqmdp, vqmdp.config",
                "print(vqmdp.__file__)",
                "print(vqmdp.config.DEFAULT_SCHEMA)",
                "from vqmdp.cli import main",
                f"assert main(['validate', {str(good)!r}]) == 0",
                f"sys.exit(main(['validate', {str(bad)!r}]))")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 2, out                     # the bad config refused, naming its key
    assert "unknown key(s) ['colour']" in proc.stderr, out
    assert f"{good}: valid" in proc.stdout, out
    module, schema = proc.stdout.splitlines()[:2]
    assert Path(module).is_relative_to(site) and Path(schema).is_relative_to(site), out


def test_the_default_config_validates_outside_the_checkout(installed):
    """``pip install .`` and the default config copied to a new folder: valid, since it names no
    file of the source tree (the worked example's task is named by the example's own config)."""
    _, work = installed
    shutil.copy(ROOT / "config.yaml", work / "config.yaml")
    proc = _run(installed, "import sys", "from vqmdp.cli import main",
                "sys.exit(main(['validate', 'config.yaml']))")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "config.yaml: valid" in proc.stdout
