rule puddle_evaluate:
    input:
        vi=f"{PUDDLE_DIR}/n{{n}}/vi.zarr",
        kernels=rules.compile_kernels.output,
    output:
        f"{PUDDLE_DIR}/n{{n}}/evaluation.json",
    params:
        evaluation=PUDDLE["evaluation"],
        code=code_hash("vqmdp.experiments.puddle"),
    threads: 2
    log:
        f"{LOGS}/puddle/evaluate_n{{n}}.log",
    benchmark:
        f"{BENCH}/puddle/evaluate_n{{n}}.tsv"
    script:
        "../scripts/puddle_evaluate.py"


if VQ:

    rule puddle_evaluate_vq:
        input:
            vq=f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/vqmaps.zarr",
            kernels=rules.compile_kernels.output,
        output:
            f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/evaluation.csv",
        params:
            evaluation=PUDDLE["evaluation"],
            code=code_hash("vqmdp.experiments.puddle_vq"),
        threads: 2
        log:
            f"{LOGS}/puddle/vq/{VQ_SPACE.wildcard_pattern}/evaluate.log",
        benchmark:
            f"{BENCH}/puddle/vq/{VQ_SPACE.wildcard_pattern}/evaluate.tsv"
        script:
            "../scripts/puddle_evaluate_vq.py"


if VQVI:

    rule puddle_evaluate_vqvi:
        input:
            vq=f"{VQ_DIR}/n~{{n}}/wx~{{n}}/wy~1/distortion~state_value/vqmaps.zarr",
            vqvi=f"{VQ_DIR}/n~{{n}}/wx~{{n}}/wy~1/distortion~state_value/vqvi.zarr",
            kernels=rules.compile_kernels.output,
        output:
            f"{VQ_DIR}/n~{{n}}/wx~{{n}}/wy~1/distortion~state_value/vqvi_evaluation.csv",
        params:
            evaluation=PUDDLE["evaluation"],
            code=code_hash("vqmdp.experiments.puddle_vqvi"),
        threads: 2
        log:
            f"{LOGS}/puddle/evaluate_vqvi_n{{n}}.log",
        benchmark:
            f"{BENCH}/puddle/evaluate_vqvi_n{{n}}.tsv"
        script:
            "../scripts/puddle_evaluate_vqvi.py"
