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
from learner.discovery.information import corrected_information, rotate
from learner.observe.features import ANGULAR, FEATURES
from learner.observe.watcher import EpisodeTrace
from msl_env import wrap_angle

_ANGULAR = np.array([name in ANGULAR for name in FEATURES])

SMOOTHING = 5
"""Samples of the trailing median the achievement test bins (one noisy sample cannot flip it)."""


@dataclass(frozen=True)
class SpaceScore:
    """A candidate space's corrected, raw and chance information, and its goal bin: the bin
    reached in the most distinct episodes (ties: most samples), with that share of episodes."""

    space: tuple[str, ...]
    corrected: float
    raw: float
    chance: float
    goal_bin: int
    recurrence: float


def reached(joint: np.ndarray, window: int) -> np.ndarray:
    """(..., T) along the last axis (one episode): the demonstrator has just *reached* this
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
    bins, and for every candidate space the joint bin (`joint`, -1 unobserved) and where a label
    may count (`countable`): with an achievement `window`, where the demonstrator has just
    reached that bin (`reached`, of the bins of the features' trailing median) and it is
    observed; with None, wherever it is observed (the result of a behaviour)."""

    def __init__(self, trace: EpisodeTrace, spaces: CandidateSpaces, window: int | None):
        if len(trace.features) == 0:
            raise ValueError("a watched episode needs at least one sample, got an empty one")
        self.features = trace.features
        self.noise = trace.noise
        self.bins = bin_indices(trace.features)
        self.joint = spaces.joints(self.bins)
        self.countable = self.joint >= 0
        if window is not None:
            smooth = _trailing_median(_unwrapped(trace.features), SMOOTHING)
            smooth[:, _ANGULAR] = wrap_angle(smooth[:, _ANGULAR])
            self.countable &= reached(spaces.joints(bin_indices(smooth)), window)

    def __len__(self) -> int:
        return len(self.features)


class SpaceHistograms:
    """H1, H2, the surrogates' H2 and the distinct-episode goal counts of every candidate
    space, summed over the episodes added so far (under one labelling)."""

    def __init__(self, spaces: CandidateSpaces, surrogates: int):
        self.spaces = spaces
        sizes = [spaces.size(space) for space in spaces.spaces]
        self.offsets = np.concatenate([[0], np.cumsum(sizes)])
        total = int(self.offsets[-1])
        self.h1 = np.zeros(total, dtype=np.int64)
        self.h2 = np.zeros(total, dtype=np.int64)
        self.chance_h2 = np.zeros((surrogates, total), dtype=np.int32)  # the big one: 4 bytes
        self.distinct = np.zeros(total, dtype=np.int64)
        """Per bin: episodes with at least one counted label in it."""
        self.episodes = 0

    def add(self, episode: EpisodeBins, labels: np.ndarray, shifts: np.ndarray) -> None:
        """Count one episode under bool `labels` (T,); `shifts` are its surrogate offsets."""
        labels = np.asarray(labels)
        if labels.dtype != bool or labels.shape != (len(episode),):
            raise ValueError(
                f"labels must be bool of shape ({len(episode)},), got {labels.dtype} "
                f"of shape {labels.shape}"
            )
        flat = episode.joint + self.offsets[:-1, None]
        self.h1 += np.bincount(flat[episode.joint >= 0], minlength=self.h1.size)
        space, t = np.nonzero(episode.countable)  # with achievement: the arrivals only
        at = flat[space, t]
        hits = at[labels[t]]
        np.add.at(self.h2, hits, 1)
        self.distinct[np.unique(hits)] += 1
        surrogate, k = np.nonzero(rotate(labels, shifts)[:, t])
        np.add.at(self.chance_h2, (surrogate, at[k]), 1)
        self.episodes += 1

    def scores(self, spread: float) -> list[SpaceScore]:
        """Every space with a counted label, best corrected information first."""
        corrected, raw, chance = corrected_information(
            self.h1, self.h2, self.chance_h2, self.offsets, spread
        )
        scores = []
        for s, space in enumerate(self.spaces.spaces):
            a, b = self.offsets[s], self.offsets[s + 1]
            h2, distinct = self.h2[a:b], self.distinct[a:b]
            if not h2.any():
                continue
            goal = int(np.lexsort((h2, distinct))[-1])
            recurrence = float(distinct[goal]) / self.episodes
            scores.append(
                SpaceScore(
                    space, float(corrected[s]), float(raw[s]), float(chance[s]), goal, recurrence
                )
            )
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
