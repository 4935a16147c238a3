rule puddle_fig2_13_table:
    input:
        puddle_store("evaluation.json"),
    output:
        f"{PUDDLE_DIR}/fig2_13.csv",
    params:
        code=code_hash("vqmdp.experiments.puddle"),
    log:
        f"{LOGS}/puddle/fig2_13_table.log",
    benchmark:
        f"{BENCH}/puddle/fig2_13_table.tsv"
    script:
        "../scripts/puddle_tabulate.py"


rule puddle_fig2_12:
    input:
        f"{PUDDLE_DIR}/n{PUDDLE['figures']['bitstring_n']}/vi.zarr",
    output:
        f"{PUDDLE_DIR}/fig2_12.txt",
    params:
        code=code_hash("vqmdp.experiments.puddle"),
    log:
        f"{LOGS}/puddle/fig2_12.log",
    benchmark:
        f"{BENCH}/puddle/fig2_12.tsv"
    script:
        "../scripts/puddle_bitstring.py"
