"""Finite MDPs, one module per kind, each with its sweep, greedy policy and Q.

- ``sparse.SparseMDP``: every (s, a) row in CSR form (any task, small to medium).
- ``separable.SeparableGridMDP``: a 2-D grid with separable, translation-invariant noise (the
  puddle world).
- ``fanout.FanoutMDP``: K equally likely successors per (s, a) in one int32 array (the
  Acrobot's 30 M states).
- ``factored``: successors formed on the fly as products of factor tables (the RoboCup
  tasks): ``ProductMDP``, any number of factors each moved by its part of a joint action (the
  ball task is one instance, two robots and a ball another), and ``FactoredMDP``, the fast
  fixed-point kernel of going to ball, tested against it.

``vqmdp.dp`` solves the first two; the others carry their own ``value_iteration``.
``stored`` keeps the first two in zarr stores. ``base`` holds what the kinds share.
"""
from .base import Result
from .factored import Factor, FactoredMDP, FactorTables, ProductMDP
from .fanout import FanoutMDP
from .separable import SeparableGridMDP
from .sparse import SparseMDP, SweepRows

__all__ = ["Factor", "FactorTables", "FactoredMDP", "FanoutMDP", "ProductMDP", "Result",
           "SeparableGridMDP", "SparseMDP", "SweepRows"]
