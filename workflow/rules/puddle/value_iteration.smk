rule puddle_value_iteration:
    input:
        mdp=map_store("{n}", "mdp.zarr"),
        kernels=rules.compile_kernels.output,
    output:
        directory(map_store("{n}", "vi.zarr")),
    params:
        value_iteration=PUDDLE["value_iteration"],
        code=code_hash("vqmdp.experiments.puddle"),
    threads: 2
    resources:
        mem_mb=puddle_mem_mb,
        runtime=JOB_MIN,
    log:
        logfile("puddle/n~{n}/value_iteration"),
    benchmark:
        benchfile("puddle/n~{n}/value_iteration")
    script:
        "../../scripts/puddle_value_iteration.py"


if VQVI:

    rule puddle_vq_value_iteration:
        input:
            mdp=map_store("{n}", "mdp.zarr"),
            vi=map_store("{n}", "vi.zarr"),
            vq=horizontal_state_value("{n}", "vqmaps.zarr"),
            kernels=rules.compile_kernels.output,
        output:
            directory(horizontal_state_value("{n}", "vqvi.zarr")),
        params:
            max_sweeps=VQVI["max_sweeps"],
            theta=VQVI["theta"],
            checkpoint_every_seconds=VQ.get("checkpoint_every_seconds", 60),
            code=code_hash("vqmdp.experiments.puddle_vqvi"),
        threads: 2
        resources:
            mem_mb=puddle_mem_mb,
            runtime=JOB_MIN,
        log:
            logfile(horizontal_state_value("{n}", "vq_value_iteration")),
        benchmark:
            benchfile(horizontal_state_value("{n}", "vq_value_iteration"))
        script:
            "../../scripts/puddle_vq_value_iteration.py"
