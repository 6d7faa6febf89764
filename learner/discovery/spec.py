"""A behaviour module's specification: plain data saying *what* the module achieves.

A spec names its state space (feature variables) and the goal state in it. Each variable has a
role: ``reach`` (the demonstrations changed it on the way into the goal: centre and tolerance),
``keep`` (it belongs to the goal but the demonstrations held it there all along, as the turn
keeps the ball at the kicker: centre and tolerance) or ``any`` (it belongs to the space, the
policy sees it, but its goal value does not matter: Table I's "distance to ball: arbitrary").
The goal region is every ``reach`` and ``keep`` variable within tolerance. The spec also says
how it was found (information, the
thresholds used, the demonstrations, the behaviour). A trained module is a spec plus weights
(`learner.act.modules`). Until a module is trained, `proxy_value` stands in for its state value in
the suppression of attention: exp(-normalised distance to the goal region), which rises wherever
a learned value would (it is what the reward of the module pays for).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from learner.observe.features import ANGULAR, feature_index
from msl_env import wrap_angle

SPEC_VERSION = 1


ROLES = ("reach", "keep", "any")
LOST = 2.0
"""A kept variable beyond this many tolerances is lost (`ModuleSpec.lost`)."""


@dataclass(frozen=True)
class VariableGoal:
    """One variable of a module's state space and its goal."""

    name: str
    role: str
    """``reach``, ``keep`` or ``any`` (see the module docstring)."""
    centre: float | None
    """Goal value (SI units); None for ``any``."""
    tolerance: float | None
    """Half-width of the goal region around `centre`; None for ``any``."""
    scale: float
    """Typical spread of the variable while watching (normalises the proxy value and inputs)."""

    @property
    def arbitrary(self) -> bool:
        return self.role == "any"

    def __post_init__(self) -> None:
        feature_index(self.name)
        if self.role not in ROLES:
            raise ValueError(f"{self.name}: role must be one of {ROLES}, got {self.role!r}")
        if (self.centre is None) != self.arbitrary or (self.tolerance is None) != self.arbitrary:
            raise ValueError(
                f"{self.name}: centre and tolerance are set exactly unless role is 'any'"
            )
        if self.tolerance is not None and not self.tolerance > 0:
            raise ValueError(f"{self.name}: tolerance must be > 0, got {self.tolerance}")
        if not self.scale > 0:
            raise ValueError(f"{self.name}: scale must be > 0, got {self.scale}")

    def error(self, values: np.ndarray) -> np.ndarray:
        """Signed distance of `values` from the goal centre (wrapped for angles)."""
        d = np.asarray(values, dtype=float) - self.centre
        return wrap_angle(d) if self.name in ANGULAR else d


@dataclass(frozen=True, eq=False)
class GoalArrays:
    """A spec's variables as parallel arrays (V,): feature columns, goal centres and
    tolerances (0 and inf for ``any``), scales, and which variables are angles, have a goal,
    are kept; `wrapped` indexes the angles with a goal."""

    columns: np.ndarray
    centre: np.ndarray
    tolerance: np.ndarray
    scale: np.ndarray
    angular: np.ndarray
    has_goal: np.ndarray
    keep: np.ndarray
    wrapped: np.ndarray

    @classmethod
    def of(cls, variables: tuple[VariableGoal, ...]) -> GoalArrays:
        angular = np.array([v.name in ANGULAR for v in variables], dtype=bool)
        has_goal = np.array([not v.arbitrary for v in variables], dtype=bool)
        return cls(
            columns=np.array([feature_index(v.name) for v in variables], dtype=int),
            centre=np.array([0.0 if v.arbitrary else v.centre for v in variables]),
            tolerance=np.array([np.inf if v.arbitrary else v.tolerance for v in variables]),
            scale=np.array([v.scale for v in variables], dtype=float),
            angular=angular,
            has_goal=has_goal,
            keep=np.array([v.role == "keep" for v in variables], dtype=bool),
            wrapped=np.flatnonzero(angular & has_goal),
        )

    def errors(self, features: np.ndarray) -> np.ndarray:
        """(T, V) signed errors from the centres (wrapped for angles; an ``any`` variable's
        value as it is) of (T, F) features."""
        e = features[:, self.columns] - self.centre
        if len(self.wrapped):
            e[:, self.wrapped] = wrap_angle(e[:, self.wrapped])
        return e


