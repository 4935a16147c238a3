"""What every workflow script does first: log to the rule's log file and use its threads."""
from __future__ import annotations

import logging
import sys


def setup(smk) -> logging.Logger:
    """Send logging and stderr to ``smk.log[0]``; let numba use ``smk.threads`` threads."""
    import numba

    handler = logging.FileHandler(smk.log[0], mode="w") if smk.log else logging.StreamHandler()
    handler.setFormatter(logging.Formatter("%(asctime)s %(name)s %(levelname)s %(message)s"))
    root = logging.getLogger()
    root.handlers[:] = [handler]
    root.setLevel(logging.INFO)
    if smk.log:
        sys.stderr = open(smk.log[0], "a", buffering=1)
    numba.set_num_threads(max(1, min(int(smk.threads), numba.config.NUMBA_NUM_THREADS)))
    return logging.getLogger(f"vqmdp.job.{smk.rule}")
