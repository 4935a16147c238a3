rule puddle_discretise:
    output:
        map_store("{n}", "grid.json"),
    params:
        code=code_hash("vqmdp.experiments.puddle"),
    threads: 1
    resources:
        mem_mb=puddle_mem_mb,
        runtime=JOB_MIN,
    log:
        logfile("puddle/n~{n}/discretise"),
    benchmark:
        benchfile("puddle/n~{n}/discretise")
    script:
        "../../scripts/puddle_discretise.py"
