"""Cost of learning a behaviour module by DQN: env steps, wall time, where time goes.

The modules are those the loop discovers in 41 recorded passes, seed 0: ``record("pass", 41,
seed=0)``, `learner.observe.watcher.watch_set` (default `WatchConfig`, `CameraNoise`) and
`learner.discovery.selection.discover` with an empty repertoire over the loop's ``CANDIDATES``, each
spec then given the starts of its observed segments (``provenance["starts"]``,
`learner.discovery.with_observed_starts`) as the loop does; without them ``observed_share`` has no
effect. Module ``k`` of the discovery is trained with ``seed=k`` (as the loop and the acceptance
tests).

1. Every pass module trained once with the default `DQNConfig()` and `PracticeConfig()`: env
   steps (decisions x `DECISION_REPEAT`) and wall time until the learning curve
   (``stats.curve``: ``eval_episodes`` greedy attempts every ``eval_every`` decisions) first
   reaches 90 % success, the whole run's time and its greedy success over 100 seeded random
   starts (``evaluate(module, 100, seed=123_000)``, the acceptance test's).
2. The same runs, timed by wrapping (``time.perf_counter`` around the calls, patched onto the
   classes in this script; nothing in ``learner`` is changed): the practice env
   (``PracticeEnv.step``/``reset`` inside the collector's rollouts), the rest of the collector
   (``Collector.rollout`` minus that: GymWrapper, tensordicts, the e-greedy policy), the replay
   buffer's ``extend``, the update path (``ReplayBuffer.sample``, ``DQNLoss.forward``,
   ``zero_grad``, ``Tensor.backward``, ``clip_grad_norm_``, ``Adam.step``, ``SoftUpdate.step``),
   the learning-curve points (with their stop confirmations), and the rest (setup,
   best-weight copies, the value range).
   Gradient updates per second: over the whole run and over the update path alone.
3. The approach module (Table I's LM1: ball distance and angle, found by
   `learner.report.table_one.matches`) from random starts only (``observed_share=0.0``) and
   from half observed-segment starts (the default 0.5), training seeds ``0..--seeds-1``: env
   steps to 90 % curve success, their means and ratio. These runs keep the default budget (so
   exploration anneals as in 1.) but evaluate the curve every 512 decisions instead of 2,048
   for resolution (the evaluations use their own envs and no torch RNG, so training is
   unchanged) and stop once 90 % is reached.

4. The learner's choices, on the turns of ``--turns`` (the pass turn, Table I's LM2, by default;
   ``shoot`` adds the shot's turn LM3 of standalone shots, the slowest module since the
   bearings) recorded at each of ``--recordings`` (the seeds the defaults were tuned on: 3, 7,
   11), training seed 0, under `LEARNER_VARIANTS` (``--variants`` picks some by number): 1. the
   first defaults (TD(0), exploration annealed over 60 % of the budget, the whole budget
   spent), 2. 5-step returns with exploration over 25 % (the whole budget), 3. that, stopping
   at a confirmed 95 % curve point (the defaults until exploration was shortened), 4. the
   defaults (exploration over 10 %): env steps to the first 90 % curve point, env steps spent,
   wall, greedy success over 100 seeded random starts.

Run it (about 15 minutes on a shared 2-core machine; ``--quick``: a 35 s smoke run)::

    SDL_VIDEODRIVER=dummy .venv/bin/python bench/module_training.py [--recordings 3,7,11]
    SDL_VIDEODRIVER=dummy .venv/bin/python bench/module_training.py --only-variants \
        --turns pass,shoot --variants 3,4
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import logging
import shlex
import sys
import time
import warnings
from collections import defaultdict

import numpy as np
import torch

import learner.act.training
from demonstrators import record
from learner.act import DQNConfig, evaluate, train_module
from learner.act.practice import PracticeConfig, PracticeEnv
from learner.act.primitives import DECISION_REPEAT
from learner.discovery import CANDIDATES, DiscoveryConfig, discover, with_observed_starts
from learner.discovery.spec import ModuleSpec
from learner.loop import RunConfig
from learner.observe.feature_noise import CameraNoise
from learner.observe.watcher import WatchConfig, watch_set
from learner.report.table_one import matches

TARGET = 0.9
UPDATE_PATH = ("sample", "loss", "zero_grad", "backward", "clip", "optimiser", "target")


class Timers:
    """Seconds and calls per key of the wrapped functions; env time split by where it is spent."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self.calls: dict[str, int] = defaultdict(int)
        self.in_rollout = False
        self.curve_times: list[float] = []  # perf_counter at the end of each curve evaluation
        self.curve_rates: list[float] = []  # and its success rate

    def reset(self) -> None:
        self.seconds.clear()
        self.calls.clear()
        self.curve_times.clear()
        self.curve_rates.clear()

    def wrap(self, owner: object, attr: str, key: str, env: bool = False) -> None:
        original = getattr(owner, attr)

        @functools.wraps(original)
        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                name = key if not env else ("env" if self.in_rollout else "env_other")
                self.seconds[name] += time.perf_counter() - start
                self.calls[name] += 1

        setattr(owner, attr, timed)

    def install(self) -> None:
        from torchrl.collectors import Collector
        from torchrl.data import ReplayBuffer
        from torchrl.objectives import DQNLoss, SoftUpdate

        self.wrap(PracticeEnv, "step", "env", env=True)
        self.wrap(PracticeEnv, "reset", "env", env=True)
        rollout = Collector.rollout

        @functools.wraps(rollout)
        def timed_rollout(collector, *args, **kwargs):
            self.in_rollout = True
            start = time.perf_counter()
            try:
                return rollout(collector, *args, **kwargs)
            finally:
                self.in_rollout = False
                self.seconds["rollout"] += time.perf_counter() - start

        Collector.rollout = timed_rollout
        self.wrap(ReplayBuffer, "extend", "extend")
        self.wrap(ReplayBuffer, "sample", "sample")
        self.wrap(DQNLoss, "forward", "loss")
        self.wrap(torch.optim.Optimizer, "zero_grad", "zero_grad")
        self.wrap(torch.Tensor, "backward", "backward")
        self.wrap(torch.nn.utils, "clip_grad_norm_", "clip")
        self.wrap(torch.optim.Adam, "step", "optimiser")
        self.wrap(SoftUpdate, "step", "target")

        curve_point = learner.act.training._Practice._curve_point

        @functools.wraps(curve_point)
        def timed_curve_point(practice):  # a learning-curve point and its stop confirmation
            start = time.perf_counter()
            out = curve_point(practice)
            self.seconds["curve"] += time.perf_counter() - start
            self.curve_times.append(time.perf_counter())
            self.curve_rates.append(practice.stats.curve[-1]["success_rate"])
            return out

        learner.act.training._Practice._curve_point = timed_curve_point


