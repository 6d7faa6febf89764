"""Measurement-noise scale of each observed variable, for normalising attention.

The reliability of a local linear model (eqs. 3-4 of the paper) compares the fit's parameter
variance with 1, so it depends on the units of the variable. Fixed physical ranges
(metres / 5, radians / pi) leave sigma^2 around 1e-4 and R stuck at 0.9999; dividing each
variable by a small multiple k of *its own measurement noise* puts the normalised residual
variance sigma_0^2 of a locally linear stretch near 1 / k^2 for every variable, which makes the
degree of attention comparable across variables and with the paper's threshold. This module
estimates that noise.

Choices:

- **Second differences.** ``d2[t] = x[t+1] - 2 x[t] + x[t-1]`` cancels any locally linear motion
  (the signal the attention model is looking for), so what remains is noise: for white Gaussian
  noise of std sigma, ``d2`` has std ``sigma * sqrt(6)``. Only triples with all three samples
  observed are used, so occlusion gaps (NaN) neither bias nor break the estimate.
- **Median, not standard deviation.** Kinks, contacts and the rare tracking glitch give a few
  large ``d2``; the median of ``|d2|`` ignores them. For a zero-mean Gaussian the median of the
  absolute value is ``Phi^-1(3/4) * std ~= 0.6745 * std``, hence
  ``sigma = median(|d2|) / (0.6745 * sqrt(6))``.
- **Angles.** Callers normally pass unwrapped angles, but an ``angular`` mask wraps ``d2`` to
  (-pi, pi] so raw wrapped bearings work too (a +-pi crossing adds exactly +-2 pi to one ``d2``).
- **Online variant.** :class:`RunningNoiseScale` keeps the last two samples and a log-spaced
  histogram of ``|d2|`` per variable (O(1) per sample, fixed memory). Its median is interpolated
  log-linearly inside the bin, so with the default 24 bins per decade (bin ratio 1.10) the
  quantisation error is well below 1 %.
- **Floor.** :func:`normalisation_scale` never returns less than a positive floor, so a noiseless
  (simulated, exact) variable does not divide by zero; a variable without any estimate (NaN)
  keeps a NaN scale, which the attention code treats as "cannot be normalised, excluded".
"""

from __future__ import annotations

import numpy as np

from learner.observe.attention import checked_angular_mask

__all__ = [
    "DEFAULT_SCALE_FLOOR",
    "RunningNoiseScale",
    "normalisation_scale",
    "robust_noise_std",
]

#: Phi^-1(3/4): median of |z| for a standard normal z (the usual "0.6745").
_MAD_TO_STD = 0.6744897501960817
#: std(d2) / sigma for white noise: Var(x1 - 2 x2 + x3) = (1 + 4 + 1) sigma^2.
_D2_GAIN = float(np.sqrt(6.0))
_D2_TO_STD = 1.0 / (_MAD_TO_STD * _D2_GAIN)

#: Default absolute floor of :func:`normalisation_scale`, in the variable's own units. 1e-6 is
#: far below any camera's noise in metres or radians, so it binds only for noiseless variables.
DEFAULT_SCALE_FLOOR = 1e-6


def _wrap(d: np.ndarray) -> np.ndarray:
    """Wrap angle differences to (-pi, pi]."""
    return d - 2.0 * np.pi * np.ceil((d - np.pi) / (2.0 * np.pi))


def robust_noise_std(
    x: np.ndarray, angular: np.ndarray | None = None, reference: np.ndarray | None = None
) -> np.ndarray:
    """Per-variable measurement-noise std of ``x`` (T, M) from the median of |second differences|.

    NaN samples are missing; only second differences whose three samples are all observed
    count. Columns flagged in ``angular`` have their second differences wrapped to (-pi, pi].
    With ``reference`` (T, M), a per-sample noise std predicted by a model, each second
    difference is divided by the reference at its middle sample, so the result is the ratio
    actual / predicted noise (a calibration factor of the model). Returns (M,); NaN for a
    variable without a single complete triple.
    """
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 2:
        raise ValueError(f"x must have shape (T, M), got {arr.shape}")
    if np.isinf(arr).any():
        raise ValueError("x contains +-inf; use NaN for missing samples")
    mask = checked_angular_mask(angular, arr.shape[1])
    out = np.full(arr.shape[1], np.nan)
    if arr.shape[0] < 3:
        return out
    d2 = arr[2:] - 2.0 * arr[1:-1] + arr[:-2]
    d2[:, mask] = _wrap(d2[:, mask])
    absd2 = np.abs(d2)
    if reference is not None:
        ref = np.asarray(reference, dtype=float)
        if ref.shape != arr.shape:
            raise ValueError(f"reference must have the shape of x {arr.shape}, got {ref.shape}")
        with np.errstate(divide="ignore", invalid="ignore"):
            absd2 = np.where(ref[1:-1] > 0, absd2 / ref[1:-1], np.nan)
    for m in range(arr.shape[1]):
        col = absd2[:, m]
        col = col[~np.isnan(col)]
        if col.size:
            out[m] = np.median(col) * _D2_TO_STD
    return out


