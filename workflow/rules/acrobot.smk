# Acrobot height task (thesis ch. 5): transitions, value iteration and evaluation of each map
# of Sec. 5.3.4, then the VQ maps of the normal map's (theta1, theta2) slices (Sec. 5.4).

if ACROBOT:

    rule acrobot_transitions:
        output:
            directory(f"{ACROBOT_DIR}/{{map}}/mdp.zarr"),
        params:
            grid=lambda w: ACROBOT["maps"][w.map],
            substeps=ACROBOT["substeps"],
            code=code_hash("vqmdp.experiments.acrobot"),
        threads: 2
        log:
            f"{LOGS}/acrobot/transitions_{{map}}.log",
        benchmark:
            f"{BENCH}/acrobot/transitions_{{map}}.tsv"
        script:
            "../scripts/acrobot_transitions.py"

    rule acrobot_value_iteration:
        input:
            f"{ACROBOT_DIR}/{{map}}/mdp.zarr",
        output:
            directory(f"{ACROBOT_DIR}/{{map}}/vi.zarr"),
        params:
            theta=ACROBOT["theta"],
            max_sweeps=ACROBOT["max_sweeps"],
            code=code_hash("vqmdp.experiments.acrobot"),
        threads: 2
        log:
            f"{LOGS}/acrobot/value_iteration_{{map}}.log",
        benchmark:
            f"{BENCH}/acrobot/value_iteration_{{map}}.tsv"
        script:
            "../scripts/acrobot_value_iteration.py"

    rule acrobot_evaluate:
        input:
            lambda w: [] if w.map == "minimum" else f"{ACROBOT_DIR}/{w.map}/vi.zarr",
        output:
            f"{ACROBOT_DIR}/{{map}}/evaluation.json",
        params:
            max_time=ACROBOT["max_time_s"],
            code=code_hash("vqmdp.experiments.acrobot"),
        threads: 2
        log:
            f"{LOGS}/acrobot/evaluate_{{map}}.log",
        benchmark:
            f"{BENCH}/acrobot/evaluate_{{map}}.tsv"
        script:
            "../scripts/acrobot_evaluate.py"

    rule acrobot_table5_4:
        input:
            [f"{ACROBOT_DIR}/{m}/evaluation.json" for m in list(ACROBOT["maps"]) + ["minimum"]],
        output:
            f"{ACROBOT_DIR}/table5_4.csv",
        params:
            code=code_hash("vqmdp.experiments.acrobot"),
        log:
            f"{LOGS}/acrobot/table5_4.log",
        benchmark:
            f"{BENCH}/acrobot/table5_4.tsv"
        script:
            "../scripts/acrobot_table5_4.py"

    def acrobot_vq(kind, measure="state_value"):
        return f"{ACROBOT_DIR}/vq/distortion~{measure}/{kind}"

    rule acrobot_figures:
        input:
            vi=f"{ACROBOT_DIR}/{ACROBOT['vq']['map']}/vi.zarr",
            vq=acrobot_vq("vqmaps.zarr"),
        output:
            fig5_2=report(f"{ACROBOT_DIR}/fig5_2.png", caption="../report/acrobot.rst",
                          category="Acrobot"),
            fig5_3=report(f"{ACROBOT_DIR}/fig5_3.png", caption="../report/acrobot.rst",
                          category="Acrobot"),
            fig5_4=report(f"{ACROBOT_DIR}/fig5_4.png", caption="../report/acrobot.rst",
                          category="Acrobot"),
            fig5_5=report(f"{ACROBOT_DIR}/fig5_5.png", caption="../report/acrobot.rst",
                          category="Acrobot"),
            fig5_14=report(f"{ACROBOT_DIR}/fig5_14.png", caption="../report/acrobot.rst",
                           category="Acrobot"),
        params:
            motion_n_codewords=1,
            code=code_hash("vqmdp.experiments.acrobot_vq", "vqmdp.plots.acrobot"),
        log:
            f"{LOGS}/acrobot/figures.log",
        benchmark:
            f"{BENCH}/acrobot/figures.tsv"
        script:
            "../scripts/acrobot_figures.py"

    rule acrobot_compress:
        input:
            mdp=f"{ACROBOT_DIR}/{ACROBOT['vq']['map']}/mdp.zarr",
            vi=f"{ACROBOT_DIR}/{ACROBOT['vq']['map']}/vi.zarr",
        output:
            directory(acrobot_vq("vqmaps.zarr", "{measure}")),
        wildcard_constraints:
            measure="state_value|difference_count|control_input",
        params:
            n_codewords=ACROBOT["vq"]["n_codewords"],
            lloyd_max_iterations=ACROBOT["vq"]["lloyd_max_iterations"],
            code=code_hash("vqmdp.experiments.acrobot_vq"),
        threads: 2
        log:
            f"{LOGS}/acrobot/compress_{{measure}}.log",
        benchmark:
            f"{BENCH}/acrobot/compress_{{measure}}.tsv"
        script:
            "../scripts/acrobot_compress.py"

    rule acrobot_evaluate_vq:
        input:
            acrobot_vq("vqmaps.zarr", "{measure}"),
        output:
            table5_6=acrobot_vq("evaluation.csv", "{measure}"),
            table5_5=acrobot_vq("times.csv", "{measure}"),
        params:
            max_time=ACROBOT["max_time_s"],
            code=code_hash("vqmdp.experiments.acrobot_vq"),
        threads: 2
        log:
            f"{LOGS}/acrobot/evaluate_vq_{{measure}}.log",
        benchmark:
            f"{BENCH}/acrobot/evaluate_vq_{{measure}}.tsv"
        script:
            "../scripts/acrobot_evaluate_vq.py"

    rule acrobot_vq_tables:
        input:
            vq=acrobot_vq("vqmaps.zarr"),
            evaluation=acrobot_vq("evaluation.csv"),
            times=acrobot_vq("times.csv"),
            table5_4=f"{ACROBOT_DIR}/table5_4.csv",
        output:
            table5_5=f"{ACROBOT_DIR}/table5_5.csv",
            table5_6=f"{ACROBOT_DIR}/table5_6.csv",
            fig5_15=report(f"{ACROBOT_DIR}/fig5_15.png", caption="../report/acrobot.rst",
                           category="Acrobot"),
            **{name: report(f"{ACROBOT_DIR}/{name}.png", caption="../report/acrobot.rst",
                            category="Acrobot") for name in ACROBOT_VQ_FIGURES},
        params:
            figures=ACROBOT_VQ_FIGURES,
            code=code_hash("vqmdp.experiments.acrobot_figures"),
        log:
            f"{LOGS}/acrobot/vq_tables.log",
        benchmark:
            f"{BENCH}/acrobot/vq_tables.tsv"
        script:
            "../scripts/acrobot_vq_tables.py"

    rule acrobot_measures:
        input:
            vq=[acrobot_vq("vqmaps.zarr", m) for m in ACROBOT_MEASURES],
            evaluation=[acrobot_vq("evaluation.csv", m) for m in ACROBOT_MEASURES],
        output:
            table7_5=f"{ACROBOT_DIR}/table7_5.csv",
            fig7_3=report(f"{ACROBOT_DIR}/fig7_3.png", caption="../report/acrobot.rst",
                          category="Acrobot"),
            fig7_4=report(f"{ACROBOT_DIR}/fig7_4.png", caption="../report/acrobot.rst",
                          category="Acrobot"),
        params:
            measures=ACROBOT_MEASURES,
            code=code_hash("vqmdp.experiments.acrobot_figures"),
        log:
            f"{LOGS}/acrobot/measures.log",
        benchmark:
            f"{BENCH}/acrobot/measures.tsv"
        script:
            "../scripts/acrobot_measures.py"

    rule acrobot_robustness:
        input:
            vi=f"{ACROBOT_DIR}/{ACROBOT['vq']['map']}/vi.zarr",
            vq=acrobot_vq("vqmaps.zarr"),
            maps=f"{ACROBOT_DIR}/table5_4.csv",
            vq_evaluation=acrobot_vq("evaluation.csv"),
        output:
            f"{ACROBOT_DIR}/{{table}}.csv",
        wildcard_constraints:
            table="tableA_[123]",
        params:
            max_time=ACROBOT["max_time_s"],
            code=code_hash("vqmdp.experiments.acrobot_vq"),
        threads: 2
        log:
            f"{LOGS}/acrobot/{{table}}.log",
        benchmark:
            f"{BENCH}/acrobot/{{table}}.tsv"
        script:
            "../scripts/acrobot_robustness.py"
