"""The package's layers: a module imports only from lower layers (or its own part), never a
private name of another module, and the figures are imported by the experiments alone."""
import ast
import importlib.util
from pathlib import Path

import pytest

import vqmdp

ROOT = Path(vqmdp.__file__).resolve().parent

# lowest first; a part of the package is a top-level module or subpackage of vqmdp
LAYERS = (
    {"__init__"},                # the version
    {"grid", "samap", "codehash", "jobs", "schemas", "lazy"},   # lazy: modules imported at first use
    {"store"},                   # zarr stores with checksums
    {"mdp", "checkpoint"},       # MDP kinds with their sweeps; checkpoints of long jobs
    {"dp"},                      # the front door of the sparse and separable solvers
    {"tasks", "vq"},             # models of the tasks; vector quantisation
    {"kdtree"},                  # k-d tree maps (cuts of vq's blockings)
    {"loc"},                     # Monte Carlo localisation on the RoboCup ground
    {"sim"},                     # continuous simulators of the tasks
    {"baselines"},               # what VQ maps are compared with
    {"export"},                  # maps as C for robots (the peers' trees among them)
    {"plots"},                   # figures
    {"experiments"},             # store-to-store steps of the workflow
    {"config", "rerun"},         # config checks; running the workflow after a kill
    {"cli"},                     # the command line
)
LAYER = {part: k for k, parts in enumerate(LAYERS) for part in parts}


def _modules():
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        yield ".".join(("vqmdp",) + parts), path


def _imports(name, path):
    """(line, imported module, imported names) of every vqmdp import, at any depth."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = importlib.util.resolve_name("." * node.level + (node.module or ""),
                                                   package)
            elif node.module and node.module.split(".")[0] == "vqmdp":
                base = node.module
            else:
                continue
            yield node.lineno, base, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "vqmdp":
                    yield node.lineno, a.name, []


def _part(module):
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _is_module(dotted):
    rel = dotted.split(".")[1:]
    base = ROOT.joinpath(*rel)
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


MODULES = list(_modules())


def test_every_part_has_a_layer():
    parts = {_part(name) for name, _ in MODULES}
    assert parts <= set(LAYER), f"parts without a layer: {sorted(parts - set(LAYER))}"


@pytest.mark.parametrize("name,path", MODULES, ids=[m[0] for m in MODULES])
def test_imports_go_down(name, path):
    mine = _part(name)
    for line, target, names in _imports(name, path):
        targets = [target] + [f"{target}.{n}" for n in names if _is_module(f"{target}.{n}")]
        for t in targets:
            theirs = _part(t)
            assert theirs == mine or LAYER[theirs] < LAYER[mine], (
                f"{path.name}:{line}: {mine} (layer {LAYER[mine]}) imports {t} "
                f"(layer {LAYER[theirs]})")
            if theirs == "plots":
                assert mine in ("plots", "experiments"), f"{path.name}:{line}: {name} draws"


@pytest.mark.parametrize("name,path", MODULES, ids=[m[0] for m in MODULES])
def test_no_private_names_of_other_modules(name, path):
    for line, target, names in _imports(name, path):
        private = [n for n in names if n.startswith("_") and not n.startswith("__")]
        assert not private or target == name, f"{path.name}:{line}: {target}.{private}"
    # module attributes: ``from .. import store`` then ``store._x``
    tree = ast.parse(path.read_text(encoding="utf-8"))
    aliases = {a.asname or a.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
               and (node.level or (node.module or "").startswith("vqmdp"))
               for a in node.names}
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in aliases and node.attr.startswith("_")
                and not node.attr.startswith("__")):
            raise AssertionError(f"{path.name}:{node.lineno}: {node.value.id}.{node.attr}")


def test_the_check_fails_on_an_upward_import(tmp_path):
    """The checker itself: a task module importing the experiments layer is caught."""
    bad = tmp_path / "bad.py"
    bad.write_text("from ..experiments import puddle\nfrom ..sim.puddle import _cell\n")
    with pytest.raises(AssertionError, match="imports vqmdp.experiments"):
        test_imports_go_down("vqmdp.tasks.bad", bad)
    with pytest.raises(AssertionError, match="_cell"):
        test_no_private_names_of_other_modules("vqmdp.tasks.bad", bad)
