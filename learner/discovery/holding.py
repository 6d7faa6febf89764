"""Whether a module's goal is a state to stay in or one passed through, from the demonstrations.

A demonstrator that arrives at the ball and then turns with it stays in the approach's goal; one
that faces the goal and kicks at once leaves its turn's goal as the ball leaves. A module whose
practice succeeds on entering its goal learns to pass through it at full speed, and the option
after it then starts with the robot still moving (the approach running into the ball at
1-1.5 m/s, the turn after it pushing the ball off: docs/method.md, section 7, "A goal held").
So a goal the demonstrations stayed in must hold in practice for as long as they were seen to
stay, the watcher's termination hold (`learner.observe.suppression.SuppressionConfig.hold`);
one they left sooner only has to be reached.
"""

from __future__ import annotations

import dataclasses

from learner.discovery.observed_starts import goal_arrivals
from learner.discovery.spec import ModuleSpec
from learner.observe.watcher import EpisodeTrace, WatchConfig


def with_holds(
    traces: list[EpisodeTrace], specs: list[ModuleSpec], watch: WatchConfig
) -> list[ModuleSpec]:
    """`specs` carrying, as ``provenance["hold"]``, the samples their goal must hold for a
    practice attempt to succeed: the watcher's termination hold when at least half of the
    demonstrations that arrived in the goal (its first remarkable sample inside it) *stayed*,
    else 0. A demonstration stayed when it was inside the goal in at least half of the hold's
    samples from its arrival on (up to the episode's end): the goal test of watched values
    flickers at the region's edge (a pass's approach is seen inside it in 6-10 of those 10
    samples, a shot's turn, kicked from at once, in 1-4)."""
    hold = watch.suppression.hold
    remarkable_of = [trace.remarkable([], watch) for trace in traces]
    out = []
    for spec in specs:
        stayed = []
        for _, _, goal, arrival in goal_arrivals(spec, traces, remarkable_of):
            after = goal[arrival : arrival + hold]
            stayed.append(2 * int(after.sum()) >= len(after))
        held = bool(stayed) and 2 * sum(stayed) >= len(stayed)
        provenance = {**spec.provenance, "hold": hold if held else 0}
        out.append(dataclasses.replace(spec, provenance=provenance))
    return out
