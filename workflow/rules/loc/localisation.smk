# The filter's errors standing, walking and after a kidnap; Table 6.9 and Fig. 6.18 under the
# protocol mode (with the strict mode beside).

if LOC:

    rule loc_errors:
        output:
            errors=reported(f"{LOC_DIR}/errors.csv", "B Monte Carlo localisation"),
            kidnap=reported(f"{LOC_DIR}/kidnap.csv", "B Monte Carlo localisation"),
            figure=reported(f"{LOC_DIR}/particles.png", "B Monte Carlo localisation"),
        params:
            cfg=LOC,
            code=code_hash("vqmdp.experiments.loc", "vqmdp.loc.camera", "vqmdp.loc.model",
                           "vqmdp.loc.mcl", "vqmdp.loc.runs", "vqmdp.plots.loc"),
        threads: 1
        resources:
            mem_mb=2000,
            runtime=60,
        log:
            logfile("loc/errors"),
        benchmark:
            benchfile("loc/errors")
        script:
            "../../scripts/loc_errors.py"

    rule loc_table6_9:
        input:
            tables=f"{BALL_DIR}/tables.zarr",
            vi=f"{BALL_DIR}/vi.zarr",
            # the chosen VQ map, unless protocol.vq_map names one (the thesis's)
            chosen=[f"{BALL_DIR}/chosen.json"] if LOC["protocol"]["vq_map"] == "chosen" else [],
        output:
            table=reported(f"{LOC_DIR}/table6_9.csv", "6.2.6 Experiment with the robot"),
            figure=reported(f"{LOC_DIR}/fig6_18.png", "6.2.6 Experiment with the robot"),
        params:
            cfg=LOC,
            n_parts=BALL["vq"]["n_parts"],
            code=code_hash("vqmdp.experiments.loc", "vqmdp.loc.camera", "vqmdp.loc.model",
                           "vqmdp.loc.mcl", "vqmdp.loc.runs", "vqmdp.sim.ball",
                           "vqmdp.sim.ball_protocol", "vqmdp.experiments.ball",
                           "vqmdp.experiments.ball_vq",
                           "vqmdp.plots.loc"),
        threads: 1
        resources:
            mem_mb=4000,
            runtime=120,
        log:
            logfile("loc/table6_9"),
        benchmark:
            benchfile("loc/table6_9")
        script:
            "../../scripts/loc_table6_9.py"
