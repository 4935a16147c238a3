# Table C.2, Fig. C.4-C.6 of the solved map and its evaluation from random starts.

if GOALKEEPER:

    rule goalkeeper_figures:
        input:
            tables=f"{GOALKEEPER_DIR}/tables.zarr",
            vi=f"{GOALKEEPER_DIR}/vi.zarr",
        output:
            tableC_2=f"{GOALKEEPER_DIR}/tableC_2.csv",
            figC_4_csv=f"{GOALKEEPER_DIR}/figC_4.csv",
            figC_4_times=f"{GOALKEEPER_DIR}/figC_4_times.csv",  # wall-clock, apart from the results
            figC_4=report(f"{GOALKEEPER_DIR}/figC_4.png", caption="../../report/goalkeeper.rst", category="Goalkeeper"),
            figC_5=report(f"{GOALKEEPER_DIR}/figC_5.png", caption="../../report/goalkeeper.rst", category="Goalkeeper"),
            figC_6=report(f"{GOALKEEPER_DIR}/figC_6.png", caption="../../report/goalkeeper.rst", category="Goalkeeper"),
            evaluation=f"{GOALKEEPER_DIR}/evaluation.csv",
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
