# Choice of blocking (thesis Sec. 4.2): horizontal against vertical (Fig. 4.10) and every
# rectangular blocking of one map against its entropy (Fig. 4.11). Each blocking is an ordinary
# VQ store, built on demand through the wildcard rules of the VQ stages.

if BLOCKING:

    rule puddle_fig4_10:
        input:
            vq=[vq_store_of(n, wx, wy, "state_value", "evaluation.csv")
                for n in BLOCKING["fig4_10"]["maps"] for wx, wy in ((n, 1), (1, n))],
            plain=f"{PUDDLE_DIR}/fig2_13.csv",
        output:
            csv=reported(f"{PUDDLE_DIR}/fig4_10.csv", "4.2 Choice of blocking"),
            png=reported(f"{PUDDLE_DIR}/fig4_10.png", "4.2 Choice of blocking"),
        params:
            code=code_hash("vqmdp.experiments.puddle_vq", "vqmdp.plots.puddle"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig4_10"),
        benchmark:
            benchfile("puddle/fig4_10")
        script:
            "../../scripts/puddle_fig4_10.py"

    rule puddle_fig4_11:
        input:
            vq=[vq_store_of(BLOCKING_N, wx, wy, "state_value", "evaluation.csv")
                for wx in divisors(BLOCKING_N) for wy in divisors(BLOCKING_N)],
            vi=map_store(BLOCKING_N, "vi.zarr"),
            plain=map_store(BLOCKING_N, "evaluation.json"),
        output:
            csv=reported(f"{PUDDLE_DIR}/fig4_11.csv", "4.2 Choice of blocking"),
            png=reported(f"{PUDDLE_DIR}/fig4_11.png", "4.2 Choice of blocking"),
        params:
            minus_J_steps=BLOCKING["fig4_11"]["minus_J_steps"],
            above_uncompressed=BLOCKING["fig4_11"]["above_uncompressed"],
            code=code_hash("vqmdp.experiments.puddle_vq", "vqmdp.plots.puddle"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig4_11"),
        benchmark:
            benchfile("puddle/fig4_11")
        script:
            "../../scripts/puddle_fig4_11.py"
