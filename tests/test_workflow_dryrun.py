"""The Snakemake workflow plans every chapter-4 target (dry run, nothing is executed), and each
rule's script is named after it and only uses the input, output and params names that the rule
declares. The rules live in one folder per task, grid values in paths as name~value."""
from __future__ import annotations

import re
import shutil
import subprocess
from types import SimpleNamespace
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
CHAPTER4_TARGETS = ["results/puddle/fig4_1.png", "results/puddle/fig4_15.png",
                    "results/puddle/table4_3.csv", "results/puddle/fig4_11.png",
                    "results/puddle/fig4_10.png"]
CHAPTER4_RULES = ["puddle_fig4_1_3", "puddle_fig4_15", "puddle_table4_3", "puddle_tune_dlvq",
                  "puddle_fig4_11", "puddle_fig4_10", "puddle_dlvq"]
BASELINE_TARGETS = [f"results/puddle/{name}" for name in
                    ("fig2_15.png", "fig2_17.png", "fig2_18.png", "fig3_16.png", "fig3_17.png",
                     "fig3_18.png", "table3_2.csv", "fig4_16.png", "peers.png")]
ACROBOT_TARGETS = [f"results/acrobot/{name}" for name in
                   ("table5_4.csv", "table5_5_times.csv", "table5_6.csv", "fig5_2.png", "fig5_4.png",
                    "fig5_7.png", "fig5_15.png", "table7_5.csv")]
needs_snakemake = pytest.mark.skipif(shutil.which("snakemake") is None,
                                     reason="snakemake is not installed")


def _dry_run(directory, targets):
    """(output, count of planned jobs per rule) of a dry run of config/test.yaml in an empty
    directory (-d): nothing exists yet, so every job is planned, and the checkout's own
    results/ and .snakemake/ are left alone."""
    cmd = ["snakemake", "-n", "--nolock", "--cores", "1", "-s", str(ROOT / "Snakefile"),
           "--configfile", str(ROOT / "config" / "test.yaml"), "--directory", str(directory),
           *targets]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    assert not any(p.name == "results" and any(p.iterdir()) for p in Path(directory).iterdir()
                   if p.is_dir()), "a dry run must not write results"
    # a group job's members (rules with `group:`) are indented under "Group job ..."
    return out, lambda rule: len(re.findall(rf"^[ \t]*rule {rule}:", out, re.M))


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """One dry run of every task's targets (each job is planned once, whichever target asks)."""
    return _dry_run(tmp_path_factory.mktemp("dry"),
                    ["all", "ball", "scoring", "goalkeeper", "summary", "thesis_figures",
                     *CHAPTER4_TARGETS,
                     *BASELINE_TARGETS,
                     *ACROBOT_TARGETS, "mapsearch_acrobot", "mapsearch_ball"])


@needs_snakemake
def test_the_quality_mode_targets_plan_each_map_and_loss(planned):
    """mapsearch_acrobot and mapsearch_ball: one search per map and loss of the config."""
    out, count = planned
    assert count("acrobot_mapsearch") == 1 and count("ball_mapsearch") == 1
    assert "results/acrobot/mapsearch/map~coarse_b/loss~1/fronts.png" in out
    assert "results/ball/mapsearch/loss~1/fronts.png" in out


@needs_snakemake
def test_dry_run_plans_the_chapter_4_targets(planned):
    out, count = planned
    for rule in CHAPTER4_RULES:
        assert count(rule), f"{rule} not planned\n{out[-3000:]}"
    # Table 4.3 pairs the uncompressed 10^2 map with the next finer map, 20^2
    tune = out[out.index("rule puddle_tune_dlvq:"):]
    tune = tune[:tune.index("wildcards:")]
    assert "results/puddle/tuned/n~10.zarr" in tune and "results/puddle/n~20/mdp.zarr" in tune
    assert "results/puddle/n~10/evaluation.json" in tune
    assert "distortion~state_value/distortion.zarr" in tune and "n~20/wx~20/wy~1" in tune
    # one DLVQ job per map of puddle.vq.vqvi.maps (10 and 20 in config/test.yaml)
    assert count("puddle_dlvq") == 2


