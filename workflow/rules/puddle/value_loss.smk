# Why compression breaks maps (thesis Sec. 4.1.1): value lost when actions change (Fig. 4.1-4.3).

if VALUE_LOSS:

    rule puddle_fig4_1_3:
        input:
            mdp1=map_store(VALUE_LOSS["fig4_1"]["n"], "mdp.zarr"),
            vi1=map_store(VALUE_LOSS["fig4_1"]["n"], "vi.zarr"),
            mdp2=map_store(VALUE_LOSS["fig4_2"]["n"], "mdp.zarr"),
            vi2=map_store(VALUE_LOSS["fig4_2"]["n"], "vi.zarr"),
            mdp3=map_store(VALUE_LOSS["fig4_3"]["n"], "mdp.zarr"),
            vi3=map_store(VALUE_LOSS["fig4_3"]["n"], "vi.zarr"),
        output:
            csv=reported(f"{PUDDLE_DIR}/fig4_1_3.csv", "4.1 Value iteration for VQ maps"),
            fig4_1=reported(f"{PUDDLE_DIR}/fig4_1.png", "4.1 Value iteration for VQ maps"),
            fig4_2=reported(f"{PUDDLE_DIR}/fig4_2.png", "4.1 Value iteration for VQ maps"),
            fig4_3=reported(f"{PUDDLE_DIR}/fig4_3.png", "4.1 Value iteration for VQ maps"),
        params:
            change=VALUE_LOSS["fig4_1"]["change"],
            code=code_hash("vqmdp.experiments.puddle_loss", "vqmdp.plots.puddle"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("puddle/fig4_1_3"),
        benchmark:
            benchfile("puddle/fig4_1_3")
        script:
            "../../scripts/puddle_fig4_1_3.py"
