# The map compressed with the ball task's tools: entropy-ranked blockings, PNN per partition,
# every VQ map evaluated from the same starts; the smallest within 1 point of every rate.

if GOALKEEPER:

    rule goalkeeper_compress:
        input:
            tables=f"{GOALKEEPER_DIR}/tables.zarr",
            vi=f"{GOALKEEPER_DIR}/vi.zarr",
        output:
            compression=reported(f"{GOALKEEPER_DIR}/compression.csv", "Beyond the thesis: VQ maps"),
            blockings=reported(f"{GOALKEEPER_DIR}/compression_blockings.csv", "Beyond the thesis: VQ maps"),
        params:
            vq=GOALKEEPER["vq"],
            evaluation=GOALKEEPER["evaluation"],
            code=code_hash("vqmdp.experiments.goalkeeper_vq"),
        threads: 2
        resources:
            mem_mb=mem_mb(2.4e9 * GOALKEEPER_SHARE),
            runtime=runtime(780 * GOALKEEPER_SHARE),
        log:
            logfile("goalkeeper/compress"),
        benchmark:
            benchfile("goalkeeper/compress")
        script:
            "../../scripts/goalkeeper_compress.py"
