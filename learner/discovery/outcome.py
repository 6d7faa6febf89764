"""The result of an observed behaviour, inferred from the demonstrations: the hierarchy's reward.

Emulation (paper, section II) reproduces the *result* of what was observed, not its trajectory. The
result is what the demonstrations' final states have in common that the rest of the trajectories
lack: the same mutual-information selection as for modules (`learner.discovery.selection`), with the
labels "this is one of the last `final_samples` samples of a demonstration" instead of "attention is
high here", without the achievement test (a result need not be entered by the demonstrator's own
motion: the ball rolls into it), and over spaces of at most two variables. For passes this finds the
ball at the receiver, for shots the ball at the goal mouth, from data alone. Demonstrations that
failed (their env reported no success) are still watched; the rule needs only that most
demonstrations end alike (`min_recurrence`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from learner.discovery.config import DiscoveryConfig
from learner.discovery.goal_search import centre_of, difference
from learner.discovery.goals import goal_region, value_scale
from learner.discovery.selection import choose, score_spaces
from learner.discovery.spec import ModuleSpec
from learner.observe.features import feature_index
from learner.observe.watcher import EpisodeTrace

RESULT_NAME = "result"
FAR_OUT = 3.0
"""Tukey's outer fence, in interquartile ranges beyond the upper quartile (`ending_alike`)."""


def final_labels(traces: list[EpisodeTrace], final_samples: int) -> list[np.ndarray]:
    labels = []
    for trace in traces:
        y = np.zeros(len(trace), dtype=bool)
        y[-final_samples:] = True
        labels.append(y)
    return labels


def ending_alike(name: str, values: np.ndarray) -> np.ndarray:
    """(N,) bool: the final `values` of one variable that are not far out from the rest: within
    Tukey's outer fence, 3 interquartile ranges beyond the upper quartile of their distances from
    the centre (median; circular mean for an angle). A quantile of all of them is no bound when
    a fifth of the demonstrations failed (recording seed 202: 9 of 41 shots ended 1.7-8.4 m from
    the goal, the rest within 0.72 m, and the 90 % quantile made a region 5.5 m wide that
    rewarded every miss); the inner fence (1.5) also cut the passes' own tail (the ball 0.1-0.2 m
    from the receiver) and narrowed their result."""
    return not_far_out(np.abs(difference(name, values, centre_of(name, values))))


def not_far_out(err: np.ndarray) -> np.ndarray:
    """(N,) bool: the distances `err` from a centre within Tukey's outer fence (`FAR_OUT`
    interquartile ranges beyond their upper quartile)."""
    q1, q3 = np.quantile(err, [0.25, 0.75])
    return err <= q3 + FAR_OUT * (q3 - q1)


def infer_result(
    traces: list[EpisodeTrace],
    config: DiscoveryConfig,
    behavior: str = "",
    final_samples: int = 5,
) -> ModuleSpec | None:
    """The result region of `behavior` as a spec (all variables ``reach``), or None.

    The space is chosen with the last `final_samples` samples as labels; the region of each
    chosen variable is then centred on the median of each demonstration's *last* sample and wide
    enough for `config.result_quantile` of those that end alike (`ending_alike`; a variable never
    seen there is left out): a result is where the demonstrations end, all of it, not only its
    most common bin (a shot ends anywhere across a 2 m goal mouth), and not where the failed
    ones end."""
    config = dataclasses.replace(config, max_size=min(config.max_size, 2), min_recurrence=0.5)
    labels = final_labels(traces, final_samples)
    chosen = choose(score_spaces(traces, labels, config), config)
    if chosen is None:
        return None
    final = np.stack([t.features[-1] for t in traces])
    everywhere = np.concatenate([t.features for t in traces])
    variables = []
    for name in chosen.space:
        col = feature_index(name)
        values = final[:, col][np.isfinite(final[:, col])]
        if values.size == 0:  # never seen at the very end: no region can be placed
            continue
        values = values[ending_alike(name, values)]
        scale = value_scale(everywhere[:, col])
        variables.append(goal_region(name, "reach", values, scale, config.result_quantile))
    if not variables:
        return None
    return ModuleSpec(
        name=RESULT_NAME,
        variables=tuple(variables),
        behavior=behavior,
        information=round(chosen.corrected, 6),
        recurrence=round(chosen.recurrence, 4),
        thresholds={
            "final_samples": final_samples,
            "result_quantile": config.result_quantile,
        },
        episodes=len(traces),
    )
