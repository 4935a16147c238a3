rule puddle_fig2_9_10:
    input:
        vi=puddle_store("vi.zarr"),
    output:
        fig2_9=report(f"{PUDDLE_DIR}/fig2_9.png", caption="../report/fig2_9.rst", category="Puddle world"),
        fig2_10=report(f"{PUDDLE_DIR}/fig2_10.png", caption="../report/fig2_10.rst", category="Puddle world"),
    params:
        code=code_hash("vqmdp.plots.puddle", "vqmdp.experiments.puddle"),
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
        code=code_hash("vqmdp.experiments.puddle_figures"),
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
        code=code_hash("vqmdp.plots.puddle", "vqmdp.experiments.puddle"),
    log:
        f"{LOGS}/puddle/fig2_13_plot.log",
    benchmark:
        f"{BENCH}/puddle/fig2_13_plot.tsv"
    script:
        "../scripts/puddle_fig_size_efficiency.py"


if VQ:

    def _horizontal_vq(n, measure="state_value"):
        return vq_store("vqmaps.zarr", n=n, wx=n, wy=1, distortion=measure)[0]

    rule puddle_vq_size_plots:
        input:
            fig3_11=f"{PUDDLE_DIR}/fig3_11.csv",
            fig7_1=f"{PUDDLE_DIR}/fig7_1.csv",
        output:
            fig3_11=report(f"{PUDDLE_DIR}/fig3_11.png", caption="../report/fig3_11.rst", category="Puddle world VQ"),
            fig7_1=report(f"{PUDDLE_DIR}/fig7_1.png", caption="../report/fig7_1.rst", category="Puddle world VQ"),
        params:
            code=code_hash("vqmdp.plots.puddle"),
        log:
            f"{LOGS}/puddle/vq_size_plots.log",
        benchmark:
            f"{BENCH}/puddle/vq_size_plots.tsv"
        script:
            "../scripts/puddle_vq_size_plots.py"

    rule puddle_fig3_10:
        input:
            vi=f"{PUDDLE_DIR}/n{VQ['figures']['fig3_10']['n']}/vi.zarr",
            vq=[
                vq_store("vqmaps.zarr", n=VQ["figures"]["fig3_10"]["n"],
                         wx=b[0] or VQ["figures"]["fig3_10"]["n"],
                         wy=b[1] or VQ["figures"]["fig3_10"]["n"], distortion="state_value")[0]
                for b in VQ["figures"]["fig3_10"]["blockings"]
            ],
        output:
            report(f"{PUDDLE_DIR}/fig3_10.png", caption="../report/fig3_10.rst", category="Puddle world VQ"),
        params:
            n_codewords=VQ["figures"]["fig3_10"]["n_codewords"],
            code=code_hash("vqmdp.experiments.puddle_figures"),
        log:
            f"{LOGS}/puddle/fig3_10.log",
        benchmark:
            f"{BENCH}/puddle/fig3_10.tsv"
        script:
            "../scripts/puddle_fig3_10.py"

    rule puddle_fig3_12_13:
        input:
            table=f"{PUDDLE_DIR}/table3_1.csv",
            vi=puddle_store("vi.zarr"),
            vq=[_horizontal_vq(n) for n in VQ["maps"]],
        output:
            fig3_12=report(f"{PUDDLE_DIR}/fig3_12.png", caption="../report/fig3_12.rst", category="Puddle world VQ"),
            fig3_13=report(f"{PUDDLE_DIR}/fig3_13.png", caption="../report/fig3_13.rst", category="Puddle world VQ"),
        params:
            vq={n: _horizontal_vq(n) for n in VQ["maps"]},
            vi={n: f"{PUDDLE_DIR}/n{n}/vi.zarr" for n in PUDDLE_N},
            trails=VQ["figures"]["fig3_13"],
            evaluation=PUDDLE["evaluation"],
            code=code_hash("vqmdp.experiments.puddle_figures"),
        threads: 2
        log:
            f"{LOGS}/puddle/fig3_12_13.log",
        benchmark:
            f"{BENCH}/puddle/fig3_12_13.tsv"
        script:
            "../scripts/puddle_fig3_12_13.py"

    rule puddle_fig7_2:
        input:
            vi=f"{PUDDLE_DIR}/n{VQ['figures']['fig7_2']['n']}/vi.zarr",
            vq=[_horizontal_vq(VQ["figures"]["fig7_2"]["n"], m) for m in VQ["distortions"]],
        output:
            report(f"{PUDDLE_DIR}/fig7_2.png", caption="../report/fig7_2.rst", category="Puddle world VQ"),
        params:
            n_codewords=VQ["figures"]["fig7_2"]["n_codewords"],
            code=code_hash("vqmdp.experiments.puddle_figures"),
        log:
            f"{LOGS}/puddle/fig7_2.log",
        benchmark:
            f"{BENCH}/puddle/fig7_2.tsv"
        script:
            "../scripts/puddle_fig7_2.py"


if VQVI:

    rule puddle_fig4_6_plot:
        input:
            table=f"{PUDDLE_DIR}/fig4_6.csv",
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
        output:
            report(f"{PUDDLE_DIR}/fig4_6.png", caption="../report/fig4_6.rst", category="Puddle world VQ"),
        params:
            code=code_hash("vqmdp.plots.puddle"),
        log:
            f"{LOGS}/puddle/fig4_6_plot.log",
        benchmark:
            f"{BENCH}/puddle/fig4_6_plot.tsv"
        script:
            "../scripts/puddle_fig4_6_plot.py"

    rule puddle_fig4_7:
        input:
            vi=f"{PUDDLE_DIR}/n{VQVI['fig4_7']['n']}/vi.zarr",
            vq=horizontal_state_value(VQVI["fig4_7"]["n"], "vqmaps.zarr"),
            vqvi=horizontal_state_value(VQVI["fig4_7"]["n"], "vqvi.zarr"),
            evaluation=horizontal_state_value(VQVI["fig4_7"]["n"], "vqvi_evaluation.csv"),
            before=horizontal_state_value(VQVI["fig4_7"]["n"], "evaluation.csv"),
        output:
            report(f"{PUDDLE_DIR}/fig4_7.png", caption="../report/fig4_7.rst", category="Puddle world VQ"),
        params:
            n_codewords=VQVI["fig4_7"]["n_codewords"],
            code=code_hash("vqmdp.experiments.puddle_figures"),
        log:
            f"{LOGS}/puddle/fig4_7.log",
        benchmark:
            f"{BENCH}/puddle/fig4_7.tsv"
        script:
            "../scripts/puddle_fig4_7.py"
