"""Validation of workflow configs: the JSON schema, then the checks a schema cannot state.

Errors name the offending key as a dotted path and what is allowed, before any job runs.
"""
from __future__ import annotations

import copy
from functools import lru_cache
from importlib.resources import files
from pathlib import Path

import jsonschema
import yaml

# package data, so that an installed vqmdp validates without a source checkout
DEFAULT_SCHEMA = files("vqmdp") / "schemas" / "config.schema.yaml"


class ConfigError(ValueError):
    """A config value that is not allowed; the message names its key."""


def _key(path) -> str:
    return ".".join(str(p) for p in path) or "(top level)"


def _schema_message(err: jsonschema.ValidationError) -> str:
    key = _key(err.absolute_path)
    if err.validator == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        extra = sorted(set(err.instance) - set(allowed)) if isinstance(err.instance, dict) else []
        where = key if err.absolute_path else "top level"
        return f"config key {where!r}: unknown key(s) {extra}; allowed: {allowed}"
    if err.validator == "enum":
        return f"config key {key!r}: {err.instance!r} is not one of {err.validator_value}"
    if err.validator == "required":
        return f"config key {key!r}: {err.message}"
    desc = err.schema.get("description")
    return f"config key {key!r}: {err.message}" + (f" ({desc})" if desc else "")


# libyaml's safe loader where PyYAML has it (the same documents, about ten times faster to
# read: every Snakemake start validates its config against the schema)
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def read_yaml(stream):
    """yaml.safe_load, by libyaml where it is there."""
    return yaml.load(stream, Loader=_SAFE_LOADER)


@lru_cache(maxsize=8)
def _parsed_schema(text: str) -> dict:
    return read_yaml(text)


def _schema_text(path=None) -> str:
    return (DEFAULT_SCHEMA if path is None else Path(path)).read_text(encoding="utf-8")


def load_schema(path=None) -> dict:
    """The schema at ``path``, by default the one shipped in the package."""
    return copy.deepcopy(_parsed_schema(_schema_text(path)))


@lru_cache(maxsize=8)
def _validator(text: str) -> jsonschema.Draft202012Validator:
    # parsed once per schema text (a changed file is read again)
    return jsonschema.Draft202012Validator(_parsed_schema(text))


def validate_config(config: dict, schema_path=None) -> dict:
    """Raise ConfigError for the first problem found; return the config unchanged."""
    validator = _validator(_schema_text(schema_path))
    errors = sorted(validator.iter_errors(config), key=lambda e: (len(e.absolute_path), str(e.absolute_path)))
    if errors:
        raise ConfigError(_schema_message(errors[0]))
    puddle = config["puddle"]
    _check_puddle(puddle)
    if "vq" in puddle:
        _check_vq(puddle["vq"], puddle["n"])
    if "baselines" in puddle:
        _check_baselines(puddle["baselines"], puddle["n"], puddle.get("vq"))
    if "acrobot" in config:
        _check_acrobot(config["acrobot"])
    if "ball" in config:
        _check_ball(config["ball"])
    if "scoring" in config:
        _check_scoring(config["scoring"])
    if "goalkeeper" in config:
        _check_goalkeeper(config["goalkeeper"])
    for section, key in (("gym", "envs"), ("tasks", "defs")):
        if section in config:
            for name, entry in config[section][key].items():
                _check_task_entry(f"{section}.{key}.{name}", name, entry,
                                  section == "gym")
    if "localisation" in config:
        _check_localisation(config["localisation"], "ball" in config)
    return config


def task_spec(name: str, entry: dict, gym: bool) -> dict:
    """The spec ``experiments.task_vq.load_task`` takes, from a gym.envs or tasks.defs entry."""
    if gym:
        return {"gym": name, "params": dict(entry.get("params") or {})}
    return {"module": entry["module"], "factory": entry.get("factory", "task"),
            "params": dict(entry.get("params") or {})}