class RunningNoiseScale:
    """Online version of :func:`robust_noise_std`: O(1) work and fixed memory per sample.

    Keeps the last two samples of each variable and a histogram of ``|d2|`` on log-spaced bins
    covering ``[lo, hi)`` with ``bins_per_decade`` bins per decade, plus an underflow bin
    ``[0, lo)`` and an overflow bin ``[hi, inf)``. The median is interpolated log-linearly inside
    its bin (linearly in the underflow bin; it saturates at ``hi`` in the overflow bin). The
    default range 1e-9..1e4 covers sub-micrometre to kilometre-scale noise in SI units.
    """

    def __init__(
        self,
        n_vars: int,
        angular: np.ndarray | None = None,
        lo: float = 1e-9,
        hi: float = 1e4,
        bins_per_decade: int = 24,
    ) -> None:
        if isinstance(n_vars, bool) or not isinstance(n_vars, (int, np.integer)):
            raise TypeError(f"n_vars must be an int, got {n_vars!r}")
        if n_vars < 1:
            raise ValueError(f"n_vars must be >= 1, got {n_vars}")
        if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 < lo < hi):
            raise ValueError(f"need 0 < lo < hi finite, got lo={lo!r}, hi={hi!r}")
        if isinstance(bins_per_decade, bool) or not isinstance(bins_per_decade, (int, np.integer)):
            raise TypeError(f"bins_per_decade must be an int, got {bins_per_decade!r}")
        if bins_per_decade < 1:
            raise ValueError(f"bins_per_decade must be >= 1, got {bins_per_decade}")
        self.n_vars = int(n_vars)
        self.angular = checked_angular_mask(angular, self.n_vars)
        self.lo = float(lo)
        self.hi = float(hi)
        self.bins_per_decade = int(bins_per_decade)
        self._log_lo = np.log10(self.lo)
        self._n_log_bins = int(np.ceil((np.log10(self.hi) - self._log_lo) * self.bins_per_decade))
        # column 0: underflow, 1..n_log_bins: log bins, n_log_bins + 1: overflow
        self._hist = np.zeros((self.n_vars, self._n_log_bins + 2), dtype=np.int64)
        self._rows = np.arange(self.n_vars)
        self._prev1 = np.full(self.n_vars, np.nan)  # x[t-1]
        self._prev2 = np.full(self.n_vars, np.nan)  # x[t-2]
        self._prev_ref = np.full(self.n_vars, np.nan)  # reference std of x[t-1]

    def new_episode(self) -> None:
        """Forget the last samples (keep the histogram): no triple spans two episodes."""
        self._prev1 = np.full(self.n_vars, np.nan)
        self._prev2 = np.full(self.n_vars, np.nan)
        self._prev_ref = np.full(self.n_vars, np.nan)

    @property
    def count(self) -> np.ndarray:
        """Number of second differences seen per variable, (M,)."""
        return self._hist.sum(axis=1)

    def update(self, x: np.ndarray, reference: np.ndarray | None = None) -> None:
        """Add one sample (M,); NaN entries are missing and break that variable's triples.

        With ``reference`` (M,), the model-predicted noise std of this sample, each |d2| is
        divided by the reference of the triple's middle sample (the previous one), exactly as
        `robust_noise_std` does."""
        arr = np.array(x, dtype=float)  # a copy: it is kept as the previous sample
        if arr.shape != (self.n_vars,):
            raise ValueError(f"x must have shape ({self.n_vars},), got {arr.shape}")
        if np.isinf(arr).any():
            raise ValueError("x contains +-inf; use NaN for missing samples")
        d2 = arr - 2.0 * self._prev1 + self._prev2
        d2[self.angular] = _wrap(d2[self.angular])
        if reference is not None:
            middle = self._prev_ref
            self._prev_ref = np.array(reference, dtype=float)
            with np.errstate(divide="ignore", invalid="ignore"):
                d2 = np.where(middle > 0, d2 / middle, np.nan)
        ok = ~np.isnan(d2)
        if ok.any():
            a = np.abs(d2[ok])
            with np.errstate(divide="ignore"):
                pos = (np.log10(a) - self._log_lo) * self.bins_per_decade
            idx = np.clip(np.floor(pos), -1, self._n_log_bins).astype(np.int64) + 1
            self._hist[self._rows[ok], idx] += 1
        self._prev2 = self._prev1
        self._prev1 = arr

    def extend(self, x: np.ndarray, reference: np.ndarray | None = None) -> None:
        """Add a run of samples (T, M) at once; the same as calling `update` on each row."""
        arr = np.asarray(x, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != self.n_vars:
            raise ValueError(f"x must have shape (T, {self.n_vars}), got {arr.shape}")
        if np.isinf(arr).any():
            raise ValueError("x contains +-inf; use NaN for missing samples")
        full = np.concatenate([self._prev2[None], self._prev1[None], arr])
        d2 = full[2:] - 2.0 * full[1:-1] + full[:-2]
        d2[:, self.angular] = _wrap(d2[:, self.angular])
        if reference is not None:
            ref = np.asarray(reference, dtype=float)
            middle = np.concatenate([self._prev_ref[None], ref[:-1]])
            with np.errstate(divide="ignore", invalid="ignore"):
                d2 = np.where(middle > 0, d2 / middle, np.nan)
            self._prev_ref = ref[-1].copy()
        ok = ~np.isnan(d2)
        with np.errstate(divide="ignore"):
            pos = (np.log10(np.abs(d2[ok])) - self._log_lo) * self.bins_per_decade
        idx = np.clip(np.floor(pos), -1, self._n_log_bins).astype(np.int64) + 1
        rows = np.broadcast_to(self._rows, d2.shape)[ok]
        np.add.at(self._hist, (rows, idx), 1)
        if len(arr) >= 2:
            self._prev2, self._prev1 = arr[-2].copy(), arr[-1].copy()
        elif len(arr) == 1:
            self._prev2, self._prev1 = self._prev1, arr[-1].copy()

    def std(self) -> np.ndarray:
        """Current noise-std estimate per variable, (M,); NaN before the first complete triple."""
        n = self._hist.sum(axis=1)
        out = np.full(self.n_vars, np.nan)
        cum = np.cumsum(self._hist, axis=1)
        for m in np.flatnonzero(n):
            half = 0.5 * n[m]
            i = int(np.searchsorted(cum[m], half))  # first bin whose cumulative count >= n/2
            below = cum[m, i - 1] if i > 0 else 0
            frac = (half - below) / self._hist[m, i]
            if i == 0:
                med = frac * self.lo
            elif i == self._n_log_bins + 1:
                med = self.hi
            else:
                med = 10.0 ** (self._log_lo + (i - 1 + frac) / self.bins_per_decade)
            out[m] = med * _D2_TO_STD
        return out


def normalisation_scale(
    std: np.ndarray, multiple: float = 3.0, floor: float = DEFAULT_SCALE_FLOOR
) -> np.ndarray:
    """Divisor for the attention model: ``max(multiple * std, floor)`` per variable.

    ``multiple = 3`` put the degree of attention's median near 0.09 and its 95th percentile near
    0.5 in a kinematic probe, the order of the paper's threshold of 0.2. ``floor`` (absolute, in
    the variable's units) keeps noiseless variables finite. NaN std (no estimate) stays NaN.
    """
    s = np.asarray(std, dtype=float)
    if not (np.isfinite(multiple) and multiple > 0):
        raise ValueError(f"multiple must be finite and > 0, got {multiple!r}")
    if not (np.isfinite(floor) and floor > 0):
        raise ValueError(f"floor must be finite and > 0, got {floor!r}")
    if np.isinf(s).any() or (s < 0).any():
        raise ValueError(f"std must be >= 0 and finite (NaN allowed), got {s!r}")
    return np.where(np.isnan(s), np.nan, np.maximum(multiple * s, floor))
