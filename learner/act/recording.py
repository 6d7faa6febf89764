"""Learned behaviours acting on the field, as frames: the pictures of the paper's Figs. 5-6.

`module_frames` renders one greedy attempt of a module in its practice env; `hierarchy_frames`
renders the integrated behaviour (the first successful attempt among a few seeded ones, or the
last one tried). `msl_env.video.save_gif` turns either into a GIF.
"""

from __future__ import annotations

import numpy as np

from learner.act.hierarchy import Hierarchy
from learner.act.modules import BehaviorModule
from learner.act.practice import PracticeEnv
from msl_env import SoccerConfig


def module_frames(
    module: BehaviorModule,
    seed: int,
    env_config: SoccerConfig | None = None,
    start: str = "observed",
) -> list[np.ndarray]:
    """One greedy attempt of `module` from a `start` ("observed" or "random"), rendered."""
    env = PracticeEnv(module.spec, env_config=env_config, render_mode="rgb_array")
    obs, _ = env.reset(seed=seed, options={"start": start})
    frames, done = [env.render()], False
    while not done:
        action = module.act_encoded(obs)
        obs, _, terminated, truncated, _ = env.step(action)
        frames.append(env.render())
        done = terminated or truncated
    env.close()
    return frames


def hierarchy_frames(hierarchy: Hierarchy, seed: int, tries: int = 1) -> list[np.ndarray]:
    """Greedy attempts of a hierarchy built with ``render_mode="rgb_array"`` from seeds `seed`,
    `seed + 1`, ...: the frames of the first successful one, or of the last."""
    frames: list[np.ndarray] = []
    for k in range(tries):
        state, done = hierarchy.task.reset(seed + k), False
        while not done:
            state, _, terminated, truncated, _ = hierarchy.task.step(hierarchy.choose(state))
            done = terminated or truncated
        frames = hierarchy.task.frames
        if hierarchy.task.success:
            break
    return frames
