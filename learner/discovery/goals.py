"""From a chosen state space to a module spec: the goal region and each variable's role.

Discovery (`learner.discovery.selection`) picks a space and its goal bin; this file turns them
into a `ModuleSpec` from the remarkable samples that reached that bin:

- **Goal** of each variable: centre (median, circular mean for angles) and tolerance (the
  `tolerance_quantile` of the goal samples' distances to it) of the values there.
- **Roles**: ``reach`` (changed on the way in), ``keep`` (held all along, as the turn keeps the
  ball at the kicker), ``any`` (in the space but its goal value could be anything: Table I's
  "arbitrary"). A variable outside the chosen space joins the goal only when the
  demonstrations end the segment at one value of it up to the observer's noise
  (`DiscoveryConfig.keep_noise`).
- **Scale** of each variable: its interquartile range while watching (inputs and proxy value).
"""

from __future__ import annotations

import numpy as np

from learner.discovery.binning import CandidateSpaces
from learner.discovery.config import DiscoveryConfig
from learner.discovery.histograms import EpisodeBins, SpaceScore
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.observe.features import ANGULAR, feature_index
from learner.observe.watcher import WatchConfig
from msl_env import wrap_angle


class WatchedSamples:
    """The watched episodes' cached arrays, concatenated (for the goal of one chosen space)."""

    def __init__(self, episodes: list[EpisodeBins], spaces: CandidateSpaces):
        self.features = np.concatenate([e.features for e in episodes])
        self.noise = np.concatenate([e.noise for e in episodes])
        self.bins = np.concatenate([e.bins for e in episodes])
        self.n_episodes = len(episodes)
        self._episodes, self._spaces = episodes, spaces

    def reached(self, space: tuple[str, ...]) -> np.ndarray:
        """(T,) the demonstrator has just reached its bin of `space` (`EpisodeBins.countable`)."""
        s = self._spaces.index(space)
        return np.concatenate([e.countable[s] for e in self._episodes])


def make_spec(
    chosen: SpaceScore,
    data: WatchedSamples,
    remarkable: np.ndarray,
    watch: WatchConfig,
    config: DiscoveryConfig,
    name: str,
    behavior: str,
) -> ModuleSpec:
    """Turn a chosen space into a module spec: goal centre and tolerance per variable from the
    remarkable samples that reached the goal bin, `arbitrary` where the goal value does not
    concentrate, and a value scale from the spread of the variable while watching.
    `remarkable` is the concatenated labels of `data`'s samples."""
    spaces = CandidateSpaces(config.variables, config.max_size)
    joint, _ = spaces.joint(data.bins, chosen.space)
    reached = remarkable & data.reached(chosen.space)
    at_goal = reached & (joint == chosen.goal_bin)
    goal_bins = dict(
        zip(chosen.space, CandidateSpaces.unravel(chosen.space, chosen.goal_bin), strict=True)
    )
    variables = []
    for variable in config.variables:
        goal = _variable_goal(variable, goal_bins, data, reached, at_goal, config)
        if goal is not None:
            variables.append(goal)
    return ModuleSpec(
        name=name,
        variables=tuple(variables),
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
            "space_raw_information": round(chosen.raw, 6),
            "chance": round(chosen.chance, 6),
        },
    )


def _variable_goal(
    name: str,
    goal_bins: dict[str, int],
    data: WatchedSamples,
    reached: np.ndarray,
    at_goal: np.ndarray,
    config: DiscoveryConfig,
) -> VariableGoal | None:
    """The goal of one candidate variable, or None when it does not belong to the module."""
    col = feature_index(name)
    in_space = name in goal_bins
    if in_space:
        goal_b = goal_bins[name]
    else:  # a variable outside the space joins the goal only when held at a telling value
        noise = data.noise[at_goal, col]
        if not np.isfinite(noise).any():  # never seen at the goal: it cannot be held there
            return None
        if _spread(name, data.features[at_goal, col]) > config.keep_noise * np.nanmedian(noise):
            return None
        held = data.bins[at_goal, col]
        counts = np.bincount(held[held >= 0], minlength=1)
        goal_b = int(np.argmax(counts))
    role = _role(name, goal_b, in_space, goal_bins, data, reached, at_goal, config)
    if role is None:
        return None
    values = data.features[:, col]
    scale = value_scale(values)
    if role == "any":
        return VariableGoal(name, "any", None, None, scale)
    goal_values = values[at_goal & (data.bins[:, col] == goal_b)]
    return goal_region(name, role, goal_values, scale, config.tolerance_quantile)


def _role(
    name: str,
    goal_bin: int,
    in_space: bool,
    goal_bins: dict[str, int],
    data: WatchedSamples,
    reached: np.ndarray,
    at_goal: np.ndarray,
    config: DiscoveryConfig,
) -> str | None:
    """``reach`` if the demonstrations changed the variable on the way into the goal, ``keep``
    if they held it at the goal value, ``any`` (in the space only) or None (outside the space)
    if its value there could be anything."""
    col = feature_index(name)
    # among the samples that reached the goal in every *other* variable of the space, does this
    # one concentrate in its goal bin?
    others = reached.copy()
    for other, b in goal_bins.items():
        if other != name:
            others &= data.bins[:, feature_index(other)] == b
    constrained = len(goal_bins) > 1 or not in_space
    observed = others & (data.bins[:, col] >= 0)  # an unseen value is no vote either way
    share = float(np.mean(data.bins[observed, col] == goal_bin)) if observed.any() else 1.0
    if constrained and share < config.arbitrary_share:
        return "any" if in_space else None
    seen = at_goal & (data.bins[:, col] >= 0)
    moved = float(np.mean(data.reached((name,))[seen])) if seen.any() else 0.0
    return "reach" if moved >= config.arbitrary_share else "keep"


def _spread(name: str, values: np.ndarray) -> float:
    """Median absolute deviation about the values' centre (circular for angles)."""
    x = values[np.isfinite(values)]
    if x.size == 0:
        return np.inf
    centre = _centre(name, x)
    d = wrap_angle(x - centre) if name in ANGULAR else x - centre
    return float(np.median(np.abs(d)))


def value_scale(values: np.ndarray) -> float:
    """A variable's value scale: its interquartile range over the watched samples (>= 0.05)."""
    spread = np.nanpercentile(values, 75) - np.nanpercentile(values, 25)
    return round(float(max(spread, 0.05)), 4)


def goal_region(
    name: str, role: str, goal_values: np.ndarray, scale: float, quantile: float
) -> VariableGoal:
    """The goal of one variable: centred on the finite `goal_values` (median; circular mean for
    angles), wide enough for `quantile` of them; ValueError when none is finite."""
    goal_values = goal_values[np.isfinite(goal_values)]
    if goal_values.size == 0:
        raise ValueError(f"{name}: no observed value at the goal to place a region around")
    centre = _centre(name, goal_values)
    err = np.abs(VariableGoal(name, "reach", centre, 1.0, scale).error(goal_values))
    tolerance = float(max(np.quantile(err, quantile), 1e-3))
    return VariableGoal(name, role, round(centre, 4), round(tolerance, 4), scale)


def _centre(name: str, values: np.ndarray) -> float:
    """Median of finite `values`, their circular mean for an angle."""
    if name in ANGULAR:
        return float(np.angle(np.mean(np.exp(1j * values))))
    return float(np.median(values))
