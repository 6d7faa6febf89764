"""GIFs of what the observer learned: each module acting, and the integrated behaviour.

The paper shows its learned behaviours as pictures (Figs. 5 and 6); a run shows them as GIFs in
``media/``: ``<module>.gif`` (the module from an observed-segment start) and ``<behavior>.gif``
(the hierarchy's first successful attempt among a few seeded ones, or its last attempt).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from learner.hierarchy import load_hierarchy
from learner.modules import BehaviorModule, load_module
from learner.practice import PracticeEnv
from msl_env import SoccerConfig
from msl_env.video import save_gif

if TYPE_CHECKING:
    from learner.loop import RunConfig, RunFolder


def module_frames(
    module: BehaviorModule,
    seed: int,
    env_config: SoccerConfig | None = None,
    start: str = "observed",
) -> list[np.ndarray]:
    """One greedy attempt of `module`, rendered."""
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


def render_behavior(
    folder: RunFolder, behavior: str, env_config: SoccerConfig, config: RunConfig, tries: int = 5
) -> None:
    """Write ``media/<module>.gif`` for the behaviour's new modules and ``media/<behavior>.gif``."""
    discovery = folder.read_json("discovery", f"{behavior}.json")
    for name in discovery["new"]:
        frames = module_frames(
            load_module(folder.repertoire, name), seed=config.seed, env_config=env_config
        )
        save_gif(frames, folder.path("media", f"{name}.gif"), fps=10)
    modules = [
        load_module(folder.repertoire, n)
        for n in folder.repertoire.names()
        if folder.repertoire.network_info(n).get("kind") == "mlp"
    ]
    hierarchy = load_hierarchy(
        folder.repertoire, behavior.upper(), modules, config.hierarchy, env_config, "rgb_array"
    )
    frames: list[np.ndarray] = []
    for k in range(tries):
        state, done = hierarchy.task.reset(50_000 + config.seed + k), False
        while not done:
            state, _, terminated, truncated, _ = hierarchy.task.step(hierarchy.choose(state))
            done = terminated or truncated
        frames = hierarchy.task.frames
        if hierarchy.task.success:
            break
    save_gif(frames[::2], folder.path("media", f"{behavior}.gif"), fps=10)
