"""vqmdp.config: the schema and the checks it cannot state, with dotted keys in the messages."""
from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from vqmdp.config import (ConfigError, _check_puddle, load_config, load_schema, puddle_vq_evaluation,
                          validate_config)

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def base():
    """The default config without its VQ and baseline parts: the puddle checks alone."""
    cfg = load_config(ROOT / "config.yaml")
    cfg["puddle"].pop("vq")
    cfg["puddle"].pop("baselines")
    cfg.pop("acrobot")
    return cfg


@pytest.fixture(scope="module")
def full():
    return load_config(ROOT / "config.yaml")


def test_shipped_configs_pass():
    # a user's own task is named by its own config (examples/user_task/config.yaml), so that
    # the default config names no file of the source tree; the test config runs the example
    on_demand = {"config.yaml": {"gym"}, "config/test.yaml": {"gym", "tasks"},
                 "config/full.yaml": set()}
    for path, extra in on_demand.items():
        cfg = load_config(ROOT / path)
        assert set(cfg) == {"puddle", "acrobot", "ball", "scoring", "goalkeeper",
                            "localisation"} | extra
        assert {"vq", "baselines"} <= set(cfg["puddle"])            # the puddle world's own
        assert set(cfg["puddle"]["vq"]["maps"]) <= set(cfg["puddle"]["n"])
        assert cfg["puddle"]["figures"]["trajectory_n"] in cfg["puddle"]["n"]
    default = load_config(ROOT / "config.yaml")["puddle"]
    assert default["n"] == [10, 20, 40, 100, 200, 400]          # Fig. 2.9 - 2.13
    assert default["evaluation"]["starts_per_axis"] == 1000      # 10^6 starts, Sec. 2.3.4
    assert default["value_iteration"]["theta"] == 1e-6


def test_only_fig7_1s_other_measures_run_from_fewer_starts(full):
    # the default: Fig. 7.1's difference-count and control-input maps from 250^2 starts, every
    # state-value map (Fig. 3.10, 3.11, Table 3.1) from the thesis's 10^6, a broken map from
    # its pilot (every 8th start per axis); full.yaml: all 10^6, no pilot
    puddle = full["puddle"]
    pilot = {"stride": 8, "max_capped_share": 0.01}
    assert puddle_vq_evaluation(puddle, "state_value") == {**puddle["evaluation"], "pilot": pilot}
    for measure in ("difference_count", "control_input"):
        assert puddle_vq_evaluation(puddle, measure) == {**puddle["evaluation"],
                                                         "starts_per_axis": 250, "pilot": pilot}
    thesis = load_config(ROOT / "config" / "full.yaml")["puddle"]
    assert puddle_vq_evaluation(thesis, "control_input") == {**thesis["evaluation"],
                                                             "pilot": None}
    assert thesis["evaluation"]["starts_per_axis"] == 1000
    assert "pilot" not in puddle["evaluation"]       # the config's own dict is left alone


def _merged(base, overlay):
    """``overlay`` merged key by key over ``base``, as Snakemake merges --configfile files."""
    out = copy.deepcopy(base)
    for key, value in overlay.items():
        out[key] = (_merged(out[key], value) if isinstance(value, dict)
                    and isinstance(out.get(key), dict) else value)
    return out


def test_chapter4_overlay_passes_and_changes_only_puddle_vq():
    default = yaml.safe_load((ROOT / "config.yaml").read_text())
    overlay = yaml.safe_load((ROOT / "config" / "chapter4.yaml").read_text())
    assert set(overlay) == {"puddle"} and set(overlay["puddle"]) == {"vq"}
    merged = validate_config(_merged(default, overlay))
    assert merged["puddle"]["vq"]["vqvi"]["maps"] == [10, 20, 40, 100, 200]
    assert merged["puddle"]["vq"]["blocking_study"]["in_all"] is True
    assert merged["puddle"]["vq"]["n_codewords"] == default["puddle"]["vq"]["n_codewords"]


