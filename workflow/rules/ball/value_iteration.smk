if BALL:

    rule ball_value_iteration:
        input:
            f"{BALL_DIR}/tables.zarr",
        output:
            directory(f"{BALL_DIR}/vi.zarr"),
        params:
            initial=BALL["initial_values"],
            max_sweeps=BALL["max_sweeps"],
            code=code_hash("vqmdp.experiments.ball"),
        threads: 2
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("ball/value_iteration"),
        benchmark:
            benchfile("ball/value_iteration")
        script:
            "../../scripts/ball_value_iteration.py"
