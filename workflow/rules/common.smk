# Shared by every stage: config validation, target lists, code hashes, kernel warm-up.
import os

import pandas as pd
from snakemake.utils import Paramspace

from vqmdp.codehash import code_hash
from vqmdp.config import validate_config

validate_config(config, os.path.join(workflow.basedir, "workflow", "schemas", "config.schema.yaml"))

PUDDLE = config["puddle"]
PUDDLE_N = PUDDLE["n"]
PUDDLE_DIR = "results/puddle"
LOGS = "results/logs"
BENCH = "results/benchmarks"

wildcard_constraints:
    n=r"\d+",
    wx=r"\d+",
    wy=r"\d+",
    distortion=r"[a-z_]+",

PUDDLE_TARGETS = [
    f"{PUDDLE_DIR}/fig2_9.png",
    f"{PUDDLE_DIR}/fig2_10.png",
    f"{PUDDLE_DIR}/fig2_11.png",
    f"{PUDDLE_DIR}/fig2_12.txt",
    f"{PUDDLE_DIR}/fig2_13.csv",
    f"{PUDDLE_DIR}/fig2_13.png",
    f"{PUDDLE_DIR}/table4_1.csv",
    f"{PUDDLE_DIR}/fig4_8.png",
]
ALL_TARGETS = PUDDLE_TARGETS


def _vq_grid(cfg):
    """(n, w_x, w_y, distortion) of every VQ store: the configured grid plus Fig. 3.10's."""
    rows = [(n, b[0] or n, b[1] or n, m) for n in cfg["maps"] for b in cfg["blockings"]
            for m in cfg["distortions"]]
    f = cfg["figures"]["fig3_10"]
    rows += [(f["n"], b[0] or f["n"], b[1] or f["n"], "state_value") for b in f["blockings"]]
    rows = sorted(set(rows))
    return pd.DataFrame(rows, columns=["n", "wx", "wy", "distortion"])


VQ = config.get("vq")
VQ_DIR = f"{PUDDLE_DIR}/vq"
if VQ:
    VQ_SPACE = Paramspace(_vq_grid(VQ))
    VQ_TARGETS = [
        f"{PUDDLE_DIR}/{name}"
        for name in ("fig3_10.png", "fig3_11.csv", "fig3_11.png", "table3_1.csv", "fig3_12.png",
                     "fig3_13.png", "fig7_1.csv", "fig7_1.png", "fig7_2.png", "vq_maps.csv")
    ]
    ALL_TARGETS = ALL_TARGETS + VQ_TARGETS
VQVI = VQ.get("vqvi") if VQ else None
if VQVI:
    ALL_TARGETS = ALL_TARGETS + [f"{PUDDLE_DIR}/fig4_6.csv", f"{PUDDLE_DIR}/fig4_6.png",
                                 f"{PUDDLE_DIR}/fig4_7.png"]


VALUE_LOSS = VQ.get("value_loss") if VQ else None
if VALUE_LOSS:
    ALL_TARGETS = ALL_TARGETS + [f"{PUDDLE_DIR}/{name}" for name in
                                 ("fig4_1.png", "fig4_2.png", "fig4_3.png", "fig4_1_3.csv")]
BLOCKING = VQ.get("blocking_study") if VQ else None
if BLOCKING:
    BLOCKING_N = BLOCKING["fig4_11"]["n"]
    if BLOCKING["in_all"]:
        ALL_TARGETS = ALL_TARGETS + [f"{PUDDLE_DIR}/{name}" for name in
                                     ("fig4_10.csv", "fig4_10.png", "fig4_11.csv", "fig4_11.png")]


def divisors(n):
    return [d for d in range(1, n + 1) if n % d == 0]


LAYERED = VQ.get("layered") if VQ else None
if LAYERED:
    ALL_TARGETS = ALL_TARGETS + [f"{PUDDLE_DIR}/{name}" for name in
                                 ("fig4_15.csv", "fig4_15.png", "table4_2.csv", "table4_3.csv")]


BASELINES = config.get("baselines")
BASELINES_DIR = f"{PUDDLE_DIR}/baselines"
BASELINE_TARGETS = [f"{PUDDLE_DIR}/{name}" for name in
                    ("fig2_15.png", "fig2_17.png", "fig2_18.csv", "fig2_18.png", "fig3_16.png",
                     "fig3_17.csv", "fig3_17.png", "fig3_18.png", "table3_2.csv", "fig4_16.png",
                     "peers.csv", "peers.png", "peers_smallest.csv")]
