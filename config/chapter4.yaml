# Overlay on config.yaml: chapter 4 at every N, as the thesis has it (Tables 4.2 and 4.3 down to
# N = 200^2 from the 400^2 maps, Fig. 4.10 and 4.11). Merged key by key over the default:
#   snakemake --cores 2 --configfile config.yaml config/chapter4.yaml
# About 40 minutes on 2 cores after the default run (see results/README.md).
vq:
  vqvi:
    maps: [10, 20, 40, 100, 200, 400]
  layered:
    table4_3:
      maps: [10, 20, 40, 100, 200]
  blocking_study:
    in_all: true
