if ACROBOT:

    rule acrobot_evaluate:
        input:
            # the 2-bit map of Eq. 5.8 is a rule, not a store
            lambda w: [] if w.map == "minimum" else acrobot_map(w.map, "vi.zarr"),
        output:
            acrobot_map("{map}", "evaluation.json"),
        params:
            max_time=ACROBOT["max_time_s"],
            code=code_hash("vqmdp.experiments.acrobot"),
        threads: 2
        resources:
            mem_mb=lambda wc: mem_mb(16 * acrobot_cells(wc.map)),
            runtime=JOB_MIN,
        log:
            logfile("acrobot/map~{map}/evaluate"),
        benchmark:
            benchfile("acrobot/map~{map}/evaluate")
        script:
            "../../scripts/acrobot_evaluate.py"

    rule acrobot_evaluate_vq:
        input:
            acrobot_vq("vqmaps.zarr", "{measure}"),
        output:
            table5_6=acrobot_vq("evaluation.csv", "{measure}"),
            table5_5=acrobot_vq("times.csv", "{measure}"),
        params:
            max_time=ACROBOT["max_time_s"],
            code=code_hash("vqmdp.experiments.acrobot_vq"),
        threads: 2
        resources:
            mem_mb=mem_mb(16 * acrobot_cells(ACROBOT["vq"]["map"])),
            runtime=JOB_MIN,
        log:
            logfile(acrobot_vq("evaluate_vq", "{measure}")),
        benchmark:
            benchfile(acrobot_vq("evaluate_vq", "{measure}"))
        script:
            "../../scripts/acrobot_evaluate_vq.py"

    rule acrobot_robustness:
        input:
            vi=acrobot_map(ACROBOT["vq"]["map"], "vi.zarr"),
            vq=acrobot_vq("vqmaps.zarr"),
            maps=f"{ACROBOT_DIR}/table5_4.csv",
            vq_evaluation=acrobot_vq("evaluation.csv"),
        output:
            reported(f"{ACROBOT_DIR}/{{table}}.csv", "A.3 Robustness to parameter errors",
                     caption="tableA"),
        wildcard_constraints:
            table="tableA_[123]",
        params:
            max_time=ACROBOT["max_time_s"],
            code=code_hash("vqmdp.experiments.acrobot_vq"),
        threads: 2
        resources:
            mem_mb=mem_mb(16 * acrobot_cells(ACROBOT["vq"]["map"])),
            runtime=runtime(1e-5 * acrobot_cells(ACROBOT["vq"]["map"])),
        log:
            logfile("acrobot/{table}"),
        benchmark:
            benchfile("acrobot/{table}")
        script:
            "../../scripts/acrobot_robustness.py"
