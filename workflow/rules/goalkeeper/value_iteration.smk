if GOALKEEPER:

    rule goalkeeper_value_iteration:
        input:
            f"{GOALKEEPER_DIR}/tables.zarr",
        output:
            directory(f"{GOALKEEPER_DIR}/vi.zarr"),
        params:
            initial=GOALKEEPER["initial_values"],
            max_sweeps=GOALKEEPER["max_sweeps"],
            code=code_hash("vqmdp.experiments.goalkeeper"),
        threads: 2
        resources:
            mem_mb=mem_mb(1.3e9 * GOALKEEPER_SHARE),
            runtime=runtime(180 * GOALKEEPER_SHARE),
        log:
            logfile("goalkeeper/value_iteration"),
        benchmark:
            benchfile("goalkeeper/value_iteration")
        script:
            "../../scripts/goalkeeper_value_iteration.py"
