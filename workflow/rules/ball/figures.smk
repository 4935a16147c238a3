# Figures of the solved map (Fig. 6.10-6.13, with its evaluation and Tables 6.4, 6.5) and of
# the VQ map of set B (Fig. 6.16, 6.17).

if BALL:

    rule ball_dp_figures:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
        output:
            fig6_10_csv=f"{BALL_DIR}/fig6_10.csv",
            fig6_10_times=f"{BALL_DIR}/fig6_10_times.csv",  # wall-clock, apart from the results
            fig6_10=report(f"{BALL_DIR}/fig6_10.png", caption="../../report/ball.rst", category="Ball"),
            table6_4_times=f"{BALL_DIR}/table6_4_times.csv",
            fig6_11=report(f"{BALL_DIR}/fig6_11.png", caption="../../report/ball.rst", category="Ball"),
            fig6_12=report(f"{BALL_DIR}/fig6_12.png", caption="../../report/ball.rst", category="Ball"),
            fig6_13=report(f"{BALL_DIR}/fig6_13.png", caption="../../report/ball.rst", category="Ball"),
            evaluation=f"{BALL_DIR}/evaluation.json",
            table6_5=f"{BALL_DIR}/table6_5.csv",
        params:
            evaluation=BALL["evaluation"],
            code=code_hash("vqmdp.experiments.ball", "vqmdp.experiments.ball_vq", "vqmdp.plots.ball"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("ball/dp_figures"),
        benchmark:
            benchfile("ball/dp_figures")
        script:
            "../../scripts/ball_dp_figures.py"

    rule ball_vq_figures:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
            labels=ball_blocking_store(BALL_XY_BLOCKING, "labels.npz"),
        output:
            fig6_16=report(f"{BALL_DIR}/fig6_16.png", caption="../../report/ball.rst", category="Ball"),
            fig6_17=report(f"{BALL_DIR}/fig6_17.png", caption="../../report/ball.rst", category="Ball"),
        params:
            n_parts=BALL["vq"]["n_parts"],
            code=code_hash("vqmdp.experiments.ball_vq", "vqmdp.plots.ball"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("ball/vq_figures"),
        benchmark:
            benchfile("ball/vq_figures")
        script:
            "../../scripts/ball_vq_figures.py"
