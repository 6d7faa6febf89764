"""H1 and H2 of every candidate state space, accumulated one watched episode at a time.

Discovery (paper III-E, `learner.discovery.selection`) scores a candidate space by the information
between "remarkable" and "in bin x", from H1 (visits per bin) and H2 (remarkable visits per bin),
corrected by the H2 of circularly shifted labels (`learner.discovery.information`). Every one of
these counts is a sum over episodes, so the observer adds an episode's counts once, when the episode
ends, and a decision after the next episode costs that episode's counts plus the scoring rather than
a recount of everything watched so far. The episode, not the sample, is the unit because three of
its inputs are final only at the episode's end: the watcher finalises an episode's suppressed
attention then (a kick is recognised a few samples late), the achievement test of a sample looks
half an attention window ahead, and a surrogate rotates the episode's labels by an offset modulo its
length.

All spaces are counted together: one flat array holds every space's bins one after the other
(in `CandidateSpaces.spaces` order), and an episode's joint bins in every space come from one
integer matrix product (`CandidateSpaces.joints`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from learner.discovery.binning import CandidateSpaces, bin_indices
from learner.discovery.goal_search import GoalRegion, resolution
from learner.discovery.information import corrected_information, rotate
from learner.observe.features import ANGULAR, FEATURES
from learner.observe.motion import onsets
from learner.observe.watcher import EpisodeTrace, WatchConfig
from msl_env import wrap_angle

_ANGULAR = np.array([name in ANGULAR for name in FEATURES])

SMOOTHING = 5
"""Samples of the trailing median the achievement test reads (one noisy sample cannot flip
it)."""


@dataclass(frozen=True)
class SpaceScore:
    """A candidate space's corrected, raw and chance information, and (once searched,
    `learner.discovery.goal_search`) its goal region."""

    space: tuple[str, ...]
    corrected: float
    raw: float
    chance: float
    goal: GoalRegion | None = None

    @property
    def recurrence(self) -> float:
        """Share of the demonstrations that arrived in the goal (0 before it is searched)."""
        return self.goal.recurrence if self.goal is not None else 0.0


def settling(
    trace: EpisodeTrace, window: int, kick_gap: int, remarkable: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Per sample and variable (T, len(FEATURES)) of one episode: ``moved``, the variable changed
    by more than one resolution (`learner.discovery.goal_search.resolution`) since the segment
    began (the last remarkable sample or motion onset at least `window` samples earlier, or the
    episode's start), and ``settled``, it stays within its attention scale of its value for the
    next `window // 2` samples, or until the next kick (what the ball does after a kick is the
    kick's doing; the impulse lies up to `kick_gap` samples before the kick is recognised). Both
    on the trailing median of the features (one noisy sample cannot flip them); False where
    unobserved or where the episode ends before the state could be seen to hold."""
    w, h = window, window // 2
    smooth = _trailing_median(_unwrapped(trace.features), SMOOTHING)
    length = len(smooth)
    t = np.arange(length)
    kicks = np.flatnonzero(trace.kicks) - kick_gap
    next_kick = np.append(kicks, length + h)[np.searchsorted(kicks, t, side="right")]
    limit = np.minimum(t + h, next_kick - 1)  # the last sample the state must hold to
    events = remarkable | onsets(trace.moving)
    latest = np.maximum.accumulate(np.where(events, t, 0))
    start = np.where(t >= w, latest[np.maximum(t - w, 0)], 0)
    settled = (np.isfinite(smooth) & ((t + h < length) | (next_kick <= t + h))[:, None]).copy()
    with np.errstate(invalid="ignore"):
        change = np.abs(smooth - smooth[start])
        change[:, _ANGULAR] = np.abs(wrap_angle(change[:, _ANGULAR]))
        moved = change > _resolutions(smooth)
        for k in range(1, h + 1):
            later = np.minimum(t + k, length - 1)
            close = np.abs(smooth[later] - smooth) <= trace.scale
            settled &= close | (t + k > limit)[:, None]
    return moved, settled


def _resolutions(values: np.ndarray) -> np.ndarray:
    """(T, len(FEATURES)) the resolution of every value."""
    return np.stack([resolution(n, values[:, i]) for i, n in enumerate(FEATURES)], axis=1)


def entered(joint: np.ndarray, window: int) -> np.ndarray:
    """(..., T) along the last axis (one episode): the demonstrator has just *entered* this
    bin: it differs from the bin `window` samples earlier and is still the bin `window // 2`
    samples later (a state passed through on the way elsewhere is not a goal)."""
    w, h = window, window // 2
    out = np.zeros(joint.shape, dtype=bool)
    length = joint.shape[-1]
    if length > w + h:
        now, before, after = (
            joint[..., w : length - h],
            joint[..., : length - w - h],
            joint[..., w + h :],
        )
        out[..., w : length - h] = (now >= 0) & (before >= 0) & (now != before) & (after == now)
    return out