if BASELINES and BASELINES["in_all"]:
    ALL_TARGETS = ALL_TARGETS + BASELINE_TARGETS


ACROBOT = config.get("acrobot")
ACROBOT_DIR = "results/acrobot"
# Fig. 5.7-5.12: the VQ maps of N_c = 32 ... 1; Fig. 5.16: the N_c = 128 codebook
ACROBOT_VQ_FIGURES = {"fig5_7": 32, "fig5_8": 16, "fig5_9": 8, "fig5_10": 4, "fig5_11": 2,
                      "fig5_12": 1, "fig5_16": 128}
if ACROBOT:
    ACROBOT_VQ_FIGURES = {k: c for k, c in ACROBOT_VQ_FIGURES.items()
                          if c in ACROBOT["vq"]["n_codewords"]}
    ACROBOT_MEASURES = ["state_value", "difference_count", "control_input"]
    ACROBOT_TARGETS = [f"{ACROBOT_DIR}/{name}" for name in
                       ["table5_4.csv", "table5_5.csv", "table5_6.csv", "fig5_2.png", "fig5_3.png",
                        "fig5_4.png", "fig5_5.png", "fig5_14.png", "fig5_15.png", "table7_5.csv",
                        "fig7_3.png", "fig7_4.png", "tableA_1.csv", "tableA_2.csv",
                        "tableA_3.csv"]
                       + [f"{k}.png" for k in ACROBOT_VQ_FIGURES]]
    if ACROBOT["in_all"]:
        ALL_TARGETS = ALL_TARGETS + ACROBOT_TARGETS


BALL = config.get("ball")
BALL_DIR = "results/ball"
if BALL:
    from vqmdp.experiments.ball import grid_from as _ball_grid
    from vqmdp.experiments.ball_vq import blocking_name as _ball_name
    from vqmdp.experiments.ball_vq import blockings as _ball_blockings

    BALL_GRID = _ball_grid(BALL["grid"], BALL["final_rule"]).to_dict()
    BALL_BLOCKINGS = [_ball_name(w) for w in _ball_blockings(
        _ball_grid(BALL["grid"]), BALL["vq"]["n_parts"], BALL["vq"]["min_elements"],
        BALL["vq"]["max_elements"])]
    from vqmdp.experiments.ball_vq import xy_blocking as _ball_xy

    BALL_XY_BLOCKING = _ball_name(_ball_xy(_ball_grid(BALL["grid"]), BALL["vq"]["n_parts"]))
    BALL_TARGETS = [f"{BALL_DIR}/{name}" for name in
                    ["table6_3a.csv", "table6_3b.csv", "fig6_10.csv", "fig6_10.png",
                     "table6_4.csv", "fig6_11.png", "fig6_12.png", "fig6_13.png",
                     "evaluation.json", "table6_5.csv", "fig6_14.csv", "fig6_14.png",
                     "table6_6.csv", "table6_7.csv", "table6_8.csv", "fig6_15.csv",
                     "fig6_15.png", "fig6_16.png", "fig6_17.png", "chosen.json",
                     "table6_9.csv"]]
    if BALL["in_all"]:
        ALL_TARGETS = ALL_TARGETS + BALL_TARGETS


def finer_map(n):
    """The next finer puddle map after n (Tables 4.2 and 4.3 pair each map with it)."""
    return min(m for m in PUDDLE_N if m > int(n))


def horizontal_state_value(n, kind):
    """A store of the state-value, horizontal-blocking VQ maps of map n."""
    return f"{VQ_DIR}/n~{n}/wx~{n}/wy~1/distortion~state_value/{kind}"


def vq_store(kind, **select):
    """Paths of one kind of VQ output for the grid rows matching ``select``."""
    df = VQ_SPACE.dataframe
    for key, value in select.items():
        df = df[df[key] == value]
    return [f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern.format(**row)}/{kind}" for row in
            df.to_dict("records")]


def puddle_store(kind):
    return [f"{PUDDLE_DIR}/n{n}/{kind}" for n in PUDDLE_N]


rule compile_kernels:
    output:
        "results/.kernels.txt",
    params:
        code=code_hash("vqmdp.experiments.warmup"),
    log:
        f"{LOGS}/compile_kernels.log",
    benchmark:
        f"{BENCH}/compile_kernels.tsv"
    script:
        "../scripts/compile_kernels.py"


onsuccess:
    print("\nvqmdp: done. Tables and figures are in results/ (listed in results/README.md):")
    for target in ALL_TARGETS:
        if os.path.exists(target):
            print(f"  {target}")
