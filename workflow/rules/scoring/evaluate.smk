# Table 6.14 in the continuous two-robot simulator (App. A.4), and the behaviour figures.

if SCORING:

    rule scoring_table6_14:
        input:
            unpack(lambda w: SCORING_VI8_INPUT),
            tables=f"{SCORING_DIR}/tables.zarr",
            vi5=f"{SCORING_DIR}/vi5.zarr",
        output:
            reported(f"{SCORING_DIR}/table6_14.csv", "6.4.6-6.4.8 The 8-D map"),
        params:
            evaluation=SCORING["evaluation"],
            vi8=SCORING_VI8_INPUT.get("vi8"),   # the 8-D row's map, or None
            code=code_hash("vqmdp.experiments.scoring"),
        threads: 2
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("scoring/table6_14"),
        benchmark:
            benchfile("scoring/table6_14")
        script:
            "../../scripts/scoring_table6_14.py"

    rule scoring_figures_5d:
        input:
            tables=f"{SCORING_DIR}/tables.zarr",
            vi5=f"{SCORING_DIR}/vi5.zarr",
            # after the evaluation, whose simulator kernels it shares: numba compiles once
            after=f"{SCORING_DIR}/table6_14.csv",
        output:
            fig6_26=reported(f"{SCORING_DIR}/fig6_26.png", "6.4.9 The 5-D map"),
            map5=reported(f"{SCORING_DIR}/fig5d_map.png", "6.4.9 The 5-D map"),
        params:
            max_decisions=SCORING["evaluation"]["max_decisions"],
            code=code_hash("vqmdp.experiments.scoring_figures"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("scoring/figures_5d"),
        benchmark:
            benchfile("scoring/figures_5d")
        script:
            "../../scripts/scoring_figures_5d.py"

    # Tables 6.15 and 6.16: the 8-D map with and without the shot decision (a) and the
    # detection of reverse states (b)
    rule scoring_tables6_15_16:
        input:
            tables=f"{SCORING_DIR}/tables.zarr",
            vi8=f"{SCORING_DIR}/vi8.json",
            after=f"{SCORING_DIR}/table6_14.csv",
        output:
            table6_15=reported(f"{SCORING_DIR}/table6_15.csv", "6.4.10 Additional algorithms"),
            table6_16=reported(f"{SCORING_DIR}/table6_16.csv", "6.4.10 Additional algorithms"),
        params:
            evaluation=SCORING["evaluation"],
            code=code_hash("vqmdp.experiments.scoring"),
        threads: 2
        resources:
            mem_mb=mem_mb(3 * SCORING_STATES),
            runtime=runtime(600 * SCORING_SHARE),
        log:
            logfile("scoring/tables6_15_16"),
        benchmark:
            benchfile("scoring/tables6_15_16")
        script:
            "../../scripts/scoring_tables6_15_16.py"


    # Predicted against realised steps by the kind of the start, and the DP's modelling
    # choices met in the simulator (experiments.scoring_consistency); the 8-D map and its VQ
    # maps when the config makes them
    def scoring_consistency_maps(wildcards=None):
        out = dict(SCORING_VI8_INPUT)
        if SCORING["vi8"]["in_tables"] and SCORING["vq8"]["in_scoring"]:
            run = f"{SCORING_DIR}/vq8_state_value_{SCORING['vq8']['start']}"
            out.update(vq8=f"{run}.json", half_steps=f"{run}_half_steps.csv")
        return out

    rule scoring_consistency:
        input:
            unpack(scoring_consistency_maps),
            tables=f"{SCORING_DIR}/tables.zarr",
            vi5=f"{SCORING_DIR}/vi5.zarr",
        output:
            reported(f"{SCORING_DIR}/consistency.csv", "6.4.6-6.4.8 The 8-D map"),
        params:
            evaluation=SCORING["evaluation"],
            maps=scoring_consistency_maps(),   # the 8-D and VQ maps' paths, or none
            code=code_hash("vqmdp.experiments.scoring_consistency"),
        threads: 2
        resources:
            mem_mb=mem_mb(3 * SCORING_STATES),
            runtime=JOB_MIN,
        log:
            logfile("scoring/consistency"),
        benchmark:
            benchfile("scoring/consistency")
        script:
            "../../scripts/scoring_consistency.py"
