"""Which state space and goal explain where attention peaks (paper III-E), one module at a time.

For every candidate space (all subsets of 1 to 3 candidate variables, `learner.binning`) the
observer builds H1 (visits per bin, over every watched sample) and H2 (remarkable samples per
bin) and scores the space by the mutual information between "remarkable" and "in bin x",
corrected for chance (`learner.information`). The best space becomes a module whose goal is
H2's most frequent bin. Three engineering choices make this robust; each is documented with its
measured effect in docs/method.md:

1. **Achievement.** A remarkable sample counts for a space only when its bin *in that space*
   changed within the last attention window and is still the same half a window later: the
   demonstrator has just arrived there and stays (a state passed through is not a goal). Without
   it, every remarkable point while the demonstrator stays at the ball (the end of the turn, the
   kick) would also vote for "at the ball", the goal of the approach, and the turn's own goal
   would never stand out. It is the option view of a module: a segment *reaches* its goal.
2. **Recurrence.** The goal bin is the one reached in the most *distinct demonstrations*
   (ties: most samples), and a module is only made when that share clears `min_recurrence`: a
   goal is what the demonstrations have in common, not what one of them did often.
3. **One module at a time, explained away by suppression.** After a module is made it joins the
   repertoire (its value is the spec's proxy until it is trained) and attention is suppressed
   with it (eqs. 6-9, with option termination) before the next space is chosen, exactly as a
   learned module would suppress a later behaviour's attention. Discovery stops when no space
   clears `min_information`.

A smaller space wins when it scores within `smaller_within` of the best: the paper's Table I
spaces have two or three variables and a fourth would only fit noise.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from learner.binning import CandidateSpaces, bin_centre, bin_indices
from learner.features import ANGULAR, FEATURES, feature_index
from learner.information import circular_surrogates, corrected_information
from learner.spec import ModuleSpec, VariableGoal
from learner.suppression import ValueModule
from learner.watcher import EpisodeTrace, WatchConfig
from msl_env import wrap_angle

_ANGULAR = np.array([name in ANGULAR for name in FEATURES])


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


@dataclass(frozen=True)
class SpaceScore:
    space: tuple[str, ...]
    corrected: float
    raw: float
    chance: float
    goal_bin: int
    recurrence: float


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


SMOOTHING = 5
"""Samples of the trailing median the achievement test bins (one noisy sample cannot flip it)."""


def _trailing_median(x: np.ndarray, k: int) -> np.ndarray:
    """Per column, the median of the last `k` samples (fewer at the start); angles by their
    circular mean would differ little over 5 samples, so a plain median of unwrapped values."""
    out = np.empty_like(x)
    padded = np.concatenate([np.repeat(x[:1], k - 1, axis=0), x])
    windows = np.lib.stride_tricks.sliding_window_view(padded, k, axis=0)
    with warnings.catch_warnings():  # all-NaN windows (an object unseen) stay NaN, silently
        warnings.simplefilter("ignore", RuntimeWarning)
        out[:] = (
            np.nanmedian(windows, axis=-1)
            if np.isnan(windows).any()
            else np.median(windows, axis=-1)
        )
    return out


class _Data:
    """Concatenated bins, labels and episode offsets of the watched traces."""

    def __init__(self, traces: list[EpisodeTrace], window: int):
        self.features = np.concatenate([t.features for t in traces])
        self.noise = np.concatenate([t.noise for t in traces])
        self.bins = bin_indices(self.features)
        smooth = np.concatenate(
            [_trailing_median(_unwrapped(t.features), SMOOTHING) for t in traces]
        )
        smooth[:, _ANGULAR] = wrap_angle(smooth[:, _ANGULAR])
        self.smooth_bins = bin_indices(smooth)
        self.starts = np.concatenate([[0], np.cumsum([len(t) for t in traces])])
        self.episode = np.repeat(np.arange(len(traces)), np.diff(self.starts))
        self.window = window
        self.n_episodes = len(traces)

    def changed(self, joint: np.ndarray) -> np.ndarray:
        """(T,) the demonstrator has just *reached* this joint bin (of smoothed values): it
        differs from the bin `window` samples earlier and is still the bin `window // 2` samples
        later (a state passed through on the way elsewhere is not a goal)."""
        w, h = self.window, self.window // 2
        out = np.zeros(len(joint), dtype=bool)
        for a, b in zip(self.starts[:-1], self.starts[1:], strict=True):
            if b - a > w + h:
                now, before, after = (
                    joint[a + w : b - h],
                    joint[a : b - w - h],
                    joint[a + w + h : b],
                )
                out[a + w : b - h] = (now >= 0) & (before >= 0) & (now != before) & (after == now)
        return out


def score_spaces(
    traces: list[EpisodeTrace],
    remarkable: list[np.ndarray],
    watch: WatchConfig,
    config: DiscoveryConfig,
    achievement: bool = True,
) -> list[SpaceScore]:
    """Score every candidate space against the labels (one bool array per trace); without
    `achievement` a label counts wherever it is (used for the result of a behaviour)."""
    data = _Data(traces, watch.attention.window)
    labels = np.concatenate(remarkable)
    rng = np.random.default_rng(config.seed)
    shifted = circular_surrogates(labels, data.starts, config.surrogates, rng)
    spaces = CandidateSpaces(config.variables, config.max_size)
    scores = []
    for space in spaces.spaces:
        joint, size = spaces.joint(data.bins, space)
        if achievement:
            arrived = data.changed(spaces.joint(data.smooth_bins, space)[0]) & (joint >= 0)
        else:
            arrived = joint >= 0
        y = labels & arrived
        if not y.any():
            continue
        corrected, raw, chance = corrected_information(
            joint, y, size, shifted & arrived, config.spread
        )
        goal, recurrence = _goal_bin(joint, y, data)
        scores.append(SpaceScore(space, corrected, raw, chance, goal, recurrence))
    scores.sort(key=lambda s: -s.corrected)
    return scores


def _goal_bin(joint: np.ndarray, y: np.ndarray, data: _Data) -> tuple[int, float]:
    """The bin reached in the most distinct demonstrations (ties: most samples), and the share."""
    bins, episodes = joint[y], data.episode[y]
    pairs = np.unique(np.stack([bins, episodes]), axis=1)
    distinct = np.bincount(pairs[0])
    samples = np.bincount(bins, minlength=len(distinct))
    best = int(np.lexsort((samples, distinct))[-1])
    return best, float(distinct[best]) / data.n_episodes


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
    traces: list[EpisodeTrace],
    remarkable: list[np.ndarray],
    watch: WatchConfig,
    config: DiscoveryConfig,
    name: str,
    behavior: str,
    achievement: bool = True,
) -> ModuleSpec:
    """Turn a chosen space into a module spec: goal centre and tolerance per variable from the
    remarkable samples that reached the goal bin, `arbitrary` where the goal value does not
    concentrate, and a value scale from the spread of the variable while watching."""
    data = _Data(traces, watch.attention.window)
    spaces = CandidateSpaces(config.variables, config.max_size)
    joint, _ = spaces.joint(data.bins, chosen.space)
    reached = np.concatenate(remarkable)
    if achievement:
        reached = reached & data.changed(spaces.joint(data.smooth_bins, chosen.space)[0])
    at_goal = reached & (joint == chosen.goal_bin)
    goal_bins = dict(
        zip(chosen.space, CandidateSpaces.unravel(chosen.space, chosen.goal_bin), strict=True)
    )
    variables = []
    for name_v in config.variables if achievement else chosen.space:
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
        role = _role(
            name_v, goal_b, in_space, goal_bins, data, reached, at_goal, config, achievement
        )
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
        episodes=len(traces),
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
    achievement: bool = True,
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
    if not achievement:
        return "reach"
    seen = at_goal & (data.bins[:, col] >= 0)
    moved = (
        float(np.mean(data.changed(data.smooth_bins[:, col].astype(np.int64))[seen]))
        if seen.any()
        else 0.0
    )
    return "reach" if moved >= config.arbitrary_share else "keep"


def _spread(name: str, values: np.ndarray) -> float:
    """Median absolute deviation about the values' centre (circular for angles)."""
    x = values[np.isfinite(values)]
    if x.size == 0:
        return np.inf
    centre = _centre(name, x, float(np.median(x)))
    d = wrap_angle(x - centre) if name in ANGULAR else x - centre
    return float(np.median(np.abs(d)))


