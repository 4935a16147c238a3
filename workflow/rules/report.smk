rule puddle_fig2_9_10:
    input:
        vi=puddle_store("vi.zarr"),
    output:
        fig2_9=report(f"{PUDDLE_DIR}/fig2_9.png", caption="../report/fig2_9.rst", category="Puddle world"),
        fig2_10=report(f"{PUDDLE_DIR}/fig2_10.png", caption="../report/fig2_10.rst", category="Puddle world"),
    params:
        code=code_hash("vqmdp.plots", "vqmdp.experiments.puddle"),
    log:
        f"{LOGS}/puddle/fig2_9_10.log",
    benchmark:
        f"{BENCH}/puddle/fig2_9_10.tsv"
    script:
        "../scripts/puddle_fig_values.py"


rule puddle_fig2_11:
    input:
        vi=f"{PUDDLE_DIR}/n{PUDDLE['figures']['trajectory_n']}/vi.zarr",
    output:
        report(f"{PUDDLE_DIR}/fig2_11.png", caption="../report/fig2_11.rst", category="Puddle world"),
    params:
        starts=PUDDLE["figures"]["trajectory_starts"],
        seed=PUDDLE["evaluation"]["seed"],
        code=code_hash("vqmdp.plots", "vqmdp.experiments.puddle"),
    log:
        f"{LOGS}/puddle/fig2_11.log",
    benchmark:
        f"{BENCH}/puddle/fig2_11.tsv"
    script:
        "../scripts/puddle_fig_trajectories.py"


rule puddle_fig2_13_plot:
    input:
        f"{PUDDLE_DIR}/fig2_13.csv",
    output:
        report(f"{PUDDLE_DIR}/fig2_13.png", caption="../report/fig2_13.rst", category="Puddle world"),
    params:
        code=code_hash("vqmdp.plots", "vqmdp.experiments.puddle"),
    log:
        f"{LOGS}/puddle/fig2_13_plot.log",
    benchmark:
        f"{BENCH}/puddle/fig2_13_plot.tsv"
    script:
        "../scripts/puddle_fig_size_efficiency.py"
