"""vqmdp.lazy: pandas is imported by the first table, not by the jobs that only touch stores."""
from __future__ import annotations

import subprocess
import sys


def test_store_jobs_import_no_pandas_until_a_table_is_made():
    code = ("import sys\n"
            "from vqmdp.experiments import puddle, puddle_vq, puddle_vqvi, puddle_layered\n"
            "from vqmdp.jobs import setup\n"
            "print('pandas' in sys.modules)\n"
            "df = puddle_vq.pd.DataFrame({'a': [1, 2]})\n"
            "print('pandas' in sys.modules, type(df).__name__, int(df['a'].sum()))\n"
            "print(repr(puddle.pd))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split("\n")
    assert out[:3] == ["False", "True DataFrame 3", "<lazy module 'pandas'>"]
