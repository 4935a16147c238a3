rule puddle_discretise:
    output:
        f"{PUDDLE_DIR}/n{{n}}/grid.json",
    params:
        code=code_hash("vqmdp.experiments.puddle"),
    log:
        f"{LOGS}/puddle/discretise_n{{n}}.log",
    benchmark:
        f"{BENCH}/puddle/discretise_n{{n}}.tsv"
    script:
        "../scripts/puddle_discretise.py"
