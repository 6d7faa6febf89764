"""Environment steps per second of soccer_v0 against two references measured in the same run.

- ``soccer_v0``: the parallel API with random actions, no rendering, episodes reset as they end.
- ``simple_spread_v4`` from ``mpe2``, PettingZoo's usual reference (3 agents, continuous actions,
  the same 400-step episodes). mpe2 depends on pygame-ce, which replaces the ``pygame`` module,
  so it lives in a separate venv (see below); without it that row is skipped.
- the floor: the same pymunk space (built by `msl_env.physics.SoccerWorld`, so bodies, joints and
  solver settings are identical) driven by a bare loop: the same random commands, control-body
  velocities re-aimed before each of the 10 sub-steps as `SoccerWorld.step` does, poses read
  back. No kicks, sensors, validation, events or dicts: what pymunk alone costs.

Actions are drawn before timing. Each env is timed in several alternating rounds and the best
round counts, so a busy machine slows all three alike. Timers around soccer_v0's parts (physics,
sensors, validation, events) and a cProfile run then say where its step time goes.

Run it (about 30 s)::

    python3 -m venv .venv-bench
    .venv-bench/bin/pip install torch==2.13.0
    .venv-bench/bin/pip install -e ".[bench]"
    .venv-bench/bin/pip install --force-reinstall --no-deps pygame-ce  # see below
    .venv-bench/bin/python bench/env_throughput.py

The project depends on ``pygame`` and mpe2 on ``pygame-ce``; both write the same ``pygame``
package, and whichever pip unpacks last wins. The last line makes it pygame-ce, as mpe2 expects;
the script reports which one is active and renders one frame to show that rendering works.
"""

from __future__ import annotations

import argparse
import cProfile
import math
import os
import pstats
import time

import numpy as np
import pymunk

from msl_env import AGENTS, SoccerConfig, soccer_v0
from msl_env.physics import SoccerWorld

AIM_VS_SPREAD = 2.0
"""soccer_v0 should run at least this many times the steps per second of simple_spread."""
AIM_VS_FLOOR = 4.0
"""soccer_v0's step should cost at most this many times the bare pymunk floor's."""
MAX_CYCLES = 400
N_ACTIONS = 4096


def _time_rounds(step_fn, seconds: float) -> float:
    """Steps per second of `step_fn(k)` over about `seconds` (checked every 256 steps)."""
    steps, start = 0, time.perf_counter()
    while True:
        for _ in range(256):
            step_fn(steps)
            steps += 1
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps / elapsed


def soccer_stepper(seed: int = 0):
    env = soccer_v0.parallel_env(max_cycles=MAX_CYCLES)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    actions = [
        {a: rng.uniform(-1, 1, 4).astype(np.float32) for a in env.possible_agents}
        for _ in range(N_ACTIONS)
    ]

    def step(k: int) -> None:
        if not env.agents:
            env.reset()
        env.step(actions[k % N_ACTIONS])

    return step, env


def spread_stepper(seed: int = 0):
    from mpe2 import simple_spread_v4

    env = simple_spread_v4.parallel_env(N=3, max_cycles=MAX_CYCLES, continuous_actions=True)
    env.reset(seed=seed)
    for i, agent in enumerate(env.possible_agents):
        env.action_space(agent).seed(seed + i)
    actions = [
        {a: env.action_space(a).sample() for a in env.possible_agents} for _ in range(N_ACTIONS)
    ]

    def step(k: int) -> None:
        if not env.agents:
            env.reset()
        env.step(actions[k % N_ACTIONS])

    return step


def floor_stepper(seed: int = 0):
    """The bare loop over soccer_v0's pymunk space (see the module docstring)."""
    config = SoccerConfig()
    r = config.robot
    world = SoccerWorld(config, AGENTS, (True,) * len(AGENTS))
    poses = np.array([(-3.0, 0.0, 0.0), (3.0, 2.0, math.pi), (0.0, -3.0, 1.5)])
    world.place(poses, np.array([0.0, 0.0]))
    rng = np.random.default_rng(seed)
    raw = rng.uniform(-1, 1, (N_ACTIONS, len(AGENTS), 3))
    norm = np.maximum(np.hypot(raw[..., 0], raw[..., 1]), 1.0)
    raw[..., :2] /= norm[..., None]
    commands = (raw * [r.max_speed, r.max_speed, r.max_turn_rate]).tolist()
    space, robots, controls, ball = world.space, world.robots, world.controls, world.ball
    pairs = list(zip(robots, controls, strict=True))
    dt, substeps = config.dt / config.substeps, config.substeps
    set_velocity = pymunk.Body.velocity.fset  # as SoccerWorld.step does
    sink = []

    def step(k: int) -> None:
        command = commands[k % N_ACTIONS]
        for control, (_, _, turn) in zip(controls, command, strict=True):
            control.angular_velocity = turn
        for _ in range(substeps):
            for (body, control), (vx, vy, _) in zip(pairs, command, strict=True):
                angle = body.angle
                c, s = math.cos(angle), math.sin(angle)
                set_velocity(control, (c * vx - s * vy, s * vx + c * vy))
            space.step(dt)
        sink[:] = [(b.position, b.angle, b.velocity, b.angular_velocity) for b in robots]
        sink.append((ball.position, ball.velocity))

    return step


