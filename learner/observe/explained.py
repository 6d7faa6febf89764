"""How much of the watched attention the known modules explain: reuse, seen in the data.

A segment that a known module explains runs from the episode's start, or from the sample after
the previous break (a recognised kick, or an entry into a known module's goal), to an entry into
a known module's goal (`EpisodeTrace.goal_entries`): the demonstrator has just done what that
module does. The share of those samples whose attention is above the threshold, before (A) and
after (A_hat) suppression, shows the reuse at work: watching shots with the pass modules
learned, the approach's attention is suppressed there, so it no longer asks for a module.
"""

from __future__ import annotations

import numpy as np

from learner.observe.watcher import EpisodeTrace, WatchConfig


def explained_segments(trace: EpisodeTrace, modules: list, config: WatchConfig) -> np.ndarray:
    """(T,) bool: the samples of `trace` inside a segment that ends at an entry into the goal
    of one of `modules`."""
    entries = trace.goal_entries(modules, config)
    out = np.zeros(len(trace), dtype=bool)
    start = 0
    for t in np.flatnonzero(entries | trace.kicks):
        if entries[t]:
            out[start : t + 1] = True
        start = t + 1
    return out


def entered_share(traces: list[EpisodeTrace], spec, config: WatchConfig) -> float:
    """The share of `traces` in which the demonstrator entered the goal region of `spec` (a
    module, or a behaviour's result) from outside (`EpisodeTrace.goal_entries`): a behaviour
    learned before whose result these demonstrations reach is part of what they do."""
    if not traces:
        return 0.0
    return float(np.mean([trace.goal_entries([spec], config).any() for trace in traces]))


def attention_share(traces: list[EpisodeTrace], modules: list, config: WatchConfig) -> dict | None:
    """Over the explained segments of every trace: their samples, and the share of them with
    attention above `config.threshold` before and after suppression by `modules`; None when
    no module is known or none of their goals is entered."""
    if not modules:
        return None
    samples = before = after = 0
    for trace in traces:
        inside = explained_segments(trace, modules, config)
        samples += int(inside.sum())
        before += int((trace.A[inside] > config.threshold).sum())
        after += int((trace.suppressed(modules, config)[inside] > config.threshold).sum())
    if samples == 0:
        return None
    return {"samples": samples, "before": before / samples, "after": after / samples}
