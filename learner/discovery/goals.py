"""From a chosen state space to a module spec: the goal region and each variable's role.

Discovery (`learner.discovery.selection`) picks a space and its goal region
(`learner.discovery.goal_search`); this file turns them into a `ModuleSpec` from the remarkable
samples that arrived in that region:

- **Goal** of each variable: centre (median, circular mean for angles) and tolerance (the
  `tolerance_quantile` of the goal samples' distances to it) of the values there.
- **Roles**: ``reach`` (changed on the way in), ``keep`` (held all along, as the turn keeps the
  ball at the kicker), ``any`` (in the space but its goal value could be anything: Table I's
  "arbitrary"). A variable outside the chosen space joins the goal only when the
  demonstrations (at least half of those that arrived seen there) end the segment at one value
  of it, up to the observer's noise (`DiscoveryConfig.keep_noise`), and its goal is narrow next
  to the variable's range (`DiscoveryConfig.keep_range`; a distance's over everything watched,
  an angle's the circle): a value held at a precision that tells the goal apart, not a
  metres-wide "keep". A body's direction that the goal implies (it fixes the ball ahead and the
  angle from the ball to that body) joins on the second test alone: its spread is the other
  two's, not the observer's noise.
- **Scale** of each variable: its interquartile range while watching (inputs and proxy value).
"""

from __future__ import annotations

import numpy as np

from learner.discovery.arrivals import WatchedSamples
from learner.discovery.config import DiscoveryConfig
from learner.discovery.goal_search import GoalRegion, centre_of, difference, resolution
from learner.discovery.space_scores import SpaceScore
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.observe.features import ANGULAR, BODIES, RELATION, feature_index
from learner.observe.watcher import WatchConfig


def make_spec(
    chosen: SpaceScore,
    data: WatchedSamples,
    remarkable: np.ndarray,
    watch: WatchConfig,
    config: DiscoveryConfig,
    name: str,
    behavior: str,
) -> ModuleSpec:
    """Turn a chosen space and its goal region into a module spec: goal centre and tolerance per
    variable from the remarkable samples that arrived in the region, `arbitrary` where the goal
    value does not concentrate, and a value scale from the spread of the variable while
    watching. `remarkable` is the concatenated labels of `data`'s samples."""
    region = chosen.goal
    reached = remarkable & data.reached(chosen.space)
    at_goal = reached & region.contains(data.features)
    goals = {}
    for variable in config.variables:
        goal = _variable_goal(variable, region, data, reached, at_goal, config)
        if goal is not None:
            goals[variable] = goal
    for variable in _implied_directions(goals, config):
        if _seen_at_goal(feature_index(variable), data, at_goal, config) and _narrow(
            variable, data, at_goal, config
        ):
            goals[variable] = _joined_goal(variable, data, at_goal, config)
    return ModuleSpec(
        name=name,
        variables=tuple(goals[v] for v in config.variables if v in goals),
        behavior=behavior,
        information=round(chosen.corrected, 6),
        recurrence=round(chosen.recurrence, 4),
        thresholds={
            "attention": watch.threshold,
            "min_information": config.min_information,
            "min_recurrence": config.min_recurrence,
        },
        episodes=data.n_episodes,
        provenance={
            "space": list(chosen.space),
            "space_raw_information": round(chosen.raw, 6),
            "chance": round(chosen.chance, 6),
        },
    )


def _variable_goal(
    name: str,
    region: GoalRegion,
    data: WatchedSamples,
    reached: np.ndarray,
    at_goal: np.ndarray,
    config: DiscoveryConfig,
) -> VariableGoal | None:
    """The goal of one candidate variable, or None when it does not belong to the module."""
    col = feature_index(name)
    if name not in region.space:
        joins = (
            _seen_at_goal(col, data, at_goal, config)
            and _consistent(name, data, at_goal, config)
            and _narrow(name, data, at_goal, config)
        )
        return _joined_goal(name, data, at_goal, config) if joins else None
    role = _role_in_space(name, region, data, reached, at_goal, config)
    if role == "any":
        return VariableGoal(name, "any", None, None, value_scale(data.features[:, col]))
    return _fitted_goal(name, role, data, at_goal, config)