@dataclass(frozen=True)
class ModuleSpec:
    name: str
    variables: tuple[VariableGoal, ...]
    behavior: str = ""
    information: float = 0.0
    """Bias-corrected mutual information (nats) that selected this space."""
    recurrence: float = 0.0
    """Share of the watched demonstrations that reached this goal at a remarkable point."""
    thresholds: dict[str, float] = field(default_factory=dict)
    """Thresholds used in the discovery (attention, information, recurrence)."""
    episodes: int = 0
    """Number of demonstrations watched when the module was made."""
    provenance: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.variables:
            raise ValueError(f"module {self.name!r} has no variables")
        if not any(v.role == "reach" for v in self.variables):
            raise ValueError(f"module {self.name!r} reaches nothing: no variable has role 'reach'")

    @property
    def variable_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables)

    @property
    def columns(self) -> list[int]:
        return self.goal.columns.tolist()

    @cached_property
    def goal(self) -> GoalArrays:
        """The variables' goals as arrays, built once per spec: the practice env, the options
        and the suppression test a goal at every decision, where a loop over the variables
        cost more than the rest of the decision's arithmetic."""
        return GoalArrays.of(self.variables)

    def errors(self, features: np.ndarray) -> np.ndarray:
        """(T, V) each variable's `VariableGoal.error` (an ``any`` variable: its value), NaN
        where unobserved."""
        return self.goal.errors(np.atleast_2d(np.asarray(features, dtype=float)))

    def in_goal(self, features: np.ndarray) -> np.ndarray:
        """(T,) bool: every non-arbitrary variable within tolerance (False where unobserved)."""
        g = self.goal
        with np.errstate(invalid="ignore"):
            inside = np.abs(self.errors(features)[:, g.has_goal]) <= g.tolerance[g.has_goal]
        return inside.all(axis=1)

    def goal_distance(
        self, features: np.ndarray, roles: tuple[str, ...] = ("reach", "keep")
    ) -> np.ndarray:
        """(T,) normalised distance to the goal region: sum over the variables with `roles` of
        max(0, |error| - tolerance) / scale; NaN where unobserved."""
        g = self.goal
        e = self.errors(features)
        total = np.zeros(len(e))
        for k, v in enumerate(self.variables):
            if v.role in roles:
                total += np.maximum(np.abs(e[:, k]) - g.tolerance[k], 0.0) / g.scale[k]
        return total

    def proxy_value(self, features: np.ndarray) -> np.ndarray:
        """Stand-in state value of an untrained module, in (0, 1] like a learned one normalised
        (`learner.act.modules.BehaviorModule.value`): exp(-distance to the goal in the *reached*
        variables), what the module makes progress in (kept ones hold all along)."""
        return np.exp(-self.goal_distance(features, ("reach",)))

    def kept(self, features: np.ndarray) -> np.ndarray:
        """(K,) bool for one feature vector: each ``keep`` variable within its tolerance (the
        ones the module starts holding, `lost` watches them)."""
        return self._within_kept(features, 1.0)

    def lost(self, features: np.ndarray, held: np.ndarray) -> bool:
        """Whether a ``keep`` variable that `held` (from `kept` at the start) has gone beyond
        `LOST` times its tolerance in one feature vector: practice ends there as a failure, so
        the module's policy means nothing beyond (an option terminates there too)."""
        held = np.asarray(held, dtype=bool)
        if held.shape != (int(self.goal.keep.sum()),):
            raise ValueError(f"held has shape {held.shape}, expected one flag per kept variable")
        return bool((held & ~self._within_kept(features, LOST)).any())

    def _within_kept(self, features: np.ndarray, tolerances: float) -> np.ndarray:
        """(K,) bool: each ``keep`` variable of one feature vector within `tolerances` times its
        tolerance (False where unobserved)."""
        g = self.goal
        with np.errstate(invalid="ignore"):
            return np.abs(self.errors(features)[0, g.keep]) <= tolerances * g.tolerance[g.keep]

    def repeats(self, other: ModuleSpec) -> bool:
        """Whether this goal says nothing `other`'s does not: each of its variables with a goal
        has the same role in `other` and an overlapping goal interval (this module's events are
        `other`'s, seen with fewer variables observed). A reached variable that `other` only keeps
        (the approach reaches the ball that the turn keeps) makes a different module."""
        theirs = {v.name: v for v in other.variables}
        for v in self.variables:
            if v.arbitrary:
                continue
            o = theirs.get(v.name)
            if o is None or o.role != v.role:
                return False
            if abs(float(o.error(np.array(v.centre)))) > o.tolerance + v.tolerance:
                return False
        return True

    # the ValueModule protocol of learner.observe.suppression
    def value(self, features: np.ndarray) -> np.ndarray:
        return self.proxy_value(features)

    def to_dict(self) -> dict[str, Any]:
        return {"spec_version": SPEC_VERSION, **asdict(self)}

    def to_json(self) -> str:
        """Standard JSON: NaN (an unseen variable in `provenance["starts"]`) is written null."""
        return json.dumps(_nan_to_none(self.to_dict()), indent=2, allow_nan=False)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ModuleSpec:
        data = dict(data)
        version = data.pop("spec_version", None)
        if type(version) is not int or version != SPEC_VERSION:
            raise ValueError(
                f"module spec version {version!r} is not {SPEC_VERSION} (this package's)"
            )
        try:
            variables = tuple(VariableGoal(**v) for v in data.pop("variables"))
            return cls(variables=variables, **data)
        except (KeyError, TypeError) as err:
            raise ValueError(f"not a module spec: {err}") from err

    @classmethod
    def from_json(cls, text: str) -> ModuleSpec:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as err:
            raise ValueError(f"module spec is not valid JSON: {err}") from err
        if not isinstance(data, dict):
            raise ValueError("module spec JSON must be an object")
        return cls.from_dict(data)


def _nan_to_none(value: Any) -> Any:
    if isinstance(value, float) and value != value:
        return None
    if isinstance(value, dict):
        return {k: _nan_to_none(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_nan_to_none(v) for v in value]
    return value
