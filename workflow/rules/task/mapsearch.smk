# Every map kind in one search on a user's or a Gymnasium task (vqmdp.experiments.mapsearch),
# and the on-demand target `mapsearch`: the puddle world's 40^2 map and every user task.


rule task_mapsearch:
    input:
        vi="results/{family}/{tname}/vi.zarr",
    output:
        **mapsearch_outputs("results/{family}/{tname}/mapsearch/loss~{loss}"),
        png=task_reported("results/{family}/{tname}/mapsearch/loss~{loss}/fronts.png",
                          "mapsearch"),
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
        "../../scripts/task_mapsearch.py"


rule mapsearch:
    input:
        [f"{PUDDLE_DIR}/mapsearch/n~40/loss~0.1/fronts.png"]
        + [f"results/task/{n}/mapsearch/loss~0.5/fronts.png" for (f, n) in TASK_ENTRIES
           if f == "task"],
