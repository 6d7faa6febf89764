"""# Soccer (RoboCup Middle-Size League)

```python
from msl_env import soccer_v0
env = soccer_v0.parallel_env(scenario="pass", render_mode="rgb_array")
```

|                    |                                                          |
|--------------------|----------------------------------------------------------|
| Actions            | Continuous                                               |
| Parallel API       | Yes (native)                                             |
| Agents             | `agents = ["passer", "receiver", "observer"]`            |
| Action shape       | (4,) in [-1, 1]                                          |
| Observation shape  | (21,)                                                    |
| State shape        | (25,)                                                    |
| Import             | `from msl_env import soccer_v0`                          |
| Registry id        | `pettingzoo.make("parallel", "msl/Soccer-v0")`           |

A top-down 2D model of a RoboCup MSL field (18 m x 12 m, 2 m goals with posts and net boxes,
boundary walls 1 m outside the lines) simulated with pymunk at 200 Hz and controlled at 20 Hz.
Three identical omni-directional robots (radius 0.25 m, 30 kg) carry a kicker and an
omni-directional camera: a **passer** and a **receiver** act out passes, shots and the
behaviour suite (receive, avoid, mark, clear), an **observer** watches (and later practises
what it learned in the passer's place).

### Actions

`Box(-1, 1, (4,), float32)` per agent: body-frame velocity x (forward), y (left), turn rate
(counter-clockwise), and kick. The velocity command is scaled by the top speed (2.5 m/s; a
command of norm > 1 is scaled back to norm 1) and the turn command by 6 rad/s; the drive then
accelerates towards the command at most 3 m/s^2 and 20 rad/s^2. The kicker fires when the kick
entry is > 0 and the kicker is charged; it launches the ball at kick x 8 m/s when the ball is in
the kick zone (surface within 0.12 m ahead, within 20 degrees of the heading) and recharges for
0.5 s either way. Finite values outside [-1, 1] are clipped; a wrong shape, a non-finite value, a
missing or an unknown agent raises `ValueError` naming the agent.

### Observations

Egocentric camera readings of the ball, the two other robots and both goals (distance between
surfaces, bearing, relative heading of robots, a visibility flag), plus odometry and kicker
readiness; see `msl_env.layout` for the named layout and `observation_layout(agent).decode(obs)`.
Noise grows with range; occluded or out-of-range objects report fill values with `visible = 0`.

### Rewards and termination

Scenario `pass`: +1 to every agent when the receiver has the ball under control after a kick by
another robot; `shoot`: +1 when the ball enters the opponent goal; `free`: always 0. The
behaviour suite's scenarios reward the *actor's* result (the passer's, or the observer's when
the passer is absent): `receive`, a ball rolled past it held under control for 0.5 s; `avoid`,
the ball reached around a robot standing in the way and held for 0.5 s (touching that robot
ends the episode); `mark`, 0.5 s standing between the ball and the own goal, 1.25-2.25 m from
the ball, facing it; `clear`, the ball kicked from near the own goal to the flank it started
on. Every scenario but `free` terminates on its result or when the ball leaves play; every
scenario truncates after `max_cycles` steps (default 400 = 20 s). See `msl_env.scenarios` (the
start distributions) and `msl_env.events`.

### Arguments

`parallel_env(scenario="pass", max_cycles=400, render_mode=None, noise=None, config=None)`:
`config` is a `msl_env.SoccerConfig` (or its dict form) with every physical parameter; `noise`
(default: the config's) switches the sensor noise; `reset(seed, options)` takes the options
documented in `msl_env.scenarios` (scenario, fixed poses, ball, absent robots).

### Rendering

`render_mode="rgb_array"` returns frames, `"human"` opens a pygame window (rendered at every
reset and step, paced at the control rate). `env.render_note` (a string, newlines allowed) is
written along the bottom of every frame, the keys of a person driving a robot for example.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from msl_env.config import SoccerConfig
from msl_env.events import EVENT_NAMES, detect
from msl_env.layout import AGENTS, state_layout
from msl_env.physics import SoccerWorld
from msl_env.referee import Referee, actor_row
from msl_env.scenarios import EpisodeSpec, check_scenario, resolve_options
from msl_env.sensors import OmniCamera

__all__ = ["env", "parallel_env", "raw_env"]


class raw_env(ParallelEnv, EzPickle):
    """The parallel-native soccer environment; see the module docstring."""

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["human", "rgb_array"],
        "name": "soccer_v0",
        "render_fps": 20,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        scenario: str = "pass",
        max_cycles: int | None = None,
        render_mode: str | None = None,
        noise: bool | None = None,
        config: SoccerConfig | Mapping[str, Any] | None = None,
    ):
        EzPickle.__init__(self, scenario, max_cycles, render_mode, noise, config)
        if isinstance(config, Mapping):
            config = SoccerConfig.from_dict(dict(config))
        config = config or SoccerConfig()
        if not isinstance(config, SoccerConfig):
            raise TypeError(f"config must be a SoccerConfig or a dict, got {type(config).__name__}")
        if noise is not None and noise != config.sensor.noise:
            config = dataclasses.replace(
                config, sensor=dataclasses.replace(config.sensor, noise=noise)
            )
        if max_cycles is not None:
            config = dataclasses.replace(config, max_cycles=max_cycles)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.config = config
        self.scenario = check_scenario(scenario)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": round(config.control_hz)}
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self._camera = OmniCamera(config)
        self._observation_space = spaces.Box(self._camera.low, self._camera.high, dtype=np.float32)
        self._observation_spaces = {a: self._observation_space for a in AGENTS}
        self._action_spaces = {
            a: spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32) for a in AGENTS
        }
        self.state_space = self._make_state_space()
        self._seed_rng = np.random.default_rng()
        self._world: SoccerWorld | None = None
        self._renderer = None
        self.render_note = ""
        self.episode: EpisodeSpec | None = None

    # ------------------------------------------------------------------------------------ spaces
    def observation_space(self, agent: str) -> spaces.Box:
        self._check_known(agent)
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        self._check_known(agent)
        return self._action_spaces[agent]

    def _check_known(self, agent: str) -> None:
        if agent not in self._observation_spaces:
            raise ValueError(f"unknown agent {agent!r}; the agents are {self.possible_agents}")

    def _make_state_space(self) -> spaces.Box:
        f = self.config.field
        hx, hy = f.half_length + f.margin, f.half_width + f.margin
        bounds = {"x": hx, "y": hy, "heading": np.pi, "vx": 30.0, "vy": 30.0, "turn_rate": 100.0}
        low, high = [], []
        for name in state_layout().names:
            key = name.split(".", 1)[1]
            if key == "present":
                low.append(0.0)
                high.append(1.0)
            else:
                low.append(-bounds[key])
                high.append(bounds[key])
        return spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)

    # ------------------------------------------------------------------------------------- reset
    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is None:
            seed = int(self._seed_rng.integers(2**63))
        else:
            self._seed_rng = np.random.default_rng(seed)
            for i, agent in enumerate(AGENTS):
                self._action_spaces[agent].seed(seed + i)
        start_seq, noise_seq = np.random.SeedSequence(seed).spawn(2)
        self._noise_rng = np.random.default_rng(noise_seq)
        self.episode = resolve_options(
            options, self.scenario, self.config, np.random.default_rng(start_seq)
        )
        self._world = SoccerWorld(self.config, AGENTS, self.episode.present)
        self._world.place(self.episode.poses, self.episode.ball)
        self.agents = [a for a, p in zip(AGENTS, self.episode.present, strict=True) if p]
        self._live = frozenset(self.agents)
        self._live_rows = [AGENTS.index(a) for a in self.agents]
        self.num_cycles = 0
        self._actor = actor_row(self.episode.present)
        self._referee = Referee(
            self.episode.scenario, self._actor, float(self.episode.ball[1]), self.config
        )
        self._events = {name: False for name in EVENT_NAMES}
        self._read_world()
        observations = self._observe()
        infos = {a: dict(self._events) for a in self.agents}
        if self.render_mode == "human":
            self.render()
        return observations, infos

    # -------------------------------------------------------------------------------------- step
    def step(self, actions: Mapping[str, Any]):
        if self._world is None or not self.agents:
            raise RuntimeError(
                "the episode has ended (or never started): call reset() before step()"
            )
        commands = self._validate(actions)
        world = self._world
        kicked_by = []
        for i in self._live_rows:
            if commands[i][3] > 0.0 and world.kick(i, commands[i][3]):
                kicked_by.append(i)
        world.set_commands(commands)
        world.step()
        self.num_cycles += 1
        self._read_world()
        shared = detect(
            self._robots, world.present, self._ball, kicked_by, self.config, self._actor
        )
        success, over = self._referee.judge(shared, kicked_by, float(self._ball[1]))
        truncated = self.num_cycles >= self.config.max_cycles
        reward = 1.0 if success else 0.0
        observations = self._observe()
        rewards, terminations, truncations, infos = {}, {}, {}, {}
        for agent, i in zip(self.agents, self._live_rows, strict=True):
            rewards[agent] = reward
            terminations[agent] = bool(over)
            truncations[agent] = bool(truncated and not over)
            infos[agent] = {**shared, "kicked": i in kicked_by, "success": bool(success)}
        self._events = infos[self.agents[0]]
        if over or truncated:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def _validate(self, actions: Mapping[str, Any]) -> list[list[float]]:
        """The clipped commands, one row of 4 per robot in AGENTS order (zeros for absent ones);
        raises ValueError naming the agent of a bad action."""
        # Fast path for the usual input, a dict of float arrays of shape (4,) for exactly the
        # live agents: plain Python on 4 floats per agent costs less than numpy calls. Anything
        # else, or a non-finite value, goes through the agent-by-agent checks, which name the
        # culprit; both paths give the same commands.
        if type(actions) is dict and actions.keys() == self._live:
            commands = [[0.0] * 4 for _ in AGENTS]
            for agent, i in zip(self.agents, self._live_rows, strict=True):
                action = actions[agent]
                if not (
                    type(action) is np.ndarray and action.shape == (4,) and action.dtype.kind == "f"
                ):
                    break
                values = action.tolist()
                if not all(map(math.isfinite, values)):
                    break
                commands[i] = [min(max(v, -1.0), 1.0) for v in values]
            else:
                return commands
        return self._validate_each(actions).tolist()

    def _validate_each(self, actions: Mapping[str, Any]) -> np.ndarray:
        if not isinstance(actions, Mapping):
            raise ValueError(
                f"actions must be a dict agent -> action, got {type(actions).__name__}"
            )
        for agent in actions:
            if agent not in self.agents:
                where = "not in this episode" if agent in AGENTS else "unknown"
                raise ValueError(
                    f"action for agent {agent!r}, which is {where}; live agents: {self.agents}"
                )
        commands = np.zeros((len(AGENTS), 4))
        for agent in self.agents:
            if agent not in actions:
                raise ValueError(f"missing action for agent {agent!r}")
            try:
                action = np.asarray(actions[agent], dtype=float)
            except (TypeError, ValueError) as err:
                raise ValueError(
                    f"action of agent {agent!r} is not numeric: {actions[agent]!r}"
                ) from err
            if action.shape != (4,):
                raise ValueError(
                    f"action of agent {agent!r} must have shape (4,), got {action.shape}"
                )
            if not np.all(np.isfinite(action)):
                raise ValueError(
                    f"action of agent {agent!r} has a non-finite value: {action.tolist()}"
                )
            commands[AGENTS.index(agent)] = np.clip(action, -1.0, 1.0)
        return commands

    # ----------------------------------------------------------------------------- observations
    def _read_world(self) -> None:
        self._robots, self._ball = self._world.read()

    def _observe(self) -> dict[str, np.ndarray]:
        ready = (self._world.kick_timer <= 0.0).astype(float)
        obs = self._camera.observe(
            self._robots, self._world.present, self._ball, ready, self._noise_rng
        )
        return {a: obs[i] for a, i in zip(self.agents, self._live_rows, strict=True)}

    def state(self) -> np.ndarray:
        """The true global state (see `msl_env.layout.state_layout`): per robot x, y, heading,
        vx, vy, turn rate, present; then the ball's x, y, vx, vy."""
        if self._world is None:
            raise RuntimeError("call reset() before state()")
        robots = np.concatenate([self._robots, self._world.present[:, None].astype(float)], axis=1)
        state = np.concatenate([robots.ravel(), self._ball])
        return np.clip(state, self.state_space.low, self.state_space.high).astype(np.float32)

    @property
    def events(self) -> dict[str, bool]:
        """The events of the last step (all False right after reset)."""
        return dict(self._events)

    # ---------------------------------------------------------------------------------- render
    def render(self):
        if self.render_mode is None:
            import gymnasium

            gymnasium.logger.warn("render() called without a render_mode; pass render_mode=...")
            return None
        if self._world is None:
            raise RuntimeError("call reset() before render()")
        if self._renderer is None:
            from msl_env.render import FieldRenderer

            self._renderer = FieldRenderer(self.config, human=self.render_mode == "human")
        frame = self._renderer.draw(
            self.state(),
            self._events,
            self.num_cycles / self.config.control_hz,
            self.episode.scenario,
            note=self.render_note,
        )
        return frame if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def parallel_env(**kwargs) -> raw_env:
    """The parallel environment (PettingZoo's factory name)."""
    return raw_env(**kwargs)


def env(**kwargs):
    """The AEC form, converted from the parallel environment."""
    return parallel_to_aec(raw_env(**kwargs))
