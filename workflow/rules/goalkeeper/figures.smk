# Table C.2, Fig. C.4-C.6 of the solved map and its evaluation from random starts.

if GOALKEEPER:

    rule goalkeeper_figures:
        input:
            tables=f"{GOALKEEPER_DIR}/tables.zarr",
            vi=f"{GOALKEEPER_DIR}/vi.zarr",
        output:
            tableC_2=reported(f"{GOALKEEPER_DIR}/tableC_2.csv", "C Tables and value iteration"),
            figC_4_csv=reported(f"{GOALKEEPER_DIR}/figC_4.csv", "C Tables and value iteration"),
            figC_4_times=reported(f"{GOALKEEPER_DIR}/figC_4_times.csv", "C Tables and value iteration"),  # wall-clock, apart from the results
            figC_4=reported(f"{GOALKEEPER_DIR}/figC_4.png", "C Tables and value iteration"),
            figC_5=reported(f"{GOALKEEPER_DIR}/figC_5.png", "C Behaviour"),
            figC_6=reported(f"{GOALKEEPER_DIR}/figC_6.png", "C Behaviour"),
            evaluation=reported(f"{GOALKEEPER_DIR}/evaluation.csv", "C Behaviour"),
        params:
            evaluation=GOALKEEPER["evaluation"],
            code=code_hash("vqmdp.experiments.goalkeeper", "vqmdp.plots.goalkeeper"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("goalkeeper/figures"),
        benchmark:
            benchfile("goalkeeper/figures")
        script:
            "../../scripts/goalkeeper_figures.py"
