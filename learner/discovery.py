"""Which state space and goal explain where attention peaks (paper III-E), one module at a time.

For every candidate space (all subsets of 1 to 3 candidate variables, `learner.binning`) the
observer builds H1 (visits per bin, over every watched sample) and H2 (remarkable samples per
bin) and scores the space by the mutual information between "remarkable" and "in bin x",
corrected for chance (`learner.information`). The best space becomes a module whose goal is
the bin reached in the most demonstrations (2. below). Three engineering choices make this
robust; each is documented with its measured effect in docs/method.md:

1. **Achievement.** A remarkable sample counts for a space only when its bin *in that space*
   changed within the last attention window and is still the same half a window later: the
   demonstrator has just arrived there and stays (a state passed through is not a goal). Without
   it, every remarkable point while the demonstrator stays at the ball (the end of the turn, the
   kick) would also vote for "at the ball", the goal of the approach, and the turn's own goal
   would never stand out. It is the option view of a module: a segment *reaches* its goal.
2. **Recurrence.** The goal bin is the one reached in the most *distinct demonstrations*
   (ties: most samples), and a module is only made when that share clears `min_recurrence`: a
   goal is what the demonstrations have in common, not what one of them did often.
3. **One module at a time, its events explained away.** After a module is made, the remarkable
   samples of the events that reached its goal (every remarkable sample within one window of
   one that reached it) stop counting, and the next space is chosen from what is left, as a
   learned module suppresses a later behaviour's attention (`learner.suppression`). Discovery
   stops when no space clears `min_information`.

A smaller space wins when it scores within `smaller_within` of the best: the paper's Table I
spaces have two or three variables and a fourth would only fit noise.

**Online.** `OnlineDiscovery` takes the episodes one at a time as the observer watches them:
each episode's counts go into every candidate space's histograms once
(`learner.space_histograms`), so the observer can say after every episode whether a new module
is warranted yet; `discover` is the same over a finished set.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from learner.binning import CandidateSpaces, bin_centre
from learner.features import ANGULAR, FEATURES, feature_index
from learner.information import surrogate_shifts
from learner.space_histograms import EpisodeBins, SpaceHistograms, SpaceScore
from learner.spec import ModuleSpec, VariableGoal
from learner.suppression import ValueModule
from learner.watcher import EpisodeTrace, WatchConfig
from msl_env import wrap_angle


@dataclass(frozen=True)
class DiscoveryConfig:
    """Parameters of the state-space and goal selection."""

    variables: tuple[str, ...] = FEATURES
    """Candidate variables (all features by default)."""
    max_size: int = 3
    """Largest candidate space (the paper's spaces have up to three variables)."""
    surrogates: int = 20
    """Circularly shifted label copies for the chance level of the information."""
    spread: float = 2.0
    """Chance level = surrogate mean + this many surrogate standard deviations."""
    min_information: float = 0.002
    """Corrected information (nats) a space needs before a module is made. The correction
    already subtracts chance plus two surrogate standard deviations, so this only guards
    against modules that explain next to nothing; at 0.005 the shot's own turn (0.002-0.008,
    its attention partly overlaps the kick) was missed in 2 of 3 seeds."""
    min_recurrence: float = 0.3
    """Share of demonstrations that must reach the goal at a remarkable sample."""
    smaller_within: float = 0.1
    """A space with fewer variables wins when it scores at least (1 - this) x the best."""
    arbitrary_share: float = 0.5
    """A variable of the chosen space has role ``any`` when, among the samples that reached the
    goal in every other variable, fewer than this share are in its goal bin (it could be
    anything); otherwise ``reach`` when at least this share of the goal samples changed its bin
    on the way in, else ``keep`` (held there all along, as the turn keeps the ball at the
    kicker)."""
    keep_noise: float = 2.0
    """A variable outside the chosen space joins the goal when the demonstrations all end the
    segment at one value of it, up to the observer's noise: its spread at the goal samples
    (median absolute deviation about their centre, circular for angles) is at most this many
    times its predicted noise std there. It joins as ``reach`` if it changed on the way in (the
    angle to the ball at the end of the approach) and as ``keep`` if not (the ball at the kicker
    through the turn: distance 0.6, angle 1.1 noise stds). The receiver's distance, different in
    every demonstration, does not join (20 noise stds)."""
    tolerance_quantile: float = 0.9
    """The goal tolerance covers this quantile of the goal samples' distance to the centre."""
    max_modules: int = 4
    """At most this many new modules per watched behaviour."""
    seed: int = 0
    """Seed of the surrogate shifts."""

    def __post_init__(self) -> None:
        for name in self.variables:
            feature_index(name)
        if not (0 < self.min_recurrence <= 1 and 0 <= self.smaller_within < 1):
            raise ValueError("min_recurrence must be in (0, 1] and smaller_within in [0, 1)")
        if self.surrogates < 1:
            raise ValueError(f"surrogates must be >= 1, got {self.surrogates}")


@dataclass
class Round:
    """One selection: every space's score and the module it made (or None)."""

    scores: list[SpaceScore]
    chosen: SpaceScore | None
    spec: ModuleSpec | None
    remarkable_share: float


@dataclass
class DiscoveryResult:
    specs: list[ModuleSpec]
    rounds: list[Round] = field(default_factory=list)


class _Data:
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


def score_spaces(
    traces: list[EpisodeTrace], labels: list[np.ndarray], config: DiscoveryConfig
) -> list[SpaceScore]:
    """Score every candidate space against the labels (one bool array per trace), each label
    counting wherever the space is observed, without the achievement test (the result of a
    behaviour, `learner.outcome`; modules are scored by `OnlineDiscovery`)."""
    spaces = CandidateSpaces(config.variables, config.max_size)
    histograms = SpaceHistograms(spaces, config.surrogates)
    rng = np.random.default_rng(config.seed)
    for trace, y in zip(traces, labels, strict=True):
        episode = EpisodeBins(trace, spaces, window=None)
        histograms.add(episode, y, surrogate_shifts(len(trace), config.surrogates, rng))
    return histograms.scores(config.spread)


def choose(scores: list[SpaceScore], config: DiscoveryConfig) -> SpaceScore | None:
    """The best space, preferring fewer variables within `smaller_within`; None when nothing
    clears the information and recurrence thresholds."""
    eligible = [
        s
        for s in scores
        if s.corrected >= config.min_information and s.recurrence >= config.min_recurrence
    ]
    if not eligible:
        return None
    best = max(s.corrected for s in eligible)
    close = [s for s in eligible if s.corrected >= (1.0 - config.smaller_within) * best]
    return min(close, key=lambda s: (len(s.space), -s.corrected))


def make_spec(
    chosen: SpaceScore,
    data: _Data,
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
    for name_v in config.variables:
        col = feature_index(name_v)
        in_space = name_v in goal_bins
        if in_space:
            goal_b = goal_bins[name_v]
        else:  # a variable outside the space joins the goal only when held at a telling value
            if _spread(name_v, data.features[at_goal, col]) > config.keep_noise * np.nanmedian(
                data.noise[at_goal, col]
            ):
                continue
            held = data.bins[at_goal, col]
            counts = np.bincount(held[held >= 0], minlength=1)
            goal_b = int(np.argmax(counts))
        role = _role(name_v, goal_b, in_space, goal_bins, data, reached, at_goal, config)
        if role is None:
            continue
        values = data.features[:, col]
        scale = value_scale(values)
        if role == "any":
            variables.append(VariableGoal(name_v, "any", None, None, scale))
            continue
        goal_values = values[at_goal & (data.bins[:, col] == goal_b)]
        variables.append(
            goal_region(
                name_v,
                role,
                goal_values,
                scale,
                config.tolerance_quantile,
                bin_centre(name_v, goal_b),
            )
        )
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


def _role(
    name: str,
    goal_bin: int,
    in_space: bool,
    goal_bins: dict[str, int],
    data: _Data,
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
    centre = _centre(name, x, float(np.median(x)))
    d = wrap_angle(x - centre) if name in ANGULAR else x - centre
    return float(np.median(np.abs(d)))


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
    fallback: float,
) -> VariableGoal:
    """The goal of one variable: centred on `goal_values` (median; circular mean for angles;
    `fallback` when none is finite), wide enough for `quantile` of them."""
    centre = _centre(name, goal_values, fallback)
    err = np.abs(VariableGoal(name, "reach", centre, 1.0, scale).error(goal_values))
    tolerance = float(max(np.quantile(err, quantile), 1e-3))
    return VariableGoal(name, role, round(centre, 4), round(tolerance, 4), scale)


def _centre(name: str, values: np.ndarray, fallback: float) -> float:
    values = values[np.isfinite(values)]
    if values.size == 0:
        return fallback
    if name in ANGULAR:
        return float(np.angle(np.mean(np.exp(1j * values))))
    return float(np.median(values))


def _explained(
    space_index: int, goal_bin: int, episode: EpisodeBins, labels: np.ndarray, window: int
) -> np.ndarray:
    """One episode's remarkable samples of the events that reached the chosen goal: every
    remarkable sample within one window of one that reached it."""
    hits = labels & episode.countable[space_index] & (episode.joint[space_index] == goal_bin)
    near = hits.copy()
    for d in range(1, window + 1):
        near[d:] |= hits[:-d]
        near[:-d] |= hits[d:]
    return near & labels


def _first_valid(scores, data, remarkable, watch, config, name, behavior):
    """The chosen space and its spec, skipping spaces in which no variable was *reached*
    (every variable arbitrary: nothing for a module to achieve)."""
    remaining = list(scores)
    while True:
        chosen = choose(remaining, config)
        if chosen is None:
            return None, None
        try:
            return chosen, make_spec(chosen, data, remarkable, watch, config, name, behavior)
        except ValueError:
            remaining.remove(chosen)


@dataclass
class _RoundState:
    """One round's labels and histograms, valid while the earlier rounds' choices (`key`: their
    spaces and goal bins) stay what they were."""

    key: tuple[tuple[tuple[str, ...], int], ...]
    histograms: SpaceHistograms
    labels: list[np.ndarray] = field(default_factory=list)


class OnlineDiscovery:
    """Discovery while the observer watches. `add` each episode as it ends: its bins, labels and
    surrogate offsets are computed and counted once. `result()` gives exactly what `discover`
    gives on the episodes so far, at the cost of the scoring plus the new episodes' counts: a
    later round's histograms (after a module explained its events away) are kept while the
    earlier rounds choose what they chose before, and recounted over every episode only when
    one of those choices changes."""

    def __init__(
        self,
        watch: WatchConfig,
        config: DiscoveryConfig,
        existing: list[ValueModule] | None = None,
        behavior: str = "",
        first_index: int = 1,
    ):
        self.watch, self.config = watch, config
        self.behavior, self.first_index = behavior, first_index
        self._modules = list(existing or [])
        self._spaces = CandidateSpaces(config.variables, config.max_size)
        self._rng = np.random.default_rng(config.seed)
        self._episodes: list[EpisodeBins] = []
        self._shifts: list[np.ndarray] = []
        self._remarkable: list[np.ndarray] = []
        self._rounds: list[_RoundState] = []

    def __len__(self) -> int:
        return len(self._episodes)

    def add(self, trace: EpisodeTrace) -> None:
        """Take in one watched episode (its remarkable samples under the fixed repertoire)."""
        window = self.watch.attention.window
        self._episodes.append(EpisodeBins(trace, self._spaces, window))
        self._shifts.append(surrogate_shifts(len(trace), self.config.surrogates, self._rng))
        self._remarkable.append(trace.remarkable(self._modules, self.watch))

    def result(self) -> DiscoveryResult:
        """The new modules warranted by the episodes so far, one round per module."""
        if not self._episodes:
            raise ValueError("discovery needs at least one watched episode, got none")
        data = _Data(self._episodes, self._spaces)
        result = DiscoveryResult(specs=[])
        key: tuple = ()
        previous = None
        while len(result.specs) < self.config.max_modules:
            state = self._round(len(result.specs), key, previous)
            labels = np.concatenate(state.labels)
            scores = state.histograms.scores(self.config.spread)
            name = f"LM{self.first_index + len(result.specs)}"
            chosen, spec = _first_valid(
                scores, data, labels, self.watch, self.config, name, self.behavior
            )
            result.rounds.append(Round(scores, chosen, spec, float(np.mean(labels))))
            if spec is None:
                break
            result.specs.append(spec)
            key = (*key, (chosen.space, chosen.goal_bin))
            previous = state
        return result

    def _round(self, index: int, key: tuple, previous: _RoundState | None) -> _RoundState:
        """Round `index` (after the choices `key`), brought up to date with every episode."""
        if index < len(self._rounds) and self._rounds[index].key == key:
            state = self._rounds[index]
        else:
            state = _RoundState(key, SpaceHistograms(self._spaces, self.config.surrogates))
            del self._rounds[index:]
            self._rounds.append(state)
        for i in range(len(state.labels), len(self._episodes)):
            if previous is None:
                labels = self._remarkable[i]
            else:
                space, goal = key[-1]
                before = previous.labels[i]
                labels = before & ~_explained(
                    self._spaces.index(space),
                    goal,
                    self._episodes[i],
                    before,
                    self.watch.attention.window,
                )
            state.labels.append(labels)
            state.histograms.add(self._episodes[i], labels, self._shifts[i])
        return state


def discover(
    traces: list[EpisodeTrace],
    watch: WatchConfig,
    config: DiscoveryConfig,
    existing: list[ValueModule] | None = None,
    behavior: str = "",
    first_index: int = 1,
) -> DiscoveryResult:
    """Find new modules in the watched `traces`, given the `existing` repertoire (all at once;
    `OnlineDiscovery` is the same, one episode at a time)."""
    online = OnlineDiscovery(watch, config, existing, behavior, first_index)
    for trace in traces:
        online.add(trace)
    return online.result()