def _pygame_report() -> str:
    """Which pygame is installed, and one rgb_array frame rendered with it."""
    env = soccer_v0.parallel_env(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    env.close()
    import pygame

    flavour = "pygame-ce" if getattr(pygame, "IS_CE", False) else "pygame"
    return f"{flavour} {pygame.version.ver}: rendered a {frame.shape} {frame.dtype} frame"


def breakdown_soccer(steps: int) -> tuple[list[tuple[str, float]], float]:
    """Microseconds per step spent in each part of soccer_v0 during `steps` random steps, from
    a timer around every call of the part (about 0.3 us each, a few per step), and the step's
    own time in the same run (resets included)."""
    from msl_env import soccer_v0 as module
    from msl_env.sensors import OmniCamera

    parts = {
        "physics: SoccerWorld commands, kicks, step, read": [
            (SoccerWorld, "set_commands"),
            (SoccerWorld, "kick"),
            (SoccerWorld, "step"),
            (SoccerWorld, "read"),
        ],
        "sensors: OmniCamera.observe": [(OmniCamera, "observe")],
        "validation: _validate": [(module.raw_env, "_validate")],
        "events: detect": [(module, "detect")],
        "total": [(module.raw_env, "step"), (module.raw_env, "reset")],
    }
    spent = dict.fromkeys(parts, 0.0)

    def timed(label, original):
        def wrapper(*args, **kwargs):
            begin = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                spent[label] += time.perf_counter() - begin

        return wrapper

    hooks = [(label, owner, name) for label, where in parts.items() for owner, name in where]
    originals = [getattr(owner, name) for _, owner, name in hooks]
    step, env = soccer_stepper(seed=1)
    for (label, owner, name), original in zip(hooks, originals, strict=True):
        setattr(owner, name, timed(label, original))
    try:
        for k in range(steps):
            step(k)
    finally:
        for (_, owner, name), original in zip(hooks, originals, strict=True):
            setattr(owner, name, original)
        env.close()
    micros = {label: value / steps * 1e6 for label, value in spent.items()}
    total = micros.pop("total")
    micros["the rest: step() body, infos, dicts, resets"] = total - sum(micros.values())
    return list(micros.items()), total


def hot_spots(steps: int, top: int = 8) -> list[tuple[str, float]]:
    """cProfile's functions with the most own time (share of the profiled total)."""
    step, env = soccer_stepper(seed=2)
    profiler = cProfile.Profile()
    profiler.runcall(lambda: [step(k) for k in range(steps)])
    env.close()
    stats = pstats.Stats(profiler)
    rows = sorted(stats.stats.items(), key=lambda item: -item[1][2])[:top]
    return [
        (f"{os.path.basename(file)}:{line}({name})", own / stats.total_tt)
        for (file, line, name), (_, _, own, _, _) in rows
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=1.5, help="length of one timed round")
    parser.add_argument("--rounds", type=int, default=5, help="rounds per env (best counts)")
    parser.add_argument("--profile-steps", type=int, default=3000, help="per breakdown repeat")
    args = parser.parse_args()
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # rendering check without a display

    steppers = {"soccer_v0": soccer_stepper()[0], "floor (bare pymunk)": floor_stepper()}
    try:
        steppers["simple_spread_v4 (mpe2)"] = spread_stepper()
    except ImportError as err:
        print(f"mpe2 is not installed ({err}); skipping simple_spread_v4. Install it in a")
        print("separate venv: pip install -e '.[bench]' (it replaces pygame with pygame-ce).")
    for step in steppers.values():  # warm up caches and allocators
        _time_rounds(step, 0.2)
    best = dict.fromkeys(steppers, 0.0)
    for _ in range(args.rounds):
        for name, step in steppers.items():
            best[name] = max(best[name], _time_rounds(step, args.seconds))

    print(f"\nsteps per second (best of {args.rounds} rounds of {args.seconds:.1f} s):")
    for name, rate in best.items():
        print(f"  {name:26s} {rate:9.0f} steps/s   {1e6 / rate:7.1f} us/step")
    soccer = best["soccer_v0"]
    floor = best["floor (bare pymunk)"]
    print("\nratios:")
    if "simple_spread_v4 (mpe2)" in best:
        ratio = soccer / best["simple_spread_v4 (mpe2)"]
        verdict = "meets" if ratio >= AIM_VS_SPREAD else "MISSES"
        aim = f"({verdict} the aim >= {AIM_VS_SPREAD})"
        print(f"  soccer / simple_spread steps/s   {ratio:5.2f}  {aim}")
    cost = floor / soccer
    verdict = "meets" if cost <= AIM_VS_FLOOR else "MISSES"
    aim = f"({verdict} the aim <= {AIM_VS_FLOOR})"
    print(f"  soccer / floor cost per step     {cost:5.2f}  {aim}")

    # the quietest of three repeats, as for the rates
    parts, total = min((breakdown_soccer(args.profile_steps) for _ in range(3)), key=lambda r: r[1])
    print(f"\nwhere soccer_v0's step goes ({args.profile_steps} steps with a timer around each")
    print(f"part: {total:.1f} us/step with the timers, {1e6 / soccer:.1f} without):")
    for name, micros in parts:
        print(f"  {name:50s} {micros:6.1f} us  {100 * micros / total:5.1f} %")
        if name.startswith("physics"):
            print(f"  {'  of which the bare pymunk floor':50s} {1e6 / floor:6.1f} us")
    print("\ncProfile hot spots (own time; cProfile inflates many small Python calls):")
    for name, share in hot_spots(args.profile_steps):
        print(f"  {name:60s} {100 * share:5.1f} %")
    print(f"\nrendering: {_pygame_report()}")


if __name__ == "__main__":
    main()
