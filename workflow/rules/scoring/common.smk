# Two-robot scoring (thesis Sec. 6.3-6.6): its config section, targets and store paths.
# The tables store holds every factor table and the final and virtual states of the 8-D
# map (tasks.scoring); the 5-D map of Sec. 6.4.9 is solved from the same store.

SCORING = config.get("scoring")
SCORING_DIR = "results/scoring"

if SCORING:
    SCORING_TARGETS = [f"{SCORING_DIR}/{name}" for name in
                       ["table6_13.csv", "states.csv", "fig5d_convergence.csv",
                        "table6_14.csv", "fig6_26.png", "fig5d_map.png"]]
    if SCORING["in_all"]:
        ALL_TARGETS += SCORING_TARGETS

    rule scoring:
        input:
            SCORING_TARGETS,
