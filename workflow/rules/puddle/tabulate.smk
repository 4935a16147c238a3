# Tables of the puddle world: CSVs collected from the stores (figures: figures.smk).

rule puddle_fig2_13_table:
    input:
        puddle_store("evaluation.json"),
    output:
        reported(f"{PUDDLE_DIR}/fig2_13.csv", "2.3.4 Size and efficiency"),
    params:
        code=code_hash("vqmdp.experiments.puddle"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("puddle/fig2_13_table"),
    benchmark:
        benchfile("puddle/fig2_13_table")
    script:
        "../../scripts/puddle_fig2_13_table.py"


rule puddle_table4_1:
    input:
        puddle_store("vi.zarr"),
    output:
        reported(f"{PUDDLE_DIR}/table4_1.csv", "4.2 Choice of blocking"),
    params:
        code=code_hash("vqmdp.experiments.puddle_vq"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("puddle/table4_1"),
    benchmark:
        benchfile("puddle/table4_1")
    script:
        "../../scripts/puddle_table4_1.py"


if VQ:

    rule puddle_vq_maps_table:
        input:
            vq_store("evaluation.csv"),
        output:
            reported(f"{PUDDLE_DIR}/vq_maps.csv", "3.5-3.6.1 VQ maps"),
        params:
            code=code_hash("vqmdp.experiments.puddle_vq"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/vq_maps_table"),
        benchmark:
            benchfile("puddle/vq_maps_table")
        script:
            "../../scripts/puddle_vq_maps_table.py"

    rule puddle_vq_tables:
        input:
            vq=f"{PUDDLE_DIR}/vq_maps.csv",
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
        output:
            fig3_11=reported(f"{PUDDLE_DIR}/fig3_11.csv", "3.5-3.6.1 VQ maps"),
            table3_1=reported(f"{PUDDLE_DIR}/table3_1.csv", "3.5-3.6.1 VQ maps"),
            fig7_1=reported(f"{PUDDLE_DIR}/fig7_1.csv", "7.2.2 Distortion measures"),
        params:
            code=code_hash("vqmdp.experiments.puddle_vq"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/vq_tables"),
        benchmark:
            benchfile("puddle/vq_tables")
        script:
            "../../scripts/puddle_vq_tables.py"


if VQVI:

    rule puddle_fig4_6_table:
        input:
            vq=f"{PUDDLE_DIR}/vq_maps.csv",
            after=[horizontal_state_value(n, "vqvi_evaluation.csv") for n in VQVI["maps"]],
        output:
            reported(f"{PUDDLE_DIR}/fig4_6.csv", "4.1 Value iteration for VQ maps"),
        params:
            code=code_hash("vqmdp.experiments.puddle_vqvi"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig4_6_table"),
        benchmark:
            benchfile("puddle/fig4_6_table")
        script:
            "../../scripts/puddle_fig4_6_table.py"
