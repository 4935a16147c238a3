if BALL:

    rule ball_value_iteration:
        input:
            f"{BALL_DIR}/tables.zarr",
        output:
            directory(f"{BALL_DIR}/vi.zarr"),
        params:
            initial=BALL["initial_values"],
            max_sweeps=BALL["max_sweeps"],
            off_field=BALL_OFF_FIELD,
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

    # the readings of the ball-off-the-field states side by side (on demand: ball_off_field)
    rule ball_off_field_value_iteration:
        input:
            f"{BALL_DIR}/tables.zarr",
        output:
            directory(f"{BALL_DIR}/off_field/{{reading}}/vi.zarr"),
        params:
            initial=BALL["initial_values"],
            max_sweeps=BALL["max_sweeps"],
            off_field=lambda w: ball_reading(w.reading),
            code=code_hash("vqmdp.experiments.ball"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile(f"ball/off_field/{{reading}}/value_iteration"),
        benchmark:
            benchfile(f"ball/off_field/{{reading}}/value_iteration")
        script:
            "../../scripts/ball_off_field_value_iteration.py"
