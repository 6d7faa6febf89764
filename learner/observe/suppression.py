"""Suppression of attention by already-learned modules (paper eqs. 6-9).

A module l whose state value V_l keeps rising along the demonstrator's observed trajectory
"explains" what the demonstrator is doing, so the attention it would otherwise raise should not
create a new module. The paper accumulates the value changes ``e_l(t) = e_l(t-1) + dV``,
``dV = V_l(t) - V_l(t-1)``, bounded by k2 (eqs. 7-8), turns them into a reliability
``R_l = 1 / (1 + exp(-k1 e_l))`` (eq. 6) and suppresses ``A_hat = (1 - max_l R_l) A`` (eq. 9).

Engineering choices, each switchable for an ablation:

1. **Bound** (``bound``). ``"freeze"`` is eq. 8 read literally: once ``|e| > k2`` after an update,
   ``dV`` is 0 for good, so one overshoot fixes the module's opinion even if the demonstrator
   turns away. ``"clamp"`` (default) clips e to [-k2, k2] after each update, the reading of k2 as
   "maximum absolute value of e": e stays bounded *and* keeps following the evidence.
2. **Evidence, not prior** (``evidence_only``). With e = 0 the paper's R_l = 0.5 would halve
   attention everywhere, even for a module whose value is flat along the trajectory, i.e. one that
   explains nothing. The suppression factor therefore uses only the evidence part
   ``s_l = max(0, 2 R_l - 1)`` (= ``tanh(k1 e_l / 2)`` for e > 0, 0 otherwise):
   ``A_hat = (1 - max_l s_l) A``. The paper's R_l is still returned for plots;
   ``evidence_only=False`` restores the literal ``(1 - max_l R_l) A``.
3. **Option termination** (``terminate``). A module whose goal has been reached keeps a high V
   while the demonstrator does something new next to it, which would hide the novel part (with
   clamping, e stays at k2 there). Each module therefore also has a goal test. ``hold`` samples
   after the demonstrator's state first enters the goal region the module's option terminates: e
   is reset to 0 and stays frozen at 0; it re-arms (accumulates again) only once the state has
   stayed *outside* the goal region for ``hold`` consecutive samples. Counting from the first
   entry and re-arming only after a sustained exit is a hysteresis: the goal test runs on the
   demonstrator's *observed* state, and observation noise makes it flicker at the goal's edge,
   which must neither postpone the termination nor restart the module. The default ``hold``
   equals the attention window length, because attention at t reflects the window of the last N
   samples: the module still explains that attention until its window has moved past the
   arrival at the goal.
4. **Leak** (``leak``): e forgets at a rate of one attention window, so it measures whether
   the demonstrator is *currently* following the module's policy (the paper: "how the observed
   behaviour follows the policy of the module"); ``leak=1`` is eq. 7 as printed.
5. **Missing values.** If V_l(t) is NaN (the module's inputs are unobservable), dV = 0 (e holds),
   and the next valid V is differenced against the last valid one, so an occlusion neither
   creates nor destroys evidence.

With no modules, A_hat == A. The recursion is sequential in time; the batch function runs the
same per-sample step as the online class, so both agree exactly.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

import numpy as np

__all__ = [
    "OnlineSuppression",
    "SuppressionConfig",
    "SuppressionTrace",
    "ValueModule",
    "suppress",
    "value_traces",
]


@dataclass(frozen=True)
class SuppressionConfig:
    """Parameters of the module reliability (eqs. 6-8) and of the engineering choices."""

    k1: float = 20.0
    """Gradient of the sigmoid (eq. 6), > 0. With the leak, e settles at dV / (1 - leak) while V
    rises steadily: a value (range 0..1) that rises over a 100-sample segment gives e = 0.1 and
    evidence tanh(1.0) = 0.76; over a 40-sample segment e = 0.25 and evidence 0.99."""

    k2: float = 0.5
    """Bound on |e| (eq. 8), > 0: how much accumulated value change counts as full evidence. For
    values in [0, 1] (a discounted goal reward of 1), 0.5 is half the range."""

    bound: Literal["clamp", "freeze"] = "clamp"
    """``"clamp"``: clip e to [-k2, k2] after each update (e keeps following the evidence).
    ``"freeze"``: eq. 8 literally, no further change once |e| > k2."""

    evidence_only: bool = True
    """Suppress by ``max(0, 2 R_l - 1)`` (a flat value explains nothing) instead of the paper's
    R_l (which halves attention at e = 0)."""

    terminate: bool = True
    """Reset e to 0 and hold it there once the module's goal has been held for ``hold``
    samples, so a finished module does not hide what the demonstrator does next."""

    hold: int = 10
    """Samples after first entering the goal before the option terminates, >= 1; default = the
    attention window length, since attention reflects the last N samples."""

    leak: float = 0.9
    """Per-sample retention of e, in (0, 1]: ``e(t) = leak * e(t-1) + dV`` (1 = eq. 7 as
    printed). With a leak, e measures the *recent* rise of V (time constant 1 / (1 - leak) =
    10 samples, one attention window): a module whose value stalls while the demonstrator does
    something else stops explaining it, even if the module never reaches its goal (the
    learned turn module's value rose during a shot's approach, then stayed high and hid the
    shot's own turn)."""

    def __post_init__(self) -> None:
        for name in ("k1", "k2"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise TypeError(f"{name} must be a real number, got {value!r}")
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be finite and > 0, got {value!r}")
        if self.bound not in ("clamp", "freeze"):
            raise ValueError(f"bound must be 'clamp' or 'freeze', got {self.bound!r}")
        for name in ("evidence_only", "terminate"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"{name} must be a bool, got {getattr(self, name)!r}")
        if isinstance(self.hold, bool) or not isinstance(self.hold, numbers.Integral):
            raise TypeError(f"hold must be an int, got {self.hold!r}")
        if self.hold < 1:
            raise ValueError(f"hold must be >= 1, got {self.hold}")
        if not (isinstance(self.leak, numbers.Real) and 0 < self.leak <= 1):
            raise ValueError(f"leak must be in (0, 1], got {self.leak!r}")


@dataclass(frozen=True)
class SuppressionTrace:
    """Batch result of :func:`suppress`."""

    e: np.ndarray
    """(L, T) accumulated value change per module after each sample."""
    R_paper: np.ndarray
    """(L, T) the paper's module reliability 1 / (1 + exp(-k1 e)) (eq. 6)."""
    factor: np.ndarray
    """(T,) suppression factor, A_hat / A."""
    A_hat: np.ndarray
    """(T,) suppressed degree of attention (eq. 9)."""


@runtime_checkable
class ValueModule(Protocol):
    """What suppression needs from a learned module, evaluated on the demonstrator's features."""

    def value(self, features: np.ndarray) -> np.ndarray:
        """State value V (T,) of each row of ``features`` (T, F); NaN if unobservable."""
        ...

    def in_goal(self, features: np.ndarray) -> np.ndarray:
        """(T,) bool: the state of each row is inside the module's goal region."""
        ...


def _sigmoid(z: float) -> float:
    if z >= 0.0:
        return 1.0 / (1.0 + math.exp(-z))
    ez = math.exp(z)
    return ez / (1.0 + ez)


class OnlineSuppression:
    """Suppressed attention one sample at a time for ``n_modules`` learned modules.

    After each :meth:`update`, ``factor`` is the suppression factor A_hat / A, :attr:`e` and
    :attr:`R_paper` the modules' state. Gives exactly the numbers of :func:`suppress`.
    """

    def __init__(self, n_modules: int, config: SuppressionConfig) -> None:
        if isinstance(n_modules, bool) or not isinstance(n_modules, numbers.Integral):
            raise TypeError(f"n_modules must be an int, got {n_modules!r}")
        if n_modules < 0:
            raise ValueError(f"n_modules must be >= 0, got {n_modules}")
        if not isinstance(config, SuppressionConfig):
            raise TypeError(f"config must be a SuppressionConfig, got {type(config).__name__}")
        self.n_modules = int(n_modules)
        self.config = config
        self.reset()

    def reset(self) -> None:
        """New episode: e = 0, no previous value, goal counters cleared."""
        self._e = [0.0] * self.n_modules
        self._last_v = [math.nan] * self.n_modules
        self._since_entry = [-1] * self.n_modules  # samples since entering the goal; -1: armed
        self._outside_run = [0] * self.n_modules  # consecutive samples outside the goal
        self._r_paper = [0.5] * self.n_modules
        self.factor = 1.0

    @property
    def e(self) -> np.ndarray:
        """Accumulated value change per module (L,) after the last update."""
        return np.array(self._e)

    @property
    def R_paper(self) -> np.ndarray:
        """The paper's module reliability (L,) (eq. 6) after the last update, for plots."""
        return np.array(self._r_paper)

    def update(self, A: float, values: np.ndarray, in_goal: np.ndarray) -> float:
        """Feed one sample: attention A, module values (L,), goal tests (L,); return A_hat."""
        if not math.isfinite(A):
            raise ValueError(f"A must be finite, got {A!r}")
        v = np.asarray(values, dtype=float)
        g = np.asarray(in_goal)
        if v.shape != (self.n_modules,):
            raise ValueError(f"values must have shape ({self.n_modules},), got {v.shape}")
        if g.shape != (self.n_modules,) or g.dtype != np.bool_:
            raise ValueError(
                f"in_goal must be a bool array of shape ({self.n_modules},), "
                f"got dtype {g.dtype}, shape {g.shape}"
            )
        return self._step(float(A), v.tolist(), g.tolist())

    def _step(self, a: float, values: list[float], in_goal: list[bool]) -> float:
        cfg = self.config
        best = 0.0
        for i, v in enumerate(values):
            e = self._e[i]
            if cfg.terminate and self._terminated(i, in_goal[i]):
                e = 0.0
            elif not math.isnan(v) and not math.isnan(self._last_v[i]):
                dv = v - self._last_v[i]
                if cfg.bound == "clamp":
                    e = min(max(cfg.leak * e + dv, -cfg.k2), cfg.k2)
                elif abs(e) <= cfg.k2:
                    e = cfg.leak * e + dv
            if not math.isnan(v):
                self._last_v[i] = v
            self._e[i] = e
            r = _sigmoid(cfg.k1 * e)
            self._r_paper[i] = r
            evidence = (math.tanh(0.5 * cfg.k1 * e) if e > 0.0 else 0.0) if cfg.evidence_only else r
            best = max(best, evidence)
        self.factor = 1.0 - best
        return self.factor * a

    def _terminated(self, i: int, in_goal: bool) -> bool:
        """Advance module i's option state by one sample; True while its option has ended."""
        hold = self.config.hold
        self._outside_run[i] = 0 if in_goal else self._outside_run[i] + 1
        if self._since_entry[i] < 0:
            if not in_goal:
                return False
            self._since_entry[i] = 0
        self._since_entry[i] += 1
        if self._outside_run[i] >= hold:  # left the goal for good: re-arm
            self._since_entry[i] = -1
            return False
        return self._since_entry[i] >= hold


def suppress(
    A: np.ndarray, values: np.ndarray, in_goal: np.ndarray, config: SuppressionConfig
) -> SuppressionTrace:
    """Suppressed attention of one episode: A (T,), values (L, T), in_goal (L, T) bool."""
    a = np.asarray(A, dtype=float)
    if a.ndim != 1:
        raise ValueError(f"A must have shape (T,), got {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError(
            f"A must be finite, got non-finite values at {np.flatnonzero(~np.isfinite(a))}"
        )
    n_steps = a.shape[0]
    v = np.asarray(values, dtype=float)
    if v.ndim != 2 or v.shape[1] != n_steps:
        raise ValueError(f"values must have shape (L, {n_steps}), got {v.shape}")
    g = np.asarray(in_goal)
    if g.shape != v.shape or g.dtype != np.bool_:
        raise ValueError(
            f"in_goal must be a bool array of shape {v.shape}, got dtype {g.dtype}, shape {g.shape}"
        )
    online = OnlineSuppression(v.shape[0], config)
    e = np.empty_like(v)
    r_paper = np.empty_like(v)
    factor = np.empty(n_steps)
    a_hat = np.empty(n_steps)
    for t, (a_t, v_t, g_t) in enumerate(zip(a.tolist(), v.T.tolist(), g.T.tolist(), strict=True)):
        a_hat[t] = online._step(a_t, v_t, g_t)
        e[:, t] = online._e
        r_paper[:, t] = online._r_paper
        factor[t] = online.factor
    return SuppressionTrace(e=e, R_paper=r_paper, factor=factor, A_hat=a_hat)


def value_traces(
    modules: Sequence[ValueModule], features: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Evaluate each module's value and goal test along ``features`` (T, F).

    Returns ``(values (L, T) float, in_goal (L, T) bool)``, the inputs of :func:`suppress`.
    """
    f = np.asarray(features, dtype=float)
    if f.ndim != 2:
        raise ValueError(f"features must have shape (T, F), got {f.shape}")
    n_steps = f.shape[0]
    values = np.empty((len(modules), n_steps))
    goals = np.empty((len(modules), n_steps), dtype=bool)
    for i, module in enumerate(modules):
        if not isinstance(module, ValueModule):
            raise TypeError(f"module {i} ({type(module).__name__}) has no value/in_goal methods")
        v = np.asarray(module.value(f), dtype=float)
        g = np.asarray(module.in_goal(f))
        if v.shape != (n_steps,):
            raise ValueError(f"module {i}: value() returned shape {v.shape}, expected ({n_steps},)")
        if g.shape != (n_steps,) or g.dtype != np.bool_:
            raise ValueError(
                f"module {i}: in_goal() returned {g.dtype} {g.shape}, expected bool ({n_steps},)"
            )
        values[i] = v
        goals[i] = g
    return values, goals
