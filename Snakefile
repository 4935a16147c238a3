# vqmdp workflow: every thesis table and figure is a target under results/ (results/README.md).
# One folder of rules per task (workflow/rules/<task>/): common.smk (its config, targets and
# paths), then one file per stage.
configfile: "config.yaml"


include: "workflow/rules/common.smk"

include: "workflow/rules/puddle/common.smk"
include: "workflow/rules/puddle/kernels.smk"
include: "workflow/rules/puddle/discretise.smk"
include: "workflow/rules/puddle/transitions.smk"
include: "workflow/rules/puddle/value_iteration.smk"
include: "workflow/rules/puddle/distortion.smk"
include: "workflow/rules/puddle/cluster.smk"
include: "workflow/rules/puddle/evaluate.smk"
include: "workflow/rules/puddle/tabulate.smk"
include: "workflow/rules/puddle/figures.smk"
include: "workflow/rules/puddle/value_loss.smk"
include: "workflow/rules/puddle/blocking.smk"
include: "workflow/rules/puddle/layered.smk"
include: "workflow/rules/puddle/baselines.smk"
include: "workflow/rules/puddle/mapsearch.smk"

include: "workflow/rules/acrobot/common.smk"
include: "workflow/rules/acrobot/transitions.smk"
include: "workflow/rules/acrobot/value_iteration.smk"
include: "workflow/rules/acrobot/evaluate.smk"
include: "workflow/rules/acrobot/compress.smk"
include: "workflow/rules/acrobot/tabulate.smk"
include: "workflow/rules/acrobot/figures.smk"
include: "workflow/rules/acrobot/mapsearch.smk"

include: "workflow/rules/ball/common.smk"
include: "workflow/rules/ball/kernels.smk"
include: "workflow/rules/ball/tables.smk"
include: "workflow/rules/ball/value_iteration.smk"
include: "workflow/rules/ball/compress.smk"
include: "workflow/rules/ball/tabulate.smk"
include: "workflow/rules/ball/figures.smk"
include: "workflow/rules/ball/mapsearch.smk"

include: "workflow/rules/goalkeeper/common.smk"
include: "workflow/rules/goalkeeper/tables.smk"
include: "workflow/rules/goalkeeper/value_iteration.smk"
include: "workflow/rules/goalkeeper/figures.smk"
include: "workflow/rules/goalkeeper/compress.smk"

include: "workflow/rules/loc/common.smk"
include: "workflow/rules/loc/localisation.smk"

include: "workflow/rules/scoring/common.smk"
include: "workflow/rules/scoring/tables.smk"
include: "workflow/rules/scoring/value_iteration.smk"
include: "workflow/rules/scoring/evaluate.smk"
include: "workflow/rules/scoring/compress.smk"

include: "workflow/rules/task/common.smk"
include: "workflow/rules/task/pipeline.smk"
include: "workflow/rules/task/mapsearch.smk"

include: "workflow/rules/summary/common.smk"
include: "workflow/rules/summary/tables.smk"
include: "workflow/rules/summary/figures.smk"


rule all:
    input:
        ALL_TARGETS,
    default_target: True
