"""How often each declared sub-goal held at the end of its phase, from the true world states."""

from __future__ import annotations

from demonstrators import DemonstrationSet
from demonstrators.subgoals import phase_end
from learner.observe.features import FEATURES, true_features
from msl_env import SoccerConfig


def hold_rates(data: DemonstrationSet, agent: str = "passer") -> dict[str, tuple[int, int]]:
    """phase -> (episodes in which its sub-goal held at the phase's end, episodes in which the
    phase ended), for every sub-goal `agent` declared."""
    config = SoccerConfig.from_dict(data.metadata["env_config"])
    rates = {}
    for goal in data.subgoals(agent):
        held = ended = 0
        for i in range(data.n_episodes):
            t = phase_end(data.phase_labels(agent, i), goal.phase)
            if t is None:
                continue
            row = true_features(data.episode(i).states[t : t + 1], config, subject=agent)[0]
            ended += 1
            held += goal.holds(dict(zip(FEATURES, row.tolist(), strict=True)))
        rates[goal.phase] = (held, ended)
    return rates