def _unwrapped(features: np.ndarray) -> np.ndarray:
    """Angles unwrapped along time (NaN gaps kept), so a median does not average across +-pi."""
    out = features.copy()
    for col, name in enumerate(FEATURES):
        if name in ANGULAR:
            x = out[:, col]
            ok = ~np.isnan(x)
            if ok.any():
                x[ok] = np.unwrap(x[ok])
    return out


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
    chosen: SpaceScore,
    traces: list[EpisodeTrace],
    remarkable: list[np.ndarray],
    window: int,
    config: DiscoveryConfig,
) -> list[np.ndarray]:
    """Per trace: the remarkable samples of the events that reached the chosen goal (every
    remarkable sample within one window of a goal-reaching one)."""
    data = _Data(traces, window)
    spaces = CandidateSpaces(config.variables, config.max_size)
    joint, _ = spaces.joint(data.bins, chosen.space)
    labels = np.concatenate(remarkable)
    hits = (
        labels
        & data.changed(spaces.joint(data.smooth_bins, chosen.space)[0])
        & (joint == chosen.goal_bin)
    )
    out = []
    for (a, b), lab in zip(
        zip(data.starts[:-1], data.starts[1:], strict=True), remarkable, strict=True
    ):
        h = hits[a:b]
        near = h.copy()
        for d in range(1, window + 1):
            near[d:] |= h[:-d]
            near[:-d] |= h[d:]
        out.append(near & lab)
    return out


def _first_valid(scores, traces, remarkable, watch, config, name, behavior):
    """The chosen space and its spec, skipping spaces in which no variable was *reached*
    (every variable arbitrary: nothing for a module to achieve)."""
    remaining = list(scores)
    while True:
        chosen = choose(remaining, config)
        if chosen is None:
            return None, None
        try:
            return chosen, make_spec(chosen, traces, remarkable, watch, config, name, behavior)
        except ValueError:
            remaining.remove(chosen)


def discover(
    traces: list[EpisodeTrace],
    watch: WatchConfig,
    config: DiscoveryConfig,
    existing: list[ValueModule] | None = None,
    behavior: str = "",
    first_index: int = 1,
) -> DiscoveryResult:
    """Find new modules in the watched `traces`, given the `existing` repertoire."""
    modules: list[ValueModule] = list(existing or [])
    result = DiscoveryResult(specs=[])
    remarkable = [t.remarkable(modules, watch) for t in traces]
    while len(result.specs) < config.max_modules:
        share = float(np.mean(np.concatenate(remarkable)))
        scores = score_spaces(traces, remarkable, watch, config)
        name = f"LM{first_index + len(result.specs)}"
        chosen, spec = _first_valid(scores, traces, remarkable, watch, config, name, behavior)
        result.rounds.append(Round(scores, chosen, spec, share))
        if spec is None:
            break
        result.specs.append(spec)
        explained = _explained(chosen, traces, remarkable, watch.attention.window, config)
        remarkable = [r & ~e for r, e in zip(remarkable, explained, strict=True)]
    return result
