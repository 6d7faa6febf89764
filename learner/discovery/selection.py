"""Which state space and goal explain where attention peaks (paper III-E), one module at a time.

For every candidate space (all subsets of 1 to 3 candidate variables, `learner.discovery.binning`)
the observer finds the goal region most demonstrations arrive in at a remarkable sample
(`learner.discovery.goal_search`) and scores the space by the information between "remarkable
arrival" and "in that goal", corrected for chance (`learner.discovery.space_scores`). The
best space becomes a module with that goal. Three engineering choices make this robust; each is
documented with its measured effect in docs/method.md:

1. **Achievement.** A remarkable sample counts for a space only where the demonstrator has just
   arrived in it (`learner.discovery.arrivals`): a state passed through is not a goal, and
   without the test every remarkable point while the demonstrator stays at the ball (the end of
   the turn, the kick) would also vote for "at the ball", the goal of the approach. It is the
   option view of a module: a segment *reaches* its goal.
2. **Recurrence.** The goal is the region reached in the most *distinct demonstrations*, and a
   module is only made when that share clears `min_recurrence`: a goal is what the
   demonstrations have in common, not what one of them did often.
3. **One module at a time, its events explained away.** After a module is made, the remarkable
   samples of the events that reached its goal (every remarkable sample within one window of one
   that reached it) stop counting, and the next space is chosen from what is left, as a learned
   module suppresses a later behaviour's attention (`learner.observe.suppression`). Discovery stops
   when no space clears `min_information`.

A smaller space wins when it scores within `smaller_within` of the best: the paper's Table I
spaces have two or three variables and a fourth would only fit noise.

**Online.** `OnlineDiscovery` takes the episodes one at a time as the observer watches them:
each episode's arrival masks, remarkable labels and surrogate labels are computed once, when it
ends, so the observer can say after every episode whether a new module is warranted yet at the
cost of the scoring (one pass over the watched samples per space); `discover` is the same over a
finished set.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from learner.discovery.arrivals import EpisodeBins, WatchedSamples
from learner.discovery.binning import CandidateSpaces
from learner.discovery.config import DiscoveryConfig
from learner.discovery.goal_search import GoalRegion
from learner.discovery.goals import make_spec
from learner.discovery.information import rotate, surrogate_shifts
from learner.discovery.space_scores import LocatedGoals, SpaceScore, score_bins, score_goals
from learner.discovery.spec import ModuleSpec
from learner.observe.suppression import ValueModule
from learner.observe.watcher import EpisodeTrace, WatchConfig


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
    reason: str = ""
    """Why no further module is warranted, in one line ("nothing warranted yet" says why)."""


def score_spaces(
    traces: list[EpisodeTrace], labels: list[np.ndarray], config: DiscoveryConfig
) -> list[SpaceScore]:
    """Score every candidate space on its bins against the labels (one bool array per trace),
    each label counting wherever the space is observed, without the achievement test (the
    result of a behaviour, `learner.discovery.outcome`; modules are scored by
    `OnlineDiscovery`)."""
    spaces = CandidateSpaces(config.variables, config.max_size)
    rng = np.random.default_rng(config.seed)
    episodes = [EpisodeBins(trace, spaces) for trace in traces]
    surrogates = [
        surrogate_labels(episode, y, surrogate_shifts(len(episode), config.surrogates, rng))
        for episode, y in zip(episodes, labels, strict=True)
    ]
    return score_bins(
        WatchedSamples(episodes, spaces),
        np.concatenate(labels),
        np.concatenate(surrogates, axis=1),
        config.spread,
    )


def surrogate_labels(episode: EpisodeBins, labels: np.ndarray, shifts: np.ndarray) -> np.ndarray:
    """(len(shifts), T) one episode's `labels` rotated over its counted samples by each shift
    (the uncounted samples stay unlabelled): chance labels with the real ones' number, runs and
    clustering, unrelated to the state."""
    labels = np.asarray(labels)
    if labels.dtype != bool or labels.shape != (len(episode),):
        raise ValueError(
            f"labels must be bool of shape ({len(episode)},), got {labels.dtype} "
            f"of shape {labels.shape}"
        )
    out = np.zeros((len(shifts), len(episode)), dtype=bool)
    out[:, episode.counted] = rotate(labels[episode.counted], shifts)
    return out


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


def _explained(
    space_index: int, goal: GoalRegion, episode: EpisodeBins, labels: np.ndarray, window: int
) -> np.ndarray:
    """One episode's remarkable samples of the events that reached the chosen goal: every
    remarkable sample within one window of one that arrived in it."""
    hits = labels & episode.countable[space_index] & goal.contains(episode.features)
    near = hits.copy()
    for d in range(1, window + 1):
        near[d:] |= hits[:-d]
        near[:-d] |= hits[d:]
    return near & labels


def _first_valid(
    scores: list[SpaceScore],
    data: WatchedSamples,
    remarkable: np.ndarray,
    watch: WatchConfig,
    config: DiscoveryConfig,
    name: str,
    behavior: str,
    known: list[ModuleSpec],
) -> tuple[SpaceScore | None, ModuleSpec | None]:
    """The chosen space and its spec, skipping spaces in which no variable was *reached*
    (every variable arbitrary: nothing for a module to achieve) and spaces whose goal `repeats`
    one of the `known` modules' (the same goal with some of its variables unobserved)."""
    remaining = list(scores)
    while True:
        chosen = choose(remaining, config)
        if chosen is None:
            return None, None
        try:
            spec = make_spec(chosen, data, remarkable, watch, config, name, behavior)
        except ValueError:
            spec = None
        if spec is not None and not any(spec.repeats(k) for k in known):
            return chosen, spec
        remaining.remove(chosen)


