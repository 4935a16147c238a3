# PNN over each blocking of Eq. 6.14, every VQ map of the N_c stops evaluated (Sec. 6.2.3).

if BALL:

    rule ball_compress:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
            # every kernel of the job compiled once, before the parallel jobs start
            kernels=rules.compile_ball_kernels.output,
        output:
            maps=ball_blocking_store("{blocking}", "maps.csv"),
            labels=ball_blocking_store("{blocking}", "labels.npz"),
        params:
            n_parts=BALL["vq"]["n_parts"],
            evaluation=BALL["evaluation"],
            code=code_hash("vqmdp.experiments.ball_vq"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        group: "ball_pnn"
        log:
            logfile(ball_blocking_store("{blocking}", "compress")),
        benchmark:
            benchfile(ball_blocking_store("{blocking}", "compress"))
        script:
            "../../scripts/ball_compress.py"
