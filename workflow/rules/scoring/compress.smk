# Compression of the 8-D map (Sec. 6.5, 7.2.4): Lloyd out of core on distortions recomputed
# per vector, each half-step's map evaluated (Fig. 6.30, 7.5), Tables 6.17 and 7.6, the
# quantisation tables (Fig. 6.31-6.33) and the chosen map bit-packed for a robot.
# The Lloyd work folders live in scoring.vq8.store_dir (Snakemake deletes declared outputs);
# the outputs are manifests naming the finished folders. A kill loses at most
# scoring.vq8.checkpoint_seconds of a pass.

if SCORING:
    VQ8 = SCORING["vq8"]

    # rule-local: a global constraint on {measure} would also bind the Acrobot's measures
    VQ8_WILDCARDS = {"measure": "state_value|difference_count", "start": "split|partition|sample"}

    rule scoring_vq8_sizes:
        output:
            reported(f"{SCORING_DIR}/vq8_sizes.csv", "6.5-6.6 Compression of the 8-D map"),
        params:
            grid=SCORING["grid"],
            code=code_hash("vqmdp.experiments.scoring_vq"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("scoring/vq8_sizes"),
        benchmark:
            benchfile("scoring/vq8_sizes")
        script:
            "../../scripts/scoring_vq8_sizes.py"

    rule scoring_vq8:
        wildcard_constraints:
            **VQ8_WILDCARDS,
        input:
            tables=f"{SCORING_DIR}/tables.zarr",
            vi8=f"{SCORING_DIR}/vi8.json",
        output:
            f"{SCORING_DIR}/vq8_{{measure}}_{{start}}.json",
        params:
            vq8=VQ8,
            # the files that decide the passes' values (the distortion source and kernel,
            # Lloyd out of core and its empty-cluster rule), not all they import: a run of
            # days resumes across edits elsewhere; the map part (the 8-D run's fingerprint)
            # covers the tables and the values
            code=source_hash("vqmdp.experiments.scoring_vq", "vqmdp.tasks.scoring_sweep",
                             "vqmdp.vq.streaming", "vqmdp.vq.lloyd"),
        threads: 2
        resources:
            mem_mb=scoring_vq8_mem_mb,
            runtime=scoring_vq8_runtime,
        log:
            logfile("scoring/vq8_{measure}_{start}"),
        benchmark:
            benchfile("scoring/vq8_{measure}_{start}")
        script:
            "../../scripts/scoring_vq8.py"

    rule scoring_vq8_half_steps:
        wildcard_constraints:
            **VQ8_WILDCARDS,
        input:
            tables=f"{SCORING_DIR}/tables.zarr",
            vi8=f"{SCORING_DIR}/vi8.json",
            vq8=f"{SCORING_DIR}/vq8_{{measure}}_{{start}}.json",
        output:
            f"{SCORING_DIR}/vq8_{{measure}}_{{start}}_half_steps.csv",
        params:
            evaluation=SCORING["evaluation"],
            code=code_hash("vqmdp.experiments.scoring_vq_eval"),
        threads: 2
        resources:
            mem_mb=mem_mb(3 * SCORING_STATES),
            runtime=runtime(3600 * SCORING_SHARE),
        log:
            logfile("scoring/vq8_{measure}_{start}_half_steps"),
        benchmark:
            benchfile("scoring/vq8_{measure}_{start}_half_steps")
        script:
            "../../scripts/scoring_vq8_half_steps.py"

    # Fig. 6.30 (state-value distortion, every start) and Fig. 7.5 (difference count)
    rule scoring_vq8_convergence:
        input:
            lambda w: [f"{SCORING_DIR}/vq8_{'state_value' if w.figure == '6_30' else 'difference_count'}_{s}_half_steps.csv" for s in
                       ([VQ8["start"]] + [s for s in VQ8["compare_starts"] if s != VQ8["start"]]
                        if w.figure == "6_30" else [VQ8["start"]])],
        output:
            csv=reported(f"{SCORING_DIR}/fig{{figure}}.csv", "6.5-6.6 Compression of the 8-D map",
                         caption="fig6_30_7_5"),
            png=reported(f"{SCORING_DIR}/fig{{figure}}.png", "6.5-6.6 Compression of the 8-D map",
                         caption="fig6_30_7_5"),
        wildcard_constraints:
            figure="6_30|7_5",
        params:
            measure=lambda w: "state_value" if w.figure == "6_30" else "difference_count",
            code=code_hash("vqmdp.experiments.scoring_vq_eval"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("scoring/fig{figure}"),
        benchmark:
            benchfile("scoring/fig{figure}")
        script:
            "../../scripts/scoring_vq8_convergence.py"

    rule scoring_table6_17:
        input:
            tables=f"{SCORING_DIR}/tables.zarr",
            vi8=f"{SCORING_DIR}/vi8.json",
            vi5=f"{SCORING_DIR}/vi5.zarr",
            vq8=f"{SCORING_DIR}/vq8_state_value_{VQ8['start']}.json",
            half_steps=f"{SCORING_DIR}/vq8_state_value_{VQ8['start']}_half_steps.csv",
        output:
            reported(f"{SCORING_DIR}/table6_17.csv", "6.5-6.6 Compression of the 8-D map"),
        params:
            evaluation=SCORING["evaluation"],
            code=code_hash("vqmdp.experiments.scoring_vq_eval"),
        threads: 2
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("scoring/table6_17"),
        benchmark:
            benchfile("scoring/table6_17")
        script:
            "../../scripts/scoring_table6_17.py"

    rule scoring_table7_6:
        input:
            tables=f"{SCORING_DIR}/tables.zarr",
            vi8=f"{SCORING_DIR}/vi8.json",
            **{f"vq8_{m}": f"{SCORING_DIR}/vq8_{m}_{VQ8['start']}.json"
               for m in ("state_value", "difference_count")},
            **{f"half_steps_{m}": f"{SCORING_DIR}/vq8_{m}_{VQ8['start']}_half_steps.csv"
               for m in ("state_value", "difference_count")},
        output:
            reported(f"{SCORING_DIR}/table7_6.csv", "7.2.4 Distortion measures"),
        params:
            evaluation=SCORING["evaluation"],
            code=code_hash("vqmdp.experiments.scoring_vq_eval"),
        threads: 2
        resources:
            mem_mb=mem_mb(3 * SCORING_STATES),
            runtime=runtime(3600 * SCORING_SHARE),
        log:
            logfile("scoring/table7_6"),
        benchmark:
            benchfile("scoring/table7_6")
        script:
            "../../scripts/scoring_table7_6.py"

    rule scoring_vq8_figures:
        input:
            tables=f"{SCORING_DIR}/tables.zarr",
            vi8=f"{SCORING_DIR}/vi8.json",
            vq8=f"{SCORING_DIR}/vq8_state_value_{VQ8['start']}.json",
            half_steps=f"{SCORING_DIR}/vq8_state_value_{VQ8['start']}_half_steps.csv",
        output:
            fig6_31=reported(f"{SCORING_DIR}/fig6_31.png", "6.5-6.6 Compression of the 8-D map"),
            fig6_32=reported(f"{SCORING_DIR}/fig6_32.png", "6.5-6.6 Compression of the 8-D map"),
            fig6_33=reported(f"{SCORING_DIR}/fig6_33.png", "6.5-6.6 Compression of the 8-D map"),
        params:
            max_decisions=SCORING["evaluation"]["max_decisions"],
            code=code_hash("vqmdp.experiments.scoring_vq_eval"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("scoring/vq8_figures"),
        benchmark:
            benchfile("scoring/vq8_figures")
        script:
            "../../scripts/scoring_vq8_figures.py"

    # the smallest-step VQ map of Table 6.17 as a robot stores it: omega, then the codebook,
    # one bit stream of Eq. 6.22's length rounded up to whole bytes
    rule scoring_vq8_export:
        input:
            vq8=f"{SCORING_DIR}/vq8_state_value_{VQ8['start']}.json",
            half_steps=f"{SCORING_DIR}/vq8_state_value_{VQ8['start']}_half_steps.csv",
        output:
            bin=reported(f"{SCORING_DIR}/vq8_map.bin", "6.5-6.6 Compression of the 8-D map"),
            json=reported(f"{SCORING_DIR}/vq8_map.json", "6.5-6.6 Compression of the 8-D map"),
        params:
            code=code_hash("vqmdp.experiments.scoring_vq_eval"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("scoring/vq8_export"),
        benchmark:
            benchfile("scoring/vq8_export")
        script:
            "../../scripts/scoring_vq8_export.py"

    # the same map as C99 for a robot (vqmdp export: the packed map, Eq. 6.21's lookup, the
    # quantiser of continuous_index8), compiled by gcc and tcc and checked against the Lloyd
    # run's stored map on every state and against the simulator's index on random
    # observations; refused above the 10 MB of Sec. 6.5.1
    rule scoring_vq8_c:
        input:
            json=f"{SCORING_DIR}/vq8_map.json",
            bin=f"{SCORING_DIR}/vq8_map.bin",
            vq8=f"{SCORING_DIR}/vq8_state_value_{VQ8['start']}.json",
        output:
            header=f"{SCORING_DIR}/vq8_c/vq8.h",
            source=f"{SCORING_DIR}/vq8_c/vq8.c",
            check=reported(f"{SCORING_DIR}/vq8_c_check.json", "6.5-6.6 Compression of the 8-D map"),
        params:
            n_points=100_000,
            code=code_hash("vqmdp.experiments.export_store"),
        threads: 1
        resources:
            # gcc on the thesis grid's 8.6 MB array: 1.1 GB resident; the check reads every
            # state, 4 M at a time, in C and in Python: 7 min at load 11 (measured_peaks.tsv)
            mem_mb=mem_mb(1.2e9 * SCORING_SHARE + 3e8),
            runtime=runtime(600 * SCORING_SHARE),
        log:
            logfile("scoring/vq8_c"),
        benchmark:
            benchfile("scoring/vq8_c")
        script:
            "../../scripts/scoring_vq8_c.py"
