"""The result of an observed behaviour, inferred from the demonstrations: the hierarchy's reward.

Emulation (paper, section II) reproduces the *result* of what was observed, not its trajectory.
The result is what the demonstrations' final states have in common that the rest of the
trajectories lack: the same mutual-information selection as for modules (`learner.discovery`),
with the labels "this is one of the last `final_samples` samples of a demonstration" instead of
"attention is high here", without the achievement test (a result need not be entered by the
demonstrator's own motion: the ball rolls into it), and over spaces of at most two variables.
For passes this finds the ball at the receiver, for shots the ball at the goal mouth, from data
alone. Demonstrations that failed (their env reported no success) are still watched; the rule
needs only that most demonstrations end alike (`min_recurrence`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from learner.discovery import DiscoveryConfig, choose, make_spec, score_spaces
from learner.spec import ModuleSpec
from learner.watcher import EpisodeTrace, WatchConfig

RESULT_NAME = "result"


def final_labels(traces: list[EpisodeTrace], final_samples: int) -> list[np.ndarray]:
    labels = []
    for trace in traces:
        y = np.zeros(len(trace), dtype=bool)
        y[-final_samples:] = True
        labels.append(y)
    return labels


def infer_result(
    traces: list[EpisodeTrace],
    watch: WatchConfig,
    config: DiscoveryConfig,
    behavior: str = "",
    final_samples: int = 5,
) -> ModuleSpec | None:
    """The result region of `behavior` as a spec (all variables ``reach``), or None."""
    config = dataclasses.replace(config, max_size=min(config.max_size, 2), min_recurrence=0.5)
    labels = final_labels(traces, final_samples)
    scores = score_spaces(traces, labels, watch, config, achievement=False)
    chosen = choose(scores, config)
    if chosen is None:
        return None
    return make_spec(
        chosen, traces, labels, watch, config, RESULT_NAME, behavior, achievement=False
    )
