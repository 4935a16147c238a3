# Tables of the Acrobot (Tables 5.4-5.6, 7.5) and the figures drawn from the same data.

if ACROBOT:

    rule acrobot_table5_4:
        input:
            [acrobot_map(m, "evaluation.json") for m in list(ACROBOT["maps"]) + ["minimum"]],
        output:
            reported(f"{ACROBOT_DIR}/table5_4.csv", "5.3 State-action maps"),
        params:
            code=code_hash("vqmdp.experiments.acrobot"),
        threads: 1
        resources:
            mem_mb=mem_mb(16 * acrobot_cells(ACROBOT["vq"]["map"])),
            runtime=JOB_MIN,
        log:
            logfile("acrobot/table5_4"),
        benchmark:
            benchfile("acrobot/table5_4")
        script:
            "../../scripts/acrobot_table5_4.py"

    rule acrobot_vq_tables:
        input:
            vq=acrobot_vq("vqmaps.zarr"),
            evaluation=acrobot_vq("evaluation.csv"),
            times=acrobot_vq("times.csv"),
            table5_4=f"{ACROBOT_DIR}/table5_4.csv",
        output:
            table5_5_times=reported(f"{ACROBOT_DIR}/table5_5_times.csv", "5.4 VQ maps"),
            table5_6=reported(f"{ACROBOT_DIR}/table5_6.csv", "5.4 VQ maps"),
            fig5_15=reported(f"{ACROBOT_DIR}/fig5_15.png", "5.4 VQ maps"),
            **{name: reported(f"{ACROBOT_DIR}/{name}.png", "5.4 VQ maps")
               for name in ACROBOT_VQ_FIGURES},
        params:
            figures=ACROBOT_VQ_FIGURES,
            code=code_hash("vqmdp.experiments.acrobot_figures"),
        threads: 1
        resources:
            mem_mb=mem_mb(16 * acrobot_cells(ACROBOT["vq"]["map"])),
            runtime=JOB_MIN,
        log:
            logfile("acrobot/vq_tables"),
        benchmark:
            benchfile("acrobot/vq_tables")
        script:
            "../../scripts/acrobot_vq_tables.py"

    rule acrobot_measures:
        input:
            vq=[acrobot_vq("vqmaps.zarr", m) for m in ACROBOT_MEASURES],
            evaluation=[acrobot_vq("evaluation.csv", m) for m in ACROBOT_MEASURES],
        output:
            table7_5=reported(f"{ACROBOT_DIR}/table7_5.csv", "7.2.3 Distortion measures"),
            fig7_3=reported(f"{ACROBOT_DIR}/fig7_3.png", "7.2.3 Distortion measures"),
            fig7_4=reported(f"{ACROBOT_DIR}/fig7_4.png", "7.2.3 Distortion measures"),
        params:
            measures=ACROBOT_MEASURES,
            code=code_hash("vqmdp.experiments.acrobot_figures"),
        threads: 1
        resources:
            mem_mb=mem_mb(40 * acrobot_cells(ACROBOT["vq"]["map"])),
            runtime=runtime(2e-5 * acrobot_cells(ACROBOT["vq"]["map"])),
        log:
            logfile("acrobot/measures"),
        benchmark:
            benchfile("acrobot/measures")
        script:
            "../../scripts/acrobot_measures.py"
