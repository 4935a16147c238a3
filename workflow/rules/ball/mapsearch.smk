# Every map kind in one search on going to ball's map (vqmdp.experiments.mapsearch with its
# FactoredModel: -J by policy evaluation on the factored MDP), the map that meets the target
# on the model then run in the ball's simulator. On demand:
# results/ball/mapsearch/loss~{loss}/fronts.png (config/test.yaml's coarse grid: minutes), or
# `snakemake mapsearch_ball` for each loss of ball.mapsearch, with the default candidate grid.

if BALL:

    rule ball_mapsearch:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
        output:
            **mapsearch_outputs(f"{BALL_DIR}/mapsearch/loss~{{loss}}"),
            png=reported(f"{BALL_DIR}/mapsearch/loss~{{loss}}/fronts.png",
                         "Beyond the thesis: the smallest map", "mapsearch"),
        params:
            # the VQ maps as the VQ grid makes them (Eq. 6.13's partitions, Eq. 6.14's blockings)
            model_options={k: BALL["vq"][k] for k in ("n_parts", "min_elements", "max_elements")},
            code=code_hash("vqmdp.experiments.mapsearch", "vqmdp.plots.mapsearch"),
        threads: 1
        resources:
            mem_mb=JOB_MB * 2,
            runtime=JOB_MIN,
        log:
            logfile(f"{BALL_DIR}/mapsearch/loss~{{loss}}/mapsearch"),
        benchmark:
            benchfile(f"{BALL_DIR}/mapsearch/loss~{{loss}}/mapsearch")
        script:
            "../../scripts/ball_mapsearch.py"

    if "mapsearch" in BALL:

        rule mapsearch_ball:
            input:
                [f"{BALL_DIR}/mapsearch/loss~{loss:g}/fronts.png"
                 for loss in BALL["mapsearch"]["losses"]],
