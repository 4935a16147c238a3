# Figures of the normal map (Fig. 5.2-5.5, 5.14); the VQ maps' are drawn with their tables.

if ACROBOT:

    rule acrobot_figures:
        input:
            vi=acrobot_map(ACROBOT["vq"]["map"], "vi.zarr"),
            vq=acrobot_vq("vqmaps.zarr"),
        output:
            fig5_2=report(f"{ACROBOT_DIR}/fig5_2.png", caption="../../report/acrobot.rst",
                          category="Acrobot"),
            fig5_3=report(f"{ACROBOT_DIR}/fig5_3.png", caption="../../report/acrobot.rst",
                          category="Acrobot"),
            fig5_4=report(f"{ACROBOT_DIR}/fig5_4.png", caption="../../report/acrobot.rst",
                          category="Acrobot"),
            fig5_5=report(f"{ACROBOT_DIR}/fig5_5.png", caption="../../report/acrobot.rst",
                          category="Acrobot"),
            fig5_14=report(f"{ACROBOT_DIR}/fig5_14.png", caption="../../report/acrobot.rst",
                           category="Acrobot"),
        params:
            motion_n_codewords=ACROBOT["figures"]["fig5_14"]["n_codewords"],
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
