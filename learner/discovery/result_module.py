"""A result no option can end in becomes a module: the whole end state the demonstrations share.

The result (`learner.discovery.outcome`) is the smallest description that tells the
demonstrations' last samples from their way there: for markers, "the own goal straight behind",
which they show only at their spot. That is enough to recognise the end in the demonstrations,
not to reproduce it from elsewhere: a learner can turn its back to the own goal anywhere. When
the demonstrator reached its end by its own motion (no kick of its own in most demonstrations),
the result is widened to every candidate variable the demonstrations end alike in
(`shared_end`); when no known module's goal ends in that whole end state, no option of the
hierarchy can bring the observer there, so it becomes a module of its own, practised from the
demonstrations' starts. A kicked result (the ball at a teammate or in a goal) is the kick's
doing, and the kick options reach it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from learner.discovery.config import DiscoveryConfig
from learner.discovery.goal_search import centre_of, difference
from learner.discovery.goals import goal_region, value_scale
from learner.discovery.observed_starts import first_placeable
from learner.discovery.outcome import ending_alike
from learner.discovery.spec import ModuleSpec
from learner.observe.features import FEATURES, feature_index
from learner.observe.watcher import EpisodeTrace, WatchConfig


def with_result_module(
    result: ModuleSpec | None,
    traces: list[EpisodeTrace],
    existing: list[ModuleSpec],
    specs: list[ModuleSpec],
    watch: WatchConfig,
    config: DiscoveryConfig,
) -> tuple[ModuleSpec | None, list[ModuleSpec]]:
    """The behaviour's result and its new modules after `result_module`: `specs` (just found,
    beside the repertoire's `existing`) and the result's module, if one is made, named after
    all of them."""
    if result is None:
        return None, specs
    name = f"LM{len(existing) + len(specs) + 1}"
    result, module = result_module(result, traces, existing + specs, watch, config, name)
    return result, specs if module is None else [*specs, module]


def result_module(
    result: ModuleSpec,
    traces: list[EpisodeTrace],
    known: list[ModuleSpec],
    watch: WatchConfig,
    config: DiscoveryConfig,
    name: str,
) -> tuple[ModuleSpec, ModuleSpec | None]:
    """(the result, its module): `result` unchanged and None when the demonstrator kicked in at
    least `config.arbitrary_share` of the demonstrations or some `known` module's goal ends in
    the result widened by `shared_end` (every variable of it has a goal there, centred inside
    its range); else the widened result, and the same region as module `name`, carrying the
    demonstrations' starts and, when most of them ended at rest, the observer's rest speed.
    The widened result is the one tested: a module that turns the own goal behind the observer
    ends in "the own goal behind" anywhere, not at the stand-off the markers share."""
    kicked = np.mean([trace.take_offs(watch).any() for trace in traces])
    if kicked >= config.arbitrary_share:
        return result, None
    widened = shared_end(result, traces, config)
    if any(ends_in(spec, widened) for spec in known):
        return result, None
    translating = [t.moving if t.translating is None else t.translating for t in traces]
    at_rest = np.mean([not moving[-1] for moving in translating]) >= config.arbitrary_share
    module = dataclasses.replace(
        widened,
        name=name,
        provenance={
            "from": "result",
            "starts": _starts(widened, traces, watch),
            "rest_speed": watch.motion.speed if at_rest else None,
        },
    )
    return widened, module


def ends_in(spec: ModuleSpec, result: ModuleSpec) -> bool:
    """Whether reaching `spec`'s goal reaches `result`: every variable of the result has a goal
    in `spec` whose centre lies inside the result's range."""
    goals = {v.name: v for v in spec.variables if not v.arbitrary}
    if not set(result.variable_names) <= set(goals):
        return False
    centres = np.full(len(FEATURES), np.nan)
    for v in goals.values():
        centres[feature_index(v.name)] = v.centre
    return bool(result.in_goal(centres[None])[0])


def shared_end(
    result: ModuleSpec, traces: list[EpisodeTrace], config: DiscoveryConfig
) -> ModuleSpec:
    """`result` with every other candidate variable the demonstrations end alike in: seen at the
    last sample of at least `config.arbitrary_share` of them, and the region their ending-alike
    last values make (`config.result_quantile` of them) at most `config.keep_range` of how far
    the watched values lie from its centre (90 % of them within: the 5-95 % span a joined
    distance is measured against, `learner.discovery.goals`). A stand-off the markers all end
    at (1.5-2.0 m from the ball) joins; the teammate's distance, different at every end, or a
    direction held all along, which tells the end from nothing, does not."""
    final = np.stack([t.features[-1] for t in traces])
    everywhere = np.concatenate([t.features for t in traces])
    variables = list(result.variables)
    for name in config.variables:
        if name in result.variable_names:
            continue
        col = feature_index(name)
        seen = np.isfinite(final[:, col])
        if seen.mean() < config.arbitrary_share:
            continue
        values = final[seen, col]
        values = values[ending_alike(name, values)]
        goal = goal_region(
            name, "reach", values, value_scale(everywhere[:, col]), config.result_quantile
        )
        watched = everywhere[np.isfinite(everywhere[:, col]), col]
        far = np.percentile(np.abs(difference(name, watched, centre_of(name, values))), 90)
        if goal.tolerance <= config.keep_range * far:
            variables.append(goal)
    order = {name: k for k, name in enumerate(FEATURES)}
    return dataclasses.replace(
        result, variables=tuple(sorted(variables, key=lambda v: order[v.name]))
    )


def _starts(spec: ModuleSpec, traces: list[EpisodeTrace], watch: WatchConfig) -> list[list[float]]:
    """Each demonstration's first acting sample with the ball seen and the end not yet reached:
    the whole demonstration is the segment that reached the result."""
    starts = []
    for trace in traces:
        acting = trace.acting(watch)
        start = first_placeable(trace.features[acting], spec.in_goal(trace.features)[acting])
        if start is not None:
            starts.append(start)
    return starts
