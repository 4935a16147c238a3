rule puddle_transitions:
    input:
        grid=f"{PUDDLE_DIR}/n{{n}}/grid.json",
        kernels=rules.compile_kernels.output,
    output:
        directory(f"{PUDDLE_DIR}/n{{n}}/mdp.zarr"),
    params:
        transitions=PUDDLE["transitions"],
        code=code_hash("vqmdp.experiments.puddle"),
    threads: 2
    log:
        f"{LOGS}/puddle/transitions_n{{n}}.log",
    benchmark:
        f"{BENCH}/puddle/transitions_n{{n}}.tsv"
    script:
        "../scripts/puddle_transitions.py"
