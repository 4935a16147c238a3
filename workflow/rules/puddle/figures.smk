# Figures of the puddle world (thesis ch. 2, 3, Sec. 4.1-4.2, 7.2); those of the studies are in
# value_loss.smk, blocking.smk, layered.smk and baselines.smk. Their parameters come from
# puddle.figures and puddle.vq.figures.

rule puddle_fig2_9_10:
    input:
        vi=puddle_store("vi.zarr"),
    output:
        fig2_9=reported(f"{PUDDLE_DIR}/fig2_9.png", "2.3.3 Computing result"),
        fig2_10=reported(f"{PUDDLE_DIR}/fig2_10.png", "2.3.3 Computing result"),
    params:
        code=code_hash("vqmdp.plots.puddle", "vqmdp.experiments.puddle"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("puddle/fig2_9_10"),
    benchmark:
        benchfile("puddle/fig2_9_10")
    script:
        "../../scripts/puddle_fig2_9_10.py"


rule puddle_fig2_11:
    input:
        vi=map_store(PUDDLE["figures"]["trajectory_n"], "vi.zarr"),
    output:
        reported(f"{PUDDLE_DIR}/fig2_11.png", "2.3.3 Computing result"),
    params:
        starts=PUDDLE["figures"]["trajectory_starts"],
        seed=PUDDLE["evaluation"]["seed"],
        code=code_hash("vqmdp.experiments.puddle_figures"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("puddle/fig2_11"),
    benchmark:
        benchfile("puddle/fig2_11")
    script:
        "../../scripts/puddle_fig2_11.py"


rule puddle_fig2_12:
    input:
        map_store(PUDDLE["figures"]["bitstring_n"], "vi.zarr"),
    output:
        reported(f"{PUDDLE_DIR}/fig2_12.txt", "2.3.3 Computing result"),
    params:
        code=code_hash("vqmdp.experiments.puddle"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("puddle/fig2_12"),
    benchmark:
        benchfile("puddle/fig2_12")
    script:
        "../../scripts/puddle_fig2_12.py"


rule puddle_fig2_13_plot:
    input:
        f"{PUDDLE_DIR}/fig2_13.csv",
    output:
        reported(f"{PUDDLE_DIR}/fig2_13.png", "2.3.4 Size and efficiency"),
    params:
        code=code_hash("vqmdp.plots.puddle", "vqmdp.experiments.puddle"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("puddle/fig2_13_plot"),
    benchmark:
        benchfile("puddle/fig2_13_plot")
    script:
        "../../scripts/puddle_fig2_13_plot.py"


rule puddle_fig4_8:
    output:
        csv=f"{PUDDLE_DIR}/fig4_8.csv",
        png=reported(f"{PUDDLE_DIR}/fig4_8.png", "4.2 Choice of blocking"),
    params:
        n=PUDDLE["figures"]["fig4_8"]["n"],  # Eq. 4.1 needs only N, N_eps, N_c and M: no map
        code=code_hash("vqmdp.experiments.puddle_vq", "vqmdp.plots.puddle"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("puddle/fig4_8"),
    benchmark:
        benchfile("puddle/fig4_8")
    script:
        "../../scripts/puddle_fig4_8.py"


if VQ:

    rule puddle_vq_size_plots:
        input:
            fig3_11=f"{PUDDLE_DIR}/fig3_11.csv",
            fig7_1=f"{PUDDLE_DIR}/fig7_1.csv",
        output:
            fig3_11=reported(f"{PUDDLE_DIR}/fig3_11.png", "3.5-3.6.1 VQ maps"),
            fig7_1=reported(f"{PUDDLE_DIR}/fig7_1.png", "7.2.2 Distortion measures"),
        params:
            code=code_hash("vqmdp.plots.puddle"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/vq_size_plots"),
        benchmark:
            benchfile("puddle/vq_size_plots")
        script:
            "../../scripts/puddle_vq_size_plots.py"

    rule puddle_fig3_10:
        input:
            vi=map_store(VQ["figures"]["fig3_10"]["n"], "vi.zarr"),
            vq=[vq_store_of(VQ["figures"]["fig3_10"]["n"], b[0] or VQ["figures"]["fig3_10"]["n"],
                            b[1] or VQ["figures"]["fig3_10"]["n"], "state_value", "vqmaps.zarr")
                for b in VQ["figures"]["fig3_10"]["blockings"]],
        output:
            reported(f"{PUDDLE_DIR}/fig3_10.png", "3.5-3.6.1 VQ maps"),
        params:
            n_codewords=VQ["figures"]["fig3_10"]["n_codewords"],
            code=code_hash("vqmdp.experiments.puddle_figures"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig3_10"),
        benchmark:
            benchfile("puddle/fig3_10")
        script:
            "../../scripts/puddle_fig3_10.py"

    rule puddle_fig3_12_13:
        input:
            table=f"{PUDDLE_DIR}/table3_1.csv",
            vi=puddle_store("vi.zarr"),
            vq=[horizontal_state_value(n, "vqmaps.zarr") for n in VQ["maps"]],
        output:
            fig3_12=reported(f"{PUDDLE_DIR}/fig3_12.png", "3.5-3.6.1 VQ maps"),
            fig3_13=reported(f"{PUDDLE_DIR}/fig3_13.png", "3.5-3.6.1 VQ maps"),
        params:
            vq={n: horizontal_state_value(n, "vqmaps.zarr") for n in VQ["maps"]},
            vi={n: map_store(n, "vi.zarr") for n in PUDDLE_N},
            trails=VQ["figures"]["fig3_13"],
            evaluation=PUDDLE["evaluation"],
            code=code_hash("vqmdp.experiments.puddle_figures"),
        threads: 2
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig3_12_13"),
        benchmark:
            benchfile("puddle/fig3_12_13")
        script:
            "../../scripts/puddle_fig3_12_13.py"

    if "fig3_19" in VQ["figures"]:

        rule puddle_fig3_19:
            input:
                vq_maps=f"{PUDDLE_DIR}/vq_maps.csv",
                plain=f"{PUDDLE_DIR}/fig2_13.csv",
                vi=map_store(VQ["figures"]["fig3_19"]["n"], "vi.zarr"),
                vq=horizontal_state_value(VQ["figures"]["fig3_19"]["n"], "vqmaps.zarr"),
            output:
                png=reported(f"{PUDDLE_DIR}/fig3_19.png", "3.7 Discussion"),
                csv=reported(f"{PUDDLE_DIR}/fig3_19.csv", "3.7 Discussion"),
            params:
                n=VQ["figures"]["fig3_19"]["n"],
                code=code_hash("vqmdp.experiments.puddle_figures", "vqmdp.plots.puddle"),
            threads: 1
            resources:
                mem_mb=JOB_MB,
                runtime=JOB_MIN,
            log:
                logfile("puddle/fig3_19"),
            benchmark:
                benchfile("puddle/fig3_19")
            script:
                "../../scripts/puddle_fig3_19.py"

    rule puddle_fig7_2:
        input:
            vi=map_store(VQ["figures"]["fig7_2"]["n"], "vi.zarr"),
            vq=[vq_store_of(VQ["figures"]["fig7_2"]["n"], VQ["figures"]["fig7_2"]["n"], 1, m,
                            "vqmaps.zarr") for m in VQ["distortions"]],
        output:
            reported(f"{PUDDLE_DIR}/fig7_2.png", "7.2.2 Distortion measures"),
        params:
            n_codewords=VQ["figures"]["fig7_2"]["n_codewords"],
            code=code_hash("vqmdp.experiments.puddle_figures"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig7_2"),
        benchmark:
            benchfile("puddle/fig7_2")
        script:
            "../../scripts/puddle_fig7_2.py"


if VQVI:

    rule puddle_fig4_6_plot:
        input:
            table=f"{PUDDLE_DIR}/fig4_6.csv",
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
        output:
            reported(f"{PUDDLE_DIR}/fig4_6.png", "4.1 Value iteration for VQ maps"),
        params:
            code=code_hash("vqmdp.plots.puddle"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig4_6_plot"),
        benchmark:
            benchfile("puddle/fig4_6_plot")
        script:
            "../../scripts/puddle_fig4_6_plot.py"

    rule puddle_fig4_7:
        input:
            vi=map_store(VQVI["fig4_7"]["n"], "vi.zarr"),
            vq=horizontal_state_value(VQVI["fig4_7"]["n"], "vqmaps.zarr"),
            vqvi=horizontal_state_value(VQVI["fig4_7"]["n"], "vqvi.zarr"),
            evaluation=horizontal_state_value(VQVI["fig4_7"]["n"], "vqvi_evaluation.csv"),
            before=horizontal_state_value(VQVI["fig4_7"]["n"], "evaluation.csv"),
        output:
            reported(f"{PUDDLE_DIR}/fig4_7.png", "4.1 Value iteration for VQ maps"),
        params:
            n_codewords=VQVI["fig4_7"]["n_codewords"],
            code=code_hash("vqmdp.experiments.puddle_figures"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig4_7"),
        benchmark:
            benchfile("puddle/fig4_7")
        script:
            "../../scripts/puddle_fig4_7.py"


if "figA_1" in PUDDLE["figures"]:

    rule puddle_figA_1:
        output:
            reported(f"{PUDDLE_DIR}/figA_1.png", "A.2 Collision with walls"),
        params:
            share=PUDDLE["figures"]["figA_1"],
            code=code_hash("vqmdp.experiments.puddle_figures", "vqmdp.plots.puddle",
                           "vqmdp.tasks.puddle"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/figA_1"),
        benchmark:
            benchfile("puddle/figA_1")
        script:
            "../../scripts/puddle_figA_1.py"
