"""Figures of the thesis, drawn from computed results (matplotlib, no screen needed): one module
per task (``puddle``, ``acrobot``, ``ball``), the puddle world's baselines and peers
(``baselines``), and what they share (``base``). Plots take plain data (arrays, tables, maps);
``vqmdp.experiments`` and the workflow scripts load the stores and call them, never the other way.
"""
