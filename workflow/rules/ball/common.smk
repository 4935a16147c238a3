# RoboCup going to ball (thesis Sec. 6.2): its config section, targets and store paths.
# One VQ job per blocking of Eq. 6.14: results/ball/vq/blocking~{blocking}/ (w1-3-6-9-15:
# the widths along x, y, theta, r, phi, as tasks.ball_blockings.blocking_name writes them).

BALL = config.get("ball")
BALL_DIR = "results/ball"

wildcard_constraints:
    blocking=r"w\d+-\d+-\d+-\d+-\d+",
    reading=r"(leave|forbid|teleport)-(corners|centre)",


def ball_blocking_store(blocking, kind):
    """What one blocking's compress job writes: maps.csv or labels.npz."""
    return f"{BALL_DIR}/vq/blocking~{blocking}/{kind}"


if BALL:
    from vqmdp.tasks.ball_blockings import blocking_name, blockings, grid_from, xy_blocking

    from vqmdp.tasks.ball import OffField

    BALL_GRID = grid_from(BALL["grid"], BALL["final_rule"]).to_dict()
    # the ball-off-the-field reading (NOTES.md), recorded with the value iteration
    BALL_OFF_FIELD = OffField(**BALL.get("off_field", {})).to_dict()
    BALL_THESIS_MAP = BALL.get("thesis_map", {"blocking": "w1-1-3-9-15", "n_codewords": 8,
                                              "n_trials": 5000})
    BALL_READINGS = [f"{r['states']}-{r['test']}" for r in BALL.get("off_field_readings", [])]

    def ball_reading(name):
        """The OffField dict of a reading's name (states-test), the default's distortion."""
        states, test = name.split("-")
        return OffField(states, test, BALL_OFF_FIELD["zero_distortion"]).to_dict()

    BALL_BLOCKINGS = [blocking_name(w) for w in blockings(
        grid_from(BALL["grid"]), BALL["vq"]["n_parts"], BALL["vq"]["min_elements"],
        BALL["vq"]["max_elements"])]
    BALL_XY_BLOCKING = blocking_name(xy_blocking(grid_from(BALL["grid"]), BALL["vq"]["n_parts"]))
    BALL_TARGETS = [f"{BALL_DIR}/{name}" for name in
                    ["table6_3a.csv", "table6_3b.csv", "fig6_10.csv", "fig6_10_times.csv",
                     "fig6_10.png", "table6_4_times.csv", "table6_4_sweeps.csv",
                     "thesis_map.csv", "fig6_11.png", "fig6_12.png", "fig6_13.png",
                     "evaluation.json", "table6_5.csv", "fig6_14.csv", "fig6_14.png",
                     "table6_6.csv", "table6_7.csv", "table6_8.csv", "fig6_15.csv",
                     "fig6_15.png", "fig6_16.png", "fig6_17.png", "chosen.json",
                     "table6_9.csv"]]
    if BALL["in_all"]:
        ALL_TARGETS += BALL_TARGETS

    rule ball:
        input:
            BALL_TARGETS,

    rule ball_off_field:
        input:
            f"{BALL_DIR}/off_field_readings.csv",
