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
