rule compile_kernels:
    output:
        "results/.kernels.txt",
    params:
        code=code_hash("vqmdp.experiments.warmup"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("compile_kernels"),
    benchmark:
        benchfile("compile_kernels")
    script:
        "../../scripts/compile_kernels.py"