def _joined_goal(
    name: str, data: WatchedSamples, at_goal: np.ndarray, config: DiscoveryConfig
) -> VariableGoal:
    """The goal of a variable from outside the space: ``reach`` when the demonstrations moved
    it on the way in, ``keep`` when they held it."""
    role = "reach" if _moved(feature_index(name), data, at_goal, config) else "keep"
    return _fitted_goal(name, role, data, at_goal, config)


def _fitted_goal(
    name: str, role: str, data: WatchedSamples, at_goal: np.ndarray, config: DiscoveryConfig
) -> VariableGoal:
    """Centre and (capped) tolerance of the goal samples' values, scale from all watched."""
    values = data.features[:, feature_index(name)]
    noise = data.noise[at_goal, feature_index(name)]
    return goal_region(
        name,
        role,
        values[at_goal],
        value_scale(values),
        config.tolerance_quantile,
        capped=True,
        noise=noise,
    )


def _implied_directions(goals: dict[str, VariableGoal], config: DiscoveryConfig) -> list[str]:
    """The bodies' directions a goal implies but leaves out: ``X_angle`` is ``ball_angle`` +
    ``ball_X_angle``, so a goal that fixes both fixes it too, but only within the sum of their
    tolerances (their box's corners included, where the demonstrations did not end). Where
    ``X_angle`` is a candidate outside the goal, it is implied: a kick at the ball ahead is
    aimed by the robot's heading."""
    fixed = {name for name, goal in goals.items() if not goal.arbitrary}
    return [
        f"{body}_angle"
        for body in sorted(BODIES - {"ball"})
        if f"{body}_angle" in config.variables
        and f"{body}_angle" not in goals
        and {"ball_angle", f"{RELATION}{body}_angle"} <= fixed
    ]


def _role_in_space(
    name: str,
    region: GoalRegion,
    data: WatchedSamples,
    reached: np.ndarray,
    at_goal: np.ndarray,
    config: DiscoveryConfig,
) -> str:
    """``reach`` when the demonstrations changed the variable on the way into the goal, ``keep``
    when they held it all along at one value they share, ``any`` when it could be anything
    there: neither, or, of the demonstrations that arrived in the goal in every *other* variable
    of the space, fewer than `arbitrary_share` did so with this one in its own goal range too.
    Demonstrations, not arrivals, are counted: one that reaches the others' goal twice, once
    away from this variable's goal and once at it (a passer lined up at a spot behind the
    ball, then at the ball), still reaches it."""
    col = feature_index(name)
    if len(region.space) > 1:
        others = reached.copy()
        for other in region.space:
            if other != name:
                others &= region.variable_contains(other, data.features[:, feature_index(other)])
        seen = others & np.isfinite(data.features[:, col])  # an unseen value is no vote
        inside = seen & region.variable_contains(name, data.features[:, col])
        voters = np.unique(data.episode[seen])
        landed = np.unique(data.episode[inside])
        if voters.size and landed.size < config.arbitrary_share * voters.size:
            return "any"
    if _moved(col, data, at_goal, config):
        return "reach"
    return "keep" if _consistent(name, data, at_goal, config) else "any"


def _moved(col: int, data: WatchedSamples, at_goal: np.ndarray, config: DiscoveryConfig) -> bool:
    """The demonstrations changed the variable on the way into the goal: it moved by more than
    its resolution since the segment began at `arbitrary_share` of the goal's arrivals."""
    seen = at_goal & np.isfinite(data.features[:, col])
    return bool(seen.any() and np.mean(data.moved[seen, col]) >= config.arbitrary_share)


def _seen_at_goal(
    col: int, data: WatchedSamples, at_goal: np.ndarray, config: DiscoveryConfig
) -> bool:
    """The variable was observed at the goal in at least `arbitrary_share` of the demonstrations
    that arrived there: a value seen in a few of them (the ball, hidden behind the kicker from
    the observer in most) says nothing about what the others held."""
    arrived = np.unique(data.episode[at_goal])
    seen = np.unique(data.episode[at_goal & np.isfinite(data.features[:, col])])
    return bool(arrived.size and seen.size >= config.arbitrary_share * arrived.size)


