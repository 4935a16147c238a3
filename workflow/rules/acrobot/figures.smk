# Figures of the normal map (Fig. 5.2-5.6) and of its VQ map's motion (Fig. 5.13, 5.14); the VQ maps' are drawn with their tables.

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
            fig5_6=reported(f"{ACROBOT_DIR}/fig5_6.png", "5.3 State-action maps"),
            fig5_13=reported(f"{ACROBOT_DIR}/fig5_13.png", "5.4 VQ maps"),
            fig5_14=reported(f"{ACROBOT_DIR}/fig5_14.png", "5.4 VQ maps"),
        params:
            motion_n_codewords=ACROBOT["figures"]["fig5_14"]["n_codewords"],
            # Fig. 5.6: the thesis's starts (Fig. 5.4, 5.5, 5.14), then theta1 raised by 30 deg
            motion_starts=[(0, 0, 0, 0), (0.1, 0, 0, 0), (1, -1, 0, 0), (30, 0, 0, 0),
                           (60, 0, 0, 0), (90, 0, 0, 0), (120, 0, 0, 0)],
            code=code_hash("vqmdp.experiments.acrobot_vq", "vqmdp.plots.acrobot"),
        threads: 1
        resources:
            mem_mb=mem_mb(16 * acrobot_cells(ACROBOT["vq"]["map"])),
            runtime=JOB_MIN,
        log:
            logfile("acrobot/figures"),
        benchmark:
            benchfile("acrobot/figures")
        script:
            "../../scripts/acrobot_figures.py"
