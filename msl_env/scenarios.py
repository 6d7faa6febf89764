"""Scenarios: where an episode starts, which result it rewards, and when it ends.

The *actor* is the robot that demonstrates: the passer, or the observer when the passer is
absent (the learner practises a behaviour in the passer's place). A result that is *held* must
last 0.5 s (`msl_env.referee.HOLD_TIME`, 10 consecutive steps).

===========  ====================================================  ============================
scenario     start (all ranges uniform, world frame, +x = attack)  success (team reward +1, ends)
===========  ====================================================  ============================
``pass``     ball x in [-5, 3], y in [-3.5, 3.5]; passer 1.5-3.5   the receiver has the ball
             m from the ball in any direction, heading within 90   under control
             deg of the ball; receiver 3.5-6.5 m from the ball,    (``ball_received``) after
             at least 30 deg away from the passer's side, facing   another robot kicked it
             the ball; observer 2.5-6 m from the ball facing the
             play
``shoot``    ball x in [0, 5.5], y in [-3.5, 3.5] (3.5-9 m from    the ball crosses the opponent
             the goal); passer 1.5-3.5 m from the ball; receiver   goal line between the posts
             and observer 2.5-6 m from the ball, clear of the      (``goal``)
             shot
``free``     ball and robots anywhere on the field                 none (never terminates)
``receive``  passer x in [-6, 6], y in [-4, 4], heading within     the actor has held the ball
             72 deg of the ball; the ball 5-8 m from it, rolling   under control
             towards a point 0.5-1.2 m to either side of the       (``ball_controlled``, the
             actor's centre, at 2.9-4.1 m/s (so it would pass      test of ``ball_received``)
             there at 0.8-1.5 m/s); receiver (idle: it passed)     for 0.5 s
             1-1.5 m behind the ball's start; observer 2.5-6 m
             from the ball, 1.5 m clear of its whole path
``avoid``    ball x in [-6, 6], y in [-3, 3]; passer 3-5 m from    the actor has held the ball
             it, heading within 90 deg of it; receiver (idle: the  under control for 0.5 s;
             obstacle) on the passer-ball segment, 40-60 % of the  ends without reward when
             way, within 0.1 m of it; observer 2.5-6 m from the    the actor touches another
             ball, 1.8 m clear of the segment                      robot (``actor_bumped``)
``mark``     ball x in [-6.5, -1], y in [-4, 4] (own half);        the actor has marked
             passer 2-5 m from it, 1.5 m or more from the marking  (``marking``: standing
             spot (1.75 m from the ball towards the own goal's     1.25-2.25 m from the ball,
             centre), its straight way there 0.8 m clear of ball   facing it, the own goal
             and receiver; receiver (idle: the opponent on the     behind it) for 0.5 s
             ball) 1.2-2 m from the ball on its far side from the
             goal; observer 2.5-6 m from the ball, clear of the
             passer's way to the spot
``clear``    ball x in [-7.5, -5], y in [0.5, 3.5] (near the own   the ball, last kicked by the
             goal, on the left); passer 1.5-3.5 m from it;         actor, reaches the flank on
             receiver (idle) and observer 2.5-6 m from it, 1.5 m   the side it started on
             clear of the clearing lane (0.74 rad left of          (``ball_at_flank``: |y| >=
             straight away from the own goal)                      4.5 m, moving away from the
                                                                   own goal)
===========  ====================================================  ============================

In every scenario but ``free`` the episode also ends (without reward) when the ball leaves the
playing area or enters a goal that is not the result. Every robot keeps 1 m (centre to centre)
from the others and from the ball, and stays 0.5 m inside the field lines; the observer is kept at
least 1 m from the lines of play (ball to receiver, ball to goal, passer to ball) so it is never
in the way. Rejection sampling draws these configurations (the suite's draws are in
`msl_env.drills`).

`reset(options=...)` accepts ``{"scenario": name, "poses": {agent: (x, y, heading)},
"ball": (x, y[, vx, vy]), "absent": [agent, ...]}``; fixed poses are used as given, the rest are
sampled. A ball given without a velocity lies still, except in ``receive``, where it is rolled
towards the actor as the scenario draws it. An absent robot is not in the physics, not in
`agents`, and never seen.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from msl_env.config import SoccerConfig
from msl_env.drills import DRILLS, clear_of_lanes, draw
from msl_env.geometry import wrap_angle
from msl_env.layout import AGENTS
from msl_env.placement import facing, segment_distance, uniform_around

SCENARIOS: tuple[str, ...] = ("pass", "shoot", "free", *DRILLS)
_OPTION_KEYS = frozenset({"scenario", "poses", "ball", "absent"})
_MAX_TRIES = 10_000


@dataclass(frozen=True)
class EpisodeSpec:
    """A fully resolved start: scenario, poses (n, 3), ball (4,), and which robots take part."""

    scenario: str
    poses: np.ndarray
    ball: np.ndarray
    present: tuple[bool, ...]


def check_scenario(name: str) -> str:
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; choose one of {SCENARIOS}")
    return name


def resolve_options(
    options: Mapping[str, Any] | None,
    default_scenario: str,
    config: SoccerConfig,
    rng: np.random.Generator,
) -> EpisodeSpec:
    """Validate `reset` options and sample whatever they leave open."""
    options = dict(options or {})
    unknown = set(options) - _OPTION_KEYS
    if unknown:  # a warning, not an error: generic tools (PettingZoo's API test) pass their own
        warnings.warn(
            f"ignoring unknown reset options {sorted(unknown)}; known: {sorted(_OPTION_KEYS)}",
            stacklevel=3,
        )
    scenario = check_scenario(options.get("scenario", default_scenario))
    absent = tuple(options.get("absent", ()))
    for agent in absent:
        if agent not in AGENTS:
            raise ValueError(f"unknown agent {agent!r} in options['absent']; agents are {AGENTS}")
    present = tuple(a not in absent for a in AGENTS)
    fixed_poses = {a: _check_pose(a, p, config) for a, p in dict(options.get("poses", {})).items()}
    fixed_ball = _check_ball(options["ball"], config) if "ball" in options else None
    actor = "passer" if present[AGENTS.index("passer")] else "observer"
    if scenario in DRILLS:
        poses, ball = _sample_drill(scenario, config, rng, fixed_poses, fixed_ball, actor)
    else:
        padded = None if fixed_ball is None else np.concatenate([fixed_ball, np.zeros(2)])[:4]
        poses, ball = _sample(scenario, config, rng, fixed_poses, padded)
    return EpisodeSpec(scenario, poses, ball, present)


def _check_pose(agent: str, pose: Any, config: SoccerConfig) -> np.ndarray:
    if agent not in AGENTS:
        raise ValueError(f"unknown agent {agent!r} in options['poses']; agents are {AGENTS}")
    arr = np.asarray(pose, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(
            f"pose of {agent!r} must be 3 finite numbers (x, y, heading), got {pose!r}"
        )
    _check_inside(f"pose of {agent!r}", arr[:2], config, config.robot.radius)
    return arr


def _check_ball(ball: Any, config: SoccerConfig) -> np.ndarray:
    arr = np.asarray(ball, dtype=float)
    if arr.shape not in ((2,), (4,)) or not np.all(np.isfinite(arr)):
        raise ValueError(
            f"options['ball'] must be 2 or 4 finite numbers (x, y[, vx, vy]), got {ball!r}"
        )
    _check_inside("options['ball']", arr[:2], config, config.ball.radius)
    return arr


def _check_inside(what: str, xy: np.ndarray, config: SoccerConfig, radius: float) -> None:
    f = config.field
    lim_x, lim_y = f.half_length + f.margin - radius, f.half_width + f.margin - radius
    if abs(xy[0]) > lim_x or abs(xy[1]) > lim_y:
        raise ValueError(
            f"{what} at {tuple(xy.tolist())} is outside the walls (|x| <= {lim_x}, |y| <= {lim_y})"
        )


def _sample(
    scenario: str,
    config: SoccerConfig,
    rng: np.random.Generator,
    fixed: dict[str, np.ndarray],
    fixed_ball: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray]:
    f = config.field
    for _ in range(_MAX_TRIES):
        ball = fixed_ball if fixed_ball is not None else _sample_ball(scenario, f, rng)
        b = ball[:2]
        poses = {}
        passer, _ = uniform_around(rng, b, 1.5, 3.5)
        poses["passer"] = np.array([*passer, facing(passer, b) + rng.uniform(-0.5, 0.5) * math.pi])
        if scenario == "pass":
            receiver, direction = uniform_around(rng, b, 3.5, 6.5)
            away = abs(wrap_angle(direction - facing(b, passer)))
            if away < math.radians(30):
                continue
        else:
            receiver, _ = uniform_around(rng, b, 2.5, 6.0)
        poses["receiver"] = np.array([*receiver, facing(receiver, b) + rng.uniform(-0.3, 0.3)])
        observer, _ = uniform_around(rng, b, 2.5, 6.0)
        centre = (b + passer) / 2.0
        poses["observer"] = np.array([*observer, facing(observer, centre) + rng.uniform(-0.5, 0.5)])
        if scenario == "free":
            for agent in AGENTS:
                xy = rng.uniform(
                    [-f.half_length + 0.5, -f.half_width + 0.5],
                    [f.half_length - 0.5, f.half_width - 0.5],
                )
                poses[agent] = np.array([*xy, rng.uniform(-math.pi, math.pi)])
        poses.update(fixed)
        stacked = np.stack([poses[a] for a in AGENTS])
        if _valid(scenario, stacked, b, config, fixed):
            stacked[:, 2] = wrap_angle(stacked[:, 2])
            return stacked, ball
    raise ValueError(_unsampled(scenario, fixed, fixed_ball))


def _sample_drill(
    scenario: str,
    config: SoccerConfig,
    rng: np.random.Generator,
    fixed: dict[str, np.ndarray],
    fixed_ball: np.ndarray | None,
    actor: str,
) -> tuple[np.ndarray, np.ndarray]:
    for _ in range(_MAX_TRIES):
        drawn = draw(scenario, config, rng, fixed, fixed_ball, actor)
        if drawn is None:
            continue
        poses, ball, lanes = drawn
        stacked = np.stack([poses[a] for a in AGENTS])
        if _valid("free", stacked, ball[:2], config, fixed) and clear_of_lanes(lanes, poses, fixed):
            stacked[:, 2] = wrap_angle(stacked[:, 2])
            return stacked, ball
    raise ValueError(_unsampled(scenario, fixed, fixed_ball))


def _unsampled(scenario: str, fixed: dict, fixed_ball: np.ndarray | None) -> str:
    return (
        f"could not sample a valid {scenario!r} start in {_MAX_TRIES} tries with the fixed poses "
        f"{ {a: tuple(p.tolist()) for a, p in fixed.items()} } and ball {fixed_ball}"
    )


def _sample_ball(scenario: str, f, rng: np.random.Generator) -> np.ndarray:
    if scenario == "pass":
        xy = rng.uniform([-5.0, -3.5], [3.0, 3.5])
    elif scenario == "shoot":
        xy = rng.uniform([0.0, -3.5], [5.5, 3.5])
    else:
        xy = rng.uniform(
            [-f.half_length + 0.5, -f.half_width + 0.5], [f.half_length - 0.5, f.half_width - 0.5]
        )
    return np.array([xy[0], xy[1], 0.0, 0.0])


def _valid(
    scenario: str, poses: np.ndarray, ball: np.ndarray, config: SoccerConfig, fixed: dict
) -> bool:
    f = config.field
    inside = (np.abs(poses[:, 0]) <= f.half_length - 0.5) & (
        np.abs(poses[:, 1]) <= f.half_width - 0.5
    )
    sampled = np.array([a not in fixed for a in AGENTS])
    if not np.all(inside | ~sampled):
        return False
    xy = poses[:, :2]
    gaps = np.linalg.norm(xy[:, None] - xy[None], axis=-1) + np.eye(len(AGENTS)) * 10
    if np.any((gaps < 1.0) & (sampled[:, None] | sampled[None, :])):
        return False
    to_ball = np.linalg.norm(xy - ball, axis=1)
    if np.any((to_ball < 1.0) & sampled):
        return False
    if scenario == "free" or "observer" in fixed:
        return True
    observer = xy[AGENTS.index("observer")]
    passer = xy[AGENTS.index("passer")]
    lanes = [(passer, ball)]
    if scenario == "pass":
        lanes.append((ball, xy[AGENTS.index("receiver")]))
    else:
        goal = np.array([f.half_length, 0.0])
        lanes.append((ball, goal))
        if (
            "receiver" not in fixed
            and segment_distance(xy[AGENTS.index("receiver")], ball, goal) < 1.5
        ):
            return False
    return all(segment_distance(observer, a, b) >= 1.0 for a, b in lanes)
