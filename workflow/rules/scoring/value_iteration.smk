# The 5-D map of Sec. 6.4.9: Robot2 alone, solved by the factored value iteration.

if SCORING:

    rule scoring_value_iteration_5d:
        input:
            f"{SCORING_DIR}/tables.zarr",
        output:
            store=directory(f"{SCORING_DIR}/vi5.zarr"),
            convergence=f"{SCORING_DIR}/fig5d_convergence.csv",
        params:
            initial=SCORING["initial_values"],
            max_sweeps=SCORING["max_sweeps"],
            code=code_hash("vqmdp.experiments.scoring"),
        threads: 2
        log:
            logfile("scoring/value_iteration_5d"),
        benchmark:
            benchfile("scoring/value_iteration_5d")
        script:
            "../../scripts/scoring_value_iteration_5d.py"
