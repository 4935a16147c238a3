if VQ:

    rule puddle_distortion:
        input:
            mdp=map_store("{n}", "mdp.zarr"),
            vi=map_store("{n}", "vi.zarr"),
            kernels=rules.compile_kernels.output,
        output:
            directory(f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/distortion.zarr"),
        params:
            code=code_hash("vqmdp.experiments.puddle_vq"),
        threads: 2
        resources:
            mem_mb=puddle_mem_mb,
            runtime=JOB_MIN,
        log:
            logfile(f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/distortion"),
        benchmark:
            benchfile(f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/distortion")
        script:
            "../../scripts/puddle_distortion.py"
