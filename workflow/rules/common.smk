# Shared by every task: config validation, where logs and benchmarks go, the default target list.
# Each task's folder (puddle/, acrobot/, ball/) holds its config, targets and path helpers in
# common.smk and its rules, one file per stage. Paths name grid values as name~value
# (Paramspace's style: n~40, map~normal, blocking~w1-3-6-9-15).
import os

from vqmdp.codehash import code_hash
from vqmdp.config import validate_config

# a task module given as a relative path is found beside the Snakefile too (snakemake -d ...)
os.environ["VQMDP_TASK_PATH"] = os.pathsep.join(
    p for p in (workflow.basedir, os.environ.get("VQMDP_TASK_PATH")) if p)
validate_config(config)  # the schema shipped in the vqmdp package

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


onsuccess:
    print("\nvqmdp: done. Tables and figures are in results/ (listed in results/README.md):")
    for target in ALL_TARGETS:
        if os.path.exists(target):
            print(f"  {target}")
