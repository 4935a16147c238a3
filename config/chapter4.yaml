# Overlay on config.yaml: chapter 4 at (nearly) every N: VQ value iteration up to 200^2 (Table 4.2
# down to 100^2; its 200^2 row needs puddle.vq.vqvi.maps with 400, as config/full.yaml has),
# Table 4.3 down to N = 200^2 from the 400^2 maps, Fig. 4.10 and 4.11. Merged key by key over
# the default:
#   snakemake --cores 2 --configfile config.yaml config/chapter4.yaml
# About 40 minutes on 2 cores after the default run (see results/README.md).
puddle:
  vq:
    vqvi:
      maps: [10, 20, 40, 100, 200]
    layered:
      table4_3:
        maps: [10, 20, 40, 100, 200]
    blocking_study:
      in_all: true