def _check_task_entry(key: str, name: str, entry: dict, gym: bool) -> None:
    """The task loads (a Task missing a part is refused, naming it) and every blocking fits
    its grid."""
    import importlib.util

    from .tasks.registry import load_task
    from .tasks.task import TaskError
    from .vq.blocking import Blocking

    if gym and importlib.util.find_spec("gymnasium") is None:
        # an optional extra: a run that needs the environment says so in its first job; the
        # default run (gym.in_all false) must not need it
        return
    try:
        task = load_task(task_spec(name, entry, gym), name)
    except TaskError as err:
        raise ConfigError(f"config key {key!r}: {err}") from None
    except TypeError as err:      # a factory given parameters it does not take
        raise ConfigError(f"config key '{key}.params': {err}") from None
    shape = task.stored_grid.shape
    for k, widths in enumerate(entry["vq"]["blockings"]):
        if len(widths) != len(shape):
            raise ConfigError(f"config key '{key}.vq.blockings.{k}': {widths} needs one width "
                              f"per axis of the stored grid {list(shape)} "
                              f"({list(task.grid.names)})")
        try:
            Blocking(tuple(shape), tuple(int(w) or n for w, n in zip(widths, shape)))
        except ValueError as err:
            raise ConfigError(f"config key '{key}.vq.blockings.{k}': {err} (0 = the whole "
                              f"axis; the stored grid is {list(shape)})") from None
    if entry["vq"].get("distortion") == "control_input" and task.controls is None:
        try:
            [float(a) for a in task.actions]
        except (TypeError, ValueError):
            raise ConfigError(f"config key '{key}.vq.distortion': control_input needs the "
                              f"task's controls (its actions are not numbers)") from None


def _check_localisation(cfg: dict, has_ball: bool) -> None:
    """What the schema cannot say of the ``localisation`` section."""
    key = "config key 'localisation"
    if not has_ball:
        raise ConfigError(f"{key}': Table 6.9 needs the ball section's map and chosen VQ map")
    cam = cfg["camera"]
    if cam["min_range_mm"] >= cam["max_range_mm"]:
        raise ConfigError(f"{key}.camera.min_range_mm': not below max_range_mm")
    for part in ("errors", "kidnap"):
        step = "burn_in" if part == "errors" else "kidnap_step"
        if cfg[part][step] >= cfg[part]["n_steps"]:
            raise ConfigError(f"{key}.{part}.{step}': must be below {part}.n_steps")
    for k, r in enumerate(cfg["protocol"]["readings"]):
        at = f"{key}.protocol.readings[{k}]'"
        if r["mode"] == "strict" and (r["pose"] != "gaussian" or r["ball_error"] != "gaussian"
                                      or r.get("persistence", 0.0) != 0.0):
            raise ConfigError(f"{at}: the strict mode draws fresh Gaussian errors only "
                              "(pose gaussian, ball_error gaussian, no persistence)")
        if r["pose"] == "mcl" and "variant" not in r:
            raise ConfigError(f"{at}: an mcl reading names its filter variant")
        if r["pose"] != "mcl" and "variant" in r:
            raise ConfigError(f"{at}: variant is for pose mcl only")


def _check_puddle(cfg: dict) -> None:
    from .tasks.puddle import final_states

    for n in cfg["n"]:
        if not final_states(n).any():
            raise ConfigError(f"config key 'puddle.n': n = {n} puts no cell inside the goal")
    for key in ("bitstring_n", "trajectory_n"):
        if cfg["figures"][key] not in cfg["n"]:
            raise ConfigError(f"config key 'puddle.figures.{key}': {cfg['figures'][key]} "
                              f"is not one of puddle.n = {cfg['n']}")
    share = cfg["figures"].get("figA_1")
    if share:
        n, (iy, ix), (ty, tx) = share["n"], share["cell"], share["successor"]
        inside = 0 <= iy < n and 0 <= ix < n
        beyond = not (0 <= ty < n and 0 <= tx < n)
        if not (inside and beyond):
            raise ConfigError("config key 'puddle.figures.figA_1': the cell must lie in the "
                              f"{n} x {n} world and the successor outside it")


def puddle_vq_evaluation(puddle_cfg: dict, distortion: str) -> dict:
    """The runs of a VQ map (experiments.puddle_vq.run_vq_map): the thesis's 10^6 starts
    (puddle.evaluation), except for the two measures only Fig. 7.1 compares, whose maps
    puddle.vq.other_measures_starts_per_axis may run from fewer starts, and except for broken
    maps, which puddle.vq.pilot (null: none) runs from its pilot's starts only: both were the
    main job's largest costs for the least."""
    vq = puddle_cfg.get("vq", {})
    fewer = vq.get("other_measures_starts_per_axis")
    runs = {**puddle_cfg["evaluation"], "pilot": vq.get("pilot")}
    if distortion != "state_value" and fewer is not None:
        runs["starts_per_axis"] = int(fewer)
    return runs


