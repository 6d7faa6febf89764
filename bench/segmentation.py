"""Segmentation quality and cost: our remarkable points against `ruptures`, in one run.

Both segment the same demonstrations, ``record(behavior, 41, seed=0)`` for passes and shots, scored
against the passer's true phase boundaries within 0.5 s (control samples, read from the recording's
``dt``), boundaries closer than that merged (`learner.discovery.segmentation.true_boundaries`).

- ours: `learner.observe.watcher.watch_set` (features, their noise, attention; the camera model
  from the default `msl_env.SensorConfig`) and `learner.discovery.segmentation.remarkable_points`
  with an empty repertoire, exactly as the headline test in
  ``tests/learner/discovery/test_segmentation.py``. Timed: both steps.
- ruptures: ``Pelt`` (jump 1 and 5) and ``Binseg`` (jump 1 and 5), costs ``l2`` (piecewise
  constant) and ``clinear`` (continuous piecewise linear: the signal alone, no time column),
  ``min_size`` one attention window, on the same traces' demonstrator-centric features
  (``EpisodeTrace.features``). Missing samples (occlusions, up to 11 % of a variable) are
  forward-filled (leading ones back-filled from the first seen value, a never-seen variable set
  to 0), angles unwrapped as ours unwraps them, then every variable standardised per episode
  (zero mean, unit std). Timed: that preparation and the detection, one pass over the episodes
  at the chosen penalty. Not timed: the features themselves, which ours computes inside
  ``watch_set`` (their time is printed separately).

The penalty of every ruptures method is tuned per behaviour over 8 values log-spaced in
[1, 300], keeping the one with the best F1 (our metric) on these very episodes: tuning on the
test data favours ruptures, while ours keeps its defaults for both behaviours. ``clinear``'s
optimum lies inside the grid; ``l2``'s at its lower edge, where the segmentation saturates at
``min_size`` (penalties 0.01-0.3 raise its F1 by less than 0.01, on seed 0).

F1 two ways, both from counts summed over all episodes (micro-averaged): our
`learner.discovery.segmentation.score` (a match within the margin inclusive, one-to-one, nearest
first); ``ruptures.metrics.precision_recall`` (strictly inside the margin, greedy in list order; its
true positives per episode are recovered as precision x predicted breakpoints). Times are the best
of ``--repeat`` runs (the machine may be shared); the ratio is a method's time over ours.

The aim: our F1 at least ruptures' best, at a tenth of its time. Run it (about two
minutes)::

    .venv/bin/python bench/segmentation.py [--episodes 41 --seed 0 --repeat 3]
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import numpy as np
import ruptures as rpt
from ruptures.metrics import precision_recall
from timing import best_of

from demonstrators import record
from learner.discovery.segmentation import (
    SegmentationScore,
    remarkable_points,
    score,
    true_boundaries,
)
from learner.observe.feature_noise import CameraNoise
from learner.observe.features import angular_mask, demonstrator_features
from learner.observe.watcher import EpisodeTrace, WatchConfig, watch_set
from msl_env import SensorConfig

MARGIN_SECONDS = 0.5
PENALTIES = np.geomspace(1.0, 300.0, 8)
ZERO = SegmentationScore(0, 0, 0)


@dataclass(frozen=True)
class Method:
    algorithm: str  # "Pelt" or "Binseg"
    model: str  # ruptures cost: "l2" or "clinear"
    jump: int

    @property
    def name(self) -> str:
        return f"{self.algorithm} {self.model} j{self.jump}"


METHODS = [Method(a, m, j) for a in ("Pelt", "Binseg") for m in ("l2", "clinear") for j in (1, 5)]


@dataclass(frozen=True)
class Row:
    method: str
    behavior: str
    ours: SegmentationScore
    theirs: SegmentationScore
    seconds: float
    penalty: float | None = None


METRICS: dict[str, Callable[[Row], float]] = {
    "our metric": lambda r: r.ours.f1,
    "ruptures'": lambda r: r.theirs.f1,
}


def ruptures_input(features: np.ndarray, angular: np.ndarray) -> np.ndarray:
    """Forward-fill NaN (back-fill the leading ones), unwrap angles, standardise per variable."""
    x = np.zeros_like(features, dtype=float)
    for m in range(features.shape[1]):
        column = features[:, m]
        seen = ~np.isnan(column)
        if not seen.any():
            continue
        last = np.maximum.accumulate(np.where(seen, np.arange(len(column)), 0))
        filled = column[np.where(seen[last], last, np.argmax(seen))]
        if angular[m]:
            filled = np.unwrap(filled)
        std = filled.std()
        x[:, m] = (filled - filled.mean()) / (std if std > 0 else 1.0)
    return x


def detector(method: Method, min_size: int) -> rpt.Pelt | rpt.Binseg:
    cls = rpt.Pelt if method.algorithm == "Pelt" else rpt.Binseg
    return cls(model=method.model, min_size=min_size, jump=method.jump)


def ruptures_score(points: list[int], truth: list[int], n: int, margin: int) -> SegmentationScore:
    """`ruptures.metrics.precision_recall` as counts (it needs n last in both lists)."""
    tp = 0
    if points and truth:
        precision, _ = precision_recall([*truth, n], [*points, n], margin=margin)
        tp = round(precision * len(points))
    return SegmentationScore(tp, len(points) - tp, len(truth) - tp)


def scores(
    found: list[list[int]], truths: list[list[int]], lengths: list[int], margin: int
) -> tuple[SegmentationScore, SegmentationScore]:
    """Summed counts over the episodes: our metric, ruptures' metric."""
    ours, theirs = ZERO, ZERO
    for points, truth, n in zip(found, truths, lengths, strict=True):
        ours = ours + score(points, truth, margin)
        theirs = theirs + ruptures_score(points, truth, n, margin)
    return ours, theirs


