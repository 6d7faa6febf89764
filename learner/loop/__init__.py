"""The learning loop as one job: its configuration, its stages and its run folder.

=================  ============================================================================
`config`           `RunConfig`: every section of the method, saved with the run
`storage`          `RunFolder`: the run folder's one owner, and its ledger of finished stages
`stages`           record, discover, train, integrate, media: one behaviour
`demos`            demonstrations given to a run instead of recorded (``--demos``)
`loop`             `run`: every behaviour in turn, resumable
`sweep`            the ``sweep.json`` of many runs, and its aggregate
=================  ============================================================================
"""

from learner.loop.config import RunConfig
from learner.loop.loop import run
from learner.loop.storage import RunFolder

__all__ = ["RunConfig", "RunFolder", "run"]
