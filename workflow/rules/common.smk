# Shared by every stage: config validation, target lists, code hashes, kernel warm-up.
import os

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

PUDDLE_TARGETS = [
    f"{PUDDLE_DIR}/fig2_9.png",
    f"{PUDDLE_DIR}/fig2_10.png",
    f"{PUDDLE_DIR}/fig2_11.png",
    f"{PUDDLE_DIR}/fig2_12.txt",
    f"{PUDDLE_DIR}/fig2_13.csv",
    f"{PUDDLE_DIR}/fig2_13.png",
]
ALL_TARGETS = PUDDLE_TARGETS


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
