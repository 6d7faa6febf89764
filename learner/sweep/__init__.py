"""Many runs of the loop over recording seeds x settings, executed as tasks on Ray.

=============  ==================================================================================
`grid`         the runs of a sweep: seeds x the grid's settings, each a `RunConfig` and a folder
`metrics`      the numbers measured on one finished run (Table I, discovery score, success, ...)
`runner`       every run as a Ray task, finished runs skipped, interrupted ones resumed
`summary`      the aggregate: ``sweep.json``, ``sweep.md`` and the curves over the swept settings
=============  ==================================================================================
"""

from learner.sweep.grid import SweepPoint, sweep_points
from learner.sweep.metrics import run_metrics
from learner.sweep.runner import run_sweep
from learner.sweep.summary import write_summary

__all__ = ["SweepPoint", "run_metrics", "run_sweep", "sweep_points", "write_summary"]
