"""The machine's two cores for one run: evaluations split in two, independent trainings side by
side.

Evaluations are a third of a run's wall (learning-curve points, stop confirmations, final
trials), and their attempts are independent: attempt k starts from seed ``seed + k`` and depends
on nothing else. Inside `two_cores()`, `run_attempts` runs the first half of an evaluation's
attempts here and the second half in a worker process, at the same time, and joins them in
order: the outcomes are the ones a single process computes, attempt for attempt.

An evaluation that gives up once its target is out of reach (`learner.act.dqn.out_of_reach`)
lets each half give up on its own failures: a half gives up only when its failures alone exceed
what the whole evaluation may lose, so each half runs at least the attempts a single process
would have run in it, and the joined outcomes are cut where a single process would have given
up: the same attempts, the same count (a choice among curve points pools its confirmation's
attempts, `learner.act.dqn.estimated_rate`).

Independent tasks (a behaviour's new modules, each trained from its own seed) run two at a
time with `in_turn`: every second one in the worker, with the same result as here.

`attempts_later` hands an evaluation whose answer can wait (a learning-curve point) to the worker
whole, while this process goes on training; where the worker is busy, the attempts run here when
their outcomes are asked for. Either way they are the outcomes `run_attempts` gives.

The worker is forked when the block opens (a clean, early fork, as PyTorch's data loaders do), so
it knows every policy registered by then; where fork is unavailable it is spawned.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from contextlib import contextmanager
from typing import TypeVar

import torch

from learner.act.dqn import out_of_reach

T = TypeVar("T")
Attempts = Callable[[Sequence[int], int, "float | None"], list]
"""``attempts(seeds, episodes, give_up_below)``: one outcome per seed it ran, in order, each a
tuple whose first item is the attempt's success; it stops once its own failures put
`give_up_below` out of reach for an evaluation of `episodes` (`learner.act.dqn.out_of_reach` on
its own counts). Picklable: a module-level function, or a `functools.partial` of one."""

_PR_SET_PDEATHSIG = 1
_worker: ProcessPoolExecutor | None = None
_lent: list[Future] = []
"""Tasks the worker runs for `in_turn`: until they are done, evaluations run here whole."""


@contextmanager
def two_cores(enabled: bool = True) -> Iterator[None]:
    """Within the block, `run_attempts` shares every evaluation with a worker process
    (`enabled=False`: the block runs everything here, as outside it)."""
    global _worker
    if not enabled or _worker is not None:
        yield
        return
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
    _worker = ProcessPoolExecutor(1, mp_context=context, initializer=_in_the_worker)
    _worker.submit(int).result()  # start it now, before this process grows
    try:
        yield
    finally:
        _worker.shutdown(cancel_futures=True)
        _worker = None
        _lent.clear()


def in_turn(tasks: Sequence[Callable[[], T]]) -> Iterator[T]:
    """The results of independent `tasks`, in their order; inside `two_cores()` every second
    task runs in the worker meanwhile (each task must then be picklable), and the evaluations of
    the others run here whole until the worker's tasks are done."""
    if _worker is None:
        yield from (task() for task in tasks)
        return
    theirs = {k: _worker.submit(task) for k, task in enumerate(tasks) if k % 2}
    _lent.extend(theirs.values())
    try:
        for k, task in enumerate(tasks):
            yield theirs[k].result() if k in theirs else task()
    finally:
        for future in theirs.values():
            future.cancel()
            _lent.remove(future)


def _in_the_worker() -> None:
    """The worker runs on one thread, has no worker of its own (a fork copies the handle), and
    on Linux dies with the run: a killed run must not leave it writing a checkpoint that the
    resumed run trains from."""
    global _worker
    _worker = None
    torch.set_num_threads(1)
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


def run_attempts(
    attempts: Attempts, seed: int, episodes: int, give_up_below: float | None = None
) -> list:
    """The outcomes of attempts from seeds ``seed .. seed + episodes - 1`` (fewer when the
    evaluation gives up), half of them in the worker inside `two_cores()`."""
    _check_episodes(episodes)
    seeds = range(seed, seed + episodes)
    if _worker is None or episodes < 2 or not all(f.done() for f in _lent):
        return attempts(seeds, episodes, give_up_below)
    half = (episodes + 1) // 2
    theirs: Future = _worker.submit(attempts, seeds[half:], episodes, give_up_below)
    mine = attempts(seeds[:half], episodes, give_up_below)
    return _as_one_process(mine + theirs.result(), episodes, give_up_below)


def attempts_later(attempts: Attempts, seed: int, episodes: int) -> Callable[[], list]:
    """``later()`` gives the outcomes of ``run_attempts(attempts, seed, episodes)``: computed
    meanwhile by the worker inside `two_cores()` when it is free now, else when asked for.
    `attempts` must not change until then (pass a copy of anything still being trained)."""
    _check_episodes(episodes)
    if _worker is None or not all(f.done() for f in _lent):
        return lambda: run_attempts(attempts, seed, episodes)
    return _worker.submit(attempts, range(seed, seed + episodes), episodes, None).result


def _check_episodes(episodes: int) -> None:
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"an evaluation needs at least one attempt, got episodes={episodes!r}")


def _as_one_process(outcomes: list, episodes: int, give_up_below: float | None) -> list:
    """The first of the joined `outcomes` a single process would have run: up to where
    `give_up_below` went out of reach for an evaluation of `episodes`."""
    successes = 0
    for k, outcome in enumerate(outcomes):
        if out_of_reach(successes, k, episodes, give_up_below):
            return outcomes[:k]
        successes += int(outcome[0])
    return outcomes
