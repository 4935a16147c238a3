# The factored Monte Carlo tables P_robot, P_ball (Eq. 6.9-6.11): the MDP of the ball task.

if BALL:

    rule ball_tables:
        output:
            store=directory(f"{BALL_DIR}/tables.zarr"),
            robot=reported(f"{BALL_DIR}/table6_3a.csv", "6.2.1 State space and transitions"),
            ball=reported(f"{BALL_DIR}/table6_3b.csv", "6.2.1 State space and transitions"),
        params:
            grid=BALL_GRID,
            tables=BALL["tables"],
            code=code_hash("vqmdp.experiments.ball"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("ball/tables"),
        benchmark:
            benchfile("ball/tables")
        script:
            "../../scripts/ball_tables.py"
