# Every map kind in one search on an Acrobot map (vqmdp.experiments.mapsearch), the map that
# meets the target on the model then run in the Acrobot's simulator. On demand:
# results/acrobot/mapsearch/map~{map}/loss~{loss}/fronts.png, or `snakemake mapsearch_acrobot`
# for each map and loss of acrobot.mapsearch, with the search's default candidate grid.


rule acrobot_mapsearch:
    input:
        vi=acrobot_map("{map}", "vi.zarr"),
    output:
        **mapsearch_outputs(f"{ACROBOT_DIR}/mapsearch/map~{{map}}/loss~{{loss}}"),
        png=reported(f"{ACROBOT_DIR}/mapsearch/map~{{map}}/loss~{{loss}}/fronts.png",
                     "Beyond the thesis: the smallest map", "mapsearch"),
    params:
        code=code_hash("vqmdp.experiments.mapsearch", "vqmdp.plots.mapsearch"),
    threads: 1
    resources:
        mem_mb=JOB_MB * 4,
        runtime=JOB_MIN,
    log:
        logfile(f"{ACROBOT_DIR}/mapsearch/map~{{map}}/loss~{{loss}}/mapsearch"),
    benchmark:
        benchfile(f"{ACROBOT_DIR}/mapsearch/map~{{map}}/loss~{{loss}}/mapsearch")
    script:
        "../../scripts/acrobot_mapsearch.py"


if ACROBOT and "mapsearch" in ACROBOT:

    rule mapsearch_acrobot:
        input:
            [f"{ACROBOT_DIR}/mapsearch/map~{m}/loss~{loss:g}/fronts.png"
             for m in ACROBOT["mapsearch"]["maps"] for loss in ACROBOT["mapsearch"]["losses"]],
