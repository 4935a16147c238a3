# Any Task through the whole chain (vqmdp.experiments.task_vq): Gymnasium environments
# (gym.envs, results/gym/{name}/) and a user's own tasks (tasks.defs, results/task/{name}/).
# Per task: mdp.zarr -> vi.zarr -> vq/blocking~{b}/vqmaps.zarr per blocking -> evaluation.csv
# -> summary.csv, smallest.csv, size_return.png. Made on demand (`snakemake gym`,
# `snakemake tasks`) unless the section's in_all is true.
from vqmdp.config import task_spec

TASK_FAMILIES = {"gym": ("gym", "envs"), "task": ("tasks", "defs")}
TASK_ENTRIES = {}
for _family, (_section, _key) in TASK_FAMILIES.items():
    for _name, _entry in (config.get(_section) or {}).get(_key, {}).items():
        TASK_ENTRIES[(_family, _name)] = _entry

wildcard_constraints:
    family="gym|task",
    tname=r"[A-Za-z][A-Za-z0-9_\-]*",
    tblocking=r"w[0-9]+(-[0-9]+)*",


def task_dir(family, name):
    return f"results/{family}/{name}"


def task_entry(wildcards):
    return TASK_ENTRIES[(wildcards.family, wildcards.tname)]


def task_spec_of(wildcards):
    return task_spec(wildcards.tname, task_entry(wildcards), wildcards.family == "gym")


def task_module_file(wildcards):
    """The user's module file, so that a change to it reruns the task's transitions."""
    from vqmdp.tasks.registry import module_path

    path = task_entry(wildcards).get("module", "")
    return [str(module_path(path))] if path.endswith(".py") else []


def task_blocking_name(widths):
    return "w" + "-".join(str(int(w)) for w in widths)


def task_vq_stores(wildcards):
    entry = task_entry(wildcards)
    return [f"{task_dir(wildcards.family, wildcards.tname)}/vq/blocking~"
            f"{task_blocking_name(b)}/vqmaps.zarr" for b in entry["vq"]["blockings"]]


def task_targets(family, name):
    return [f"{task_dir(family, name)}/{f}" for f in ("summary.csv", "smallest.csv",
                                                      "size_return.png")]


GYM_TARGETS = [t for (f, n) in TASK_ENTRIES if f == "gym" for t in task_targets(f, n)]
USER_TASK_TARGETS = [t for (f, n) in TASK_ENTRIES if f == "task" for t in task_targets(f, n)]
if config.get("gym", {}).get("in_all"):
    ALL_TARGETS += GYM_TARGETS
if config.get("tasks", {}).get("in_all"):
    ALL_TARGETS += USER_TASK_TARGETS


rule gym:
    input:
        GYM_TARGETS,


rule tasks:
    input:
        USER_TASK_TARGETS,


def task_threshold(wildcards):
    """The return a map must reach: the entry's, else Gymnasium's reward_threshold."""
    ev = task_entry(wildcards)["evaluation"]
    if "threshold" in ev:
        return ev["threshold"]
    if wildcards.family == "gym":
        from vqmdp.sim.gym import threshold

        return threshold(wildcards.tname)
    return None


def task_reported(path, caption):
    """``path`` in the report: the family's category (Gymnasium or a user's task), the task's
    name as subcategory, the caption workflow/report/task/<caption>.rst."""
    return report(path, caption=f"../../report/task/{caption}.rst",
                  category=lambda w: REPORT_CATEGORIES[w.family], subcategory="{tname}")
