"""Where a remarkable sample may count for a candidate space: where the demonstrator arrives.

A remarkable sample (attention above threshold, `learner.observe.watcher`) votes for a space only
where the demonstrator has just *arrived* in it: a state passed through on the way elsewhere is
no goal, and without the test every remarkable sample while the demonstrator stays at the ball
(the end of the turn, the kick) would also vote for "at the ball", the approach's goal. Two tests
of an arrival, per sample and space, on the trailing median of the features (one noisy sample
cannot flip them):

- ``entry`` (`entered`): the space's fixed bin (`learner.discovery.binning`) changed within the
  last attention window and is still the same half a window later;
- ``settle`` (`settling`): one of the space's variables moved by a resolution since the segment
  began and all of them hold still for half a window (or until the next kick): a goal deep
  inside a wide bin (a stand-off two metres from a teammate) is entered long before the
  arrival, but it settles at the arrival.

A space with a ball variable takes no arrival after the demonstrator's kick until it has the ball
within reach again (`EpisodeTrace.ball_released`): where the ball rolls meanwhile is the kick's
doing, even when the kicker backs off or turns away and so acts again. A variable of the ball
alone (`learner.observe.features.BALL_ONLY`: its distance to a teammate or a goal) moves by the
demonstrator's doing only while the ball is within its reach, and a space of such variables
only arrives there: a ball rolled by a teammate changes them whatever the demonstrator does
(watching receptions, its roll away from the passer was the first module found at every
recording seed).

The default counts an arrival by either test (`DiscoveryConfig.arrival`; docs/method.md section 6
compares the three). `EpisodeBins` keeps one episode's masks; `WatchedSamples` concatenates them
over the episodes watched so far.
"""

from __future__ import annotations

import warnings

import numpy as np

from learner.discovery.binning import CandidateSpaces, bin_indices
from learner.discovery.goal_search import resolution
from learner.observe.features import ANGULAR, BALL_ONLY, FEATURES
from learner.observe.motion import onsets, within_reach
from learner.observe.watcher import EpisodeTrace, WatchConfig
from msl_env import wrap_angle

_ANGULAR = np.array([name in ANGULAR for name in FEATURES])
_BALL = np.array([name.startswith("ball_") for name in FEATURES], dtype=np.int64)
_BALL_ONLY = np.array([name in BALL_ONLY for name in FEATURES])

SMOOTHING = 5
"""Samples of the trailing median the achievement test reads (one noisy sample cannot flip
it)."""


