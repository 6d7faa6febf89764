"""Scripted demonstrators behind one small `Policy` protocol, and the recorder of demonstrations.

Registered policies: ``pass``, ``shoot``, ``intercept`` (the ``receive`` behaviour), ``avoid``,
``mark`` and ``clear`` (the passer's behaviours, each declaring its sub-goals,
`demonstrators.subgoals`), ``receive`` (the pass receiver), ``watch`` (the observer while it
observes), ``idle`` (stands still). Any object with `act(observation)` can stand in
(`reset(seed)`, `phase` and `phases` are optional); pass ``"module:Class"``. A scripted passer
can also act imperfectly (`demonstrators.imperfect`, ``record(..., style="imperfect")``).
"""

from demonstrators.avoiding import AvoidPolicy
from demonstrators.clearing import ClearPolicy
from demonstrators.dataset import DatasetError, DemonstrationSet, Episode
from demonstrators.idle import IdlePolicy
from demonstrators.imperfect import Imperfect
from demonstrators.intercepting import InterceptPolicy
from demonstrators.kicking import BallToTarget, PassPolicy, ShootPolicy
from demonstrators.marking import MarkPolicy
from demonstrators.policy import (
    Policy,
    PolicyError,
    UserPolicy,
    make_policy,
    register_policy,
    registered_policies,
)
from demonstrators.recorder import record
from demonstrators.subgoals import SubGoal
from demonstrators.supporting import ReceivePolicy, WatchPolicy

register_policy("pass", lambda agent: PassPolicy(agent))
register_policy("shoot", lambda agent: ShootPolicy(agent))
register_policy("receive", lambda agent: ReceivePolicy(agent))
register_policy("intercept", lambda agent: InterceptPolicy(agent))
register_policy("avoid", lambda agent: AvoidPolicy(agent))
register_policy("mark", lambda agent: MarkPolicy(agent))
register_policy("clear", lambda agent: ClearPolicy(agent))
register_policy("watch", lambda agent: WatchPolicy(agent))
register_policy("idle", lambda agent: IdlePolicy(agent))

__all__ = [
    "AvoidPolicy",
    "BallToTarget",
    "ClearPolicy",
    "DatasetError",
    "DemonstrationSet",
    "Episode",
    "IdlePolicy",
    "Imperfect",
    "InterceptPolicy",
    "MarkPolicy",
    "PassPolicy",
    "Policy",
    "PolicyError",
    "ReceivePolicy",
    "ShootPolicy",
    "SubGoal",
    "UserPolicy",
    "WatchPolicy",
    "make_policy",
    "record",
    "register_policy",
    "registered_policies",
]
