"""Figures in the style of the paper: attention over an observed episode (Figs. 4(a), 7(a)), the
information of each variable and chosen space (Figs. 4(b), 7(b)), and learning curves."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def attention_figure(
    A: np.ndarray,
    A_hat: np.ndarray,
    threshold: float,
    boundaries: list[tuple[int, str]],
    title: str,
    path: Path,
) -> Path:
    """A and the suppressed A_hat of one watched episode, the threshold, and the
    demonstrator's true phase boundaries (ground truth the learner never saw)."""
    fig, ax = plt.subplots(figsize=(9, 3.2))
    t = np.arange(len(A))
    ax.plot(t, A, color="0.7", lw=1, label="A (eq. 5)")
    ax.plot(t, A_hat, color="C3", lw=1.5, label="Â (eq. 9)")
    ax.axhline(threshold, color="k", ls=":", lw=1, label=f"threshold {threshold}")
    top = max(float(np.nanmax(A)) if len(A) else 1.0, threshold) * 1.05
    for step, label in boundaries:
        ax.axvline(step, color="C0", ls="--", lw=0.8)
        ax.text(step + 0.5, top * 0.95, label, fontsize=7, color="C0", va="top", rotation=90)
    ax.set_xlabel("step (20 Hz)")
    ax.set_ylabel("degree of attention")
    ax.set_ylim(0, top)
    ax.set_title(title)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def information_figure(
    single: dict[str, float], chosen: list[tuple[str, float]], title: str, path: Path
) -> Path:
    """Bias-corrected information of every single variable, and of each chosen space."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.6), gridspec_kw={"width_ratios": [3, 2]})
    names = list(single)
    a.bar(range(len(names)), [single[n] for n in names], color="C0")
    a.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize=7)
    a.axhline(0, color="k", lw=0.6)
    a.set_ylabel("corrected MI (nats)")
    a.set_title("each variable (first round)", fontsize=9)
    if chosen:
        b.bar(range(len(chosen)), [v for _, v in chosen], color="C3")
        b.set_xticks(
            range(len(chosen)), [n for n, _ in chosen], rotation=30, ha="right", fontsize=7
        )
    b.set_title("chosen spaces", fontsize=9)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def learning_curves(
    success: dict[str, list[tuple[float, float]]],
    returns: dict[str, list[tuple[float, float]]],
    xlabel: str,
    title: str,
    path: Path,
) -> Path:
    """Success rate (left) and mean return (right, for the learners that record it) against env
    steps (or episodes) per learner, from the same greedy evaluations."""
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 3.4))
    for ax, curves, ylabel in ((left, success, "success rate"), (right, returns, "mean return")):
        for name, points in curves.items():
            if points:
                x, y = zip(*points, strict=True)
                ax.plot(x, y, marker="o", label=name)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        if any(curves.values()):
            ax.legend(fontsize=8)
    left.set_ylim(-0.02, 1.02)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
