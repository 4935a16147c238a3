# Shared by every task: config validation, where logs and benchmarks go, the default target list.
# Each task's folder (puddle/, acrobot/, ball/) holds its config, targets and path helpers in
# common.smk and its rules, one file per stage. Paths name grid values as name~value
# (Paramspace's style: n~40, map~normal, blocking~w1-3-6-9-15).
import math
import os

from vqmdp.codehash import code_hash, source_hash
from vqmdp.config import puddle_vq_evaluation, validate_config

# a task module given as a relative path is found beside the Snakefile too (snakemake -d ...)
os.environ["VQMDP_TASK_PATH"] = os.pathsep.join(
    p for p in (workflow.basedir, os.environ.get("VQMDP_TASK_PATH")) if p)
validate_config(config)  # the schema shipped in the vqmdp package
# numba's parallel kernels run on OpenMP threads, which by default spin while they wait; on a
# busy machine that spinning takes CPU from the other jobs (measured: puddle_evaluate_vqvi 4 %
# less CPU and 8 % less wall passive, at load 5). Every job inherits it; a user's setting wins.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

LOGS = "results/logs"
BENCH = "results/benchmarks"
ALL_TARGETS = []  # each task adds the targets its config puts in the default run


def logfile(name):
    """A rule's log, results/logs/<task>/<grid values>/<step>.log (wildcards allowed); ``name``
    may also be a path under results/, as a store's folder gives: results/puddle/n~40/transitions
    logs to results/logs/puddle/n~40/transitions.log."""
    return f"{LOGS}/{name.removeprefix('results/')}.log"


# The HTML report (snakemake --report results/report.html): one category per task, the thesis
# section as subcategory, and each file's caption in workflow/report/<task>/<name>.rst naming the
# table or figure it reproduces and the thesis's value. Captions are Jinja templates: a rule
# whose output has a wildcard renders one caption per value (snakemake.wildcards).
REPORT_CATEGORIES = {"puddle": "Puddle world (ch. 2-4)", "acrobot": "Acrobot (ch. 5)",
                     "ball": "Going to ball (Sec. 6.2)", "scoring": "Scoring by two robots (Sec. 6.3-6.6)",
                     "goalkeeper": "Goalkeeper (App. C)", "summary": "Summary (ch. 7)",
                     "loc": "Localisation (App. B, Sec. 6.2.6)",
                     "gym": "Gymnasium tasks (beyond the thesis)",
                     "task": "User tasks (beyond the thesis)"}
report: "../report/workflow.rst"


def reported(path, section, caption=None):
    """``path`` (results/<task>/<name>.<ext>) marked for the report under ``section``; its
    caption is workflow/report/<task>/<caption or name>.rst."""
    task, name = path.removeprefix("results/").split("/", 1)
    stem = caption or name.split("/")[-1].split(".")[0]
    return report(path, caption=f"../../report/{task}/{stem}.rst",
                  category=REPORT_CATEGORIES[task], subcategory=section)


def benchfile(name):
    """A rule's benchmark: the same name as its log, under results/benchmarks/."""
    return f"{BENCH}/{name.removeprefix('results/')}.tsv"


# ----------------------------------------------------------------------------- resources
# Every rule that runs a job declares what it needs, so that a cluster's scheduler (README
# "Running on a cluster") neither kills it nor keeps it waiting for more than it uses:
#
#     threads: 1                 # numba threads it uses (2 for the parallel kernels)
#     resources:
#         mem_mb=JOB_MB,         # resident memory at its peak, MB
#         runtime=JOB_MIN,       # wall clock, minutes
#
# JOB_MB and JOB_MIN suit a job that loads the package and small arrays (measured 140-600 MiB
# and seconds to a few minutes). A job whose memory or time grows with its grid says so with
# mem_mb() and runtime() of the bytes it holds and the seconds it takes at that size, as
# functions of the grid (of the wildcards, `lambda wc: ...`, where the grid is one). The
# figures behind each rule's values are in workflow/measured_peaks.tsv (the max_rss and s
# columns of results/benchmarks/ files, with the config and machine they came from);
# tests/test_resources.py checks that every rule of the workflow declares all three and that
# no declared value is below a recorded peak. A new rule: declare them, run it once, add its
# benchmark's row to measured_peaks.tsv.
JOB_MB = 2000
JOB_MIN = 30


def mem_mb(n_bytes=0.0, base_mb=JOB_MB, margin=1.5):
    """MB to request: base_mb (interpreter, libraries, small arrays) plus ``margin`` times the
    ``n_bytes`` of arrays the job holds at its peak."""
    return int(math.ceil(base_mb + margin * n_bytes / 1e6))


def runtime(seconds=0.0, base_min=JOB_MIN, margin=3.0):
    """Minutes to request: base_min plus ``margin`` times the ``seconds`` the work takes (on
    the project's 2-core machine; a cluster's cores are rarely slower)."""
    return int(math.ceil(base_min + margin * seconds / 60.0))


onsuccess:
    print("\nvqmdp: done. Tables and figures are in results/ (listed in results/README.md):")
    for target in ALL_TARGETS:
        if os.path.exists(target):
            print(f"  {target}")


# ----------------------------------------------------------------------------- map search
def mapsearch_outputs(folder):
    """The files of `vqmdp compress --max-loss` (vqmdp.experiments.mapsearch) in ``folder``
    beside its figure (the rule's ``png``, the one its script names)."""
    return {"answer": f"{folder}/answer.json", "fronts": f"{folder}/fronts.csv",
            "tried": f"{folder}/tried.csv", "chosen": directory(f"{folder}/chosen.zarr"),
            "c": directory(f"{folder}/c")}