def run_ruptures(
    method: Method, features: list[np.ndarray], min_size: int, penalties: np.ndarray
) -> list[list[list[int]]]:
    """Breakpoints (without the final n) per penalty per episode; Binseg is fitted once."""
    angular = angular_mask()
    out: list[list[list[int]]] = [[] for _ in penalties]
    for f in features:
        algo = detector(method, min_size).fit(ruptures_input(f, angular))
        for k, pen in enumerate(penalties):
            out[k].append(algo.predict(pen=float(pen))[:-1])
    return out


def benchmark(behavior: str, args: argparse.Namespace) -> list[Row]:
    data = record(behavior, args.episodes, seed=args.seed)
    margin = round(MARGIN_SECONDS / data.metadata["dt"])
    config = WatchConfig()
    camera = CameraNoise.from_sensor(SensorConfig())
    observations = [e.observations for e in data.episodes()]
    truths = [true_boundaries(e.phases[config.demonstrator], margin) for e in data.episodes()]
    lengths = [len(o) for o in observations]

    def ours() -> tuple[list[EpisodeTrace], list[list[int]]]:
        traces = watch_set(observations, config, camera)
        return traces, [remarkable_points(t, [], config) for t in traces]

    seconds, (traces, points) = best_of(args.repeat, ours)
    who = (config.demonstrator, config.receiver)
    t_features, _ = best_of(
        args.repeat, lambda: [demonstrator_features(o, *who) for o in observations]
    )
    print(
        f"{behavior}: {len(observations)} episodes, {sum(lengths)} samples, "
        f"{sum(map(len, truths))} true boundaries, margin {margin} samples; "
        f"features alone {t_features:.3f} s (inside ours, not in ruptures' times)"
    )
    rows = [Row("ours", behavior, *scores(points, truths, lengths, margin), seconds)]
    features = [t.features for t in traces]
    min_size = config.attention.window
    for method in METHODS:
        grid = run_ruptures(method, features, min_size, PENALTIES)
        graded = [scores(found, truths, lengths, margin) for found in grid]
        best = max(range(len(PENALTIES)), key=lambda k: graded[k][0].f1)
        pen = PENALTIES[best : best + 1]
        t, _ = best_of(args.repeat, partial(run_ruptures, method, features, min_size, pen))
        rows.append(Row(method.name, behavior, *graded[best], t, float(pen[0])))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--episodes", type=int, default=41)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3, help="best of R timed runs")
    args = parser.parse_args()

    rows = [row for behavior in ("pass", "shoot") for row in benchmark(behavior, args)]
    print(f"\npenalty grid: {', '.join(f'{p:.3g}' for p in PENALTIES)}")
    header = (
        f"{'method':<17} {'behaviour':<9} {'penalty':>7} {'F1 ours':>8} {'(P/R)':>11} "
        f"{'F1 rpt':>7} {'seconds':>8} {'x ours':>7}"
    )
    print(header)
    print("-" * len(header))
    ours = {r.behavior: r for r in rows if r.method == "ours"}
    for r in rows:
        pen = "-" if r.penalty is None else f"{r.penalty:.3g}"
        pr = f"{r.ours.precision:.2f}/{r.ours.recall:.2f}"
        ratio = r.seconds / ours[r.behavior].seconds
        print(
            f"{r.method:<17} {r.behavior:<9} {pen:>7} {r.ours.f1:8.3f} {pr:>11} "
            f"{r.theirs.f1:7.3f} {r.seconds:8.3f} {ratio:7.2f}"
        )

    print("\naim: our F1 >= ruptures' best, at <= 1/10 of that method's time")
    for behavior, mine in ours.items():
        others = [r for r in rows if r.behavior == behavior and r.method != "ours"]
        for label, f1 in METRICS.items():
            top = max(others, key=f1)
            quality = f1(mine) >= f1(top)
            speed = mine.seconds <= top.seconds / 10
            verdict = "met" if quality and speed else "MISSED"
            print(
                f"  {behavior:<5} {label:<10}: best {top.method} F1 {f1(top):.3f} in "
                f"{top.seconds:.3f} s; ours {f1(mine):.3f} in {mine.seconds:.3f} s "
                f"(F1 {'>=' if quality else '<'}, its time / ours {top.seconds / mine.seconds:.2f})"
                f": {verdict}"
            )


if __name__ == "__main__":
    main()
