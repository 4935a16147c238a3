if VQ:

    rule puddle_distortion:
        input:
            mdp=f"{PUDDLE_DIR}/n{{n}}/mdp.zarr",
            vi=f"{PUDDLE_DIR}/n{{n}}/vi.zarr",
            kernels=rules.compile_kernels.output,
        output:
            directory(f"{VQ_DIR}/{VQ_SPACE.wildcard_pattern}/distortion.zarr"),
        params:
            code=code_hash("vqmdp.experiments.puddle_vq"),
        threads: 2
        log:
            f"{LOGS}/puddle/vq/{VQ_SPACE.wildcard_pattern}/distortion.log",
        benchmark:
            f"{BENCH}/puddle/vq/{VQ_SPACE.wildcard_pattern}/distortion.tsv"
        script:
            "../scripts/puddle_distortion.py"
