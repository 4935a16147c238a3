if VQ:

    rule puddle_cluster:
        input:
            distortion=f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/distortion.zarr",
            kernels=rules.compile_kernels.output,
        output:
            directory(f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/vqmaps.zarr"),
        params:
            n_codewords=VQ["n_codewords"] + [VQ["figures"]["fig3_10"]["n_codewords"]],
            lloyd_max_iterations=VQ["lloyd_max_iterations"],
            checkpoint_every_seconds=VQ["checkpoint_every_seconds"],
            code=code_hash("vqmdp.experiments.puddle_vq"),
        threads: 2
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile(f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/cluster"),
        benchmark:
            benchfile(f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/cluster")
        script:
            "../../scripts/puddle_cluster.py"
