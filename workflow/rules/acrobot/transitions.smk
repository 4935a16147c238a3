if ACROBOT:

    rule acrobot_transitions:
        output:
            directory(acrobot_map("{map}", "mdp.zarr")),
        params:
            grid=lambda w: ACROBOT["maps"][w.map],
            substeps=ACROBOT["substeps"],
            code=code_hash("vqmdp.experiments.acrobot"),
        threads: 2
        resources:
            mem_mb=lambda wc: mem_mb(80 * acrobot_cells(wc.map)),
            runtime=lambda wc: runtime(2e-6 * acrobot_cells(wc.map)),
        log:
            logfile("acrobot/map~{map}/transitions"),
        benchmark:
            benchfile("acrobot/map~{map}/transitions")
        script:
            "../../scripts/acrobot_transitions.py"
