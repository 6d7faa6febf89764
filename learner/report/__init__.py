"""Reports of a run: the paper's Table I, its figures, learning curves and success rates in
``report.md``, and ``report.html``, the interactive page that plays the watched episodes."""

from learner.report.report import write_report
from learner.report.table_one import PAPER_TABLE_I, matches

__all__ = ["PAPER_TABLE_I", "matches", "write_report"]
