"""vqmdp: finite MDPs for robot tasks, dynamic programming, and state-action maps
compressed by vector quantisation (after Ueda's thesis)."""

__version__ = "0.1.0"