def load_config(path) -> dict:
    """Validate a config file. A task module named by a relative path is looked for in the
    working directory, then beside the config file and in its parent folder (a checkout's
    config/test.yaml names examples/… from the checkout's root)."""
    import os

    from .tasks.registry import SEARCH_PATH_VARIABLE

    with open(path, encoding="utf-8") as fh:
        cfg = read_yaml(fh) or {}
    here = Path(path).resolve().parent
    before = os.environ.get(SEARCH_PATH_VARIABLE)
    os.environ[SEARCH_PATH_VARIABLE] = os.pathsep.join(
        p for p in (before, str(here), str(here.parent)) if p)
    try:
        return validate_config(cfg)
    finally:
        if before is None:
            os.environ.pop(SEARCH_PATH_VARIABLE, None)
        else:
            os.environ[SEARCH_PATH_VARIABLE] = before


def _check_widths(key, n, blocking):
    for axis, w in zip(("w_x", "w_y"), blocking):
        if w and n % w:
            allowed = [0] + [d for d in range(1, n + 1) if n % d == 0]
            raise ConfigError(f"config key {key!r}: {axis} = {w} does not divide the {n} cells of "
                              f"map n = {n}; allowed: {allowed} (0 = the whole axis)")


def _check_vq(cfg: dict, puddle_n) -> None:
    for n in cfg["maps"]:
        if n not in puddle_n:
            raise ConfigError(f"config key 'puddle.vq.maps': {n} is not one of "
                              f"puddle.n = {puddle_n}")
        for k, b in enumerate(cfg["blockings"]):
            _check_widths(f"puddle.vq.blockings.{k}", n, b)
    figs = cfg["figures"]
    for name in ("fig3_10", "fig7_2"):
        if figs[name]["n"] not in cfg["maps"]:
            raise ConfigError(f"config key 'puddle.vq.figures.{name}.n': {figs[name]['n']} is "
                              f"not one of puddle.vq.maps = {cfg['maps']}")
        if figs[name]["n_codewords"] not in cfg["n_codewords"]:
            raise ConfigError(f"config key 'puddle.vq.figures.{name}.n_codewords': "
                              f"{figs[name]['n_codewords']} is not one of puddle.vq.n_codewords")
    if "fig3_19" in figs:
        n = figs["fig3_19"]["n"]
        if n not in cfg["maps"] or "state_value" not in cfg["distortions"] or \
                not any(list(b) == [0, 1] for b in cfg["blockings"]):
            raise ConfigError(f"config key 'puddle.vq.figures.fig3_19.n': {n} needs a horizontal "
                              "state-value VQ store: n in puddle.vq.maps, [0, 1] in "
                              "puddle.vq.blockings and state_value in puddle.vq.distortions")
    if "vqvi" in cfg:
        vqvi = cfg["vqvi"]
        for n in vqvi["maps"]:
            if n not in cfg["maps"]:
                raise ConfigError(f"config key 'puddle.vq.vqvi.maps': {n} is not one of "
                                  f"puddle.vq.maps = {cfg['maps']}")
        f47 = vqvi["fig4_7"]
        if f47["n"] not in vqvi["maps"]:
            raise ConfigError(f"config key 'puddle.vq.vqvi.fig4_7.n': {f47['n']} is not one of "
                              f"puddle.vq.vqvi.maps = {vqvi['maps']}")
        if f47["n_codewords"] not in cfg["n_codewords"] or f47["n_codewords"] > f47["n"]:
            raise ConfigError(f"config key 'puddle.vq.vqvi.fig4_7.n_codewords': "
                              f"{f47['n_codewords']} is not one of puddle.vq.n_codewords up to "
                              f"N_nu = {f47['n']}")
        if "state_value" not in cfg["distortions"] or [0, 1] not in cfg["blockings"]:
            raise ConfigError("config key 'puddle.vq.vqvi': needs the state_value distortion and "
                              "the horizontal blocking [0, 1] in puddle.vq.distortions and "
                              "puddle.vq.blockings")
    if "blocking_study" in cfg:
        study = cfg["blocking_study"]
        for key, maps in (("fig4_10.maps", study["fig4_10"]["maps"]),
                          ("fig4_11.n", [study["fig4_11"]["n"]])):
            for n in maps:
                if n not in puddle_n:
                    raise ConfigError(f"config key 'puddle.vq.blocking_study.{key}': map {n} is "
                                      f"not one of puddle.n = {puddle_n}")
        f411 = study["fig4_11"]
        if not f411["minus_J_steps"] and not f411["above_uncompressed"]:
            raise ConfigError("config key 'puddle.vq.blocking_study.fig4_11': give at least one "
                              "target in minus_J_steps or above_uncompressed")
    for name, spec in cfg.get("value_loss", {}).items():
        if spec["n"] not in puddle_n:
            raise ConfigError(f"config key 'puddle.vq.value_loss.{name}.n': {spec['n']} is not "
                              f"one of puddle.n = {puddle_n}")
    if "layered" in cfg:
        if "vqvi" not in cfg:
            raise ConfigError("config key 'puddle.vq.layered': needs puddle.vq.vqvi (DLVQ maps "
                              "are made of the VQ maps after value iteration)")
        for n in cfg["layered"]["table4_3"]["maps"]:
            finer = [m for m in sorted(puddle_n) if m > n]
            if n not in puddle_n or not finer:
                raise ConfigError(f"config key 'puddle.vq.layered.table4_3.maps': {n} needs to be "
                                  f"one of puddle.n = {puddle_n} with a finer map after it")
            if min(cfg["layered"]["table4_3"]["n_codewords"]) > finer[0]:
                raise ConfigError(f"config key 'puddle.vq.layered.table4_3.n_codewords': no N_c "
                                  f"up to the {finer[0]} vectors of map {finer[0]}, the VQ maps "
                                  f"for {n}")
    n10 = figs["fig3_10"]["n"]
    for k, b in enumerate(figs["fig3_10"]["blockings"]):
        _check_widths(f"puddle.vq.figures.fig3_10.blockings.{k}", n10, b)
        n_vectors = (n10 // (b[0] or n10)) * (n10 // (b[1] or n10))
        if figs["fig3_10"]["n_codewords"] > n_vectors:
            raise ConfigError(f"config key 'puddle.vq.figures.fig3_10.n_codewords': "
                              f"{figs['fig3_10']['n_codewords']} exceeds the {n_vectors} vectors "
                              f"of blocking {b} on n = {n10}")
    for n in figs["fig3_13"]["uncompressed"]:
        if n not in puddle_n:
            raise ConfigError(f"config key 'puddle.vq.figures.fig3_13.uncompressed': {n} is not "
                              f"one of puddle.n = {puddle_n}")


def _check_baselines(cfg: dict, puddle_n, vq) -> None:
    from .baselines.tree import thesis_node_counts

    if not vq or "layered" not in vq:
        raise ConfigError("config key 'puddle.baselines': needs puddle.vq with puddle.vq.vqvi and "
                          "puddle.vq.layered (the comparisons draw the VQ and DLVQ maps)")
    if "state_value" not in vq["distortions"] or [0, 1] not in vq["blockings"]:
        raise ConfigError("config key 'puddle.baselines': needs the state_value distortion and the "
                          "horizontal blocking [0, 1] in puddle.vq.distortions and "
                          "puddle.vq.blockings")
    vf = cfg["value_functions"]
    for key, maps, within, where in (
            ("value_functions.plain", vf["plain"], puddle_n, "puddle.n"),
            ("value_functions.interpolation", vf["interpolation"], puddle_n, "puddle.n"),
            ("value_functions.tile", vf["tile"], puddle_n, "puddle.n"),
            ("value_functions.fig2_15", vf["fig2_15"], vf["tile"],
             "puddle.baselines.value_functions.tile"),
            ("value_functions.fig2_17", vf["fig2_17"], puddle_n, "puddle.n"),
            ("trees.maps", cfg["trees"]["maps"], puddle_n, "puddle.n"),
            ("peers.maps", cfg["peers"]["maps"], vq["maps"], "puddle.vq.maps")):
        for n in maps:
            if n not in within:
                raise ConfigError(f"config key 'puddle.baselines.{key}': {n} is not one of "
                                  f"{where} = {list(within)}")
    f316 = cfg["trees"]["fig3_16"]
    if f316["n"] not in cfg["trees"]["maps"]:
        raise ConfigError(f"config key 'puddle.baselines.trees.fig3_16.n': {f316['n']} is not one "
                          f"of puddle.baselines.trees.maps = {cfg['trees']['maps']}")
    counts = thesis_node_counts(cfg["trees"]["max_nodes"])
    for k in f316["n_nodes"]:
        if k not in counts:
            raise ConfigError(f"config key 'puddle.baselines.trees.fig3_16.n_nodes': {k} is not an "
                              f"n 10^m up to puddle.baselines.trees.max_nodes = "
                              f"{cfg['trees']['max_nodes']}")


def _check_acrobot(cfg: dict) -> None:
    vq = cfg["vq"]
    if vq["map"] not in cfg["maps"]:
        raise ConfigError(f"config key 'acrobot.vq.map': {vq['map']!r} is not one of acrobot.maps = "
                          f"{sorted(cfg['maps'])}")
    grid = cfg["maps"][vq["map"]]
    n_vectors = grid["n_theta1"] // 2 * grid["n_theta2"]
    for c in vq["n_codewords"]:
        if c > n_vectors:
            raise ConfigError(f"config key 'acrobot.vq.n_codewords': {c} exceeds the {n_vectors} "
                              f"(theta1, theta2) slices of map {vq['map']!r}")
    for name in cfg.get("mapsearch", {}).get("maps", []):
        if name not in cfg["maps"]:
            raise ConfigError(f"config key 'acrobot.mapsearch.maps': {name!r} is not one of "
                              f"acrobot.maps = {sorted(cfg['maps'])}")
    fig5_14 = cfg["figures"]["fig5_14"]["n_codewords"]
    if fig5_14 not in vq["n_codewords"]:
        raise ConfigError(f"config key 'acrobot.figures.fig5_14.n_codewords': {fig5_14} is not "
                          f"one of acrobot.vq.n_codewords = {vq['n_codewords']}")


def _check_ball(cfg: dict) -> None:
    from .tasks.ball_blockings import blockings, grid_from

    grid = grid_from(cfg["grid"])
    vq = cfg["vq"]
    if grid.n_theta % vq["n_parts"]:
        raise ConfigError(f"config key 'ball.vq.n_parts': {vq['n_parts']} does not divide the "
                          f"{grid.n_theta} theta intervals of grid {cfg['grid']!r}")
    if vq["min_elements"] > vq["max_elements"]:
        raise ConfigError("config key 'ball.vq.min_elements': larger than ball.vq.max_elements")
    if not blockings(grid, vq["n_parts"], vq["min_elements"], vq["max_elements"]):
        raise ConfigError(f"config key 'ball.vq.min_elements': no blocking of grid "
                          f"{cfg['grid']!r} has between {vq['min_elements']} and "
                          f"{vq['max_elements']} elements")
    if "thesis_map" in cfg:
        from .tasks.ball_blockings import parse_blocking

        part = list(grid.shape)
        part[2] //= vq["n_parts"]
        widths = parse_blocking(cfg["thesis_map"]["blocking"])
        if any(n % w for w, n in zip(widths, part)):
            raise ConfigError(f"config key 'ball.thesis_map.blocking': {widths} does not divide "
                              f"the partition {tuple(part)} of grid {cfg['grid']!r}")


def _check_scoring(cfg: dict) -> None:
    from .tasks.scoring import GRIDS

    nx, ny = GRIDS[cfg["grid"]].shape5[:2]
    n_vectors = nx * nx * ny * ny      # Eq. 6.21: one vector per (x1, x2, y1, y2)
    if cfg["vq8"]["n_codewords"] > n_vectors:
        raise ConfigError(f"config key 'scoring.vq8.n_codewords': {cfg['vq8']['n_codewords']} "
                          f"exceeds the {n_vectors} vectors of grid {cfg['grid']!r}")


def _check_goalkeeper(cfg: dict) -> None:
    from .tasks.ball_blockings import blockings
    from .tasks.goalkeeper import blocking_width_choices, grid_from

    grid = grid_from(cfg["grid"])
    vq = cfg["vq"]
    if grid.n_theta % vq["n_parts"]:
        raise ConfigError(f"config key 'goalkeeper.vq.n_parts': {vq['n_parts']} does not divide "
                          f"the {grid.n_theta} theta intervals of grid {cfg['grid']!r}")
    if not blockings(grid, vq["n_parts"], vq["min_elements"], vq["max_elements"],
                     blocking_width_choices(grid, vq["n_parts"])):
        raise ConfigError(f"config key 'goalkeeper.vq.min_elements': no blocking of grid "
                          f"{cfg['grid']!r} has between {vq['min_elements']} and "
                          f"{vq['max_elements']} elements")
