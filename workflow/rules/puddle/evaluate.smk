rule puddle_evaluate:
    input:
        vi=map_store("{n}", "vi.zarr"),
        kernels=rules.compile_kernels.output,
    output:
        map_store("{n}", "evaluation.json"),
    params:
        evaluation=PUDDLE["evaluation"],
        code=code_hash("vqmdp.experiments.puddle"),
    threads: 2
    resources:
        mem_mb=puddle_mem_mb,
        runtime=JOB_MIN,
    log:
        logfile("puddle/n~{n}/evaluate"),
    benchmark:
        benchfile("puddle/n~{n}/evaluate")
    script:
        "../../scripts/puddle_evaluate.py"


if VQ:

    rule puddle_evaluate_vq:
        input:
            vq=f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/vqmaps.zarr",
            kernels=rules.compile_kernels.output,
        output:
            f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/evaluation.csv",
        params:
            evaluation=lambda w: puddle_vq_evaluation(PUDDLE, w.distortion),
            code=code_hash("vqmdp.experiments.puddle_vq"),
        threads: 2
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        group: "puddle_evaluate_vq"
        log:
            logfile(f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/evaluate"),
        benchmark:
            benchfile(f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/evaluate")
        script:
            "../../scripts/puddle_evaluate_vq.py"


if VQVI:

    rule puddle_evaluate_vqvi:
        input:
            vq=horizontal_state_value("{n}", "vqmaps.zarr"),
            vqvi=horizontal_state_value("{n}", "vqvi.zarr"),
            kernels=rules.compile_kernels.output,
        output:
            horizontal_state_value("{n}", "vqvi_evaluation.csv"),
        params:
            evaluation=puddle_vq_evaluation(PUDDLE, "state_value"),
            code=code_hash("vqmdp.experiments.puddle_vqvi"),
        threads: 2
        resources:
            mem_mb=puddle_mem_mb,
            runtime=JOB_MIN,
        log:
            logfile(horizontal_state_value("{n}", "evaluate_vqvi")),
        benchmark:
            benchfile(horizontal_state_value("{n}", "evaluate_vqvi"))
        script:
            "../../scripts/puddle_evaluate_vqvi.py"
