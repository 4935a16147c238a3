"""Vector quantisation of state-action maps (thesis ch. 3): blocking, distortions, PNN, Lloyd."""
from .blocking import Blocking
from .vqmap import VQMap

__all__ = ["Blocking", "VQMap"]
