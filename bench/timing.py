"""Timing shared by the benchmarks (imported by the scripts beside it, run as
``python bench/NAME.py``)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")


def best_of(repeat: int, fn: Callable[[], T]) -> tuple[float, T]:
    """Shortest wall time of ``repeat`` calls (the machine may be shared) and the last result."""
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - start)
    return best, result
