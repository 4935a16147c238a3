# Two-robot scoring (thesis Sec. 6.3-6.6): its config section, targets and store paths.
# The tables store holds every factor table and the final and virtual states of the 8-D
# map (tasks.scoring); the 5-D map of Sec. 6.4.9 is solved from the same store.

SCORING = config.get("scoring")
SCORING_DIR = "results/scoring"

if SCORING:
    from vqmdp.tasks.scoring import grid_from as scoring_grid_from

    # sizes the 8-D jobs' resources scale with (common.smk "resources"; thesis grid: 610,829,100
    # states, 196 (x1, x2) slabs, vectors of 38,475 elements)
    SCORING_GRID = scoring_grid_from(SCORING["grid"])
    SCORING_STATES = SCORING_GRID.n_states
    SCORING_SHARE = SCORING_STATES / 610_829_100      # of the thesis grid's, where it was measured

    def scoring_vi8_processes():
        """Processes of the 8-D value iteration on this job's node: 1, or N workers of
        scheduler local:N (an address: the workers run elsewhere, the job only sends tasks)."""
        scheduler = SCORING["vi8"]["scheduler"] or ""
        return int(scheduler.split(":")[1]) if scheduler.startswith("local:") else 1

    # The 8-D value iteration's resident memory: per process, the tables (0.6 GB on the thesis
    # grid) and the slabs it holds (up to ten previous slabs a task reads, and its own being
    # written: 70 MB each on the thesis grid); measured 1.83 GiB in one process.
    SCORING_VI8_SLAB_MB = 70 * SCORING_SHARE * 196 / SCORING_GRID.n_x ** 2
    SCORING_VI8_PROCESS_MB = (600 * SCORING_SHARE
                              + (11 + SCORING["vi8"]["slabs_per_task"]) * SCORING_VI8_SLAB_MB)
    scoring_vi8_mem_mb = mem_mb(1e6 * scoring_vi8_processes() * SCORING_VI8_PROCESS_MB)
    # 700 sweeps (603 to Delta = 0 on the coarse grid) of 220 s at the thesis size; a job cut
    # off by the cluster's limit is resubmitted (profiles: retries) and resumes its batch
    scoring_vi8_runtime = runtime(700 * 220 * SCORING_SHARE)
    # Lloyd out of core: the accumulators (N_c x 38,475 x 73 int32 on the thesis grid: 2.9 GB
    # at N_c = 256), V (2 bytes a state) and its Robot1-inner copy for the distortions kernel
    # (2 bytes), the map (1 byte); measured 5.55 GiB before the copy. Up to
    # max_iterations passes of one sweep's cost (1,379 s a pass at the thesis size, N_c = 256).
    SCORING_VECTOR = math.prod(SCORING_GRID.shape8[4:])
    scoring_vq8_mem_mb = mem_mb(SCORING["vq8"]["n_codewords"] * SCORING_VECTOR * 73 * 4
                                + 5 * SCORING_STATES)
    scoring_vq8_runtime = runtime(SCORING["vq8"]["max_iterations"] * 1379 * SCORING_SHARE
                                  * max(1.0, SCORING["vq8"]["n_codewords"] / 256))
    SCORING_TARGETS = [f"{SCORING_DIR}/{name}" for name in
                       ["table6_13.csv", "states.csv", "fig5d_convergence.csv",
                        "reverse_readings.csv", "table6_14.csv", "consistency.csv",
                        "fig6_26.png", "fig5d_map.png"]]
    SCORING_8D_TARGETS = [f"{SCORING_DIR}/{name}" for name in
                          ["vi8.json", "fig6_24.csv", "fig6_24_times.csv", "fig6_24.png",
                           "table6_15.csv", "table6_16.csv", "fig6_25.png", "fig6_28_29.png"]]
    SCORING_VQ8_TARGETS = [f"{SCORING_DIR}/{name}" for name in
                           ["vq8_sizes.csv", "fig6_30.csv", "fig6_30.png", "table6_17.csv",
                            "fig7_5.csv", "fig7_5.png", "table7_6.csv", "fig6_31.png",
                            "fig6_32.png", "fig6_33.png", "vq8_map.bin", "vq8_map.json",
                            "vq8_c_check.json"]]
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
