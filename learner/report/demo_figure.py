"""The sensor values of one observed demonstration, in the style of the paper's Fig. 3(b).

Three demonstrator-centric variables of the passer, computed by
`learner.observe.features.demonstrator_features` from the *observer's* observations, never the true
state: the figure shows what the learner has to work with, noise and occlusions included. Each is
normalised to [0, 1] over the episode, as the paper does, and drawn against control steps; the
true phase boundaries (the passer's own labels) are labelled vertical lines, so one sees whether
the variables change where the phases do. Passes show the receiver variables, shots the goal
variables. Angles are unwrapped first (a bearing crossing +-pi is not a jump); samples where an
object was not seen are gaps. Drawn with matplotlib's Agg canvas, no pyplot and no window.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from demonstrators.dataset import DemonstrationSet
from learner.observe.features import ANGULAR, Geometry, demonstrator_features, feature_index
from msl_env import SoccerConfig
from msl_env.files import atomic_open

VARIABLES: dict[str, tuple[str, ...]] = {
    "pass": ("ball_receiver_distance", "ball_receiver_angle", "ball_distance"),
    "shoot": ("ball_goal_distance", "ball_goal_angle", "ball_distance"),
}
"""The variables drawn per scenario (any scenario but ``shoot`` gets the pass variables)."""
CAPTIONS: dict[str, str] = {
    "ball_receiver_distance": "distance between ball and receiver",
    "ball_receiver_angle": "angle between ball and receiver",
    "ball_distance": "distance between passer and ball",
    "ball_goal_distance": "distance between ball and goal",
    "ball_goal_angle": "angle between ball and goal",
}


def sensor_series(dataset: DemonstrationSet, episode: int) -> dict[str, np.ndarray]:
    """Variable name -> (T,) its values over `episode`, normalised to [0, 1] (NaN: unseen)."""
    scenario = dataset.metadata["scenario"]
    names = VARIABLES["shoot" if scenario == "shoot" else "pass"]
    config = SoccerConfig.from_dict(dataset.metadata["env_config"])
    features = demonstrator_features(
        dataset.episode(episode).observations, "passer", geometry=Geometry.from_config(config)
    )
    return {name: _normalised(features[:, feature_index(name)], name in ANGULAR) for name in names}


def _normalised(x: np.ndarray, angular: bool) -> np.ndarray:
    out = x.astype(float)
    seen = ~np.isnan(out)
    if not seen.any():
        return out
    if angular:
        out[seen] = np.unwrap(out[seen])
    low, high = out[seen].min(), out[seen].max()
    return (out - low) / (high - low) if high > low else np.where(seen, 0.0, np.nan)


def phase_boundaries(
    dataset: DemonstrationSet, episode: int, agent: str = "passer"
) -> list[tuple[int, str]]:
    """(sample, phase) where `agent` enters each phase of `episode`, the start included."""
    labels = dataset.phase_labels(agent, episode)
    return [(t, p) for t, p in enumerate(labels) if t == 0 or p != labels[t - 1]]


def plot_demo(dataset: DemonstrationSet, episode: int, path: str | os.PathLike) -> Path:
    """Draw `episode` of `dataset` to `path` (format from the suffix, e.g. .png, .pdf, .svg),
    written atomically; returns the path."""
    path = Path(path)
    fig = Figure(figsize=(9.0, 4.0), layout="constrained")
    canvas = FigureCanvasAgg(fig)
    fmt = path.suffix.lstrip(".").lower()
    if fmt not in canvas.get_supported_filetypes():
        raise ValueError(
            f"cannot write a figure to {str(path)!r}: the suffix must be one of "
            f"{sorted(canvas.get_supported_filetypes())}"
        )
    series = sensor_series(dataset, episode)
    names = list(series)
    ax = fig.add_subplot()
    for name, values in series.items():
        ax.plot(np.arange(len(values)), values, label=CAPTIONS[name], linewidth=1.4)
    text_x = -np.inf
    for t, phase in phase_boundaries(dataset, episode):
        if t > 0:
            ax.axvline(t, color="0.4", linestyle="--", linewidth=0.8)
        text_x = max(t + 0.5, text_x + 0.02 * len(series[names[0]]))  # no overlapping labels
        ax.text(text_x, 1.03, phase, rotation=90, va="bottom", fontsize=8, color="0.25")
    ax.set_xlim(0, len(series[names[0]]) - 1)
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel(f"control step ({1000 * dataset.metadata['dt']:g} ms)")
    ax.set_ylabel("normalised sensor value")
    ax.set_title(
        f"{dataset.behavior} demonstration {episode % dataset.n_episodes}: "
        "the passer's variables as the observer saw them",
        pad=46,
    )
    ax.legend(loc="center left", fontsize=8)
    with atomic_open(path) as fh:
        fig.savefig(fh, format=fmt, dpi=120)
    return path
