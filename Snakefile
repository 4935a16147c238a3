# vqmdp workflow: every thesis table and figure is a target under results/ (results/README.md).
configfile: "config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/discretise.smk"
include: "workflow/rules/transitions.smk"
include: "workflow/rules/value_iteration.smk"
include: "workflow/rules/distortion.smk"
include: "workflow/rules/cluster.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/tabulate.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/value_loss.smk"
include: "workflow/rules/blocking.smk"
include: "workflow/rules/layered.smk"
include: "workflow/rules/baselines.smk"
include: "workflow/rules/acrobot.smk"
include: "workflow/rules/ball.smk"


rule all:
    input:
        ALL_TARGETS,
    default_target: True
