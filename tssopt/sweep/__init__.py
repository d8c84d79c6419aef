"""``tssopt sweep``: trade studies and Monte Carlo runs of many problems on Dask.

- :mod:`~tssopt.sweep.spec`: the sweep file, its points and metrics (checked at load);
- :mod:`~tssopt.sweep.point`: what a worker runs for one point;
- :mod:`~tssopt.sweep.runner`: the dask cluster, resuming, progress and results.csv;
- :mod:`~tssopt.sweep.report`: results.parquet, plots and report.md.
"""

from tssopt.sweep.report import event_probabilities, probability_interval, write_outputs
from tssopt.sweep.runner import SweepClash, SweepOutcome, run_sweep, table_columns
from tssopt.sweep.spec import Sweep, SweepPoint, load_sweep

__all__ = [
    "Sweep",
    "SweepClash",
    "SweepOutcome",
    "SweepPoint",
    "event_probabilities",
    "load_sweep",
    "probability_interval",
    "run_sweep",
    "table_columns",
    "write_outputs",
]
