# P_robot, P_ball, P_kick, P_rev (Eq. 6.15-6.18), the final, ball-out and reverse states.

if SCORING:

    rule scoring_tables:
        output:
            store=directory(f"{SCORING_DIR}/tables.zarr"),
            table6_13=reported(f"{SCORING_DIR}/table6_13.csv", "6.4.4 Transitions and states"),
            states=reported(f"{SCORING_DIR}/states.csv", "6.4.4 Transitions and states"),
            readings=reported(f"{SCORING_DIR}/reverse_readings.csv",
                              "6.4.4 Transitions and states"),
        params:
            grid=SCORING["grid"],
            tables=SCORING["tables"],
            code=code_hash("vqmdp.experiments.scoring"),
        threads: 2
        resources:
            mem_mb=4000,
            runtime=runtime(600 * SCORING_SHARE),
        log:
            logfile("scoring/tables"),
        benchmark:
            benchfile("scoring/tables")
        script:
            "../../scripts/scoring_tables.py"