@needs_snakemake
def test_dry_run_plans_the_baseline_targets(planned, tmp_path):
    out, count = planned
    # config/test.yaml: plain and interpolated 10^2, 20^2; tile coding of 10^2
    assert count("puddle_value_function_agents") == 5
    assert count("puddle_tile_values") == 1
    assert count("puddle_trees") == 2 and count("puddle_peers") == 2
    assert count("puddle_kdtree") == 2 and count("puddle_searched") == 2
    for rule in ("puddle_fig2_15_17", "puddle_fig2_18", "puddle_fig3_16", "puddle_fig3_17_18",
                 "puddle_table3_2", "puddle_peers_compare", "compile_baseline_kernels"):
        assert count(rule) == 1, rule
    assert "results/puddle/baselines/value_functions/kind~tile/n~10.csv" in out
    # not in the default target unless puddle.baselines.in_all
    plain, _ = _dry_run(tmp_path, ["all"])
    assert "puddle_peers" not in plain and "acrobot_" not in plain and "ball_" not in plain
    assert "summary_tables" not in plain
    assert "goalkeeper_" not in plain


@needs_snakemake
def test_dry_run_plans_the_acrobot_targets(planned):
    out, count = planned
    # config/test.yaml: maps normal and coarse_b, plus the 2-bit minimum map (no store)
    assert count("acrobot_transitions") == 2 and count("acrobot_value_iteration") == 2
    assert count("acrobot_evaluate") == 3
    for rule in ("acrobot_table5_4", "acrobot_vq_tables", "acrobot_figures", "acrobot_measures"):
        assert count(rule) == 1, rule
    # one VQ store per distortion measure (Table 7.5), control_input too
    assert count("acrobot_compress") == 3
    assert "results/acrobot/vq/distortion~control_input/evaluation.csv" in out
    assert "results/acrobot/map~minimum/evaluation.json" in out
    assert "results/logs/acrobot/map~normal/value_iteration.log" in out


@needs_snakemake
def test_dry_run_plans_the_ball_targets(planned):
    out, count = planned
    # config/test.yaml: the coarse grid, 20 to 200 elements per vector
    assert count("ball_compress") == 17 and count("ball_vq_tables") == 1
    assert "results/ball/vq/blocking~w1-1-4-3-5/labels.npz" in out
    assert "results/logs/ball/vq/blocking~w1-1-4-3-5/compress.log" in out


@needs_snakemake
def test_dry_run_plans_the_scoring_targets(planned):
    out, count = planned
    for rule in ("scoring_tables", "scoring_value_iteration_5d", "scoring_table6_14",
                 "scoring_figures_5d"):
        assert count(rule) == 1, rule
    assert "results/scoring/table6_14.csv" in out and "results/scoring/fig6_26.png" in out


@needs_snakemake
def test_dry_run_plans_the_summary_tables(planned):
    """Ch. 7's tables: the puddle world's results (in the default run) are inputs; the tasks
    made on demand are read when present, so they are not planned for the summary's sake."""
    out, count = planned
    assert count("summary_tables") == 1
    job = out[out.index("rule summary_tables:"):]
    job = job[:job.index("jobid:")]
    assert "results/puddle/table3_1.csv" in job and "results/puddle/fig7_1.csv" in job
    assert "results/puddle/table4_3.csv" in job              # Table 7.1 takes its rows
    assert "results/puddle/n~10/vi.zarr" in job and "results/acrobot" not in job
    assert "results/summary/table7_7.csv" in job and "results/logs/summary/tables.log" in job


@needs_snakemake
def test_dry_run_plans_the_thesis_figures(planned):
    """Fig. 1.14 takes every task's map; Fig. 3.19, 5.13 and A.1 come from their tasks' rules."""
    out, count = planned
    for rule in ("summary_fig1_14", "puddle_fig3_19", "puddle_figA_1", "acrobot_figures"):
        assert count(rule) == 1, rule
    job = out[out.index("rule summary_fig1_14:"):]
    job = job[:job.index("jobid:")]
    for store in ("results/puddle/n~20/vi.zarr", "results/acrobot/map~normal/vi.zarr",
                  "results/ball/vi.zarr"):
        assert store in job, store


@needs_snakemake
def test_dry_run_plans_the_goalkeeper_targets(planned):
    out, count = planned
    for rule in ("goalkeeper_tables", "goalkeeper_value_iteration", "goalkeeper_figures"):
        assert count(rule) == 1, rule
    for name in ("tableC_2.csv", "figC_4.csv", "figC_4.png", "figC_5.png", "figC_6.png",
                 "evaluation.csv"):
        assert f"results/goalkeeper/{name}" in out, name
    assert "results/benchmarks/goalkeeper/value_iteration.tsv" in out


