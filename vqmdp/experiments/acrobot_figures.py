"""Acrobot figures drawn from several VQ maps or stores: load them, label them, and hand them
to ``vqmdp.plots.acrobot``. (Apart from ``acrobot_vq`` so that its compress and evaluate jobs
do not load matplotlib.)"""
from __future__ import annotations

import numpy as np

from ..plots import acrobot as acrobot_plots
from ..sim import acrobot as sim
from .acrobot import load_policy
from .acrobot_vq import load_vqmaps


def vq_map_figures(vq_path, figures: dict, pngs) -> list:
    """Fig. 5.7-5.12, 5.16: the VQ map of each N_c in ``figures`` (name such as "fig5_7" ->
    N_c), drawn to ``pngs[name]``; returns the Figures."""
    grid, maps = load_vqmaps(vq_path)
    drawn = []
    for name, c in figures.items():
        number = name.replace("fig", "Fig. ").replace("_", ".")
        drawn.append(acrobot_plots.vq_map(grid, maps[c], pngs[name], f"N_c = {c} map ({number})"))
    return drawn


def fig7_3(vq_paths: dict, png):
    """Fig. 7.3: the representative vector of the smallest VQ map (N_c = 1) of each measure
    (measure -> VQ store)."""
    codewords = {}
    for measure, path in vq_paths.items():
        grid, maps = load_vqmaps(path)
        codewords[measure.replace("_", " ")] = maps[min(maps)].codebook[0]
    return acrobot_plots.measure_codewords(grid, codewords, png)


def fig5_6(vi_path, starts_deg, png, max_time: float = 120.0):
    """Fig. 5.6: from each start in turn, the first half cycle of each kind of motion of
    ``sim.acrobot.motion_segments`` not yet drawn; kinds never seen are left out."""
    grid, policy = load_policy(vi_path)
    examples = {}
    for start in starts_deg:
        trial = sim.trajectory(grid, policy, np.deg2rad(np.asarray(start, dtype=float)),
                               max_time=max_time)
        for kind, first, last in sim.motion_segments(trial):
            examples.setdefault(kind, (trial, first, last, tuple(start)))
    ordered = {k: examples[k] for k in sim.MOTION_KINDS if k in examples}
    return acrobot_plots.typical_motions(ordered, png)
