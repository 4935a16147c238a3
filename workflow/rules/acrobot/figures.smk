# Figures of the normal map (Fig. 5.2-5.5) and of its VQ map's motion (Fig. 5.13, 5.14); the VQ maps' are drawn with their tables.

if ACROBOT:

    rule acrobot_figures:
        input:
            vi=acrobot_map(ACROBOT["vq"]["map"], "vi.zarr"),
            vq=acrobot_vq("vqmaps.zarr"),
        output:
            fig5_2=reported(f"{ACROBOT_DIR}/fig5_2.png", "5.3 State-action maps"),
            fig5_3=reported(f"{ACROBOT_DIR}/fig5_3.png", "5.3 State-action maps"),
            fig5_4=reported(f"{ACROBOT_DIR}/fig5_4.png", "5.3 State-action maps"),
            fig5_5=reported(f"{ACROBOT_DIR}/fig5_5.png", "5.3 State-action maps"),
            fig5_13=reported(f"{ACROBOT_DIR}/fig5_13.png", "5.4 VQ maps"),
            fig5_14=reported(f"{ACROBOT_DIR}/fig5_14.png", "5.4 VQ maps"),
        params:
            motion_n_codewords=ACROBOT["figures"]["fig5_14"]["n_codewords"],
            code=code_hash("vqmdp.experiments.acrobot_vq", "vqmdp.plots.acrobot"),
        log:
            logfile("acrobot/figures"),
        benchmark:
            benchfile("acrobot/figures")
        script:
            "../../scripts/acrobot_figures.py"
