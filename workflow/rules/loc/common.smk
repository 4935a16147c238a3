# Monte Carlo localisation (thesis App. B, Sec. 6.1.3) and the going-to-ball trials under the
# thesis's protocol (Sec. 6.2.6, Table 6.9): its config section, targets and paths.
# results/loc/: errors.csv, kidnap.csv, particles.png (the filter alone, seconds to minutes);
# table6_9.csv and fig6_18.png (need the ball task's map and chosen VQ map).

LOC = config.get("localisation")
LOC_DIR = "results/loc"

if LOC:
    LOC_TARGETS = [f"{LOC_DIR}/{name}" for name in
                   ["errors.csv", "kidnap.csv", "particles.png", "table6_9.csv", "fig6_18.png"]]
    if LOC["in_all"]:
        ALL_TARGETS += LOC_TARGETS

    rule localisation:
        input:
            LOC_TARGETS,
