# Multi-layered VQ (thesis Sec. 4.3-4.4): DLVQ maps of the VQ maps after value iteration
# (Fig. 4.15, Table 4.2) and Table 4.3's tuned search.

if LAYERED:

    def tuned_store(n, suffix):
        """Table 4.3's search against map n: its store (zarr) or its table (csv)."""
        return f"{PUDDLE_DIR}/tuned/n~{n}.{suffix}"

    rule puddle_dlvq:
        input:
            vq=horizontal_state_value("{n}", "vqmaps.zarr"),
            vqvi=horizontal_state_value("{n}", "vqvi.zarr"),
            after=horizontal_state_value("{n}", "vqvi_evaluation.csv"),
        output:
            store=directory(horizontal_state_value("{n}", "dlvq.zarr")),
            csv=horizontal_state_value("{n}", "dlvq.csv"),
        params:
            n_layers=LAYERED["n_layers"],
            code=code_hash("vqmdp.experiments.puddle_layered"),
        threads: 1
        resources:
            mem_mb=puddle_mem_mb,
            runtime=JOB_MIN,
        log:
            logfile(horizontal_state_value("{n}", "dlvq")),
        benchmark:
            benchfile(horizontal_state_value("{n}", "dlvq"))
        script:
            "../../scripts/puddle_dlvq.py"

    rule puddle_fig4_15:
        input:
            dlvq=[horizontal_state_value(n, "dlvq.csv") for n in VQVI["maps"]],
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
        output:
            fig4_15=reported(f"{PUDDLE_DIR}/fig4_15.csv", "4.3 Multi-layered VQ"),
            table4_2=reported(f"{PUDDLE_DIR}/table4_2.csv", "4.3 Multi-layered VQ"),
            png=reported(f"{PUDDLE_DIR}/fig4_15.png", "4.3 Multi-layered VQ"),
        params:
            code=code_hash("vqmdp.experiments.puddle_layered", "vqmdp.plots.puddle"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig4_15"),
        benchmark:
            benchfile("puddle/fig4_15")
        script:
            "../../scripts/puddle_fig4_15.py"

    rule puddle_tune_dlvq:
        input:
            mdp=lambda w: map_store(finer_map(w.n), "mdp.zarr"),
            vi=lambda w: map_store(finer_map(w.n), "vi.zarr"),
            distortion=lambda w: horizontal_state_value(finer_map(w.n), "distortion.zarr"),
            target=map_store("{n}", "evaluation.json"),
            kernels=rules.compile_kernels.output,
        output:
            store=directory(tuned_store("{n}", "zarr")),
            csv=tuned_store("{n}", "csv"),
        params:
            n_codewords=LAYERED["table4_3"]["n_codewords"],
            lloyd_max_iterations=VQ["lloyd_max_iterations"],
            vqvi_max_sweeps=VQVI["max_sweeps"],
            theta=VQVI["theta"],
            evaluation=puddle_vq_evaluation(PUDDLE, "state_value"),
            n_layers=LAYERED["n_layers"],
            code=code_hash("vqmdp.experiments.puddle_layered"),
        threads: 2
        resources:
            mem_mb=puddle_mem_mb,
            runtime=lambda wc: runtime(0.02 * int(wc.n) ** 2),
        log:
            logfile("puddle/tuned/n~{n}/tune_dlvq"),
        benchmark:
            benchfile("puddle/tuned/n~{n}/tune_dlvq")
        script:
            "../../scripts/puddle_tune_dlvq.py"

    rule puddle_table4_3:
        input:
            tuned=[tuned_store(n, "csv") for n in LAYERED["table4_3"]["maps"]],
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
        output:
            reported(f"{PUDDLE_DIR}/table4_3.csv", "4.3 Multi-layered VQ"),
        params:
            code=code_hash("vqmdp.experiments.puddle_layered"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/table4_3"),
        benchmark:
            benchfile("puddle/table4_3")
        script:
            "../../scripts/puddle_table4_3.py"
