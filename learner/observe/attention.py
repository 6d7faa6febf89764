"""Degree of attention: reliability of sliding local linear models (paper eqs. 1-5).

Each observed state variable m gets a local linear model ``x = a t + b`` fitted by least squares
to its last ``N`` samples. The fit's parameter variances (eqs. 1-2) give a reliability R_m
(eqs. 3-4) that is high while the trajectory is locally linear; the degree of attention
``A(t) = sum_m |R_m(t) - R_m(t-1)|`` (eq. 5) peaks where linearity breaks, i.e. at the
boundaries between sub-behaviours.

Choices the paper leaves open, made explicit here:

- **Time base.** Sample k of the window (k = 0 oldest .. N-1 newest) sits at
  ``t_k = (k - (N - 1)) * time_step``: the origin is the *newest* sample, so ``b`` is the
  model's current value and ``sigma_b`` its uncertainty, and ``time_step`` is the spacing in the
  chosen unit (1.0 = sample index, 0.05 = seconds at 20 Hz). Because the times are the same for
  every window, ``sigma^2 = sqrt(sigma_a^4 + sigma_b^4) = g * sigma_0^2`` with the constant
  ``g = sqrt(N^2 + S_tt^2) / (N S_tt - S_t^2)``: the time origin and unit only set ``g``
  (0.346 for N = 10, time_step = 1; 4.86 for time_step = 0.05), which is why they are parameters.
- **Normalisation.** The paper's sigma^2 is computed on normalised values ``x / scale_m``. Since
  ``sigma_0^2`` scales with ``scale^2``, we store the *raw* sigma^2 and divide by ``scale_m^2``
  only when turning it into R. The scale can therefore change at any time without creating
  attention: A(t) compares the windows t-1 and t both at the *current* scale. A NaN scale marks a
  variable that cannot be normalised (no noise estimate): its R is NaN and it never contributes.
  See :mod:`learner.observe.noise_scale` for the scale itself.
- **Missing samples (occlusion).** NaN is a missing sample (+-inf is rejected). A window with any
  NaN has undefined R (NaN), and a variable contributes to A(t) only when both windows t-1 and t
  are complete, so a gap can never create attention by itself: every A(t) that is computed is
  exactly the value the same complete windows would give without the gap. A(t) = 0 when no
  variable contributes.
- **Index convention.** Arrays are aligned to the newer sample: ``R[t]`` is the window ending at
  sample t and ``A[t]`` uses ``R[t]`` and ``R[t-1]`` (the paper's ``A(t)`` uses ``R(t+1)`` and
  ``R(t)``: same quantity, shifted by one to stay causal). ``A[0..N-1] = 0`` (warm-up).
- **Angles** are unwrapped before fitting, or a bearing crossing +-pi looks like a jump. Flag them
  with the ``angular`` mask. Unwrapping adds ``2 pi n`` with an integer turn count ``n`` that is
  updated by ``-ceil((d - pi) / 2 pi)`` per step (d = raw difference, i.e. the step is wrapped to
  (-pi, pi]) and restarts at 0 with every NaN-separated run. The batch code does this with
  integer cumulative sums (equal to ``np.unwrap`` on each run up to rounding), the online code
  step by step; both give bit-identical unwrapped values.
- **Precision.** The batch fit subtracts each window's mean and sums squared residuals, so a
  large offset or trend costs no precision. The online fit keeps the window sums
  ``S_x, S_xx, S_tx`` of the *detrended* values ``v = x - (ref_m + c_m (tau - tau_m))``, where
  the anchor line (value ``ref_m``, slope ``c_m`` per sample, anchor sample ``tau_m``) is the last
  exact fit of the window. ``sigma_0^2`` is invariant to subtracting any line, and with the line
  removed the sums are of residual size, so ``S_xx - b S_x - a S_tx`` does not cancel
  catastrophically on steady high-SNR ramps. The sums are updated in O(1) per sample; they are
  recomputed exactly from the ring buffer, re-anchoring the line, when a variable's window first
  becomes complete and then every :attr:`OnlineAttention.RECOMPUTE_EVERY` = 16 updates
  (amortised O(N / 16) per sample), which bounds round-off drift. A new run starts with the
  anchor at its first sample and slope 0.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

__all__ = [
    "AttentionConfig",
    "AttentionTrace",
    "OnlineAttention",
    "degree_of_attention",
    "reliability",
    "window_sigma2",
]

_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class AttentionConfig:
    """Parameters of the local linear model; they set the scale of R and of every threshold."""

    window: int = 10
    """Samples per local linear fit, N >= 3 (N - 2 degrees of freedom for sigma_0^2). 10 samples
    = 0.5 s at 20 Hz: enough degrees of freedom (8) that sigma_0^2 is not dominated by one noisy
    sample, short enough that a sub-behaviour of about a second is locally linear and a peak lands
    within 0.5 s of the boundary that caused it."""

    time_step: float = 1.0
    """Spacing of consecutive samples in the time unit of the fit, > 0. 1.0 measures time in
    samples (the kinematic probe's choice): sigma^2 is then mostly sigma_b^2, the uncertainty of
    the current value. 0.05 (seconds at 20 Hz) makes sigma_a^2 grow as 1 / time_step^2 and
    dominate, multiplying sigma^2 by 14 for N = 10, so every threshold would move with it."""

    change: str = "drop"
    """Which reliability changes count as attention: ``"drop"`` (default) sums only decreases,
    ``sum_m max(0, R_m(t-1) - R_m(t))``; ``"absolute"`` is eq. 5 as printed, ``sum_m |dR_m|``.
    A break in a trajectory shows first as a drop of R while the window straddles it; N samples
    later the window leaves the break and R *recovers*, which eq. 5 counts as a second, equally
    large peak one window after the boundary. Counting drops keeps one response per break, at
    the break (the measured effect: docs/method.md, section 3)."""

    def __post_init__(self) -> None:
        if self.change not in ("drop", "absolute"):
            raise ValueError(f"change must be 'drop' or 'absolute', got {self.change!r}")
        if isinstance(self.window, bool) or not isinstance(self.window, numbers.Integral):
            raise TypeError(f"window must be an int, got {self.window!r}")
        if self.window < 3:
            raise ValueError(f"window must be >= 3 (a line has 2 parameters), got {self.window}")
        if isinstance(self.time_step, bool) or not isinstance(self.time_step, numbers.Real):
            raise TypeError(f"time_step must be a real number, got {self.time_step!r}")
        if not (math.isfinite(self.time_step) and self.time_step > 0):
            raise ValueError(f"time_step must be finite and > 0, got {self.time_step!r}")

    @property
    def times(self) -> np.ndarray:
        """Times of the window's samples, oldest first; the newest sits at 0."""
        return (np.arange(self.window) - (self.window - 1)) * float(self.time_step)

    @property
    def sigma2_gain(self) -> float:
        """g in ``sigma^2 = g * sigma_0^2`` (eqs. 1, 2 and 4 with this window's fixed times)."""
        t = self.times
        s_tt = float(t @ t)
        d = self.window * s_tt - float(t.sum()) ** 2
        return math.hypot(self.window, s_tt) / d


@dataclass(frozen=True)
class AttentionTrace:
    """Batch result, all arrays aligned to the newer sample (row t = window ending at t)."""

    sigma2_raw: np.ndarray
    """(T, M) sigma^2 of eq. 4 on unnormalised values; NaN where the window is incomplete."""
    R: np.ndarray
    """(T, M) reliability (eq. 3) at the scale of its own time step; NaN where undefined."""
    A: np.ndarray
    """(T,) degree of attention (eq. 5); A[t] compares windows t-1 and t at scale[t]."""


def _as_series(x: np.ndarray) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 2 or arr.shape[1] < 1:
        raise ValueError(f"x must have shape (T, M) with M >= 1, got {arr.shape}")
    if np.isinf(arr).any():
        raise ValueError("x contains +-inf; use NaN for missing samples")
    return arr


def checked_angular_mask(angular: np.ndarray | None, n_vars: int) -> np.ndarray:
    """A copy of the bool mask (n_vars,) of angular variables (None: none), checked."""
    if angular is None:
        return np.zeros(n_vars, dtype=bool)
    mask = np.asarray(angular)
    if mask.dtype != np.bool_:
        raise TypeError(f"angular must be a boolean mask, got dtype {mask.dtype}")
    if mask.shape != (n_vars,):
        raise ValueError(f"angular must have shape ({n_vars},), got {mask.shape}")
    return mask.copy()


def _check_scale(scale: np.ndarray, n_vars: int, n_steps: int | None = None) -> np.ndarray:
    sc = np.asarray(scale, dtype=float)
    allowed = [(n_vars,)] if n_steps is None else [(n_vars,), (n_steps, n_vars)]
    if sc.shape not in allowed:
        raise ValueError(f"scale must have shape {' or '.join(map(str, allowed))}, got {sc.shape}")
    if np.isinf(sc).any() or (sc <= 0).any():
        raise ValueError(f"scale must be finite and > 0 (NaN = unusable variable), got {sc!r}")
    return sc.copy()


def _turn_steps(d: np.ndarray) -> np.ndarray:
    """Whole turns to remove from raw angle steps so they land in (-pi, pi]; 0 where NaN."""
    j = np.ceil((d - np.pi) / _TWO_PI)
    return np.where(np.isnan(j), 0.0, j)


def _unwrap_runs(x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Unwrap the ``mask`` columns of ``x`` (T, M) separately on each NaN-separated run."""
    out = x.copy()
    if not mask.any() or x.shape[0] == 0:
        return out
    a = x[:, mask]
    turns = np.zeros_like(a)
    turns[1:] = np.cumsum(_turn_steps(np.diff(a, axis=0)), axis=0)
    valid = ~np.isnan(a)
    start = valid.copy()
    start[1:] &= ~valid[:-1]
    first = np.maximum.accumulate(
        np.where(start, np.arange(a.shape[0])[:, None], 0), axis=0
    )  # index of the current run's first sample
    n = np.take_along_axis(turns, first, axis=0) - turns
    out[:, mask] = a + _TWO_PI * n
    return out


def window_sigma2(
    x: np.ndarray, config: AttentionConfig, angular: np.ndarray | None = None
) -> np.ndarray:
    """Raw sigma^2 (eq. 4 on unnormalised values) of the window ending at each sample.

    ``x`` is (T, M) with NaN for missing samples; returns (T, M), NaN where the window is
    incomplete (t < N - 1 or any NaN in it). Vectorised over time and variables.
    """
    arr = _as_series(x)
    u = _unwrap_runs(arr, checked_angular_mask(angular, arr.shape[1]))
    n = config.window
    out = np.full(arr.shape, np.nan)
    if arr.shape[0] < n:
        return out
    w = sliding_window_view(u, n, axis=0)  # (T - N + 1, M, N), oldest sample first
    tc = config.times - config.times.mean()
    xc = w - w.mean(axis=-1, keepdims=True)
    slope = (xc @ tc) / (tc @ tc)
    resid = xc - slope[..., None] * tc
    sigma0_2 = np.einsum("...k,...k->...", resid, resid) / (n - 2)
    out[n - 1 :] = config.sigma2_gain * sigma0_2
    return out


def _reliability(sigma2_raw: np.ndarray, scale2: np.ndarray) -> np.ndarray:
    """Eq. 3 from raw sigma^2 and scale^2; np.minimum propagates NaN (undefined stays NaN)."""
    return 1.0 - np.minimum(sigma2_raw / scale2, 1.0)


def reliability(sigma2_raw: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Reliability R = max(0, 1 - sigma2_raw / scale^2) (eq. 3); NaN stays NaN.

    ``sigma2_raw`` is (M,) or (T, M); ``scale`` is (M,) or, for (T, M) input, also (T, M).
    """
    s2 = np.asarray(sigma2_raw, dtype=float)
    if s2.ndim not in (1, 2) or s2.shape[-1] < 1:
        raise ValueError(f"sigma2_raw must have shape (M,) or (T, M), got {s2.shape}")
    if (s2 < 0).any() or np.isinf(s2).any():
        raise ValueError("sigma2_raw must be >= 0 and finite (NaN = undefined)")
    sc = _check_scale(scale, s2.shape[-1], s2.shape[0] if s2.ndim == 2 else None)
    return _reliability(s2, sc * sc)


def _attention(r_now: np.ndarray, r_prev: np.ndarray, change: str) -> np.ndarray:
    """Eq. 5 over the variables whose R is defined at both times (np.fmax drops NaN); with
    ``change="drop"`` only decreases of R count."""
    delta = r_prev - r_now if change == "drop" else np.abs(r_now - r_prev)
    return np.fmax(delta, 0.0).sum(axis=-1)


def degree_of_attention(
    x: np.ndarray,
    config: AttentionConfig,
    scale: np.ndarray,
    angular: np.ndarray | None = None,
) -> AttentionTrace:
    """Batch degree of attention of one episode ``x`` (T, M); ``scale`` is (M,) or (T, M)."""
    arr = _as_series(x)
    sc = _check_scale(scale, arr.shape[1], arr.shape[0])
    s2 = window_sigma2(arr, config, angular)
    sc2 = sc * sc
    r = _reliability(s2, sc2)
    a = np.zeros(arr.shape[0])
    if arr.shape[0] > 1:
        a[1:] = _attention(
            r[1:], _reliability(s2[:-1], sc2[1:] if sc.ndim == 2 else sc2), config.change
        )
    return AttentionTrace(sigma2_raw=s2, R=r, A=a)


class OnlineAttention:
    """Degree of attention one sample at a time, O(1) work per variable per sample.

    Gives the same numbers as :func:`degree_of_attention` (to round-off) on the same stream when
    :meth:`reset` is called where the batch episodes start. After each :meth:`update`,
    ``sigma2_raw`` (M,) holds the raw sigma^2 of the windows ending at that sample (NaN where
    incomplete) and :attr:`R` their reliability at the current scale.
    """

    RECOMPUTE_EVERY: ClassVar[int] = 16
    """Updates between exact recomputations (and re-anchoring) of the window sums."""

    def __init__(
        self,
        n_vars: int,
        config: AttentionConfig,
        scale: np.ndarray,
        angular: np.ndarray | None = None,
    ) -> None:
        if isinstance(n_vars, bool) or not isinstance(n_vars, numbers.Integral):
            raise TypeError(f"n_vars must be an int, got {n_vars!r}")
        if n_vars < 1:
            raise ValueError(f"n_vars must be >= 1, got {n_vars}")
        if not isinstance(config, AttentionConfig):
            raise TypeError(f"config must be an AttentionConfig, got {type(config).__name__}")
        self.n_vars = int(n_vars)
        self.config = config
        self._scale = _check_scale(scale, self.n_vars)
        self._scale2 = self._scale * self._scale
        self._angular = checked_angular_mask(angular, self.n_vars)
        self._any_angular = bool(self._angular.any())
        t = config.times
        self._times = t
        self._tc = t - t.mean()
        self._h = float(config.time_step)
        self._s_t = float(t.sum())
        self._s_tt = float(t @ t)
        self._d = config.window * self._s_tt - self._s_t**2
        self._gain = config.sigma2_gain
        self.reset()

    @property
    def scale(self) -> np.ndarray:
        """Current normalisation scale (M,) (a copy)."""
        return self._scale.copy()

    @property
    def R(self) -> np.ndarray:
        """Reliability (M,) of the last update's windows at the current scale; NaN if undefined."""
        return _reliability(self.sigma2_raw, self._scale2)

    def set_scale(self, scale: np.ndarray) -> None:
        """Change the normalisation; the next A compares both windows at the new scale."""
        self._scale = _check_scale(scale, self.n_vars)
        self._scale2 = self._scale * self._scale
        self._r_last = None

    def reset(self) -> None:
        """Start a new episode: clear the windows and unwrapping state, keep the scale."""
        m, n = self.n_vars, self.config.window
        self._buf = np.full((m, n), np.nan)  # unwrapped samples, ring slot = tau % N
        self._tau = 0  # index of the next sample in this episode
        self._run = np.zeros(m, dtype=np.int64)  # consecutive valid samples, capped at N
        self._ref = np.zeros(m)  # anchor line: value at sample _anchor ...
        self._slope = np.zeros(m)  # ... and slope per sample
        self._anchor = np.zeros(m, dtype=np.int64)
        self._sx = np.zeros(m)
        self._sxx = np.zeros(m)
        self._stx = np.zeros(m)
        self._last_raw = np.full(m, np.nan)
        self._turns = np.zeros(m)
        self.sigma2_raw = np.full(m, np.nan)
        self._r_last: np.ndarray | None = None  # R of sigma2_raw at the current scale

    def _detrend(self, u: np.ndarray, tau: int) -> np.ndarray:
        return (u - self._ref) - self._slope * (tau - self._anchor)

    def update(self, x: np.ndarray) -> float:
        """Add one sample (M,) (NaN = missing) and return the degree of attention A for it."""
        u = np.array(x, dtype=float)
        if u.shape != (self.n_vars,):
            raise ValueError(f"x must have shape ({self.n_vars},), got {u.shape}")
        valid = np.isfinite(u)
        all_valid = bool(valid.all())
        if not all_valid and np.isinf(u).any():
            raise ValueError("x contains +-inf; use NaN for missing samples")
        if self._any_angular:
            u = self._unwrap(u)
        full = self._slide(u, valid, all_valid)
        n = self.config.window
        a = (n * self._stx - self._s_t * self._sx) / self._d
        b = (self._s_tt * self._sx - self._s_t * self._stx) / self._d
        sigma0_2 = np.maximum((self._sxx - b * self._sx - a * self._stx) / (n - 2), 0.0)
        r_prev = self._r_last
        if r_prev is None:
            r_prev = _reliability(self.sigma2_raw, self._scale2)
        self.sigma2_raw = np.where(full, self._gain * sigma0_2, np.nan)
        self._r_last = _reliability(self.sigma2_raw, self._scale2)
        return float(_attention(self._r_last, r_prev, self.config.change))

    def _unwrap(self, u: np.ndarray) -> np.ndarray:
        """The angular entries of `u` unwrapped against the previous sample: the turn count n
        changes by -ceil((d - pi) / 2 pi) per step and restarts at 0 after a gap; it stays 0
        on non-angular columns, where adding 2 pi * 0 leaves u unchanged."""
        d = u - self._last_raw
        cont = self._angular & ~np.isnan(d)
        self._turns = np.where(cont, self._turns - np.ceil((d - np.pi) / _TWO_PI), 0.0)
        self._last_raw = u.copy()
        return u + _TWO_PI * self._turns

    def _slide(self, u: np.ndarray, valid: np.ndarray, all_valid: bool) -> np.ndarray:
        """Slide every window by one sample in O(1): drop the oldest sample of full windows,
        age all times by one step, add `u` at t = 0; a missing value empties its window.
        Returns which windows are now complete."""
        n, tau, slot = self.config.window, self._tau, self._tau % self.config.window
        was_full = self._run == n
        v_old = self._detrend(self._buf[:, slot], tau - n)
        if not (all_valid and was_full.all()):
            v_old = np.where(valid & was_full, v_old, 0.0)
        self._sx -= v_old
        self._sxx -= v_old * v_old
        self._stx -= v_old * self._times[0]
        self._stx -= self._h * self._sx
        start = valid & (self._run == 0)
        if start.any():
            self._ref[start] = u[start]
            self._slope[start] = 0.0
            self._anchor[start] = tau
        v = self._detrend(u, tau)
        if not all_valid:
            v[~valid] = 0.0
        self._sx += v
        self._sxx += v * v
        self._run += 1
        np.minimum(self._run, n, out=self._run)
        if not all_valid:
            missing = ~valid
            for arr in (self._sx, self._sxx, self._stx, self._run):
                arr[missing] = 0
        self._buf[:, slot] = u
        self._tau += 1
        full = self._run == n
        if self._tau % self.RECOMPUTE_EVERY == 0:
            self._reanchor(full)
        elif not was_full.all() and (full & ~was_full).any():
            self._reanchor(full & ~was_full)
        return full

    def _reanchor(self, lanes: np.ndarray) -> None:
        """Fit the complete windows of ``lanes`` exactly, anchor their line there, redo the sums."""
        n, tau = self.config.window, self._tau - 1  # tau of the newest sample
        w = self._buf[lanes][:, (self._tau + np.arange(n)) % n]  # oldest first
        slope_t = ((w - w.mean(axis=1, keepdims=True)) @ self._tc) / (self._tc @ self._tc)
        self._ref[lanes] = w.mean(axis=1) - slope_t * self._times.mean()  # fit's value at t=0
        self._slope[lanes] = slope_t * self._h
        self._anchor[lanes] = tau
        v = (w - self._ref[lanes, None]) - self._slope[lanes, None] * (np.arange(n) - (n - 1))
        self._sx[lanes] = v.sum(axis=1)
        self._sxx[lanes] = np.einsum("mk,mk->m", v, v)
        self._stx[lanes] = v @ self._times