def _why_none(
    scores: list[SpaceScore],
    labels: np.ndarray,
    config: DiscoveryConfig,
    watch: WatchConfig,
    found: list[ModuleSpec],
) -> str:
    """One line saying why no (further) module is warranted by these scores and labels."""
    if not labels.any():
        if found:
            return "the modules found explain every remarkable event"
        return (
            f"nothing remarkable: the attention never rose above {watch.threshold} while the "
            "demonstrator acted"
        )
    if not scores:
        return "no remarkable sample where the demonstrator had just reached a new state"
    best = scores[0]
    if best.corrected < config.min_information:
        return (
            f"the most informative space ({' + '.join(best.space)}) explains "
            f"{best.corrected:.4f} nats beyond chance, below the {config.min_information} a "
            "module needs"
        )
    informative = [s for s in scores if s.corrected >= config.min_information]
    recurrence = max(s.recurrence for s in informative)
    if recurrence < config.min_recurrence:
        return (
            f"the informative spaces reach their goal in at most {recurrence:.0%} of the "
            f"demonstrations, below the {config.min_recurrence:.0%} a module needs"
        )
    return "no informative space has a variable that the demonstrations reached"


@dataclass
class _RoundState:
    """One round's labels and surrogate labels per episode, valid while the earlier rounds'
    choices (`key`: their spaces and goal regions) stay what they were."""

    key: tuple[tuple[tuple[str, ...], GoalRegion], ...]
    labels: list[np.ndarray] = field(default_factory=list)
    surrogates: list[np.ndarray] = field(default_factory=list)


class OnlineDiscovery:
    """Discovery while the observer watches. `add` each episode as it ends: its arrival masks,
    labels and surrogate offsets are computed once. `result()` gives exactly what `discover`
    gives on the episodes so far, at the cost of the scoring plus the new episodes' labels: a
    later round's labels (after a module explained its events away) are kept while the earlier
    rounds choose what they chose before, and recomputed over every episode only when one of
    those choices changes."""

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
        self._known = [spec for spec in map(_spec_of, self._modules) if spec is not None]
        self._spaces = CandidateSpaces(config.variables, config.max_size)
        self._rng = np.random.default_rng(config.seed)
        self._episodes: list[EpisodeBins] = []
        self._shifts: list[np.ndarray] = []
        self._remarkable: list[np.ndarray] = []
        self._rounds: list[_RoundState] = []
        self._located = LocatedGoals()

    def __len__(self) -> int:
        return len(self._episodes)

    def add(self, trace: EpisodeTrace) -> None:
        """Take in one watched episode (its remarkable samples under the fixed repertoire)."""
        remarkable = trace.remarkable(self._modules, self.watch)
        episode = EpisodeBins(trace, self._spaces, self.watch, remarkable, self.config.arrival)
        self._episodes.append(episode)
        counted = int(episode.counted.sum())
        self._shifts.append(surrogate_shifts(counted, self.config.surrogates, self._rng))
        self._remarkable.append(remarkable)

    def result(self) -> DiscoveryResult:
        """The new modules warranted by the episodes so far, one round per module."""
        if not self._episodes:
            raise ValueError("discovery needs at least one watched episode, got none")
        data = WatchedSamples(self._episodes, self._spaces)
        result = DiscoveryResult(specs=[])
        key: tuple = ()
        previous = None
        while len(result.specs) < self.config.max_modules:
            state = self._round(len(result.specs), key, previous)
            labels = np.concatenate(state.labels)
            surrogates = np.concatenate(state.surrogates, axis=1)
            scores = score_goals(data, labels, surrogates, self.config.spread, self._located)
            name = f"LM{self.first_index + len(result.specs)}"
            chosen, spec = _first_valid(
                scores,
                data,
                labels,
                self.watch,
                self.config,
                name,
                self.behavior,
                [*self._known, *result.specs],
            )
            result.rounds.append(Round(scores, chosen, spec, float(np.mean(labels))))
            if spec is None:
                result.reason = _why_none(scores, labels, self.config, self.watch, result.specs)
                break
            result.specs.append(spec)
            key = (*key, (chosen.space, chosen.goal))
            previous = state
        else:
            result.reason = f"at most {self.config.max_modules} new modules per behaviour"
        self._located.decision_done()
        return result

    def _round(self, index: int, key: tuple, previous: _RoundState | None) -> _RoundState:
        """Round `index` (after the choices `key`), brought up to date with every episode."""
        if index < len(self._rounds) and self._rounds[index].key == key:
            state = self._rounds[index]
        else:
            state = _RoundState(key)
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
            state.surrogates.append(surrogate_labels(self._episodes[i], labels, self._shifts[i]))
        return state


def _spec_of(module: ValueModule) -> ModuleSpec | None:
    """A repertoire module's spec (a spec stands in for its untrained module)."""
    return module if isinstance(module, ModuleSpec) else getattr(module, "spec", None)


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
