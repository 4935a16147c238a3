# RoboCup going to ball (thesis Sec. 6.2): factored tables, fixed-point value iteration,
# evaluation, entropy per slicing axis, PNN over the blockings of Eq. 6.14, conditions I-III.

if BALL:

    rule ball_tables:
        output:
            store=directory(f"{BALL_DIR}/tables.zarr"),
            robot=f"{BALL_DIR}/table6_3a.csv",
            ball=f"{BALL_DIR}/table6_3b.csv",
        params:
            grid=BALL_GRID,
            tables=BALL["tables"],
            code=code_hash("vqmdp.experiments.ball"),
        log:
            f"{LOGS}/ball/tables.log",
        benchmark:
            f"{BENCH}/ball/tables.tsv"
        script:
            "../scripts/ball_tables.py"

    rule ball_value_iteration:
        input:
            f"{BALL_DIR}/tables.zarr",
        output:
            directory(f"{BALL_DIR}/vi.zarr"),
        params:
            initial=BALL["initial_values"],
            max_sweeps=BALL["max_sweeps"],
            code=code_hash("vqmdp.experiments.ball"),
        threads: 2
        log:
            f"{LOGS}/ball/value_iteration.log",
        benchmark:
            f"{BENCH}/ball/value_iteration.tsv"
        script:
            "../scripts/ball_value_iteration.py"

    rule ball_dp_figures:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
        output:
            fig6_10_csv=f"{BALL_DIR}/fig6_10.csv",
            fig6_10=report(f"{BALL_DIR}/fig6_10.png", caption="../report/ball.rst", category="Ball"),
            table6_4=f"{BALL_DIR}/table6_4.csv",
            fig6_11=report(f"{BALL_DIR}/fig6_11.png", caption="../report/ball.rst", category="Ball"),
            fig6_12=report(f"{BALL_DIR}/fig6_12.png", caption="../report/ball.rst", category="Ball"),
            fig6_13=report(f"{BALL_DIR}/fig6_13.png", caption="../report/ball.rst", category="Ball"),
            evaluation=f"{BALL_DIR}/evaluation.json",
            table6_5=f"{BALL_DIR}/table6_5.csv",
        params:
            evaluation=BALL["evaluation"],
            code=code_hash("vqmdp.experiments.ball", "vqmdp.experiments.ball_vq", "vqmdp.plots.ball"),
        log:
            f"{LOGS}/ball/dp_figures.log",
        benchmark:
            f"{BENCH}/ball/dp_figures.tsv"
        script:
            "../scripts/ball_dp_figures.py"

    rule compile_ball_kernels:
        output:
            "results/.ball_kernels.txt",
        params:
            code=code_hash("vqmdp.experiments.warmup_ball"),
        log:
            f"{LOGS}/compile_ball_kernels.log",
        benchmark:
            f"{BENCH}/compile_ball_kernels.tsv"
        script:
            "../scripts/compile_ball_kernels.py"

    rule ball_compress:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
            # every kernel of the job compiled once, before the parallel jobs start
            kernels="results/.ball_kernels.txt",
        output:
            maps=f"{BALL_DIR}/vq/{{blocking}}/maps.csv",
            labels=f"{BALL_DIR}/vq/{{blocking}}/labels.npz",
        wildcard_constraints:
            blocking=r"w\d+-\d+-\d+-\d+-\d+",
        params:
            n_parts=BALL["vq"]["n_parts"],
            evaluation=BALL["evaluation"],
            code=code_hash("vqmdp.experiments.ball_vq"),
        log:
            f"{LOGS}/ball/compress_{{blocking}}.log",
        benchmark:
            f"{BENCH}/ball/compress_{{blocking}}.tsv"
        script:
            "../scripts/ball_compress.py"

    rule ball_vq_tables:
        input:
            maps=[f"{BALL_DIR}/vq/{b}/maps.csv" for b in BALL_BLOCKINGS],
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
        output:
            grid=f"{BALL_DIR}/vq_grid.csv",
            fig6_14_csv=f"{BALL_DIR}/fig6_14.csv",
            fig6_14=report(f"{BALL_DIR}/fig6_14.png", caption="../report/ball.rst", category="Ball"),
            table6_6=f"{BALL_DIR}/table6_6.csv",
            table6_7=f"{BALL_DIR}/table6_7.csv",
            table6_8=f"{BALL_DIR}/table6_8.csv",
            fig6_15_csv=f"{BALL_DIR}/fig6_15.csv",
            fig6_15=report(f"{BALL_DIR}/fig6_15.png", caption="../report/ball.rst", category="Ball"),
            chosen=f"{BALL_DIR}/chosen.json",
        params:
            n_parts=BALL["vq"]["n_parts"],
            ratios=BALL["vq"]["ratios"],
            code=code_hash("vqmdp.experiments.ball_vq", "vqmdp.plots.ball"),
        log:
            f"{LOGS}/ball/vq_tables.log",
        benchmark:
            f"{BENCH}/ball/vq_tables.tsv"
        script:
            "../scripts/ball_vq_tables.py"

    rule ball_vq_figures:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
            labels=f"{BALL_DIR}/vq/{BALL_XY_BLOCKING}/labels.npz",
        output:
            fig6_16=report(f"{BALL_DIR}/fig6_16.png", caption="../report/ball.rst", category="Ball"),
            fig6_17=report(f"{BALL_DIR}/fig6_17.png", caption="../report/ball.rst", category="Ball"),
        params:
            n_parts=BALL["vq"]["n_parts"],
            code=code_hash("vqmdp.experiments.ball_vq", "vqmdp.plots.ball"),
        log:
            f"{LOGS}/ball/vq_figures.log",
        benchmark:
            f"{BENCH}/ball/vq_figures.tsv"
        script:
            "../scripts/ball_vq_figures.py"

    rule ball_table6_9:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
            chosen=f"{BALL_DIR}/chosen.json",
        output:
            f"{BALL_DIR}/table6_9.csv",
        params:
            n_parts=BALL["vq"]["n_parts"],
            conditions=BALL["conditions"],
            max_steps=BALL["evaluation"]["max_steps"],
            code=code_hash("vqmdp.experiments.ball_vq"),
        log:
            f"{LOGS}/ball/table6_9.log",
        benchmark:
            f"{BENCH}/ball/table6_9.tsv"
        script:
            "../scripts/ball_table6_9.py"

    rule ball:
        input:
            BALL_TARGETS,