def settling(
    trace: EpisodeTrace, watch: WatchConfig, remarkable: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Per sample and variable (T, len(FEATURES)) of one episode: ``moved``, the variable changed
    by more than one resolution (`learner.discovery.goal_search.resolution`) since the segment
    began (the last remarkable sample or motion onset at least one attention window earlier, or
    the episode's start; a variable of the ball alone, only by the changes while the ball was
    within the demonstrator's reach), and ``settled``, it stays within its attention scale of its
    value for the next half window (or to the episode's end, if sooner), or until the next
    kick's take-off (`EpisodeTrace.take_offs`: what the ball does after it is the kick's doing).
    Both on the trailing median of the features (one noisy sample cannot flip them); False where
    unobserved and at the last sample (nothing after it to tell)."""
    w = watch.attention.window
    h = w // 2
    smooth = _trailing_median(_unwrapped(trace.features), SMOOTHING)
    length = len(smooth)
    t = np.arange(length)
    take_off = np.flatnonzero(trace.take_offs(watch))
    next_take_off = np.append(take_off, length + h)[np.searchsorted(take_off, t)]
    limit = np.minimum(t + h, next_take_off)  # the last sample the state must hold to
    events = remarkable | onsets(trace.moving)
    latest = np.maximum.accumulate(np.where(events, t, 0))
    start = np.where(t >= w, latest[np.maximum(t - w, 0)], 0)
    settled = (np.isfinite(smooth) & (t + 1 < length)[:, None]).copy()
    path = _by_the_demonstrator(smooth, within_reach(trace.features, watch.motion))
    with np.errstate(invalid="ignore"):
        change = np.abs(path - path[start])
        change[:, _ANGULAR] = np.abs(wrap_angle(change[:, _ANGULAR]))
        moved = change > _resolutions(smooth, trace.noise)
        for k in range(1, h + 1):
            later = np.minimum(t + k, length - 1)
            close = np.abs(smooth[later] - smooth) <= trace.scale
            settled &= close | (t + k > limit)[:, None]
    return moved, settled


def _by_the_demonstrator(smooth: np.ndarray, near: np.ndarray) -> np.ndarray:
    """`smooth` with each variable of the ball alone (`BALL_ONLY`) replaced by the sum of its
    changes while the ball stayed within the demonstrator's reach (`near`, at both ends of a
    step): how far the demonstrator moved it. Its changes meanwhile (a teammate's pass rolling)
    are not the demonstrator's doing."""
    path = smooth.copy()
    step = np.diff(smooth[:, _BALL_ONLY], axis=0) * (near[1:] & near[:-1])[:, None]
    path[1:, _BALL_ONLY] = np.nancumsum(step, axis=0)
    path[0, _BALL_ONLY] = 0.0
    seen = np.isfinite(smooth[:, _BALL_ONLY])
    path[:, _BALL_ONLY] = np.where(seen, path[:, _BALL_ONLY], np.nan)
    return path


def _resolutions(values: np.ndarray, noise: np.ndarray) -> np.ndarray:
    """(T, len(FEATURES)) the resolution of every value, seen with its predicted noise."""
    return np.stack(
        [resolution(n, values[:, i], noise[:, i]) for i, n in enumerate(FEATURES)], axis=1
    )


def entered(joint: np.ndarray, window: int) -> np.ndarray:
    """(..., T) along the last axis (one episode): the demonstrator has just *entered* this
    bin: it differs from the bin `window` samples earlier and is still the bin `window // 2`
    samples later, or at the episode's last sample if that comes sooner (a demonstration may end
    the moment its result is reached; a state passed through on the way elsewhere is no
    goal). The very last sample has nothing after it to tell."""
    w, h = window, window // 2
    out = np.zeros(joint.shape, dtype=bool)
    length = joint.shape[-1]
    if length > w + 1:
        now, before = joint[..., w : length - 1], joint[..., : length - 1 - w]
        after = joint[..., np.minimum(np.arange(w, length - 1) + h, length - 1)]
        out[..., w : length - 1] = (now >= 0) & (before >= 0) & (now != before) & (after == now)
    return out


class EpisodeBins:
    """What discovery keeps of one watched episode: its features and their noise, per-feature
    bins, for every candidate space the joint bin (`joint`, -1 unobserved) and whether it is
    seen (`observed`), the samples that count at all (`counted`: while the demonstrator acts,
    the statistics of the behaviour rather than of standing still before or after it), and
    where a label may count (`countable`). Watched with a `WatchConfig` (discovery), a label
    counts for a space where the demonstrator has just arrived there, by the `arrival` test
    (``entry``, ``settle`` or ``either``, this module's docstring). Without one (the result of
    a behaviour), a label counts at every observed sample, all of them counted."""

    def __init__(
        self,
        trace: EpisodeTrace,
        spaces: CandidateSpaces,
        watch: WatchConfig | None = None,
        remarkable: np.ndarray | None = None,
        arrival: str = "either",
    ):
        if len(trace.features) == 0:
            raise ValueError("a watched episode needs at least one sample, got an empty one")
        self.features = trace.features
        self.noise = trace.noise
        self.bins = bin_indices(trace.features)
        self.joint = spaces.joints(self.bins)
        self.observed = self.joint >= 0
        self.countable = self.observed.copy()
        self.moved = np.zeros(trace.features.shape, dtype=bool)
        self.counted = np.ones(len(trace), dtype=bool)
        if watch is None:
            return
        self.counted = trace.acting(watch)
        window = watch.attention.window
        labels = np.zeros(len(trace), bool) if remarkable is None else remarkable
        self.moved, settled = settling(trace, watch, labels)
        arrived = np.zeros_like(self.countable)
        if arrival in ("entry", "either"):
            smooth = _trailing_median(_unwrapped(trace.features), SMOOTHING)
            smooth[:, _ANGULAR] = wrap_angle(smooth[:, _ANGULAR])
            arrived |= entered(spaces.joints(bin_indices(smooth)), window)
        if arrival in ("settle", "either"):
            all_settled = settled.astype(np.int64) @ spaces.membership
            any_moved = self.moved.astype(np.int64) @ spaces.membership
            sizes = spaces.membership.sum(axis=0)
            arrived |= ((all_settled == sizes) & (any_moved > 0)).T
        self.countable &= arrived
        self.countable[_BALL @ spaces.membership > 0] &= ~trace.ball_released(watch)
        near = within_reach(trace.features, watch.motion)
        self.countable[(~_BALL_ONLY).astype(np.int64) @ spaces.membership == 0] &= near

    def __len__(self) -> int:
        return len(self.features)


class WatchedSamples:
    """The watched episodes' masks and values, concatenated: the arrivals of every space, and the
    values a chosen space's goal is made of."""

    def __init__(self, episodes: list[EpisodeBins], spaces: CandidateSpaces):
        self.spaces = spaces
        self.features = np.concatenate([e.features for e in episodes])
        self.noise = np.concatenate([e.noise for e in episodes])
        self.moved = np.concatenate([e.moved for e in episodes])
        self.counted = np.concatenate([e.counted for e in episodes])
        self.joint = np.concatenate([e.joint for e in episodes], axis=1)
        self.observed = np.concatenate([e.observed for e in episodes], axis=1)
        self.countable = np.concatenate([e.countable for e in episodes], axis=1)
        self.episode = np.concatenate([np.full(len(e), i) for i, e in enumerate(episodes)])
        self.n_episodes = len(episodes)

    def reached(self, space: tuple[str, ...]) -> np.ndarray:
        """(N,) the demonstrator has just arrived in `space` (`EpisodeBins.countable`)."""
        return self.countable[self.spaces.index(space)]

    def arrivals(self, space: tuple[str, ...], labels: np.ndarray) -> np.ndarray:
        """The samples at which a label counts for `space`: labelled, and arrived there."""
        return np.flatnonzero(labels & self.reached(space))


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
