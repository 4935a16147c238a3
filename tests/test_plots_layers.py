"""The figures' place among the layers: ``vqmdp.plots`` draws plain data and imports the lower
layers only (tasks, sim, vq, grid, samap, baselines ...), never ``vqmdp.experiments``; the lower
layers import neither. Checked on the import closure ``codehash`` follows, so an import inside
a function counts too."""
from __future__ import annotations

from pathlib import Path

import pytest

import vqmdp
from vqmdp.codehash import module_closure

ROOT = Path(vqmdp.__file__).parent
# the top: what runs jobs and reads configs may import any layer
TOP = {"vqmdp.cli", "vqmdp.config", "vqmdp.jobs"}


def _modules(package=None):
    """Every vqmdp module in ``package`` (a folder of vqmdp), or in all of vqmdp."""
    base = ROOT / package if package else ROOT
    names = []
    for path in sorted(base.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        names.append(".".join(("vqmdp",) + parts))
    return names


def _within(closure, package):
    return [m for m in closure if m == package or m.startswith(package + ".")]


@pytest.mark.parametrize("module", _modules("plots"))
def test_plots_do_not_import_experiments(module):
    assert _within(module_closure(module), "vqmdp.experiments") == []


LOWER = [m for m in _modules() if m not in TOP and not m.startswith(("vqmdp.experiments",
                                                                     "vqmdp.plots"))]


@pytest.mark.parametrize("module", LOWER)
def test_lower_layers_import_neither_plots_nor_experiments(module):
    closure = module_closure(module)
    assert _within(closure, "vqmdp.plots") + _within(closure, "vqmdp.experiments") == []


def test_the_check_sees_an_experiments_import():
    """The experiments that draw figures reach the plots (so the closure is the one walked)."""
    assert _within(module_closure("vqmdp.experiments.ball_vq"), "vqmdp.plots") == [
        "vqmdp.plots", "vqmdp.plots.ball", "vqmdp.plots.base"]
    assert "vqmdp.tasks.ball" in LOWER and "vqmdp.vq.pnn" in LOWER
