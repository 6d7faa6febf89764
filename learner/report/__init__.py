"""Reports: the tables and figures of a run, in the style of the paper's."""
