"""Direct whole-data-set forms of what the package computes per episode or vectorised, for the
tests to compare against: H1 and H2 by one bincount, surrogate labels by `np.roll` of each
episode, and the plug-in information of one table by its entropies."""

from __future__ import annotations

import itertools

import numpy as np

from learner.discovery.information import surrogate_shifts


def histograms(joint: np.ndarray, labels: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """H1 and H2 of joint bin indices (T,) (-1 = unobserved, skipped) and bool labels (T,)."""
    ok = joint >= 0
    return np.bincount(joint[ok], minlength=size), np.bincount(joint[ok & labels], minlength=size)


def circular_surrogates(
    labels: np.ndarray, starts: np.ndarray, count: int, rng: np.random.Generator
) -> np.ndarray:
    """(count, T) copies of `labels`, every episode (``starts[i]:starts[i+1]``) rolled by its
    own offset (drawn as the package draws them, `surrogate_shifts`, episode after episode)."""
    out = np.empty((count, labels.size), dtype=bool)
    for a, b in itertools.pairwise(starts):
        for k, shift in enumerate(surrogate_shifts(b - a, count, rng)):
            out[k, a:b] = np.roll(labels[a:b], shift)
    return out


def entropy(counts: np.ndarray) -> float:
    p = counts[counts > 0] / counts.sum()
    return float(-(p * np.log(p)).sum())


def mi_by_entropies(h1: np.ndarray, h2: np.ndarray) -> float:
    """H(X) + H(Y) - H(X, Y) from the (bins, 2) joint count table (0 without visits)."""
    joint = np.stack([h2, h1 - h2], axis=1).astype(float)
    if joint.sum() == 0:
        return 0.0
    return entropy(joint.sum(axis=1)) + entropy(joint.sum(axis=0)) - entropy(joint.ravel())
