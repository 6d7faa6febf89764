"""Where practice starts: the demonstrator's situation at the start of each observed segment.

Practice (`learner.act.practice`) starts half its attempts like an observed segment that reached
the module's goal (`PracticeConfig.observed_share`): the paper learns from observed situations.
docs/method.md (section 7) gives the measured effect of this choice and of the variant tried.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator

import numpy as np

from learner.discovery.spec import ModuleSpec
from learner.observe.features import feature_index
from learner.observe.watcher import EpisodeTrace, WatchConfig


def with_observed_starts(
    traces: list[EpisodeTrace], specs: list[ModuleSpec], watch: WatchConfig
) -> list[ModuleSpec]:
    """`specs` carrying, as ``provenance["starts"]``, the demonstrator's variables at the start
    of each observed segment that reached the spec's goal: the last remarkable sample at least
    two windows before the arrival (or the episode's first acting sample), or the first sample
    after it with the ball seen (a start is placed relative to it) and the goal not yet
    reached; a segment without such a sample gives no start. A start may lie outside the
    module's initiation set (a turn's segment often starts on the approach's last stretch,
    before the ball is held); practice enforces only the kept variables that held at the
    start (moving the starts into the initiation set did worse: docs/method.md)."""
    window = watch.attention.window
    remarkable_of = [trace.remarkable([], watch) for trace in traces]  # the same for every spec
    out = []
    for spec in specs:
        starts = []
        for trace, remarkable, goal, t in goal_arrivals(spec, traces, remarkable_of):
            before = np.flatnonzero(remarkable[: max(t - 2 * window, 0)])
            acting = np.flatnonzero(trace.acting(watch))
            s = int(before[-1]) if before.size else int(acting[0]) if acting.size else 0
            start = first_placeable(trace.features[s : t + 1], goal[s : t + 1])
            if start is not None:
                starts.append(start)
        out.append(dataclasses.replace(spec, provenance={**spec.provenance, "starts": starts}))
    return out


_PLACED_BY = [feature_index("ball_distance"), feature_index("ball_angle")]
"""A practice start is placed relative to the ball (`learner.act.practice`)."""


def first_placeable(features: np.ndarray, in_goal: np.ndarray) -> list[float] | None:
    """The first of (T, F) `features` a practice start can be placed at: the ball seen and
    the goal (`in_goal`, (T,)) not yet reached; None when there is none."""
    placeable = np.flatnonzero(np.isfinite(features[:, _PLACED_BY]).all(axis=1) & ~in_goal)
    return features[int(placeable[0])].tolist() if placeable.size else None


def goal_arrivals(
    spec: ModuleSpec, traces: list[EpisodeTrace], remarkable_of: list[np.ndarray]
) -> Iterator[tuple[EpisodeTrace, np.ndarray, np.ndarray, int]]:
    """Each watched episode that arrived in `spec`'s goal (a remarkable sample inside it, with
    `remarkable_of` its remarkable samples): its trace, those samples, the goal test per sample
    and the first such arrival."""
    for trace, remarkable in zip(traces, remarkable_of, strict=True):
        goal = spec.in_goal(trace.features)
        arrivals = np.flatnonzero(goal & remarkable)
        if arrivals.size:
            yield trace, remarkable, goal, int(arrivals[0])
