# The smallest map of every kind for a quality target (vqmdp.experiments.mapsearch; the rule
# of `vqmdp compress STORE --max-loss L`): every kind's Pareto front of size against -J, the
# chosen map marked. On demand: `snakemake --cores 1 mapsearch` (the puddle world's 40^2 map
# and the user tasks); the Acrobot's: results/acrobot/mapsearch/map~{map}/loss~{loss}/.
MAPSEARCH_OUT = ("answer.json", "fronts.csv", "tried.csv")


def mapsearch_outputs(folder, png):
    return {**{f.split(".")[0]: f"{folder}/{f}" for f in MAPSEARCH_OUT},
            "chosen": directory(f"{folder}/chosen.zarr"), "png": png}


for _task in ("puddle", "acrobot"):
    _folder = {"puddle": f"{PUDDLE_DIR}/mapsearch/n~{{n}}/loss~{{loss}}",
               "acrobot": f"{ACROBOT_DIR}/mapsearch/map~{{map}}/loss~{{loss}}"}[_task]

    rule:
        name:
            f"{_task}_mapsearch"
        input:
            vi=map_store("{n}", "vi.zarr") if _task == "puddle" else acrobot_map("{map}", "vi.zarr"),
        output:
            **mapsearch_outputs(_folder, reported(f"{_folder}/fronts.png",
                                                  "Beyond the thesis: the smallest map",
                                                  "mapsearch")),
        params:
            code=code_hash("vqmdp.experiments.mapsearch", "vqmdp.plots.mapsearch"),
        threads: 1
        resources:
            mem_mb=JOB_MB * 2,
            runtime=JOB_MIN,
        log:
            logfile(f"{_folder}/mapsearch"),
        benchmark:
            benchfile(f"{_folder}/mapsearch")
        script:
            "../scripts/mapsearch.py"


rule task_mapsearch:
    input:
        vi="results/{family}/{tname}/vi.zarr",
    output:
        **mapsearch_outputs("results/{family}/{tname}/mapsearch/loss~{loss}",
                            task_reported("results/{family}/{tname}/mapsearch/loss~{loss}/fronts.png",
                                          "mapsearch")),
    params:
        code=code_hash("vqmdp.experiments.mapsearch", "vqmdp.plots.mapsearch"),
    threads: 1
    resources:
        mem_mb=JOB_MB * 2,
        runtime=JOB_MIN,
    log:
        logfile("results/{family}/{tname}/mapsearch/loss~{loss}/mapsearch"),
    benchmark:
        benchfile("results/{family}/{tname}/mapsearch/loss~{loss}/mapsearch")
    script:
        "../scripts/mapsearch.py"


rule mapsearch:
    input:
        [f"{PUDDLE_DIR}/mapsearch/n~40/loss~0.1/fronts.png"]
        + [f"results/task/{n}/mapsearch/loss~0.5/fronts.png" for (f, n) in TASK_ENTRIES
           if f == "task"],
