# The factored Monte Carlo tables P_robot, P_ball (as for going to ball, the ball out of view
# kept apart) and the final kinds of Table C.1(b): the MDP of the goalkeeper.

if GOALKEEPER:

    rule goalkeeper_tables:
        output:
            store=directory(f"{GOALKEEPER_DIR}/tables.zarr"),
            robot=reported(f"{GOALKEEPER_DIR}/tableC_1_robot.csv", "C Tables and value iteration"),
            ball=reported(f"{GOALKEEPER_DIR}/tableC_1_ball.csv", "C Tables and value iteration"),
        params:
            grid=GOALKEEPER_GRID,
            tables=GOALKEEPER["tables"],
            code=code_hash("vqmdp.experiments.goalkeeper"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("goalkeeper/tables"),
        benchmark:
            benchfile("goalkeeper/tables")
        script:
            "../../scripts/goalkeeper_tables.py"
