# Figures the thesis has beyond the tasks' own lists (Fig. 1.14, 3.19, 5.6, 5.13, A.1): on demand,
# `snakemake thesis_figures` (the Acrobot's and the ball task's maps are an hour's work each at
# the default config).
# Fig. 1.14's puddle panel: the 20^2 map (the grid Fig. 3.19 also draws), else the finest.
FIG1_14_PUDDLE_N = 20 if 20 in PUDDLE_N else max(PUDDLE_N)


rule summary_fig1_14:
    input:   # a task without its config section is left out of the figure
        puddle=map_store(FIG1_14_PUDDLE_N, "vi.zarr"),
        acrobot=acrobot_map(ACROBOT["vq"]["map"], "vi.zarr") if ACROBOT else [],
        ball=f"{BALL_DIR}/vi.zarr" if BALL else [],
    output:
        reported(f"{SUMMARY_DIR}/fig1_14.png", "1.5 The tasks"),
    params:
        code=code_hash("vqmdp.experiments.overview", "vqmdp.plots.overview"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("summary/fig1_14"),
    benchmark:
        benchfile("summary/fig1_14")
    script:
        "../../scripts/summary_fig1_14.py"


THESIS_FIGURES = [f"{SUMMARY_DIR}/fig1_14.png"]
if "figA_1" in PUDDLE["figures"]:
    THESIS_FIGURES.append(f"{PUDDLE_DIR}/figA_1.png")
if VQ and "fig3_19" in VQ["figures"]:
    THESIS_FIGURES += [f"{PUDDLE_DIR}/fig3_19.png", f"{PUDDLE_DIR}/fig3_19.csv"]
if ACROBOT:
    THESIS_FIGURES += [f"{ACROBOT_DIR}/fig5_6.png", f"{ACROBOT_DIR}/fig5_13.png"]


rule thesis_figures:
    input:
        THESIS_FIGURES,
