if BALL:

    rule compile_ball_kernels:
        output:
            "results/.ball_kernels.txt",
        params:
            code=code_hash("vqmdp.experiments.warmup_ball"),
        threads: 1
        resources:
            mem_mb=JOB_MB,
            runtime=JOB_MIN,
        log:
            logfile("compile_ball_kernels"),
        benchmark:
            benchfile("compile_ball_kernels")
        script:
            "../../scripts/compile_ball_kernels.py"