class EpisodeBins:
    """What discovery keeps of one watched episode: its features and their noise, per-feature
    bins, for every candidate space the joint bin (`joint`, -1 unobserved), the samples that
    count at all (`counted`: while the demonstrator acts, the statistics of the behaviour
    rather than of standing still before or after it), and where a label may count
    (`countable`). Watched with a `WatchConfig` (discovery), a label counts for a space where
    the demonstrator has just *arrived* there: the ``entry`` test (default) has it enter the
    space's bin, of the features' trailing median, within the last attention window and stay
    half a window (`entered`); the ``settle`` test has every variable of the space settle after
    at least one of them moved by a resolution (`settling`). Without one (the result of a
    behaviour), a label counts at every observed sample, all of them counted."""

    def __init__(
        self,
        trace: EpisodeTrace,
        spaces: CandidateSpaces,
        watch: WatchConfig | None = None,
        remarkable: np.ndarray | None = None,
        arrival: str = "entry",
    ):
        if len(trace.features) == 0:
            raise ValueError("a watched episode needs at least one sample, got an empty one")
        self.features = trace.features
        self.noise = trace.noise
        self.bins = bin_indices(trace.features)
        self.joint = spaces.joints(self.bins)
        self.countable = self.joint >= 0
        self.moved = np.zeros(trace.features.shape, dtype=bool)
        self.counted = np.ones(len(trace), dtype=bool)
        if watch is None:
            return
        self.counted = trace.acting(watch)
        window = watch.attention.window
        labels = np.zeros(len(trace), bool) if remarkable is None else remarkable
        self.moved, settled = settling(trace, window, watch.kick_gap, labels)
        if arrival == "entry":
            smooth = _trailing_median(_unwrapped(trace.features), SMOOTHING)
            smooth[:, _ANGULAR] = wrap_angle(smooth[:, _ANGULAR])
            self.countable &= entered(spaces.joints(bin_indices(smooth)), window)
        else:
            all_settled = settled.astype(np.int64) @ spaces.membership
            any_moved = self.moved.astype(np.int64) @ spaces.membership
            sizes = spaces.membership.sum(axis=0)
            self.countable &= ((all_settled == sizes) & (any_moved > 0)).T

    def __len__(self) -> int:
        return len(self.features)


class SpaceHistograms:
    """H1, H2 and the surrogates' H2 of every candidate space, summed over the episodes added so
    far (under one labelling)."""

    def __init__(self, spaces: CandidateSpaces, surrogates: int):
        self.spaces = spaces
        sizes = [spaces.size(space) for space in spaces.spaces]
        self.offsets = np.concatenate([[0], np.cumsum(sizes)])
        total = int(self.offsets[-1])
        self.h1 = np.zeros(total, dtype=np.int64)
        self.h2 = np.zeros(total, dtype=np.int64)
        self.chance_h2 = np.zeros((surrogates, total), dtype=np.int32)  # the big one: 4 bytes
        self.episodes = 0

    def add(self, episode: EpisodeBins, labels: np.ndarray, shifts: np.ndarray) -> None:
        """Count one episode's counted samples under bool `labels` (T,); `shifts` are its
        surrogate offsets over the counted samples."""
        labels = np.asarray(labels)
        if labels.dtype != bool or labels.shape != (len(episode),):
            raise ValueError(
                f"labels must be bool of shape ({len(episode)},), got {labels.dtype} "
                f"of shape {labels.shape}"
            )
        counted = episode.counted
        joint, labels = episode.joint[:, counted], labels[counted]
        flat = joint + self.offsets[:-1, None]
        self.h1 += np.bincount(flat[joint >= 0], minlength=self.h1.size)
        space, t = np.nonzero(episode.countable[:, counted])  # with achievement: the arrivals
        at = flat[space, t]
        hits = at[labels[t]]
        np.add.at(self.h2, hits, 1)
        surrogate, k = np.nonzero(rotate(labels, shifts)[:, t])
        np.add.at(self.chance_h2, (surrogate, at[k]), 1)
        self.episodes += 1

    def scores(self, spread: float) -> list[SpaceScore]:
        """Every space with a counted label, best corrected information first."""
        corrected, raw, chance = corrected_information(
            self.h1, self.h2, self.chance_h2, self.offsets, spread
        )
        scores = [
            SpaceScore(space, float(corrected[s]), float(raw[s]), float(chance[s]))
            for s, space in enumerate(self.spaces.spaces)
            if self.h2[self.offsets[s] : self.offsets[s + 1]].any()
        ]
        scores.sort(key=lambda s: -s.corrected)
        return scores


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
