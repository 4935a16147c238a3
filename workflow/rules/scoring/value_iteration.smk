# The 5-D map of Sec. 6.4.9: Robot2 alone, solved by the factored value iteration.

if SCORING:

    rule scoring_value_iteration_5d:
        input:
            f"{SCORING_DIR}/tables.zarr",
        output:
            store=directory(f"{SCORING_DIR}/vi5.zarr"),
            convergence=reported(f"{SCORING_DIR}/fig5d_convergence.csv", "6.4.9 The 5-D map"),
        params:
            initial=SCORING["initial_values"],
            max_sweeps=SCORING["max_sweeps"],
            code=code_hash("vqmdp.experiments.scoring"),
        threads: 2
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("scoring/value_iteration_5d"),
        benchmark:
            benchfile("scoring/value_iteration_5d")
        script:
            "../../scripts/scoring_value_iteration_5d.py"


    # The 8-D map (Sec. 6.4.6): days at the thesis's size. The work store lives in
    # scoring.vi8.store_dir, beside the output (Snakemake deletes declared outputs); the
    # output is a manifest naming the finished store. A kill loses at most one batch of slabs.
    rule scoring_value_iteration_8d:
        input:
            f"{SCORING_DIR}/tables.zarr",
        output:
            reported(f"{SCORING_DIR}/vi8.json", "6.4.6-6.4.8 The 8-D map"),
        params:
            vi8=SCORING["vi8"],
            # what decides the sweeps' values (the stop only decides how many are run)
            config={k: SCORING[k] for k in ("grid", "tables")},
            # the kernel's own code, not all it imports: with the operator's arrays (the
            # job's "tables" part) it decides the values, so a run of days resumes across
            # edits elsewhere in the package (experiments.scoring_vi.operator_identity)
            code=source_hash("vqmdp.experiments.scoring_vi", "vqmdp.tasks.scoring_sweep"),
        threads: max(2, scoring_vi8_processes())
        resources:
            mem_mb=scoring_vi8_mem_mb,
            runtime=scoring_vi8_runtime,
            # what each slab a worker holds adds (scoring/common.smk; 70 MB on the thesis grid)
            mem_mb_per_slab=math.ceil(SCORING_VI8_SLAB_MB),
        log:
            logfile("scoring/value_iteration_8d"),
        benchmark:
            benchfile("scoring/value_iteration_8d")
        script:
            "../../scripts/scoring_value_iteration_8d.py"

    rule scoring_fig6_24:
        input:
            f"{SCORING_DIR}/vi8.json",
        output:
            csv=reported(f"{SCORING_DIR}/fig6_24.csv", "6.4.6-6.4.8 The 8-D map"),
            times=reported(f"{SCORING_DIR}/fig6_24_times.csv", "6.4.6-6.4.8 The 8-D map"),
            png=reported(f"{SCORING_DIR}/fig6_24.png", "6.4.6-6.4.8 The 8-D map"),
        params:
            code=code_hash("vqmdp.experiments.scoring_figures"),
        threads: 1
        resources:
            mem_mb=mem_mb(3 * SCORING_STATES),
            runtime=JOB_MIN,
        log:
            logfile("scoring/fig6_24"),
        benchmark:
            benchfile("scoring/fig6_24")
        script:
            "../../scripts/scoring_fig6_24.py"

    rule scoring_figures_8d:
        input:
            tables=f"{SCORING_DIR}/tables.zarr",
            vi8=f"{SCORING_DIR}/vi8.json",
            # after the tables of the 8-D map, whose simulator kernels it shares
            after=f"{SCORING_DIR}/table6_15.csv",
        output:
            fig6_25=reported(f"{SCORING_DIR}/fig6_25.png", "6.4.6-6.4.8 The 8-D map"),
            fig6_28_29=reported(f"{SCORING_DIR}/fig6_28_29.png", "6.4.6-6.4.8 The 8-D map"),
        params:
            max_decisions=SCORING["evaluation"]["max_decisions"],
            code=code_hash("vqmdp.experiments.scoring_figures"),
        threads: 1
        resources:
            mem_mb=mem_mb(3 * SCORING_STATES),
            runtime=runtime(600 * SCORING_SHARE),
        log:
            logfile("scoring/figures_8d"),
        benchmark:
            benchfile("scoring/figures_8d")
        script:
            "../../scripts/scoring_figures_8d.py"
