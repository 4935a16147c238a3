# Every map kind in one search (vqmdp.experiments.mapsearch, `vqmdp compress --max-loss L`)
# on map n: each kind's Pareto front of size against -J, the smallest that meets -J(plain) + L.


rule puddle_mapsearch:
    input:
        vi=map_store("{n}", "vi.zarr"),
    output:
        **mapsearch_outputs(f"{PUDDLE_DIR}/mapsearch/n~{{n}}/loss~{{loss}}"),
        png=reported(f"{PUDDLE_DIR}/mapsearch/n~{{n}}/loss~{{loss}}/fronts.png",
                     "Beyond the thesis: the smallest map", "mapsearch"),
    params:
        code=code_hash("vqmdp.experiments.mapsearch", "vqmdp.plots.mapsearch"),
    threads: 1
    resources:
        mem_mb=JOB_MB * 2,
        runtime=JOB_MIN,
    log:
        logfile(f"{PUDDLE_DIR}/mapsearch/n~{{n}}/loss~{{loss}}/mapsearch"),
    benchmark:
        benchfile(f"{PUDDLE_DIR}/mapsearch/n~{{n}}/loss~{{loss}}/mapsearch")
    script:
        "../../scripts/puddle_mapsearch.py"
