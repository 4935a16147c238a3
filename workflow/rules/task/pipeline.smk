rule task_transitions:
    input:
        task_module_file,
    output:
        directory("results/{family}/{tname}/mdp.zarr"),
    params:
        spec=task_spec_of,
        code=code_hash("vqmdp.experiments.task_vq"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("{family}/{tname}/transitions"),
    benchmark:
        benchfile("{family}/{tname}/transitions")
    script:
        "../../scripts/task_transitions.py"


rule task_value_iteration:
    input:
        "results/{family}/{tname}/mdp.zarr",
    output:
        directory("results/{family}/{tname}/vi.zarr"),
    params:
        vi=lambda w: task_entry(w)["value_iteration"],
        code=code_hash("vqmdp.experiments.task_vq"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("{family}/{tname}/value_iteration"),
    benchmark:
        benchfile("{family}/{tname}/value_iteration")
    script:
        "../../scripts/task_value_iteration.py"


rule task_compress:
    input:
        mdp="results/{family}/{tname}/mdp.zarr",
        vi="results/{family}/{tname}/vi.zarr",
    output:
        directory("results/{family}/{tname}/vq/blocking~{tblocking}/vqmaps.zarr"),
    params:
        vq=lambda w: task_entry(w)["vq"],
        widths=lambda w: [int(x) for x in w.tblocking[1:].split("-")],
        spec=task_spec_of,
        code=code_hash("vqmdp.experiments.task_vq"),
    threads: 2
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("{family}/{tname}/vq/blocking~{tblocking}/compress"),
    benchmark:
        benchfile("{family}/{tname}/vq/blocking~{tblocking}/compress")
    script:
        "../../scripts/task_compress.py"


rule task_evaluate:
    input:
        mdp="results/{family}/{tname}/mdp.zarr",
        vi="results/{family}/{tname}/vi.zarr",
        vq=task_vq_stores,
    output:
        "results/{family}/{tname}/evaluation.csv",
    params:
        evaluation=lambda w: task_entry(w)["evaluation"],
        code=code_hash("vqmdp.experiments.task_vq"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("{family}/{tname}/evaluate"),
    benchmark:
        benchfile("{family}/{tname}/evaluate")
    script:
        "../../scripts/task_evaluate.py"


rule task_summary:
    input:
        "results/{family}/{tname}/evaluation.csv",
    output:
        summary=task_reported("results/{family}/{tname}/summary.csv", "summary"),
        smallest=task_reported("results/{family}/{tname}/smallest.csv", "smallest"),
        plot=task_reported("results/{family}/{tname}/size_return.png", "size_return"),
    params:
        threshold=lambda w: task_threshold(w),
        code=code_hash("vqmdp.experiments.task_vq"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("{family}/{tname}/summary"),
    benchmark:
        benchfile("{family}/{tname}/summary")
    script:
        "../../scripts/task_summary.py"
