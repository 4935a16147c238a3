rule puddle_value_iteration:
    input:
        mdp=f"{PUDDLE_DIR}/n{{n}}/mdp.zarr",
        kernels=rules.compile_kernels.output,
    output:
        directory(f"{PUDDLE_DIR}/n{{n}}/vi.zarr"),
    params:
        value_iteration=PUDDLE["value_iteration"],
        code=code_hash("vqmdp.experiments.puddle"),
    threads: 2
    log:
        f"{LOGS}/puddle/value_iteration_n{{n}}.log",
    benchmark:
        f"{BENCH}/puddle/value_iteration_n{{n}}.tsv"
    script:
        "../scripts/puddle_value_iteration.py"


if VQVI:

    rule puddle_vq_value_iteration:
        input:
            mdp=f"{PUDDLE_DIR}/n{{n}}/mdp.zarr",
            vi=f"{PUDDLE_DIR}/n{{n}}/vi.zarr",
            vq=f"{VQ_DIR}/n~{{n}}/wx~{{n}}/wy~1/distortion~state_value/vqmaps.zarr",
            kernels=rules.compile_kernels.output,
        output:
            directory(f"{VQ_DIR}/n~{{n}}/wx~{{n}}/wy~1/distortion~state_value/vqvi.zarr"),
        params:
            max_sweeps=VQVI["max_sweeps"],
            theta=VQVI["theta"],
            code=code_hash("vqmdp.experiments.puddle_vqvi"),
        threads: 2
        log:
            f"{LOGS}/puddle/vqvi_n{{n}}.log",
        benchmark:
            f"{BENCH}/puddle/vqvi_n{{n}}.tsv"
        script:
            "../scripts/puddle_vq_value_iteration.py"