@needs_snakemake
def test_every_planned_path_names_grid_values_one_way(planned):
    """Grid values appear in paths as name~value only (n~40, not n40/ or a bare value)."""
    out, _ = planned
    paths = set(re.findall(r"results/[\w~./-]+", out))
    assert any("/n~10/" in p for p in paths) and any("map~normal" in p for p in paths)
    odd = sorted(p for p in paths if re.search(r"/n\d|_n\d|/w\d|/(normal|coarse_b|minimum)/", p))
    assert not odd, odd


# ----------------------------------------------------------------------------- rule <-> script
def _rules(text):
    """{rule name: {section: set of declared names, 'script': path}} of one .smk file."""
    out = {}
    for m in re.finditer(r"^([ \t]*)rule (\w+):\n((?:\1[ \t]+.*\n|[ \t]*\n)*)", text, re.M):
        indent, name, body = len(m.group(1)), m.group(2), m.group(3)
        sections, current = {}, None
        for line in body.splitlines():
            depth = len(line) - len(line.lstrip())
            head = re.match(r"^\s+(\w+):\s*(.*)$", line)
            if head and depth == indent + 4:
                current = head.group(1)
                sections[current] = {"names": set(), "text": head.group(2)}
                continue
            if current and line.strip():
                sections[current]["text"] += " " + line.strip()
                key = re.match(r"^\s+(\w+)\s*=", line)
                if key and depth == indent + 8:
                    sections[current]["names"].add(key.group(1))
        if "script" in sections:
            out[name] = {k: v["names"] for k, v in sections.items()}
            out[name]["script"] = re.search(r'"([^"]+)"', sections["script"]["text"]).group(1)
    return out


def _used(script_text):
    """(kind, name) for every snakemake.<kind>.<name>, also through aliases like
    ``p = snakemake.params`` or ``i, o = snakemake.input, snakemake.output``."""
    aliases = {}
    for m in re.finditer(r"^([\w ,]+?)\s*=\s*(.+)$", script_text, re.M):
        names = [x.strip() for x in m.group(1).split(",")]
        values = [x.strip() for x in m.group(2).split(",")]
        for a, v in zip(names, values):
            k = re.fullmatch(r"snakemake\.(input|output|params)", v)
            if k:
                aliases[a] = k.group(1)
    used = {(k, n) for k, n in re.findall(r"snakemake\.(input|output|params)\.(\w+)", script_text)}
    for a, kind in aliases.items():
        used |= {(kind, n) for n in re.findall(rf"\b{re.escape(a)}\.(\w+)", script_text)}
    return used


def test_parser_reads_a_rule_and_its_aliases():
    smk = ("if X:\n\n    rule r1:\n        input:\n            a=f(1),\n            b=g(2,\n"
           "                  c=3),\n        params:\n            p=1,\n        script:\n"
           "            \"../scripts/r1.py\"\n")
    rules = _rules(smk)
    assert rules == {"r1": {"input": {"a", "b"}, "params": {"p"}, "script": "../scripts/r1.py"}}
    used = _used("i, o, ch = snakemake.input, snakemake.output, snakemake.params.p\n"
                 "q = snakemake.params\nf(i.a, o.x, q.p, snakemake.input.b)\n")
    assert used == {("input", "a"), ("output", "x"), ("params", "p"), ("input", "b")}


RULE_FILES = sorted((ROOT / "workflow" / "rules").rglob("*.smk"))


def test_rules_live_in_one_folder_per_task():
    """Only what every task shares sits beside the task folders; each folder has its common.smk
    and the Snakefile includes every rule file, in that order."""
    top = ROOT / "workflow" / "rules"
    assert sorted(p.name for p in top.glob("*.smk")) == ["common.smk"]
    tasks = sorted(p.name for p in top.iterdir() if p.is_dir())
    assert tasks == ["acrobot", "ball", "goalkeeper", "loc", "puddle", "scoring", "summary",
                     "task"]
    for task in tasks:
        assert (top / task / "common.smk").exists()
    snakefile = (ROOT / "Snakefile").read_text()
    included = re.findall(r'^include: "(.+)"$', snakefile, re.M)
    assert sorted(included) == sorted(str(p.relative_to(ROOT)) for p in RULE_FILES)
    for task in tasks:
        mine = [i for i in included if f"/{task}/" in i]
        assert mine[0].endswith(f"{task}/common.smk"), mine
    # the Snakefile itself: the config file, the includes and rule all, nothing else
    statements = [line for line in snakefile.splitlines() if line and not line[0].isspace()
                  and not line.startswith("#")]
    assert [s for s in statements if not s.startswith("include: ")] == [
        'configfile: "config.yaml"', "rule all:"]


