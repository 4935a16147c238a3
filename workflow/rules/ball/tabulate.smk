# Tables over the VQ grid (Tables 6.6-6.8, Fig. 6.14, 6.15) and conditions I-III (Table 6.9).

if BALL:

    rule ball_vq_tables:
        input:
            maps=[ball_blocking_store(b, "maps.csv") for b in BALL_BLOCKINGS],
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
        output:
            grid=f"{BALL_DIR}/vq_grid.csv",
            fig6_14_csv=reported(f"{BALL_DIR}/fig6_14.csv", "6.2.3-6.2.4 Compression and entropy"),
            fig6_14=reported(f"{BALL_DIR}/fig6_14.png", "6.2.3-6.2.4 Compression and entropy"),
            table6_6=reported(f"{BALL_DIR}/table6_6.csv", "6.2.3-6.2.4 Compression and entropy"),
            table6_7=reported(f"{BALL_DIR}/table6_7.csv", "6.2.3-6.2.4 Compression and entropy"),
            table6_8=reported(f"{BALL_DIR}/table6_8.csv", "6.2.5 High-ratio compression"),
            fig6_15_csv=reported(f"{BALL_DIR}/fig6_15.csv", "6.2.5 High-ratio compression"),
            fig6_15=reported(f"{BALL_DIR}/fig6_15.png", "6.2.5 High-ratio compression"),
            chosen=reported(f"{BALL_DIR}/chosen.json", "6.2.5 High-ratio compression"),
        params:
            n_parts=BALL["vq"]["n_parts"],
            ratios=BALL["vq"]["ratios"],
            code=code_hash("vqmdp.experiments.ball_vq", "vqmdp.plots.ball"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("ball/vq_tables"),
        benchmark:
            benchfile("ball/vq_tables")
        script:
            "../../scripts/ball_vq_tables.py"

    rule ball_table6_9:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
            chosen=f"{BALL_DIR}/chosen.json",
        output:
            reported(f"{BALL_DIR}/table6_9.csv", "6.2.6 Experiment with noisy sensing"),
        params:
            n_parts=BALL["vq"]["n_parts"],
            conditions=BALL["conditions"],
            max_steps=BALL["evaluation"]["max_steps"],
            code=code_hash("vqmdp.experiments.ball_vq"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("ball/table6_9"),
        benchmark:
            benchfile("ball/table6_9")
        script:
            "../../scripts/ball_table6_9.py"

    rule ball_thesis_map:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
            kernels=rules.compile_ball_kernels.output,
        output:
            reported(f"{BALL_DIR}/thesis_map.csv", "6.2.5 High-ratio compression"),
        params:
            n_parts=BALL["vq"]["n_parts"],
            thesis_map=BALL_THESIS_MAP,
            evaluation=BALL["evaluation"],
            code=code_hash("vqmdp.experiments.ball_vq"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("ball/thesis_map"),
        benchmark:
            benchfile("ball/thesis_map")
        script:
            "../../scripts/ball_thesis_map.py"

    rule ball_off_field_reading:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/off_field/{{reading}}/vi.zarr",
            kernels=rules.compile_ball_kernels.output,
        output:
            f"{BALL_DIR}/off_field/{{reading}}/reading.csv",
        params:
            n_parts=BALL["vq"]["n_parts"],
            thesis_map=BALL_THESIS_MAP,
            evaluation=BALL["evaluation"],
            code=code_hash("vqmdp.experiments.ball_vq"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("ball/off_field/{reading}/reading"),
        benchmark:
            benchfile("ball/off_field/{reading}/reading")
        script:
            "../../scripts/ball_off_field_reading.py"

    rule ball_off_field_readings:
        input:
            [f"{BALL_DIR}/off_field/{r}/reading.csv" for r in BALL_READINGS],
        output:
            reported(f"{BALL_DIR}/off_field_readings.csv", "6.2.2 The map and its evaluation"),
        params:
            code=code_hash("vqmdp.experiments.ball_vq"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("ball/off_field_readings"),
        benchmark:
            benchfile("ball/off_field_readings")
        script:
            "../../scripts/ball_off_field_readings.py"