TIMERS = Timers()


class Reached(Exception):
    """Raised from `on_progress` to stop a run once its curve has reached the target."""


def first_reach(curve: list[dict], target: float = TARGET) -> int | None:
    """Index of the first curve point with success >= target."""
    return next((i for i, p in enumerate(curve) if p["success_rate"] >= target), None)


LEARNER_VARIANTS = {
    "TD(0), eps over 60 %, whole budget": {"n_steps": 1, "eps_fraction": 0.6, "stop_at": None},
    "5-step, eps over 25 %, whole budget": {"eps_fraction": 0.25, "stop_at": None},
    "5-step, eps over 25 %, stop at 95 %": {"eps_fraction": 0.25},
    "default: eps over 10 %, stop at 95 %": {},
}
"""Part 4: `DQNConfig` overrides against the defaults (5-step, eps over 10 %, stop at 95 %)."""

TURNS = {"pass": "LM2", "shoot": "LM3"}
"""Part 4's turns: of each behaviour (standalone, empty repertoire), the paper's module."""


def behaviour_specs(behavior: str, episodes: int, seed: int = 0) -> list[ModuleSpec]:
    data = record(behavior, episodes, seed=seed)
    traces = watch_set([ep.observations for ep in data.episodes()], WatchConfig(), CameraNoise())
    config = RunConfig()
    variables = DiscoveryConfig(variables=CANDIDATES)
    specs = discover(traces, config.watch, variables, [], behavior).specs
    return with_observed_starts(traces, specs, config.watch)


def full_run(spec: ModuleSpec, seed: int, dqn: DQNConfig, trials: int) -> dict:
    TIMERS.reset()
    start = time.perf_counter()
    module = train_module(spec, dqn, seed=seed)
    wall = time.perf_counter() - start
    seconds = dict(TIMERS.seconds)
    curve, times = module.stats.curve, list(TIMERS.curve_times)
    k = first_reach(curve)
    final = evaluate(module, trials, seed=123_000)
    update = sum(seconds.get(key, 0.0) for key in UPDATE_PATH)
    return {
        "steps90": None if k is None else curve[k]["frames"] * DECISION_REPEAT,
        "wall90": None if k is None else times[k] - start,
        "final": final,
        "wall": wall,
        "updates": module.stats.updates,
        "steps": module.stats.frames * DECISION_REPEAT,
        "update_calls": TIMERS.calls.get("backward", 0),
        "parts": {
            "env": seconds.get("env", 0.0),
            "collector": seconds.get("rollout", 0.0) - seconds.get("env", 0.0),
            "buffer": seconds.get("extend", 0.0),
            "updates": update,
            "curve": seconds.get("curve", 0.0),
        },
    }


