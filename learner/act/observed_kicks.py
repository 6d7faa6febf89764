"""The kicks the demonstrations showed, as powers of the observer's own kicker: its kick options.

The observer recognises each kick of the demonstrator (`learner.observe.motion.kick_mask`) and
sees how fast the ball leaves: the peak of its tracked speed over the next `LOOKAHEAD` samples,
as a share of the full kick speed of the kicker it has itself (the demonstrators' robots are
of its kind). Measured against the scripted styles at recording seed 3 (41 each): shots
(power 0.75-1.0) were seen at 0.73-1.04, passes at 0.29-0.62. The hierarchy is then offered the
`HierarchyConfig.kick_powers` nearest to those seen, not every one: a shot kicked at half power
stops short of the goal, and choosing among six powers where three were ever used only widens
what the higher level must explore.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from learner.discovery.outcome import not_far_out
from learner.observe.features import feature_index
from learner.observe.watcher import EpisodeTrace

LOOKAHEAD = 8
"""Samples after a recognised kick over which the ball's peak speed is read (0.4 s: the
tracker's smoothing needs a few samples to reach the launch speed)."""


def kick_powers_seen(traces: list[EpisodeTrace], max_kick_speed: float) -> np.ndarray:
    """(K,) the power of every recognised kick of `traces` whose ball was seen after it."""
    speed = feature_index("ball_speed")
    seen = []
    for trace in traces:
        for t in np.flatnonzero(trace.kicks):
            after = trace.features[t : t + LOOKAHEAD, speed]
            if np.isfinite(after).any():
                seen.append(float(np.nanmax(after)) / max_kick_speed)
    return np.asarray(seen)


def kick_options(
    seen: Sequence[float] | np.ndarray, powers: tuple[float, ...]
) -> tuple[float, ...]:
    """The `powers` nearest to the `seen` ones within Tukey's outer fence around their median
    (a dribble touch read as a weak kick is far out), in the order of `powers`; none when no
    kick was seen."""
    seen = np.asarray(seen, dtype=float)
    if seen.size == 0:
        return ()
    alike = seen[not_far_out(np.abs(seen - np.median(seen)))]
    levels = np.asarray(powers, dtype=float)
    nearest = {int(np.argmin(np.abs(levels - power))) for power in alike}
    return tuple(p for k, p in enumerate(powers) if k in nearest)
