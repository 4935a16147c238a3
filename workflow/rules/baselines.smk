# Baselines (thesis Sec. 2.4 value functions, Sec. 3.6.2 binary trees) and the peers a user
# would pick instead (decision trees, k-means VQ, lossless compressors), all on the maps'
# size-efficiency axes. Made on demand: snakemake --cores 2 results/puddle/peers.png

if BASELINES:
    VALUE_FUNCTIONS = BASELINES["value_functions"]
    TREES = BASELINES["trees"]
    PEERS = BASELINES["peers"]

    def value_function_csvs(kind=None):
        kinds = [kind] if kind else ["plain", "interpolation", "tile"]
        return [f"{BASELINES_DIR}/value_functions/{k}/n~{n}.csv" for k in kinds
                for n in VALUE_FUNCTIONS[k]]

    rule compile_baseline_kernels:
        output:
            "results/.baseline_kernels.txt",
        params:
            code=code_hash("vqmdp.experiments.warmup_baselines"),
        log:
            f"{LOGS}/compile_baseline_kernels.log",
        benchmark:
            f"{BENCH}/compile_baseline_kernels.tsv"
        script:
            "../scripts/compile_baseline_kernels.py"

    rule puddle_tile_values:
        input:
            plain=f"{PUDDLE_DIR}/n{{n}}/vi.zarr",
            kernels=rules.compile_kernels.output,
        output:
            directory(f"{BASELINES_DIR}/tile/n~{{n}}.zarr"),
        params:
            value_iteration=PUDDLE["value_iteration"],
            transitions=PUDDLE["transitions"],
            code=code_hash("vqmdp.experiments.puddle_baselines"),
        threads: 2
        log:
            f"{LOGS}/puddle/baselines/tile_n{{n}}.log",
        benchmark:
            f"{BENCH}/puddle/baselines/tile_n{{n}}.tsv"
        script:
            "../scripts/puddle_tile_values.py"

    def _value_function_source(w):
        if w.kind == "tile":
            return f"{BASELINES_DIR}/tile/n~{w.n}.zarr"
        return f"{PUDDLE_DIR}/n{w.n}/vi.zarr"

    rule puddle_value_function_agents:
        input:
            source=_value_function_source,
            kernels=rules.compile_baseline_kernels.output,
        output:
            f"{BASELINES_DIR}/value_functions/{{kind}}/n~{{n}}.csv",
        wildcard_constraints:
            kind="plain|interpolation|tile",
        params:
            samples=VALUE_FUNCTIONS["samples"],
            bits=VALUE_FUNCTIONS["bits"],
            starts_per_axis=VALUE_FUNCTIONS["starts_per_axis"],
            seed=PUDDLE["evaluation"]["seed"],
            max_steps=PUDDLE["evaluation"]["max_steps"],
            code=code_hash("vqmdp.experiments.puddle_baselines"),
        threads: 2
        log:
            f"{LOGS}/puddle/baselines/value_functions_{{kind}}_n{{n}}.log",
        benchmark:
            f"{BENCH}/puddle/baselines/value_functions_{{kind}}_n{{n}}.tsv"
        script:
            "../scripts/puddle_value_function_agents.py"

    rule puddle_fig2_15_17:
        input:
            tiles=[f"{BASELINES_DIR}/tile/n~{n}.zarr" for n in VALUE_FUNCTIONS["fig2_15"]],
            vi=[f"{PUDDLE_DIR}/n{n}/vi.zarr" for n in VALUE_FUNCTIONS["fig2_17"]],
        output:
            fig2_15=report(f"{PUDDLE_DIR}/fig2_15.png", caption="../report/fig2_15.rst",
                           category="Puddle world baselines"),
            fig2_17=report(f"{PUDDLE_DIR}/fig2_17.png", caption="../report/fig2_17.rst",
                           category="Puddle world baselines"),
        params:
            code=code_hash("vqmdp.experiments.puddle_baselines", "vqmdp.plots.baselines"),
        log:
            f"{LOGS}/puddle/fig2_15_17.log",
        benchmark:
            f"{BENCH}/puddle/fig2_15_17.tsv"
        script:
            "../scripts/puddle_fig2_15_17.py"

    rule puddle_fig2_18:
        input:
            agents=value_function_csvs(),
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
        output:
            csv=f"{PUDDLE_DIR}/fig2_18.csv",
            png=report(f"{PUDDLE_DIR}/fig2_18.png", caption="../report/fig2_18.rst",
                       category="Puddle world baselines"),
        params:
            code=code_hash("vqmdp.experiments.puddle_baselines", "vqmdp.plots.baselines"),
        log:
            f"{LOGS}/puddle/fig2_18.log",
        benchmark:
            f"{BENCH}/puddle/fig2_18.tsv"
        script:
            "../scripts/puddle_fig2_18.py"

    rule puddle_trees:
        input:
            distortion=horizontal_state_value("{n}", "distortion.zarr"),
            kernels=rules.compile_baseline_kernels.output,
        output:
            store=directory(f"{BASELINES_DIR}/trees/n~{{n}}.zarr"),
            csv=f"{BASELINES_DIR}/trees/n~{{n}}.csv",
        params:
            max_nodes=TREES["max_nodes"],
            evaluation=PUDDLE["evaluation"],
            code=code_hash("vqmdp.experiments.puddle_baselines"),
        threads: 2
        log:
            f"{LOGS}/puddle/baselines/trees_n{{n}}.log",
        benchmark:
            f"{BENCH}/puddle/baselines/trees_n{{n}}.tsv"
        script:
            "../scripts/puddle_trees.py"

    rule puddle_fig3_16:
        input:
            trees=f"{BASELINES_DIR}/trees/n~{TREES['fig3_16']['n']}.zarr",
        output:
            report(f"{PUDDLE_DIR}/fig3_16.png", caption="../report/fig3_16.rst",
                   category="Puddle world baselines"),
        params:
            n_nodes=TREES["fig3_16"]["n_nodes"],
            code=code_hash("vqmdp.experiments.puddle_baselines", "vqmdp.plots.baselines"),
        log:
            f"{LOGS}/puddle/fig3_16.log",
        benchmark:
            f"{BENCH}/puddle/fig3_16.tsv"
        script:
            "../scripts/puddle_fig3_16.py"

    rule puddle_fig3_17_18:
        input:
            trees=[f"{BASELINES_DIR}/trees/n~{n}.csv" for n in TREES["maps"]],
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
            vq=f"{PUDDLE_DIR}/fig3_11.csv",
            dlvq=f"{PUDDLE_DIR}/fig4_15.csv",
        output:
            fig3_17=f"{PUDDLE_DIR}/fig3_17.csv",
            fig3_17_png=report(f"{PUDDLE_DIR}/fig3_17.png", caption="../report/fig3_17.rst",
                               category="Puddle world baselines"),
            fig3_18=report(f"{PUDDLE_DIR}/fig3_18.png", caption="../report/fig3_18.rst",
                           category="Puddle world baselines"),
            fig4_16=report(f"{PUDDLE_DIR}/fig4_16.png", caption="../report/fig4_16.rst",
                           category="Puddle world baselines"),
        params:
            code=code_hash("vqmdp.experiments.puddle_baselines", "vqmdp.plots.baselines"),
        log:
            f"{LOGS}/puddle/fig3_17_18.log",
        benchmark:
            f"{BENCH}/puddle/fig3_17_18.tsv"
        script:
            "../scripts/puddle_fig3_17_18.py"

    rule puddle_table3_2:
        input:
            trees=f"{BASELINES_DIR}/trees/n~{TREES['fig3_16']['n']}.zarr",
            vq=[horizontal_state_value(n, "vqmaps.zarr") for n in sorted({10, 400} & set(VQ["maps"]))],
        output:
            f"{PUDDLE_DIR}/table3_2.csv",
        params:
            n_nodes=TREES["fig3_16"]["n_nodes"],
            maps=PUDDLE_N,
            code=code_hash("vqmdp.experiments.puddle_baselines"),
        log:
            f"{LOGS}/puddle/table3_2.log",
        benchmark:
            f"{BENCH}/puddle/table3_2.tsv"
        script:
            "../scripts/puddle_table3_2.py"

    rule puddle_peers:
        input:
            vi=f"{PUDDLE_DIR}/n{{n}}/vi.zarr",
            distortion=horizontal_state_value("{n}", "distortion.zarr"),
            kernels=rules.compile_kernels.output,
        output:
            store=directory(f"{BASELINES_DIR}/peers/n~{{n}}.zarr"),
            csv=f"{BASELINES_DIR}/peers/n~{{n}}.csv",
        params:
            max_leaf_nodes=PEERS["max_leaf_nodes"],
            n_codewords=VQ["n_codewords"],
            compressors=PEERS["compressors"],
            evaluation=PUDDLE["evaluation"],
            code=code_hash("vqmdp.experiments.puddle_baselines"),
        threads: 2
        log:
            f"{LOGS}/puddle/baselines/peers_n{{n}}.log",
        benchmark:
            f"{BENCH}/puddle/baselines/peers_n{{n}}.tsv"
        script:
            "../scripts/puddle_peers.py"

    rule puddle_peers_compare:
        input:
            peers=[f"{BASELINES_DIR}/peers/n~{n}.csv" for n in PEERS["maps"]],
            trees=f"{PUDDLE_DIR}/fig3_17.csv",
            value_functions=f"{PUDDLE_DIR}/fig2_18.csv",
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
            vq=f"{PUDDLE_DIR}/fig3_11.csv",
            dlvq=f"{PUDDLE_DIR}/fig4_15.csv",
        output:
            csv=f"{PUDDLE_DIR}/peers.csv",
            smallest=f"{PUDDLE_DIR}/peers_smallest.csv",
            png=report(f"{PUDDLE_DIR}/peers.png", caption="../report/peers.rst",
                       category="Puddle world baselines"),
        params:
            targets=BASELINES["targets_minus_J_steps"],
            code=code_hash("vqmdp.experiments.puddle_baselines", "vqmdp.plots.baselines"),
        log:
            f"{LOGS}/puddle/peers.log",
        benchmark:
            f"{BENCH}/puddle/peers.tsv"
        script:
            "../scripts/puddle_peers_compare.py"
