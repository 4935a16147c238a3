# Baselines (thesis Sec. 2.4 value functions, Sec. 3.6.2 binary trees) and the peers a user
# would pick instead (decision trees, k-means VQ, lossless compressors), all on the maps'
# size-efficiency axes. Made on demand: snakemake --cores 2 results/puddle/peers.png

if BASELINES:
    VALUE_FUNCTIONS = BASELINES["value_functions"]
    TREES = BASELINES["trees"]
    PEERS = BASELINES["peers"]

    def value_function_csv(kind, n):
        """The agents of one value function: plain, interpolated or tile-coded, map n."""
        return f"{BASELINES_DIR}/value_functions/kind~{kind}/n~{n}.csv"

    def value_function_csvs():
        return [value_function_csv(k, n) for k in ("plain", "interpolation", "tile")
                for n in VALUE_FUNCTIONS[k]]

    rule compile_baseline_kernels:
        output:
            "results/.baseline_kernels.txt",
        params:
            code=code_hash("vqmdp.experiments.warmup_baselines"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("compile_baseline_kernels"),
        benchmark:
            benchfile("compile_baseline_kernels")
        script:
            "../../scripts/compile_baseline_kernels.py"

    rule puddle_tile_values:
        input:
            plain=map_store("{n}", "vi.zarr"),
            kernels=rules.compile_kernels.output,
        output:
            directory(baseline_store("tile", "{n}", "zarr")),
        params:
            value_iteration=PUDDLE["value_iteration"],
            transitions=PUDDLE["transitions"],
            code=code_hash("vqmdp.experiments.puddle_baselines"),
        threads: 2
        resources:
            mem_mb=puddle_mem_mb,
            runtime=JOB_MIN,
        log:
            logfile("puddle/baselines/tile/n~{n}/tile_values"),
        benchmark:
            benchfile("puddle/baselines/tile/n~{n}/tile_values")
        script:
            "../../scripts/puddle_tile_values.py"

    def value_function_source(w):
        if w.kind == "tile":
            return baseline_store("tile", w.n, "zarr")
        return map_store(w.n, "vi.zarr")

    rule puddle_value_function_agents:
        input:
            source=value_function_source,
            kernels=rules.compile_baseline_kernels.output,
        output:
            value_function_csv("{kind}", "{n}"),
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
        resources:
            mem_mb=puddle_mem_mb,
            runtime=JOB_MIN,
        log:
            logfile("puddle/baselines/value_functions/kind~{kind}/n~{n}/value_function_agents"),
        benchmark:
            benchfile("puddle/baselines/value_functions/kind~{kind}/n~{n}/value_function_agents")
        script:
            "../../scripts/puddle_value_function_agents.py"

    rule puddle_fig2_15_17:
        input:
            tiles=[baseline_store("tile", n, "zarr") for n in VALUE_FUNCTIONS["fig2_15"]],
            vi=[map_store(n, "vi.zarr") for n in VALUE_FUNCTIONS["fig2_17"]],
        output:
            fig2_15=reported(f"{PUDDLE_DIR}/fig2_15.png", "2.4 Comparison with value functions"),
            fig2_17=reported(f"{PUDDLE_DIR}/fig2_17.png", "2.4 Comparison with value functions"),
        params:
            code=code_hash("vqmdp.experiments.puddle_baselines", "vqmdp.plots.baselines"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig2_15_17"),
        benchmark:
            benchfile("puddle/fig2_15_17")
        script:
            "../../scripts/puddle_fig2_15_17.py"

    rule puddle_fig2_18:
        input:
            agents=value_function_csvs(),
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
        output:
            csv=reported(f"{PUDDLE_DIR}/fig2_18.csv", "2.4 Comparison with value functions"),
            png=reported(f"{PUDDLE_DIR}/fig2_18.png", "2.4 Comparison with value functions"),
        params:
            code=code_hash("vqmdp.experiments.puddle_baselines", "vqmdp.plots.baselines"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig2_18"),
        benchmark:
            benchfile("puddle/fig2_18")
        script:
            "../../scripts/puddle_fig2_18.py"

    rule puddle_trees:
        input:
            distortion=horizontal_state_value("{n}", "distortion.zarr"),
            kernels=rules.compile_baseline_kernels.output,
        output:
            store=directory(baseline_store("trees", "{n}", "zarr")),
            csv=baseline_store("trees", "{n}", "csv"),
        params:
            max_nodes=TREES["max_nodes"],
            evaluation=PUDDLE["evaluation"],
            code=code_hash("vqmdp.experiments.puddle_baselines"),
        threads: 2
        resources:
            mem_mb=puddle_mem_mb,
            runtime=JOB_MIN,
        log:
            logfile("puddle/baselines/trees/n~{n}/trees"),
        benchmark:
            benchfile("puddle/baselines/trees/n~{n}/trees")
        script:
            "../../scripts/puddle_trees.py"

    rule puddle_fig3_16:
        input:
            trees=baseline_store("trees", TREES["fig3_16"]["n"], "zarr"),
        output:
            reported(f"{PUDDLE_DIR}/fig3_16.png", "3.6.2 Comparison with trees"),
        params:
            n_nodes=TREES["fig3_16"]["n_nodes"],
            code=code_hash("vqmdp.experiments.puddle_baselines", "vqmdp.plots.baselines"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig3_16"),
        benchmark:
            benchfile("puddle/fig3_16")
        script:
            "../../scripts/puddle_fig3_16.py"

    rule puddle_fig3_17_18:
        input:
            trees=[baseline_store("trees", n, "csv") for n in TREES["maps"]],
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
            vq=f"{PUDDLE_DIR}/fig3_11.csv",
            dlvq=f"{PUDDLE_DIR}/fig4_15.csv",
        output:
            fig3_17=reported(f"{PUDDLE_DIR}/fig3_17.csv", "3.6.2 Comparison with trees"),
            fig3_17_png=reported(f"{PUDDLE_DIR}/fig3_17.png", "3.6.2 Comparison with trees"),
            fig3_18=reported(f"{PUDDLE_DIR}/fig3_18.png", "3.6.2 Comparison with trees"),
            fig4_16=reported(f"{PUDDLE_DIR}/fig4_16.png", "4.3 Multi-layered VQ"),
        params:
            code=code_hash("vqmdp.experiments.puddle_baselines", "vqmdp.plots.baselines"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig3_17_18"),
        benchmark:
            benchfile("puddle/fig3_17_18")
        script:
            "../../scripts/puddle_fig3_17_18.py"

    rule puddle_table3_2:
        input:
            trees=baseline_store("trees", TREES["fig3_16"]["n"], "zarr"),
            vq=[horizontal_state_value(n, "vqmaps.zarr") for n in sorted({10, 400} & set(VQ["maps"]))],
        output:
            reported(f"{PUDDLE_DIR}/table3_2.csv", "3.6.2 Comparison with trees"),
        params:
            n_nodes=TREES["fig3_16"]["n_nodes"],
            maps=PUDDLE_N,
            code=code_hash("vqmdp.experiments.puddle_baselines"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/table3_2"),
        benchmark:
            benchfile("puddle/table3_2")
        script:
            "../../scripts/puddle_table3_2.py"

    rule puddle_peers:
        input:
            vi=map_store("{n}", "vi.zarr"),
            distortion=horizontal_state_value("{n}", "distortion.zarr"),
            kernels=rules.compile_kernels.output,
        output:
            store=directory(baseline_store("peers", "{n}", "zarr")),
            csv=baseline_store("peers", "{n}", "csv"),
        params:
            max_leaf_nodes=PEERS["max_leaf_nodes"],
            n_codewords=VQ["n_codewords"],
            compressors=PEERS["compressors"],
            evaluation=PUDDLE["evaluation"],
            code=code_hash("vqmdp.experiments.puddle_baselines"),
        threads: 2
        resources:
            mem_mb=puddle_mem_mb,
            runtime=JOB_MIN,
        log:
            logfile("puddle/baselines/peers/n~{n}/peers"),
        benchmark:
            benchfile("puddle/baselines/peers/n~{n}/peers")
        script:
            "../../scripts/puddle_peers.py"

    rule puddle_kdtree:
        input:
            vi=map_store("{n}", "vi.zarr"),
            distortion=horizontal_state_value("{n}", "distortion.zarr"),
            kernels=rules.compile_kernels.output,
        output:
            store=directory(baseline_store("kdtree", "{n}", "zarr")),
            csv=baseline_store("kdtree", "{n}", "csv"),
        params:
            max_leaf_nodes=PEERS["max_leaf_nodes"],
            evaluation=PUDDLE["evaluation"],
            code=code_hash("vqmdp.experiments.puddle_kdtree"),
        threads: 1
        resources:
            mem_mb=puddle_mem_mb,
            runtime=JOB_MIN,
        log:
            logfile("puddle/baselines/kdtree/n~{n}/kdtree"),
        benchmark:
            benchfile("puddle/baselines/kdtree/n~{n}/kdtree")
        script:
            "../../scripts/puddle_kdtree.py"

    rule puddle_searched:
        # the map search's kinds (vqmdp.experiments.mapsearch) on map n, in the simulator
        input:
            vi=map_store("{n}", "vi.zarr"),
            mdp=map_store("{n}", "mdp.zarr"),
            kernels=rules.compile_kernels.output,
        output:
            store=directory(baseline_store("searched", "{n}", "zarr")),
            csv=baseline_store("searched", "{n}", "csv"),
            screened=baseline_store("searched", "{n}", "screened.csv"),
        params:
            max_leaf_nodes=PEERS["max_leaf_nodes"],
            n_codewords=VQ["n_codewords"],
            lloyd_max_iterations=VQ["lloyd_max_iterations"],
            vqvi_sweeps=VQVI["max_sweeps"],
            vqvi_maps=VQVI["maps"],
            search=PEERS.get("search", {}),
            evaluation=PUDDLE["evaluation"],
            code=code_hash("vqmdp.experiments.puddle_searched"),
        threads: 1
        resources:
            mem_mb=puddle_mem_mb,
            runtime=JOB_MIN,
        log:
            logfile("puddle/baselines/searched/n~{n}/searched"),
        benchmark:
            benchfile("puddle/baselines/searched/n~{n}/searched")
        script:
            "../../scripts/puddle_searched.py"

    rule puddle_peers_compare:
        input:
            peers=[baseline_store("peers", n, "csv") for n in PEERS["maps"]],
            kdtree=[baseline_store("kdtree", n, "csv") for n in PEERS["maps"]],
            searched=[baseline_store("searched", n, "csv") for n in PEERS["maps"]],
            trees=f"{PUDDLE_DIR}/fig3_17.csv",
            value_functions=f"{PUDDLE_DIR}/fig2_18.csv",
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
            vq=f"{PUDDLE_DIR}/fig3_11.csv",
            dlvq=f"{PUDDLE_DIR}/fig4_15.csv",
        output:
            csv=reported(f"{PUDDLE_DIR}/peers.csv", "Beyond the thesis: peers"),
            smallest=reported(f"{PUDDLE_DIR}/peers_smallest.csv", "Beyond the thesis: peers"),
            png=reported(f"{PUDDLE_DIR}/peers.png", "Beyond the thesis: peers"),
        params:
            targets=BASELINES["targets_minus_J_steps"],
            code=code_hash("vqmdp.experiments.puddle_baselines", "vqmdp.plots.baselines",
                           "vqmdp.experiments.puddle_kdtree"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/peers"),
        benchmark:
            benchfile("puddle/peers")
        script:
            "../../scripts/puddle_peers_compare.py"
