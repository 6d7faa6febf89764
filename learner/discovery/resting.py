"""Whether a module's goal is a place to come to rest in, from the demonstrations.

A demonstrator that walks up to the ball stops there before it turns with it; one that faces the
goal while orbiting the ball kicks from the orbit. A module whose practice succeeds on entering
its goal learns to enter it at full speed, and the option after it starts with the robot still
moving: a learned approach arrives at 0.7-1.5 m/s where the demonstrators stopped, and the turn
after it pushes the ball away (docs/method.md, section 7, "Arriving at rest"). So a goal the
demonstrations came to rest in is reached, in practice and when the option runs, only below the
speed the observer calls rest (`learner.observe.motion.MotionConfig.speed`).
"""

from __future__ import annotations

import dataclasses

from learner.discovery.observed_starts import goal_arrivals
from learner.discovery.spec import ModuleSpec
from learner.observe.watcher import EpisodeTrace, WatchConfig


def with_rests(
    traces: list[EpisodeTrace], specs: list[ModuleSpec], watch: WatchConfig
) -> list[ModuleSpec]:
    """`specs` carrying, as ``provenance["rest_speed"]``, the translation speed (m/s) below which
    their goal counts as reached: the observer's rest speed when at least half of the
    demonstrations that arrived in the goal (its first remarkable sample inside it) came to rest
    within a termination hold of that arrival (`EpisodeTrace.rests`) and did not kick within
    the hold after it, else None (reaching the goal is enough). A demonstration that kicks from
    the goal leaves it by kicking, and its stop is the kick's own (the innate kick fires
    standing still; the shot's demonstrators slow down to kick at the end of their turn:
    docs/method.md, section 7, "Arriving at rest")."""
    hold = watch.suppression.hold
    remarkable_of = [trace.remarkable([], watch) for trace in traces]
    cues = {id(trace): (trace.rests(watch), trace.take_offs(watch)) for trace in traces}
    out = []
    for spec in specs:
        came_to_rest = []
        for trace, _, _, arrival in goal_arrivals(spec, traces, remarkable_of):
            rests, take_offs = cues[id(trace)]  # the same for every spec
            came_to_rest.append(
                bool(rests[max(arrival - hold, 0) : arrival + hold + 1].any())
                and not take_offs[arrival : arrival + hold + 1].any()
            )
        at_rest = bool(came_to_rest) and 2 * sum(came_to_rest) >= len(came_to_rest)
        speed = watch.motion.speed if at_rest else None
        out.append(dataclasses.replace(spec, provenance={**spec.provenance, "rest_speed": speed}))
    return out
