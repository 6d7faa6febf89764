"""Reports of a run: the paper's Table I, its figures, learning curves and success rates."""

from learner.report.report import write_report
from learner.report.table_one import PAPER_TABLE_I, matches

__all__ = ["PAPER_TABLE_I", "matches", "write_report"]
