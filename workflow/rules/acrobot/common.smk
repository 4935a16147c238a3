# Acrobot height task (thesis ch. 5): its config section, default targets and store paths.
# Stores per map (Sec. 5.3.4): results/acrobot/map~{map}/; VQ maps of the normal map's
# (theta1, theta2) slices (Sec. 5.4): results/acrobot/vq/distortion~{measure}/.

ACROBOT = config.get("acrobot")
ACROBOT_DIR = "results/acrobot"
# Fig. 5.7-5.12: the VQ maps of N_c = 32 ... 1; Fig. 5.16: the N_c = 128 codebook
ACROBOT_VQ_FIGURES = {"fig5_7": 32, "fig5_8": 16, "fig5_9": 8, "fig5_10": 4, "fig5_11": 2,
                      "fig5_12": 1, "fig5_16": 128}
ACROBOT_MEASURES = ["state_value", "difference_count", "control_input"]

wildcard_constraints:
    map=r"[a-z][a-z0-9_]*",


def acrobot_map(name, kind):
    """A store of one Acrobot map: mdp.zarr, vi.zarr or evaluation.json."""
    return f"{ACROBOT_DIR}/map~{name}/{kind}"


def acrobot_vq(kind, measure="state_value"):
    """A VQ store of the compressed map, by distortion measure."""
    return f"{ACROBOT_DIR}/vq/distortion~{measure}/{kind}"


def acrobot_cells(name):
    """Cells a map stores, theta1 < 180 deg (the mirror half, Table 5.3): what its jobs'
    memory and time grow with (0 for the 2-bit map of Eq. 5.8, which has no grid)."""
    dims = ACROBOT["maps"].get(name)
    if dims is None:
        return 0
    return dims["n_theta1"] * dims["n_theta2"] * dims["n_dtheta1"] * dims["n_dtheta2"] // 2


if ACROBOT:
    ACROBOT_VQ_FIGURES = {k: c for k, c in ACROBOT_VQ_FIGURES.items()
                          if c in ACROBOT["vq"]["n_codewords"]}
    ACROBOT_TARGETS = [f"{ACROBOT_DIR}/{name}" for name in
                       ["table5_4.csv", "table5_5_times.csv", "table5_6.csv", "fig5_2.png", "fig5_3.png",
                        "fig5_4.png", "fig5_5.png", "fig5_6.png", "fig5_13.png", "fig5_14.png", "fig5_15.png", "table7_5.csv",
                        "fig7_3.png", "fig7_4.png", "tableA_1.csv", "tableA_2.csv",
                        "tableA_3.csv"]
                       + [f"{k}.png" for k in ACROBOT_VQ_FIGURES]]
    if ACROBOT["in_all"]:
        ALL_TARGETS += ACROBOT_TARGETS
