from vqmdp.experiments import puddle_loss
from vqmdp.jobs import setup
from vqmdp.plots import puddle as puddle_plots

setup(snakemake)
i, o, change = snakemake.input, snakemake.output, snakemake.params.change
one = puddle_loss.one_change(i.mdp1, i.vi1, change["x"], change["y"], change["action"])
serious = puddle_loss.most_serious_change(i.mdp2, i.vi2)
pair = puddle_loss.synergic_pair(i.mdp3, i.vi3)
puddle_loss.loss_table(puddle_loss.loss_rows("4.1", one) + puddle_loss.loss_rows("4.2", serious)
                       + puddle_loss.loss_rows("4.3", pair), o.csv)
puddle_plots.value_loss_maps(one, o.fig4_1, "Value lost by changing one action (Fig. 4.1)")
puddle_plots.value_loss_maps(serious, o.fig4_2,
                             "The single change that loses the most value (Fig. 4.2)")
puddle_plots.value_loss_maps(pair, o.fig4_3,
                             "Two changes lose more together than apart (Fig. 4.3)",
                             with_original=False)
