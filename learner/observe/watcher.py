"""Watching demonstrations: features, their noise, attention, suppression and motion cues.

For every watched sample the observer computes the demonstrator-centric variables
(`learner.observe.features`), their predicted noise (`learner.observe.feature_noise`), the degree of
attention (`learner.observe.attention`) with each variable normalised by ``scale_multiple`` times
its noise, and whether the demonstrator is acting or has just kicked (`learner.observe.motion`). The
suppression by existing modules (`learner.observe.suppression`) and by the innate kick turns A into
A_hat.

**Normalisation** (``normalisation``): ``"sensor-model"`` (default) uses the per-sample noise
predicted from the observer's own camera model, times a per-variable calibration factor (the
median ratio of actual to predicted second differences) learned from the episodes watched
*before* the current one (1 for the first); ``"empirical"`` uses one global robust noise level
per variable from second differences, as in the DESIGN notes' kinematic probe (an ablation).

**Hindsight** (``hindsight``): a learned module's evidence only counts on the way to its own
goal, which the observer knows once the episode ends.

**The innate kick** explains the break its impulse makes in the ball's trajectory: the
variables that involve the ball restart their local linear models at a recognised kick, exactly
as after an occlusion gap, so the launch itself raises no attention, while the variables that do
not involve the ball (the demonstrator's relation to the receiver and the goal) keep reporting
whatever the demonstrator itself does around the kick. The kick is recognised a few samples after
the impulse (the ball's tracked speed must rise), so the online watcher finalises an episode's
attention when the episode ends. The window after a recognised kick (the ball in flight, the
kicker coming to rest) is a consequence of the primitive and never counts as remarkable.

`watch_set` analyses a whole recorded set (vectorised per episode); `Watcher` does the same one
sample at a time and gives identical numbers (tested).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from learner.observe.attention import AttentionConfig, OnlineAttention, degree_of_attention
from learner.observe.feature_noise import CameraNoise, feature_noise_std
from learner.observe.features import (
    FEATURES,
    Geometry,
    OnlineFeatures,
    angular_mask,
    demonstrator_features,
    feature_index,
)
from learner.observe.motion import (
    MotionConfig,
    acting_mask,
    ball_released,
    kick_mask,
    motion_masks,
    rests,
    take_offs,
)
from learner.observe.noise_scale import RunningNoiseScale, normalisation_scale, robust_noise_std
from learner.observe.suppression import (
    OnlineSuppression,
    SuppressionConfig,
    ValueModule,
    suppress,
    value_traces,
)

_ANGULAR = angular_mask()
_GOAL_DISTANCE = feature_index("goal_distance")


@dataclass(frozen=True)
class WatchConfig:
    """How the observer watches; every field is a documented parameter of the method."""

    demonstrator: str = "passer"
    """The robot whose behaviour is learned."""
    receiver: str = "receiver"
    """The robot the `receiver_*` variables refer to."""
    attention: AttentionConfig = field(default_factory=AttentionConfig)
    """Window, time base and change rule of the local linear models."""
    normalisation: str = "sensor-model"
    """``"sensor-model"`` or ``"empirical"`` (see the module docstring)."""
    scale_multiple: float = 3.0
    """Each variable is divided by this multiple of its noise std before the fit."""
    threshold: float = 0.2
    """k of the paper: a sample is remarkable when A_hat > k (the paper's 0.2)."""
    suppression: SuppressionConfig = field(default_factory=SuppressionConfig)
    """Module reliability (eqs. 6-8) and its bound/termination choices."""
    motion: MotionConfig = field(default_factory=MotionConfig)
    """Acting and kick cues."""
    hindsight: bool = True
    """Recognition in hindsight: a module explains attention (suppresses it) only at samples
    after which the demonstrator reaches that module's goal later in the episode: a rising value
    alone is weak evidence, it also rises by chance near a goal (docs/method.md, section 4).
    The episode's suppressed attention is final when the episode ends (as for kicks)."""
    kick_gap: int = 4
    """Samples before a recognised kick over which the ball's variables restart their models
    (the impulse happened within them; the tracked speed needs them to rise)."""

    def __post_init__(self) -> None:
        if self.normalisation not in ("sensor-model", "empirical"):
            raise ValueError(
                f"normalisation must be 'sensor-model' or 'empirical', got {self.normalisation!r}"
            )
        if not self.scale_multiple > 0:
            raise ValueError(f"scale_multiple must be > 0, got {self.scale_multiple}")
        if not self.threshold > 0:
            raise ValueError(f"threshold must be > 0, got {self.threshold}")


@dataclass
class EpisodeTrace:
    """One watched demonstration, everything aligned to its samples."""

    features: np.ndarray
    """(T, F) demonstrator-centric variables."""
    noise: np.ndarray
    """(T, F) predicted noise std (calibration not applied)."""
    scale: np.ndarray
    """(T, F) normalisation used by the attention model."""
    A: np.ndarray
    """(T,) degree of attention before suppression."""
    moving: np.ndarray
    """(T,) the demonstrator moved or turned over the last motion window."""
    kicks: np.ndarray
    """(T,) a kick launched the ball at this sample."""
    translating: np.ndarray | None = None
    """(T,) the demonstrator translated over the last motion window (None: as `moving`)."""

    def __len__(self) -> int:
        return len(self.A)

    def suppressed(self, modules: list[ValueModule], config: WatchConfig) -> np.ndarray:
        """A_hat: attention suppressed by `modules` (eqs. 6-9), each module's evidence kept only
        where the demonstrator went on to reach that module's goal (`WatchConfig.hindsight`)."""
        if not modules:
            return self.A.copy()
        values, in_goal = value_traces(modules, self.features)
        if not config.hindsight:
            return suppress(self.A, values, in_goal, config.suppression).A_hat
        factor = np.ones(len(self))
        for v, g in zip(values, in_goal, strict=True):
            own = suppress(self.A, v[None], g[None], config.suppression).factor
            reached_later = np.flip(np.logical_or.accumulate(np.flip(g)))
            factor = np.minimum(factor, np.where(reached_later, own, 1.0))
        return factor * self.A

    def acting(self, config: WatchConfig) -> np.ndarray:
        """(T,) the demonstrator moves or turns within one motion window of the sample."""
        return acting_mask(self.moving, config.motion)

    def take_offs(self, config: WatchConfig) -> np.ndarray:
        """(T,) the last sample before each kick's impulse (`learner.observe.motion.take_offs`):
        the demonstrator invoked the innate kick there, so whatever it did before ended there."""
        return take_offs(self.features, self.kicks, config.motion, config.kick_gap)

    def ball_released(self, config: WatchConfig) -> np.ndarray:
        """(T,) from just after each take-off until the demonstrator has the ball within reach
        again (`learner.observe.motion.ball_released`): a kicker that backs off or turns away
        after its kick acts again, but the ball's roll to a teammate meanwhile is still the
        kick's consequence."""
        return ball_released(self.features, self.take_offs(config), config.motion)

    def after_kick(self, config: WatchConfig) -> np.ndarray:
        """(T,) what follows a kick until the demonstrator acts again: from just after its
        take-off (`take_offs`) to at least one attention window after the kick is recognised,
        and on until the demonstrator moves or turns over a motion window wholly after the
        take-off, or its next take-off. The ball rolls on, reaches a teammate, and the kicker
        comes to rest: consequences of the innate primitive rather than a sub-behaviour (the
        trailing motion cue and the acting dilation would otherwise count up to two motion
        windows of the roll as acting, and a ball reaching its receiver became a module)."""
        out = np.zeros(len(self), dtype=bool)
        launches = np.append(np.flatnonzero(self.take_offs(config)), len(self))
        for take_off, kick, following in zip(
            launches[:-1], np.flatnonzero(self.kicks), launches[1:], strict=True
        ):
            fresh = take_off + config.motion.window + 1  # its motion window starts after it
            moves = np.flatnonzero(self.moving[fresh:following])
            again = fresh + moves[0] if moves.size else following
            out[take_off + 1 : max(kick + config.attention.window + 1, again)] = True
        return out

    def goal_entries(self, modules: list[ValueModule], config: WatchConfig) -> np.ndarray:
        """(T,) samples at which the demonstrator entered the goal of one of `modules` from
        outside (outside for a whole termination hold before: observation noise makes the goal
        test flicker at its edge; so never within the first hold of an episode, where there is no
        such evidence): the end of a recognised behaviour."""
        out = np.zeros(len(self), dtype=bool)
        if not modules:
            return out
        hold = config.suppression.hold
        _, in_goal = value_traces(modules, self.features)
        for g in in_goal:
            recently_in = np.zeros(len(g), dtype=bool)
            recently_in[:hold] = True
            for d in range(1, hold + 1):
                recently_in[d:] |= g[:-d]
            out |= g & ~recently_in
        return out

    def arrivals(self, modules: list[ValueModule], config: WatchConfig) -> np.ndarray:
        """(T,) samples within one termination hold after a `goal_entries` sample: attention
        there is explained by the module whose behaviour just ended."""
        out = np.zeros(len(self), dtype=bool)
        for t in np.flatnonzero(self.goal_entries(modules, config)):
            out[t : t + config.suppression.hold + 1] = True
        return out

    def remarkable(self, modules: list[ValueModule], config: WatchConfig) -> np.ndarray:
        """(T,) bool: A_hat above the threshold while the demonstrator acts, the demonstrator
        coming to rest, or its kick's take-off (breaks in its own behaviour that the attention
        on its relations may be too noisy to see, or that the kick's own restart hides),
        outside the window that follows a kick and outside the arrivals at existing modules'
        goals."""
        above = self.suppressed(modules, config) > config.threshold
        return (
            ((above & self.acting(config)) | self.rests(config) | self.take_offs(config))
            & ~self.after_kick(config)
            & ~self.arrivals(modules, config)
        )

    def rests(self, config: WatchConfig) -> np.ndarray:
        """(T,) the samples where the demonstrator, seen, comes to rest (`learner.observe.motion
        .rests`), outside the window that follows a kick (the kicker coming to rest is the
        kick's consequence)."""
        seen = np.isfinite(self.features[:, _GOAL_DISTANCE])  # the demonstrator is seen
        translating = self.moving if self.translating is None else self.translating
        return rests(translating, seen, config.motion.window) & ~self.after_kick(config)


def _gamma(calibration: RunningNoiseScale) -> np.ndarray:
    """Per-variable actual/predicted noise ratio so far (1 where there is no data yet)."""
    ratio = calibration.std()
    return np.where(np.isfinite(ratio) & (ratio > 0), ratio, 1.0)


def watch_set(
    observations: list[np.ndarray],
    config: WatchConfig,
    camera: CameraNoise,
    geometry: Geometry | None = None,
) -> list[EpisodeTrace]:
    """Watch recorded episodes (each the observer's (T, D) observations) in order."""
    geometry = geometry or Geometry()
    feats = [
        demonstrator_features(o, config.demonstrator, config.receiver, geometry)
        for o in observations
    ]
    noise = [
        feature_noise_std(o, camera, config.demonstrator, config.receiver, geometry)
        for o in observations
    ]
    empirical = None
    if config.normalisation == "empirical":
        gap = np.full((1, len(FEATURES)), np.nan)
        empirical = robust_noise_std(
            np.concatenate([np.concatenate([f, gap]) for f in feats]), _ANGULAR
        )
    traces = []
    calibration = RunningNoiseScale(len(FEATURES), _ANGULAR)
    for obs, f, n in zip(observations, feats, noise, strict=True):
        if empirical is not None:
            scale = np.tile(normalisation_scale(empirical, config.scale_multiple), (len(f), 1))
        else:
            scale = _model_scale(n, _gamma(calibration), config.scale_multiple)
            calibration.new_episode()
            calibration.extend(f, reference=n)
        kicks = kick_mask(f, config.motion)
        A = degree_of_attention(
            _attention_input(f, kicks, config), config.attention, scale, _ANGULAR
        ).A
        moving, translating = motion_masks(obs, config.demonstrator, config.motion, geometry)
        traces.append(EpisodeTrace(f, n, scale, A, moving, kicks, translating))
    return traces


_BALL_VARIABLES = np.array([name.startswith("ball_") for name in FEATURES])
UNATTENDED = np.array([name.startswith(("own_goal", "ball_own_goal")) for name in FEATURES])
"""Variables the attention model leaves out: the own goal's. Both goals are fixed points on the
field's axis, so the demonstrator's relations to the two repeat one change (its own motion on
the field), and counting it twice doubled the attention's noise (docs/method.md, section 3);
they remain candidates of discovery."""


def _attention_input(features: np.ndarray, kicks: np.ndarray, config: WatchConfig) -> np.ndarray:
    """The attention model's input: the unattended variables missing throughout, the ball's
    around each recognised kick."""
    out = features.copy()
    out[:, UNATTENDED] = np.nan
    for t in np.flatnonzero(kicks):
        out[max(t - config.kick_gap, 0) : t + 1, _BALL_VARIABLES] = np.nan
    return out


def _model_scale(noise: np.ndarray, gamma: np.ndarray, multiple: float) -> np.ndarray:
    scale = normalisation_scale(noise * gamma, multiple)
    # a variable without a noise prediction (object unseen) cannot contribute anyway: any finite
    # positive scale keeps the attention code's validation happy
    return np.where(np.isfinite(scale), scale, 1.0)


class Watcher:
    """Online form of `watch_set`: `observe(obs)` per sample, `end_episode()` per episode.

    Attention and suppression run sample by sample (O(1) per variable); the acting cue needs the
    demonstrator's motion around a sample, so the per-sample remarkable labels and the
    histograms are committed when the episode ends (`end_episode` returns the trace)."""

    def __init__(
        self,
        config: WatchConfig,
        camera: CameraNoise,
        modules: list[ValueModule] | None = None,
        geometry: Geometry | None = None,
    ):
        if config.normalisation != "sensor-model":
            raise ValueError("the online watcher normalises by the sensor model only")
        self.config = config
        self.camera = camera
        self.geometry = geometry or Geometry()
        self.modules = list(modules or [])
        self._features = OnlineFeatures(config.demonstrator, config.receiver, self.geometry)
        self._calibration = RunningNoiseScale(len(FEATURES), _ANGULAR)
        self._gamma = np.ones(len(FEATURES))
        self._attention = OnlineAttention(
            len(FEATURES), config.attention, np.ones(len(FEATURES)), _ANGULAR
        )
        self._suppression = OnlineSuppression(len(self.modules), config.suppression)
        self.traces: list[EpisodeTrace] = []
        self._start_episode()

    def _start_episode(self) -> None:
        self._features.reset()
        self._attention.reset()
        self._suppression.reset()
        self._calibration.new_episode()
        self._obs: list[np.ndarray] = []
        self._rows: list[tuple[np.ndarray, np.ndarray, np.ndarray, float, float]] = []

    def observe(self, observation: np.ndarray) -> float:
        """One observer observation in; the suppressed attention of this sample out (before the
        kick explanation, which needs the ball's next samples)."""
        obs = np.asarray(observation, dtype=float)
        features = self._features.update(obs)
        noise = feature_noise_std(
            obs[None], self.camera, self.config.demonstrator, self.config.receiver, self.geometry
        )[0]
        self._calibration.update(features, reference=noise)
        scale = _model_scale(noise[None], self._gamma, self.config.scale_multiple)[0]
        self._attention.set_scale(scale)
        a = self._attention.update(np.where(UNATTENDED, np.nan, features))
        if self.modules:
            values, in_goal = value_traces(self.modules, features[None])
            a_hat = self._suppression.update(a, values[:, 0], in_goal[:, 0])
        else:
            a_hat = a
        self._obs.append(obs)
        self._rows.append((features, noise, scale, a, a_hat))
        return a_hat

    def end_episode(self) -> EpisodeTrace:
        """Close the episode: motion cues, trace; the calibration is refreshed for the next."""
        features, noise, scale, a, _ = (np.array(c) for c in zip(*self._rows, strict=True))
        obs = np.array(self._obs)
        kicks = kick_mask(features, self.config.motion)
        if kicks.any():  # finalise: the kick's restart of the ball variables' models
            a = degree_of_attention(
                _attention_input(features, kicks, self.config),
                self.config.attention,
                scale,
                _ANGULAR,
            ).A
        moving, translating = motion_masks(
            obs, self.config.demonstrator, self.config.motion, self.geometry
        )
        trace = EpisodeTrace(features, noise, scale, a, moving, kicks, translating)
        self.traces.append(trace)
        self._gamma = _gamma(self._calibration)
        self._start_episode()
        return trace
