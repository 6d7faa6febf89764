"""Mutual information between "attention is high here" and "the state is in bin x" (paper III-E).

From the two histograms of the paper, H1 (visits per bin) and H2 (visits with high attention
per bin), the joint distribution of X (the bin) and Y (attention above threshold) is
``p(x, 1) = H2 / n``, ``p(x, 0) = (H1 - H2) / n``, and

    I(X; Y) = sum_x sum_y p(x, y) log(p(x, y) / (p(x) p(y)))   [nats].

**Bias.** The plug-in estimate grows with the number of occupied bins even when X and Y are
independent (Miller 1955: by about (bins - 1) / (2 n) for a binary Y), so a three-variable space
would always beat a one-variable space. `corrected_information` subtracts what the same space
scores on *surrogate* labels: the attention sequence of every episode circularly shifted by a
random offset, which keeps the number, length and temporal clustering of high-attention runs and
the visit statistics, but breaks their relation to the state. The correction is the surrogates'
mean plus `spread` standard deviations, a one-sided significance margin, so a space scores above
zero only when it explains more than chance, and a larger space wins only when its extra
information exceeds its extra chance information.
"""

from __future__ import annotations

import itertools

import numpy as np


def mutual_information(h1: np.ndarray, h2: np.ndarray) -> float:
    """I(X; Y) in nats from visit counts `h1` and high-attention counts `h2` (same shape)."""
    if np.shape(h1) != np.shape(h2):
        raise ValueError(
            f"H1 and H2 must have the same shape, got {np.shape(h1)} and {np.shape(h2)}"
        )
    h1 = np.asarray(h1, dtype=float).ravel()
    h2 = np.asarray(h2, dtype=float).ravel()
    if np.any(h2 > h1) or np.any(h2 < 0):
        raise ValueError("H2 must count a subset of H1's visits (0 <= H2 <= H1 per bin)")
    n = h1.sum()
    k = h2.sum()
    if n == 0 or k == 0 or k == n:
        return 0.0
    joint = np.concatenate([h2, h1 - h2]) / n
    px = np.concatenate([h1, h1]) / n
    py = np.repeat([k / n, 1.0 - k / n], h1.size)
    nz = joint > 0
    return float(np.sum(joint[nz] * np.log(joint[nz] / (px[nz] * py[nz]))))


def histograms(joint: np.ndarray, labels: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """H1 and H2 of joint bin indices (T,) (-1 = unobserved, skipped) and bool labels (T,)."""
    ok = joint >= 0
    h1 = np.bincount(joint[ok], minlength=size)
    h2 = np.bincount(joint[ok & labels], minlength=size)
    return h1, h2


def circular_surrogates(
    labels: np.ndarray, starts: np.ndarray, count: int, rng: np.random.Generator
) -> np.ndarray:
    """(count, T) copies of `labels` with every episode (``starts[i]:starts[i+1]``) circularly
    shifted by its own random offset."""
    labels = np.asarray(labels, dtype=bool)
    out = np.empty((count, labels.size), dtype=bool)
    for a, b in itertools.pairwise(starts):
        length = b - a
        if length == 0:
            continue
        shifts = rng.integers(length, size=count)
        idx = (np.arange(length)[None, :] - shifts[:, None]) % length
        out[:, a:b] = labels[a:b][idx]
    return out


def corrected_information(
    joint: np.ndarray,
    labels: np.ndarray,
    size: int,
    surrogates: np.ndarray,
    spread: float = 2.0,
) -> tuple[float, float, float]:
    """(corrected, raw, chance) information of a space: raw plug-in MI minus the surrogates'
    mean + `spread` std. `surrogates` are (S, T) label copies (see `circular_surrogates`)."""
    h1, h2 = histograms(joint, labels, size)
    raw = mutual_information(h1, h2)
    ok = joint >= 0
    chance = [
        mutual_information(h1, np.bincount(joint[ok & s], minlength=size)) for s in surrogates
    ]
    baseline = float(np.mean(chance) + spread * np.std(chance)) if chance else 0.0
    return raw - baseline, raw, baseline