def _all_rules():
    """(rule file, rule name, spec) of every rule that runs a script."""
    return [(smk, rule, spec) for smk in RULE_FILES for rule, spec in _rules(smk.read_text()).items()]


def test_every_rule_has_its_script_log_and_benchmark():
    rules = _all_rules()
    assert len(rules) >= 60
    assert len({rule for _, rule, _ in rules}) == len(rules), "a rule name used twice"
    for smk, rule, spec in rules:
        script = Path(spec["script"])
        assert script.name == f"{rule}.py", f"{smk.name}:{rule} runs {script.name}"
        assert (smk.parent / script).resolve().exists(), f"{rule}: no script {script}"
        assert "log" in spec and "benchmark" in spec, f"{smk.name}:{rule} lacks a log or benchmark"
    scripts = {p.name for p in (ROOT / "workflow" / "scripts").glob("*.py")}
    assert scripts == {f"{rule}.py" for _, rule, _ in rules}, "a script no rule runs"


@pytest.fixture(scope="module")
def every_task_workflow(tmp_path_factory):
    """The parsed workflow of config/test.yaml with every in_all set: all targets are listed."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import ConfigSettings, OutputSettings, ResourceSettings

    config = yaml.safe_load((ROOT / "config" / "test.yaml").read_text())

    def every(section):
        for key, value in section.items():
            if key == "in_all":
                section[key] = True
            elif isinstance(value, dict):
                every(value)
    every(config)
    directory = tmp_path_factory.mktemp("every")
    (directory / "every.yaml").write_text(yaml.safe_dump(config))
    with SnakemakeApi(OutputSettings()) as api:
        workflow = api.workflow(snakefile=ROOT / "Snakefile", workdir=directory,
                                resource_settings=ResourceSettings(cores=1),
                                config_settings=ConfigSettings(
                                    configfiles=[directory / "every.yaml"]))._workflow
        yield workflow


@needs_snakemake
def test_every_target_is_in_the_report_with_a_caption(every_task_workflow):
    """Every target of the run (and the summary's) is marked for the report in its task's
    category with a thesis section, and its caption file exists."""
    from snakemake.io import get_flag_value, is_flagged

    names = every_task_workflow.globals
    targets = names["ALL_TARGETS"] + names["SUMMARY_TARGETS"] + names["THESIS_FIGURES"]
    assert len(targets) >= 120
    categories = names["REPORT_CATEGORIES"]
    unreported = []
    for target in targets:
        items = [item for rule in every_task_workflow.rules for item in rule.output
                 if item.match(target)]
        assert len(items) == 1, f"{target}: made by {len(items)} rules"
        if not is_flagged(items[0], "report"):
            unreported.append(target)
            continue
        flag = get_flag_value(items[0], "report")
        task = target.split("/")[1]
        category = flag.category          # a function of the wildcards where a path has them
        if callable(category):
            category = category(SimpleNamespace(**items[0].match(target).groupdict()))
        assert category == categories[task] and flag.subcategory, target
        caption = Path(flag.caption.get_path_or_uri(secret_free=True))
        assert caption.is_file(), f"{target}: no caption {caption}"
        assert caption.read_text().strip(), f"{target}: empty caption {caption}"
    assert not unreported, "not in the report: " + ", ".join(unreported)


def test_scripts_use_only_declared_names():
    missing = []
    n_rules = 0
    for smk in RULE_FILES:
        for rule, spec in _rules(smk.read_text()).items():
            script = (smk.parent / spec["script"]).resolve()
            assert script.exists(), f"{rule}: no script {script}"
            n_rules += 1
            for kind, name in sorted(_used(script.read_text())):
                if name not in spec.get(kind, set()):
                    missing.append(f"{smk.name}:{rule} {script.name} uses snakemake.{kind}.{name}")
    assert n_rules >= 30
    assert not missing, "\n".join(missing)
