"""How long recording demonstrations takes, and where the time goes.

The aim: ``record("pass", 41, seed=0)``, the data set the learner watches, in under 10 s on one
core. The script times that call as users make it (best of ``--rounds``), then once more with a
timer around every env call (``step``, ``reset``, ``state``) and every policy's ``act``; what is
left is the recorder's own bookkeeping (collecting rows, the event vectors, the final arrays).
The timers are installed by wrapping the env and policy instances the recorder creates (its
`soccer_v0.parallel_env` and `make_policy`), so the recorder's code runs unchanged; their own
cost shows as the difference between the timed and the plain totals. ``--profile`` adds a
cProfile listing of the plain call.

Run it (a few seconds)::

    .venv/bin/python bench/record_demos.py [--behavior pass] [--episodes 41] [--rounds 3]
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time
from collections import defaultdict
from collections.abc import Callable
from contextlib import contextmanager

import demonstrators.recorder as recorder
from demonstrators import record
from msl_env import soccer_v0

AIM_SECONDS = 10.0
"""41 demonstrations should take less than this, in seconds."""


def _timed(fn: Callable, totals: dict[str, float], counts: dict[str, int], key: str) -> Callable:
    def wrapper(*args, **kwargs):
        start = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            totals[key] += time.perf_counter() - start
            counts[key] += 1

    return wrapper


@contextmanager
def instrumented():
    """Time every env call and policy act of the `record` calls made inside the block."""
    totals: dict[str, float] = defaultdict(float)
    counts: dict[str, int] = defaultdict(int)
    make_env, make_policy = soccer_v0.parallel_env, recorder.make_policy

    def timed_env(**kwargs):
        env = make_env(**kwargs)
        for name in ("step", "reset", "state"):
            setattr(env, name, _timed(getattr(env, name), totals, counts, f"env.{name}"))
        return env

    def timed_policy(name: str, agent: str):
        policy = make_policy(name, agent)
        policy.act = _timed(policy.act, totals, counts, f"act {agent} ({name})")
        return policy

    soccer_v0.parallel_env, recorder.make_policy = timed_env, timed_policy
    try:
        yield totals, counts
    finally:
        soccer_v0.parallel_env, recorder.make_policy = make_env, make_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--behavior", default="pass")
    parser.add_argument("--episodes", type=int, default=41)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rounds", type=int, default=3, help="plain runs; the best counts")
    parser.add_argument("--profile", action="store_true", help="also print a cProfile listing")
    args = parser.parse_args()
    run = dict(behavior=args.behavior, episodes=args.episodes, seed=args.seed)

    plain = []
    for _ in range(args.rounds):
        start = time.perf_counter()
        dataset = record(**run)
        plain.append(time.perf_counter() - start)
    best = min(plain)
    samples = len(dataset.observations)
    steps = samples - dataset.n_episodes
    verdict = "met" if best < AIM_SECONDS else "MISSED"
    print(
        f"record({args.behavior!r}, {args.episodes}, seed={args.seed}): {samples} samples "
        f"({steps} steps), {int(dataset.success.sum())}/{dataset.n_episodes} successful"
    )
    print(
        f"  plain: best {best:.3f} s of {args.rounds} ({', '.join(f'{t:.3f}' for t in plain)}); "
        f"{1e6 * best / steps:.0f} us per step; aim < {AIM_SECONDS:g} s: {verdict} "
        f"({AIM_SECONDS / best:.1f}x margin)"
    )

    with instrumented() as (totals, counts):
        start = time.perf_counter()
        record(**run)
        timed_total = time.perf_counter() - start
    rows = sorted(totals.items(), key=lambda kv: -kv[1])
    groups = {
        "env": sum(v for k, v in totals.items() if k.startswith("env.")),
        "policies": sum(v for k, v in totals.items() if k.startswith("act ")),
    }
    groups["recorder (the rest)"] = timed_total - sum(groups.values())
    print(f"  timed run: {timed_total:.3f} s (vs the plain best: timer overhead and noise)")
    for name, seconds in groups.items():
        print(f"    {name:<22} {seconds:7.3f} s  {100 * seconds / timed_total:5.1f} %")
    for key, seconds in rows:
        per_call = 1e6 * seconds / counts[key]
        print(f"      {key:<28} {seconds:7.3f} s  {counts[key]:6d} calls  {per_call:7.1f} us/call")

    if args.profile:
        profiler = cProfile.Profile()
        profiler.runcall(record, **run)
        pstats.Stats(profiler).sort_stats("tottime").print_stats(20)


if __name__ == "__main__":
    main()
