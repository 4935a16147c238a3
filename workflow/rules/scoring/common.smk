# Two-robot scoring (thesis Sec. 6.3-6.6): its config section, targets and store paths.
# The tables store holds every factor table and the final and virtual states of the 8-D
# map (tasks.scoring); the 5-D map of Sec. 6.4.9 is solved from the same store.

SCORING = config.get("scoring")
SCORING_DIR = "results/scoring"

if SCORING:
    SCORING_TARGETS = [f"{SCORING_DIR}/{name}" for name in
                       ["table6_13.csv", "states.csv", "fig5d_convergence.csv",
                        "table6_14.csv", "fig6_26.png", "fig5d_map.png"]]
    SCORING_8D_TARGETS = [f"{SCORING_DIR}/{name}" for name in
                          ["vi8.json", "fig6_24.csv", "fig6_24_times.csv", "fig6_24.png",
                           "table6_15.csv", "table6_16.csv", "fig6_25.png", "fig6_28_29.png"]]
    SCORING_VQ8_TARGETS = [f"{SCORING_DIR}/{name}" for name in
                           ["vq8_sizes.csv", "fig6_30.csv", "fig6_30.png", "table6_17.csv",
                            "fig7_5.csv", "fig7_5.png", "table7_6.csv", "fig6_31.png",
                            "fig6_32.png", "fig6_33.png", "vq8_map.bin", "vq8_map.json"]]
    # Table 6.14's 8-D row needs the 8-D map: only when the config says it is to be made
    SCORING_VI8_INPUT = ({"vi8": f"{SCORING_DIR}/vi8.json"} if SCORING["vi8"]["in_tables"]
                         else {})
    if SCORING["vi8"]["in_tables"]:
        SCORING_TARGETS += SCORING_8D_TARGETS
    if SCORING["vq8"]["in_scoring"]:
        SCORING_TARGETS += SCORING_VQ8_TARGETS
    if SCORING["in_all"]:
        ALL_TARGETS += SCORING_TARGETS

    rule scoring:
        input:
            SCORING_TARGETS,

    # the 8-D map and what needs it, whatever scoring.vi8.in_tables says
    rule scoring_8d:
        input:
            SCORING_8D_TARGETS,

    # the compression of the 8-D map and what it gives, whatever scoring.vq8.in_scoring says
    rule scoring_compression:
        input:
            SCORING_VQ8_TARGETS,
