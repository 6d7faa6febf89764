"""From watched episodes to module specs: which state space and goal explain the attention
(paper III-E), segmentation, and the behaviour's result.

=================  ============================================================================
`binning`          fixed bins of every variable; the candidate state spaces
`information`      mutual information with a surrogate chance level
`arrivals`         where the demonstrator has just arrived in each space, episode by episode
`goal_search`      the goal region most demonstrations arrive in, wherever it lies
`space_scores`     a space's information on its goal region, chance-corrected
`config`           the discovery parameters and default candidate variables
`selection`        space and goal selection, online (`OnlineDiscovery`) or over a set
`goals`            a chosen space's goal region and roles, as a `ModuleSpec`
`spec`             the module spec: plain data saying what a module achieves
`watching`         a recorded set watched online, a decision after every episode
`segmentation`     remarkable points, scored against the demonstrators' true phases
`outcome`          the behaviour's result, from the demonstrations' final states
`observed_starts`  where practice starts, from the observed segments
`resting`          whether a goal is a place the demonstrators came to rest in
`result_module`    a result no option ends in, as a module of the whole shared end state
=================  ============================================================================
"""

from learner.discovery.config import CANDIDATES, DiscoveryConfig
from learner.discovery.observed_starts import with_observed_starts
from learner.discovery.outcome import infer_result
from learner.discovery.resting import with_rests
from learner.discovery.result_module import result_module
from learner.discovery.segmentation import remarkable_points, score_set
from learner.discovery.selection import DiscoveryResult, OnlineDiscovery, discover
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.discovery.watching import Watched, watch

__all__ = [
    "CANDIDATES",
    "DiscoveryConfig",
    "DiscoveryResult",
    "ModuleSpec",
    "OnlineDiscovery",
    "VariableGoal",
    "Watched",
    "discover",
    "infer_result",
    "remarkable_points",
    "result_module",
    "score_set",
    "watch",
    "with_observed_starts",
    "with_rests",
]
