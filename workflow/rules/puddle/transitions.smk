rule puddle_transitions:
    input:
        grid=map_store("{n}", "grid.json"),
        kernels=rules.compile_kernels.output,
    output:
        directory(map_store("{n}", "mdp.zarr")),
    params:
        transitions=PUDDLE["transitions"],
        code=code_hash("vqmdp.experiments.puddle"),
    threads: 2
    resources:
        mem_mb=puddle_mem_mb,
        runtime=JOB_MIN,
    log:
        logfile("puddle/n~{n}/transitions"),
    benchmark:
        benchfile("puddle/n~{n}/transitions")
    script:
        "../../scripts/puddle_transitions.py"
