"""Mutual information between "attention is high here" and "the state is in bin x" (paper III-E).

Discovery uses two bins per candidate space, in its goal region and elsewhere
(`learner.discovery.space_scores`); the estimate is the paper's for any bins. From the two
histograms of the paper, H1 (visits per bin) and H2 (visits with high attention per bin), the
joint distribution of X (the bin) and Y (attention above threshold) is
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

import numpy as np


def segment_information(h1: np.ndarray, h2: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """(R, S) I(X; Y) in nats of every segment ``offsets[s]:offsets[s + 1]`` of the bins (one
    candidate space each) under every labelling: `h1` (B,) visits per bin, `h2` (R, B) labelled
    visits per bin, one row per labelling. Only occupied bins are evaluated (an empty bin adds
    nothing), so the cost follows the data, not the number of bins."""
    h1 = np.asarray(h1)
    h2 = np.asarray(h2)
    if h2.ndim != 2 or h2.shape[1] != h1.size:
        raise ValueError(f"H2 must have shape (rows, {h1.size}), got {h2.shape}")
    offsets = np.asarray(offsets)
    if offsets[0] != 0 or offsets[-1] != h1.size or np.any(np.diff(offsets) < 0):
        raise ValueError(f"offsets must rise from 0 to {h1.size}, got {offsets.tolist()}")
    occupied = np.flatnonzero(h1)
    x1, x2 = h1[occupied], h2[:, occupied]
    if np.count_nonzero(h2) != np.count_nonzero(x2) or np.any(x2 > x1) or np.any(x2 < 0):
        raise ValueError("H2 must count a subset of H1's visits (0 <= H2 <= H1 per bin)")
    x1, x2 = x1.astype(float), x2.astype(float)
    bounds = np.searchsorted(occupied, offsets)
    sizes = np.diff(bounds)

    def per_segment(values: np.ndarray) -> np.ndarray:
        out = np.zeros((values.shape[0], len(sizes)))
        if occupied.size:
            out[:, sizes > 0] = np.add.reduceat(values, bounds[:-1][sizes > 0], axis=1)
        return out

    n = per_segment(x1[None])
    k = per_segment(x2)
    segment = np.repeat(np.arange(len(sizes)), sizes)
    total, share = n[0, segment], k[:, segment] / n[0, segment]
    px = x1 / total
    with np.errstate(divide="ignore", invalid="ignore"):
        p1, p0 = x2 / total, (x1 - x2) / total
        term1 = np.where(x2 > 0, p1 * np.log(p1 / (px * share)), 0.0)
        term0 = np.where(x1 > x2, p0 * np.log(p0 / (px * (1.0 - share))), 0.0)
    information = per_segment(term1 + term0)
    information[(k == 0) | (k == n)] = 0.0
    return information


def surrogate_shifts(length: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """(count,) random circular offsets of one episode of `length` samples (none drawn for an
    empty episode, so the generator's sequence depends only on the non-empty episodes)."""
    if length == 0:
        return np.zeros(count, dtype=np.int64)
    return rng.integers(length, size=count)


def rotate(labels: np.ndarray, shifts: np.ndarray) -> np.ndarray:
    """(len(shifts), T) copies of one episode's `labels`, each rotated by its shift."""
    length = labels.size
    idx = (np.arange(length)[None, :] - shifts[:, None]) % max(length, 1)
    return labels[idx]


def corrected_information(
    h1: np.ndarray,
    h2: np.ndarray,
    chance_h2: np.ndarray,
    offsets: np.ndarray,
    spread: float = 2.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per segment of the bins (a candidate space, see `segment_information`): (corrected, raw,
    chance) information from H1, H2 and the H2 of each surrogate labelling (rows of
    `chance_h2`, labels rotated by `rotate`): the raw plug-in MI minus the surrogates' mean +
    `spread` std."""
    raw = segment_information(h1, np.ravel(h2)[None], offsets)[0]
    chance = segment_information(h1, chance_h2, offsets)
    baseline = chance.mean(axis=0) + spread * chance.std(axis=0) if len(chance) else 0.0 * raw
    return raw - baseline, raw, baseline
