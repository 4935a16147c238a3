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


if VQ:

    rule puddle_vq_maps_table:
        input:
            vq_store("evaluation.csv"),
        output:
            f"{PUDDLE_DIR}/vq_maps.csv",
        params:
            code=code_hash("vqmdp.experiments.puddle_vq"),
        log:
            f"{LOGS}/puddle/vq_maps_table.log",
        benchmark:
            f"{BENCH}/puddle/vq_maps_table.tsv"
        script:
            "../scripts/puddle_vq_collect.py"

    rule puddle_vq_tables:
        input:
            vq=f"{PUDDLE_DIR}/vq_maps.csv",
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
        output:
            fig3_11=f"{PUDDLE_DIR}/fig3_11.csv",
            table3_1=f"{PUDDLE_DIR}/table3_1.csv",
            fig7_1=f"{PUDDLE_DIR}/fig7_1.csv",
        params:
            code=code_hash("vqmdp.experiments.puddle_vq"),
        log:
            f"{LOGS}/puddle/vq_tables.log",
        benchmark:
            f"{BENCH}/puddle/vq_tables.tsv"
        script:
            "../scripts/puddle_vq_tables.py"


rule puddle_table4_1:
    input:
        puddle_store("vi.zarr"),
    output:
        f"{PUDDLE_DIR}/table4_1.csv",
    params:
        code=code_hash("vqmdp.experiments.puddle_vq"),
    log:
        f"{LOGS}/puddle/table4_1.log",
    benchmark:
        f"{BENCH}/puddle/table4_1.tsv"
    script:
        "../scripts/puddle_table4_1.py"


rule puddle_fig4_8:
    output:
        csv=f"{PUDDLE_DIR}/fig4_8.csv",
        png=report(f"{PUDDLE_DIR}/fig4_8.png", caption="../report/fig4_8.rst", category="Puddle world VQ"),
    params:
        n=40,  # the thesis's N = 40^2 map; Eq. 4.1 needs only N, N_eps, N_c and M
        code=code_hash("vqmdp.experiments.puddle_vq", "vqmdp.plots.puddle"),
    log:
        f"{LOGS}/puddle/fig4_8.log",
    benchmark:
        f"{BENCH}/puddle/fig4_8.tsv"
    script:
        "../scripts/puddle_fig4_8.py"


if VQVI:

    rule puddle_fig4_6_table:
        input:
            vq=f"{PUDDLE_DIR}/vq_maps.csv",
            after=[horizontal_state_value(n, "vqvi_evaluation.csv") for n in VQVI["maps"]],
        output:
            f"{PUDDLE_DIR}/fig4_6.csv",
        params:
            code=code_hash("vqmdp.experiments.puddle_vqvi"),
        log:
            f"{LOGS}/puddle/fig4_6_table.log",
        benchmark:
            f"{BENCH}/puddle/fig4_6_table.tsv"
        script:
            "../scripts/puddle_fig4_6_table.py"