def test_a_config_check_loads_no_experiment():
    """Validating every section (the ball's blockings included) stays below the experiments."""
    code = ("import sys\nfrom vqmdp.config import load_config\n"
            f"load_config({str(ROOT / 'config.yaml')!r})\n"
            "print(sorted(m for m in sys.modules if m.startswith('vqmdp.')))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "vqmdp.tasks.ball_blockings" in proc.stdout
    assert "vqmdp.experiments" not in proc.stdout, proc.stdout


def test_default_schema_ships_inside_the_package():
    import vqmdp
    from vqmdp.config import DEFAULT_SCHEMA

    package = Path(vqmdp.__file__).resolve().parent
    assert Path(str(DEFAULT_SCHEMA)).resolve().is_relative_to(package)
    assert not (ROOT / "workflow" / "schemas").exists()
    assert load_schema()["required"] == ["puddle"]


def _set(cfg, dotted, value):
    *head, last = dotted.split(".")
    node = cfg
    for k in head:
        node = node[k]
    node[last] = value


@pytest.mark.parametrize("dotted, value, key, words", [
    ("puddle.transitions.foo", 1, "puddle.transitions", ["unknown", "foo"]),
    ("puddle.evaluation.starts", 5, "puddle.evaluation", ["unknown", "starts"]),
    ("puddle.value_iteration.theta", "small", "puddle.value_iteration.theta", ["number"]),
    ("puddle.transitions.renormalise", "yes", "puddle.transitions.renormalise", ["boolean"]),
    ("puddle.evaluation.seed", 1.5, "puddle.evaluation.seed", ["integer"]),
    ("puddle.transitions.eta", 0.5, "puddle.transitions.eta", ["maximum"]),
    ("puddle.transitions.eta", 0.0, "puddle.transitions.eta", ["minimum"]),
    ("puddle.evaluation.max_steps", 0, "puddle.evaluation.max_steps", ["minimum"]),
    ("puddle.value_iteration.order", "random", "puddle.value_iteration.order", ["ascending"]),
    ("puddle.n", [5, 10], "puddle.n", ["minimum of 10"]),
    ("puddle.n", [], "puddle.n", ["non-empty"]),
    ("puddle.n", [10, 10], "puddle.n", ["non-unique"]),
    ("puddle.figures.trajectory_n", 30, "puddle.figures.trajectory_n", ["puddle.n"]),
    ("puddle.figures.bitstring_n", 15, "puddle.figures.bitstring_n", ["puddle.n"]),
    ("puddle.figures.trajectory_starts.D", [0.5, 1.0], "puddle.figures.trajectory_starts.D",
     ["maximum"]),
])
def test_bad_values_name_the_key(base, dotted, value, key, words):
    cfg = copy.deepcopy(base)
    _set(cfg, dotted, value)
    with pytest.raises(ConfigError) as info:
        validate_config(cfg)
    msg = str(info.value)
    assert f"'{key}" in msg, msg
    for w in words:
        assert w in msg, msg


def test_unknown_top_level_key(base):
    cfg = copy.deepcopy(base)
    cfg["penalty_kick"] = {}
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['penalty_kick'\]"):
        validate_config(cfg)


def test_missing_section(base):
    cfg = copy.deepcopy(base)
    del cfg["puddle"]["evaluation"]
    with pytest.raises(ConfigError, match="'puddle'.*evaluation"):
        validate_config(cfg)


def test_config_error_is_value_error():
    assert issubclass(ConfigError, ValueError)


def test_load_config_from_file(tmp_path, base):
    cfg = copy.deepcopy(base)
    cfg["puddle"]["n"] = [10, 20]
    cfg["puddle"]["figures"]["trajectory_n"] = 20
    good = tmp_path / "good.yaml"
    good.write_text(yaml.safe_dump(cfg))
    assert load_config(good)["puddle"]["n"] == [10, 20]
    cfg["puddle"]["figures"]["trajectory_n"] = 400
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(cfg))
    with pytest.raises(ConfigError, match="puddle.figures.trajectory_n"):
        load_config(bad)
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    with pytest.raises(ConfigError, match="puddle"):
        load_config(empty)


def test_n_without_goal_cells(tmp_path, base):
    """The schema refuses n < 10; the goal check behind it names puddle.n as well."""
    cfg = copy.deepcopy(base)
    cfg["puddle"]["n"] = [9]
    with pytest.raises(ConfigError, match="puddle.n"):
        validate_config(cfg)
    # with a schema that lets n = 9 through, the semantic check refuses it
    schema = load_schema()
    schema["properties"]["puddle"]["properties"]["n"]["items"]["minimum"] = 1
    loose = tmp_path / "schema.yaml"
    loose.write_text(yaml.safe_dump(schema))
    cfg["puddle"]["figures"]["trajectory_n"] = 9
    cfg["puddle"]["figures"]["bitstring_n"] = 9
    with pytest.raises(ConfigError, match=r"'puddle\.n': n = 9 puts no cell inside the goal"):
        validate_config(cfg, schema_path=loose)
    cfg["puddle"]["n"] = [10, 11, 19]
    cfg["puddle"]["figures"]["trajectory_n"] = 11
    cfg["puddle"]["figures"]["bitstring_n"] = 19
    validate_config(cfg, schema_path=loose)
    with pytest.raises(ConfigError, match="n = 3"):
        _check_puddle({"n": [10, 3], "figures": {"bitstring_n": 10, "trajectory_n": 10}})


