"""A recorded episode drawn again from its stored true states, phase labels and events.

It never re-simulates, so it shows exactly what was recorded, whatever the code has become
since (``msl-learn render-demo``).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from demonstrators.dataset import DemonstrationSet
from msl_env import SoccerConfig
from msl_env.video import replay


def episode_frames(dataset: DemonstrationSet, index: int, every: int = 1) -> Iterator[np.ndarray]:
    """The frames of episode `index`: its stored states, phase labels and events (lazy)."""
    episode = dataset.episode(index)
    names = dataset.metadata["phase_names"]
    labels = {a: [names[a][c] for c in codes.tolist()] for a, codes in episode.phases.items()}
    title = f"{dataset.behavior} #{index % dataset.n_episodes}"
    config = SoccerConfig.from_dict(dataset.metadata["env_config"])
    return replay(
        episode.states,
        config,
        events=episode.events,
        event_names=dataset.metadata["event_names"],
        labels=labels,
        title=title,
        every=every,
    )