def steps_to_target(spec: ModuleSpec, seed: int, dqn: DQNConfig, share: float) -> int | None:
    """Env steps at the first curve point >= TARGET, stopping there; None within the budget."""
    frames, seen = 0, len(TIMERS.curve_rates)

    def progress(batch: int) -> None:  # called after each batch, after its curve point if any
        nonlocal frames, seen
        frames += batch
        if len(TIMERS.curve_rates) > seen and TIMERS.curve_rates[-1] >= TARGET:
            raise Reached(frames)
        seen = len(TIMERS.curve_rates)

    try:
        module = train_module(
            spec, dqn, PracticeConfig(observed_share=share), seed=seed, on_progress=progress
        )
    except Reached as reached:
        return int(reached.args[0]) * DECISION_REPEAT
    k = first_reach(module.stats.curve)
    return None if k is None else module.stats.curve[k]["frames"] * DECISION_REPEAT


def learner_variants(
    dqn: DQNConfig, recordings: list[int], trials: int, behaviors: list[str], labels: list[str]
) -> None:
    """Part 4: each behaviour's turn, of each recording, under the `LEARNER_VARIANTS` named by
    `labels`."""
    for behavior in behaviors:
        paper = TURNS[behavior]
        print(f"\nthe {behavior} turn (paper {paper}) under the learner's variants, seed 0")
        columns = ("steps to 90%", "steps", "wall", "final")
        print(f"{'recording':>9} {'variant':<38} " + " ".join(f"{c:>12}" for c in columns))
        for recording in recordings:
            specs = behaviour_specs(behavior, 41, recording)
            turn = next((s for s in specs if matches(s, paper)), None)
            if turn is None:
                print(f"{recording:>9} no discovered spec matches Table I's {paper}")
                continue
            for label in labels:
                overrides = LEARNER_VARIANTS[label]
                run = full_run(turn, 0, dataclasses.replace(dqn, **overrides), trials)
                final = f"{run['final']['successes']}/{run['final']['episodes']}"
                wall = f"{run['wall']:.0f} s"
                print(
                    f"{recording:>9} {label:<38} {fmt_steps(run['steps90']):>12} "
                    f"{run['steps']:>12,} {wall:>12} {final:>12}",
                    flush=True,
                )