def _per_episode(name: str, data: WatchedSamples, at_goal: np.ndarray) -> np.ndarray:
    """The variable's value at the goal in each demonstration that arrived there (the median of
    its observed arrivals; circular mean for an angle)."""
    values = data.features[at_goal, feature_index(name)]
    seen = np.isfinite(values)
    episodes = data.episode[at_goal][seen]
    return np.array([centre_of(name, values[seen][episodes == e]) for e in np.unique(episodes)])


def _consistent(
    name: str, data: WatchedSamples, at_goal: np.ndarray, config: DiscoveryConfig
) -> bool:
    """The demonstrations all end the segment at one value of the variable: their values there
    (one per demonstration, `_per_episode`) spread by at most `keep_noise` times the variable's
    predicted noise."""
    noise = data.noise[at_goal, feature_index(name)]
    per_episode = _per_episode(name, data, at_goal)
    if per_episode.size == 0 or not np.isfinite(noise).any():  # never seen at the goal
        return False
    return _spread(name, per_episode) <= config.keep_noise * float(np.nanmedian(noise))


def _narrow(name: str, data: WatchedSamples, at_goal: np.ndarray, config: DiscoveryConfig) -> bool:
    """The goal the demonstrations' values make is narrow next to the variable's range (the
    `tolerance_quantile` of their distances to its centre at most `keep_range` times that
    range): a value held at a precision that tells the goal apart, not a metres-wide band. A
    distance's range is the span of its 5th to 95th percentile over everything watched; an
    angle's is the circle, whatever was watched: a direction held all along (a shooter that
    always faces the ball) is still a narrow goal among the directions a learner could face."""
    if name in ANGULAR:
        span = 2.0 * np.pi
    else:
        everywhere = data.features[:, feature_index(name)]
        span = np.nanpercentile(everywhere, 95) - np.nanpercentile(everywhere, 5)
    held = goal_region(
        name, "keep", _per_episode(name, data, at_goal), 1.0, config.tolerance_quantile
    )
    return bool(held.tolerance <= config.keep_range * span)


def _spread(name: str, values: np.ndarray) -> float:
    """Median absolute deviation about the values' centre (circular for angles)."""
    x = values[np.isfinite(values)]
    if x.size == 0:
        return np.inf
    return float(np.median(np.abs(difference(name, x, centre_of(name, x)))))


def value_scale(values: np.ndarray) -> float:
    """A variable's value scale: its interquartile range over the watched samples (>= 0.05)."""
    spread = np.nanpercentile(values, 75) - np.nanpercentile(values, 25)
    return round(float(max(spread, 0.05)), 4)


def goal_region(
    name: str,
    role: str,
    goal_values: np.ndarray,
    scale: float,
    quantile: float,
    capped: bool = False,
    noise: np.ndarray | None = None,
) -> VariableGoal:
    """The goal of one variable: centred on the finite `goal_values` (median; circular mean for
    angles), wide enough for `quantile` of them, and, when `capped`, no wider than one state
    (the variable's resolution there, seen with the median of the goal samples' predicted
    `noise`, as a goal region's box is); ValueError when none is finite."""
    goal_values = goal_values[np.isfinite(goal_values)]
    if goal_values.size == 0:
        raise ValueError(f"{name}: no observed value at the goal to place a region around")
    centre = centre_of(name, goal_values)
    err = np.abs(difference(name, goal_values, centre))
    tolerance = float(max(np.quantile(err, quantile), 1e-3))
    if capped:
        typical = np.nanmedian(noise) if noise is not None and np.isfinite(noise).any() else 0.0
        tolerance = min(tolerance, float(resolution(name, centre, typical)))
    return VariableGoal(name, role, round(centre, 4), round(tolerance, 4), scale)
