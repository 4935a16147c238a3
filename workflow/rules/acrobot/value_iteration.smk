if ACROBOT:

    rule acrobot_value_iteration:
        input:
            acrobot_map("{map}", "mdp.zarr"),
        output:
            directory(acrobot_map("{map}", "vi.zarr")),
        params:
            theta=ACROBOT["theta"],
            max_sweeps=ACROBOT["max_sweeps"],
            code=code_hash("vqmdp.experiments.acrobot"),
        threads: 2
        resources:
            mem_mb=lambda wc: mem_mb(80 * acrobot_cells(wc.map)),
            runtime=lambda wc: runtime(4e-6 * acrobot_cells(wc.map)),
        log:
            logfile("acrobot/map~{map}/value_iteration"),
        benchmark:
            benchfile("acrobot/map~{map}/value_iteration")
        script:
            "../../scripts/acrobot_value_iteration.py"
