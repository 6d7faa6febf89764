"""Named seed streams: every random draw of a run derives from its one seed by these offsets.

A run with seed s records behaviour number k from ``s + BEHAVIOR_STRIDE * k``; within a
behaviour each stream below is offset from that seed, so evaluations never replay the starts
that training saw, and each learning-curve point is taken on starts of its own. The offsets
are far apart so that no two streams overlap for any realistic number of attempts.
"""

BEHAVIOR_STRIDE = 1_000
"""Seed distance between consecutive behaviours of one run."""
MODULE_EVALUATION = 30_000
"""The final evaluation of a module (random starts), from the behaviour's seed."""
HIERARCHY_EVALUATION = 40_000
"""The final evaluation of a hierarchy (scenario starts), from the behaviour's seed."""
LEARNING_CURVE = 50_000
"""A module's learning-curve points, from its training seed plus the frames at which each is
taken (every point on starts of its own)."""
MEDIA = 50_000
"""The attempts rendered to GIFs, from the behaviour's seed."""
VALUE_RANGE = 70_000
"""The greedy attempts that calibrate a module's value range, from its training seed."""
STOP_CONFIRMATION = 110_000
"""The attempts that confirm a learning-curve point high enough to stop training early, plus
the frames at which the point is taken."""
HIERARCHY_CURVE = 90_000
"""A hierarchy's learning-curve points, plus the attempt number at which each is taken."""