@pytest.mark.parametrize("dotted, value, key", [
    ("vq.colour", 1, "'puddle.vq'"),
    ("vq.maps", [10, 30], "'puddle.vq.maps'"),
    ("vq.blockings", [[3, 1]], "'puddle.vq.blockings.0'"),
    ("vq.blockings", [[0, 1, 2]], "'puddle.vq.blockings.0'"),
    ("vq.distortions", ["euclid"], "'puddle.vq.distortions.0'"),
    ("vq.n_codewords", [0, 2], "'puddle.vq.n_codewords.0'"),
    ("vq.lloyd_max_iterations", 0, "'puddle.vq.lloyd_max_iterations'"),
    ("vq.other_measures_starts_per_axis", 0, "'puddle.vq.other_measures_starts_per_axis'"),
    ("vq.figures.fig3_10.n", 30, "'puddle.vq.figures.fig3_10.n'"),
    ("vq.figures.fig3_10.n_codewords", 11, "'puddle.vq.figures.fig3_10.n_codewords'"),
    ("vq.figures.fig3_10.blockings", [[7, 7]], "'puddle.vq.figures.fig3_10.blockings.0'"),
    ("vq.figures.fig7_2.n_codewords", 12, "'puddle.vq.figures.fig7_2.n_codewords'"),
    ("vq.figures.fig3_13.uncompressed", [20, 30], "'puddle.vq.figures.fig3_13.uncompressed'"),
    ("figures.fig4_8.n", 0, "'puddle.figures.fig4_8.n'"),
])
def test_bad_vq_values_are_refused_naming_the_key(full, dotted, value, key):
    cfg = copy.deepcopy(full)
    _set(cfg, "puddle." + dotted, value)
    with pytest.raises(ConfigError) as err:
        validate_config(cfg)
    assert key in str(err.value)


def test_vq_and_baselines_at_top_level_are_refused(full):
    """They are the puddle world's: a config written before they moved under puddle: fails."""
    for key in ("vq", "baselines"):
        cfg = copy.deepcopy(full)
        cfg[key] = cfg["puddle"].pop(key)
        with pytest.raises(ConfigError, match=rf"unknown key\(s\) \['{key}'\]"):
            validate_config(cfg)


def test_codewords_beyond_the_vectors_of_a_figure_blocking(full):
    """(50, 50) blocks on n = 100 give 4 vectors: Fig. 3.10 cannot show N_c = 10 of them."""
    cfg = copy.deepcopy(full)
    cfg["puddle"]["vq"]["figures"]["fig3_10"]["blockings"] = [[50, 50]]
    with pytest.raises(ConfigError, match=r"fig3_10.n_codewords.*exceeds the 4 vectors"):
        validate_config(cfg)


BAD_CONFIGS = sorted((ROOT / "tests" / "bad_configs").glob("*.yaml"))


def test_there_are_at_least_30_bad_configs():
    assert len(BAD_CONFIGS) >= 30


@pytest.mark.parametrize("path", BAD_CONFIGS, ids=lambda p: p.stem)
def test_bad_config_file_is_refused_naming_its_key(path):
    """Each file's first line says which key the error must name."""
    first = path.read_text().splitlines()[0]
    assert first.startswith("# expect: ")
    key = first[len("# expect: "):].strip()
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert key in str(err.value), str(err.value)


def test_the_shipped_configs_validate_without_gymnasium(monkeypatch):
    """The Quick start installs no gymnasium: its gym section (made on demand) must not stop
    the default run's validation; a Gymnasium job then names the missing package."""
    import importlib.util

    from vqmdp.config import load_config

    import sys

    find_spec = importlib.util.find_spec
    for name in [m for m in sys.modules if m == "gymnasium" or m.startswith("gymnasium.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "gymnasium", None)      # import gymnasium fails
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "gymnasium" else find_spec(name, *a))
    for path in ("config.yaml", "config/test.yaml"):
        cfg = load_config(ROOT / path)
        assert "MountainCar-v0" in cfg["gym"]["envs"]
