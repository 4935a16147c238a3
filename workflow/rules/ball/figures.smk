# Figures of the solved map (Fig. 6.10-6.13, with its evaluation and Tables 6.4, 6.5) and of
# the VQ map of set B (Fig. 6.16, 6.17).

if BALL:

    rule ball_dp_figures:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
        output:
            fig6_10_csv=reported(f"{BALL_DIR}/fig6_10.csv", "6.2.2 The map and its evaluation"),
            fig6_10_times=reported(f"{BALL_DIR}/fig6_10_times.csv", "6.2.2 The map and its evaluation"),  # wall-clock, apart from the results
            fig6_10=reported(f"{BALL_DIR}/fig6_10.png", "6.2.2 The map and its evaluation"),
            table6_4_times=reported(f"{BALL_DIR}/table6_4_times.csv", "6.2.2 The map and its evaluation"),
            table6_4_sweeps=reported(f"{BALL_DIR}/table6_4_sweeps.csv", "6.2.2 The map and its evaluation"),
            fig6_11=reported(f"{BALL_DIR}/fig6_11.png", "6.2.2 The map and its evaluation"),
            fig6_12=reported(f"{BALL_DIR}/fig6_12.png", "6.2.2 The map and its evaluation"),
            fig6_13=reported(f"{BALL_DIR}/fig6_13.png", "6.2.2 The map and its evaluation"),
            evaluation=reported(f"{BALL_DIR}/evaluation.json", "6.2.2 The map and its evaluation"),
            table6_5=reported(f"{BALL_DIR}/table6_5.csv", "6.2.3-6.2.4 Compression and entropy"),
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
            fig6_16=reported(f"{BALL_DIR}/fig6_16.png", "6.2.5 High-ratio compression"),
            fig6_17=reported(f"{BALL_DIR}/fig6_17.png", "6.2.5 High-ratio compression"),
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
