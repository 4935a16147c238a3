"""The Snakemake workflow plans every chapter-4 target (dry run, nothing is executed), and each
rule's script only uses the input, output and params names that the rule declares."""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TARGETS = ["results/puddle/fig4_1.png", "results/puddle/fig4_15.png",
           "results/puddle/table4_3.csv", "results/puddle/fig4_11.png",
           "results/puddle/fig4_10.png", "all"]
RULES = ["puddle_fig4_1_3", "puddle_fig4_15", "puddle_table4_3", "puddle_tune_dlvq",
         "puddle_fig4_11", "puddle_fig4_10", "puddle_dlvq"]


@pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake is not installed")
def test_dry_run_plans_the_chapter_4_targets(tmp_path):
    """Run in an empty directory (-d): nothing exists yet, so every job is planned, and the
    checkout's own results/ and .snakemake/ are left alone."""
    cmd = ["snakemake", "-n", "--nolock", "--cores", "1", "-s", str(ROOT / "Snakefile"),
           "--configfile", str(ROOT / "config" / "test.yaml"), "--directory", str(tmp_path),
           *TARGETS]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    for rule in RULES:
        assert re.search(rf"^rule {rule}:", out, re.M), f"{rule} not planned\n{out[-3000:]}"
    # Table 4.3 pairs the uncompressed 10^2 map with the next finer map, 20^2
    tune = out[out.index("rule puddle_tune_dlvq:"):]
    tune = tune[:tune.index("wildcards:")]
    assert "results/puddle/tuned/n10.zarr" in tune and "results/puddle/n20/mdp.zarr" in tune
    assert "results/puddle/n10/evaluation.json" in tune
    assert "distortion~state_value/distortion.zarr" in tune and "n~20/wx~20/wy~1" in tune
    # one DLVQ job per map of vq.vqvi.maps (10 and 20 in config/test.yaml)
    assert len(re.findall(r"^rule puddle_dlvq:", out, re.M)) == 2
    assert not any(p.name == "results" and any(p.iterdir()) for p in tmp_path.iterdir()
                   if p.is_dir()), "a dry run must not write results"


BASELINE_TARGETS = [f"results/puddle/{name}" for name in
                    ("fig2_15.png", "fig2_17.png", "fig2_18.png", "fig3_16.png", "fig3_17.png",
                     "fig3_18.png", "table3_2.csv", "fig4_16.png", "peers.png")]


def _dry_run(tmp_path, targets):
    """(output, count of planned jobs per rule) of a dry run of config/test.yaml."""
    cmd = ["snakemake", "-n", "--nolock", "--cores", "1", "-s", str(ROOT / "Snakefile"),
           "--configfile", str(ROOT / "config" / "test.yaml"), "--directory", str(tmp_path),
           *targets]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    return out, lambda rule: len(re.findall(rf"^rule {rule}:", out, re.M))


@pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake is not installed")
def test_dry_run_plans_the_baseline_targets(tmp_path):
    out, count = _dry_run(tmp_path, BASELINE_TARGETS)
    # config/test.yaml: plain and interpolated 10^2, 20^2; tile coding of 10^2
    assert count("puddle_value_function_agents") == 5
    assert count("puddle_tile_values") == 1
    assert count("puddle_trees") == 2 and count("puddle_peers") == 2
    for rule in ("puddle_fig2_15_17", "puddle_fig2_18", "puddle_fig3_16", "puddle_fig3_17_18",
                 "puddle_table3_2", "puddle_peers_compare", "compile_baseline_kernels"):
        assert count(rule) == 1, rule
    assert "results/puddle/baselines/value_functions/tile/n~10.csv" in out
    # not in the default target unless baselines.in_all
    plain, _ = _dry_run(tmp_path, ["all"])
    assert "puddle_peers" not in plain


ACROBOT_TARGETS = [f"results/acrobot/{name}" for name in
                   ("table5_4.csv", "table5_5.csv", "table5_6.csv", "fig5_2.png", "fig5_4.png",
                    "fig5_7.png", "fig5_15.png")]


@pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake is not installed")
def test_dry_run_plans_the_acrobot_targets(tmp_path):
    out, count = _dry_run(tmp_path, ACROBOT_TARGETS)
    # config/test.yaml: maps normal and coarse_b, plus the 2-bit minimum map (no store)
    assert count("acrobot_transitions") == 2 and count("acrobot_value_iteration") == 2
    assert count("acrobot_evaluate") == 3
    for rule in ("acrobot_table5_4", "acrobot_compress", "acrobot_vq_tables", "acrobot_figures"):
        assert count(rule) == 1, rule
    assert "results/acrobot/minimum/evaluation.json" in out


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


def test_scripts_use_only_declared_names():
    missing = []
    n_rules = 0
    for smk in sorted((ROOT / "workflow" / "rules").glob("*.smk")):
        for rule, spec in _rules(smk.read_text()).items():
            script = (smk.parent / spec["script"]).resolve()
            assert script.exists(), f"{rule}: no script {script}"
            n_rules += 1
            for kind, name in sorted(_used(script.read_text())):
                if name not in spec.get(kind, set()):
                    missing.append(f"{smk.name}:{rule} {script.name} uses snakemake.{kind}.{name}")
    assert n_rules >= 30
    assert not missing, "\n".join(missing)
