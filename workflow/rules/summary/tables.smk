rule summary_tables:
    input:
        SUMMARY_REQUIRED,
    output:
        **{t: reported(f"{SUMMARY_DIR}/{t}.csv", SUMMARY_SECTIONS[t]) for t in SUMMARY_TABLES},
    params:
        sources=SUMMARY_SOURCES,
        present=SUMMARY_PRESENT,
        code=code_hash("vqmdp.experiments.summary"),
    threads: 1
    resources:
        mem_mb=JOB_MB,
        runtime=JOB_MIN,
    log:
        logfile("summary/tables"),
    benchmark:
        benchfile("summary/tables")
    script:
        "../../scripts/summary_tables.py"


rule summary:
    input:
        SUMMARY_TARGETS,