def fmt_steps(steps: float | None) -> str:
    return "never" if steps is None else f"{steps:,.0f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=3, help="training seeds of part 3")
    parser.add_argument("--trials", type=int, default=100, help="final greedy evaluations")
    parser.add_argument("--recordings", default="3,7,11", help="recording seeds of part 4")
    parser.add_argument("--turns", default="pass", help="part 4's behaviours: pass, shoot")
    parser.add_argument("--only-variants", action="store_true", help="part 4 alone")
    parser.add_argument("--variants", help="part 4's variants by number (1-based), e.g. 3,4")
    parser.add_argument("--quick", action="store_true", help="tiny budgets: a smoke run")
    args = parser.parse_args()
    torch.set_num_threads(1)
    warnings.filterwarnings("ignore")
    began = time.perf_counter()
    if args.quick:
        dqn = DQNConfig(frames=512, init_random_frames=128, eval_every=256)
        args.seeds, args.trials, args.recordings = 1, 10, "3"
    else:
        dqn = DQNConfig()
    fine = dataclasses.replace(dqn, eval_every=min(512, dqn.eval_every // 2))
    TIMERS.install()  # imports torchrl, whose logger is set up on import
    logging.getLogger("torchrl").setLevel(logging.WARNING)
    recordings = [int(r) for r in args.recordings.split(",")]
    turns = args.turns.split(",")
    unknown = sorted(set(turns) - set(TURNS))
    if unknown:
        parser.error(f"--turns: unknown behaviour(s) {unknown}; known: {sorted(TURNS)}")
    if not args.only_variants:
        measure_pass_modules(dqn, fine, args.seeds, args.trials)
    labels = list(LEARNER_VARIANTS)
    try:
        chosen = [labels[int(k) - 1] for k in args.variants.split(",")] if args.variants else labels
    except (ValueError, IndexError):
        parser.error(f"--variants: numbers 1-{len(labels)} expected, got {args.variants!r}")
    learner_variants(dqn, recordings, args.trials, turns, chosen)

    print(f"\ntotal {time.perf_counter() - began:.0f} s")
    print("command: " + shlex.join([sys.executable, *sys.argv]))


def measure_pass_modules(dqn: DQNConfig, fine: DQNConfig, seeds: int, trials: int) -> None:
    """Parts 1-3: every pass module's cost and time shares; the approach's observed starts."""
    specs = behaviour_specs("pass", 41)

    print(
        f"pass modules: 41 demonstrations, seed 0; {dqn.frames:,} decisions "
        f"({dqn.frames * DECISION_REPEAT:,} env steps), curve every {dqn.eval_every:,} decisions "
        f"x {dqn.eval_episodes} attempts; 1 decision = {DECISION_REPEAT} env steps"
    )
    runs = []
    for k, spec in enumerate(specs):
        runs.append(full_run(spec, k, dqn, trials))
    header = (
        f"{'module':<6} {'paper':<5} {'variables':<59} {'seed':>4} {'steps to 90%':>12} "
        f"{'wall 90%':>8} {'final':>7} {'steps':>7} {'wall':>7}"
    )
    print(header)
    for k, (spec, run) in enumerate(zip(specs, runs, strict=True)):
        paper = next((m for m in ("LM1", "LM2", "LM3") if matches(spec, m)), "-")
        names = ",".join(spec.variable_names)
        wall90 = "never" if run["wall90"] is None else f"{run['wall90']:.0f} s"
        final = f"{run['final']['successes']}/{run['final']['episodes']}"
        print(
            f"{spec.name:<6} {paper:<5} {names:<59} {k:>4} {fmt_steps(run['steps90']):>12} "
            f"{wall90:>8} {final:>7} {run['steps']:>7,} {run['wall']:>5.0f} s"
        )

    print("\nwhere the time goes (same runs, share of each run's wall time; wrapped calls)")
    parts = ("env", "collector", "buffer", "updates", "curve")
    print(
        f"{'module':<6} "
        + " ".join(f"{p:>9}" for p in (*parts, "other"))
        + f" {'updates':>7} {'upd/s':>6} {'upd/s path':>10}"
    )
    for spec, run in zip(specs, runs, strict=True):
        shares = [run["parts"][p] / run["wall"] for p in parts]
        shares.append(1.0 - sum(shares))
        path = run["parts"]["updates"]
        assert run["update_calls"] == run["updates"], "a wrapped update call was missed"
        print(
            f"{spec.name:<6} "
            + " ".join(f"{s:>9.1%}" for s in shares)
            + f" {run['updates']:>7,} {run['updates'] / run['wall']:>6.1f}"
            f" {run['updates'] / max(path, 1e-9):>10.1f}"
        )
    print(
        "env = PracticeEnv.step/reset in the collector; collector = rest of Collector.rollout; "
        "updates = sample+loss+backward+clip+Adam+target; "
        "curve = learning-curve points and their stop confirmations"
    )

    approach = next((s for s in specs if matches(s, "LM1")), None)
    if approach is None:
        print("\nno discovered spec matches Table I's LM1: part 3 skipped")
    else:
        print(
            f"\napproach {approach.name} (paper LM1; "
            f"{len(approach.provenance['starts'])} observed starts): "
            f"env steps to {TARGET:.0%} curve success (curve every {fine.eval_every} decisions, "
            f"budget {dqn.frames * DECISION_REPEAT:,} env steps)"
        )
        print(f"{'seed':>5} {'random only':>12} {'observed 0.5':>12}")
        results: dict[float, list[int | None]] = {0.0: [], 0.5: []}
        for seed in range(seeds):
            for share in results:
                results[share].append(steps_to_target(approach, seed, fine, share))
            print(f"{seed:>4} {fmt_steps(results[0.0][-1]):>12} {fmt_steps(results[0.5][-1]):>12}")
        means = {}
        for share, values in results.items():
            reached = [v for v in values if v is not None]
            means[share] = float(np.mean(reached)) if reached else None
        label = "mean" if all(v is not None for vs in results.values() for v in vs) else "mean*"
        print(f"{label:>5} {fmt_steps(means[0.0]):>12} {fmt_steps(means[0.5]):>12}")
        if label == "mean*":
            print("* over the seeds that reached 90 % within the budget only")
        if means[0.0] is not None and means[0.5] is not None:
            print(f"ratio random only / observed = {means[0.0] / means[0.5]:.2f}")


if __name__ == "__main__":
    main()
