if ACROBOT:

    rule acrobot_compress:
        input:
            mdp=acrobot_map(ACROBOT["vq"]["map"], "mdp.zarr"),
            vi=acrobot_map(ACROBOT["vq"]["map"], "vi.zarr"),
        output:
            directory(acrobot_vq("vqmaps.zarr", "{measure}")),
        wildcard_constraints:
            measure="|".join(ACROBOT_MEASURES),
        params:
            n_codewords=ACROBOT["vq"]["n_codewords"],
            lloyd_max_iterations=ACROBOT["vq"]["lloyd_max_iterations"],
            code=code_hash("vqmdp.experiments.acrobot_vq"),
        threads: 2
        resources:
            mem_mb=mem_mb(40 * acrobot_cells(ACROBOT["vq"]["map"])),
            runtime=runtime(6e-6 * acrobot_cells(ACROBOT["vq"]["map"])),
        log:
            logfile(acrobot_vq("compress", "{measure}")),
        benchmark:
            benchfile(acrobot_vq("compress", "{measure}"))
        script:
            "../../scripts/acrobot_compress.py"
