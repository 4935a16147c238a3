# RoboCup goalkeeper (thesis App. C): its config section, targets and store paths.

GOALKEEPER = config.get("goalkeeper")
GOALKEEPER_DIR = "results/goalkeeper"

if GOALKEEPER:
    from vqmdp.tasks.goalkeeper import grid_from as goalkeeper_grid_from

    GOALKEEPER_GRID = goalkeeper_grid_from(GOALKEEPER["grid"],
                                           GOALKEEPER["action_set"]).to_dict()
    # the share of the thesis grid's 2,980,152 states, where its jobs were measured (resources)
    GOALKEEPER_SHARE = goalkeeper_grid_from(GOALKEEPER["grid"]).n_states / 2_980_152
    GOALKEEPER_TARGETS = [f"{GOALKEEPER_DIR}/{name}" for name in
                          ["tableC_1_robot.csv", "tableC_1_ball.csv", "tableC_2.csv",
                           "figC_4.csv", "figC_4_times.csv", "figC_4.png", "figC_5.png",
                           "figC_6.png", "evaluation.csv", "compression.csv",
                           "compression_blockings.csv"]]
    if GOALKEEPER["in_all"]:
        ALL_TARGETS += GOALKEEPER_TARGETS

    rule goalkeeper:
        input:
            GOALKEEPER_TARGETS,
