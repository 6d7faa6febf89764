"""One recursive `from_dict` rebuilds every configuration from its JSON or TOML form."""

from __future__ import annotations

import json

import pytest

from learner.loop import RunConfig
from msl_env import SoccerConfig
from msl_env.settings import from_dict


@pytest.mark.parametrize("config", [SoccerConfig(), RunConfig(), RunConfig.quick()])
def test_a_configuration_survives_json_exactly(config) -> None:
    """Nested sections come back as their dataclasses, lists as tuples: equal to the original."""
    data = json.loads(json.dumps(config.to_dict()))
    assert from_dict(type(config), data) == config


def test_an_unknown_key_is_named_with_its_section() -> None:
    data = RunConfig().to_dict()
    data["dqn"]["fraems"] = 10
    with pytest.raises(ValueError, match=r"unknown setting 'dqn\.fraems'"):
        RunConfig.from_dict(data)
    with pytest.raises(ValueError, match="unknown setting 'sensors'"):
        SoccerConfig.from_dict({"sensors": {}})


def test_a_section_that_is_not_a_table_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match=r"watch\.attention must be a table"):
        RunConfig.from_dict({"watch": {"attention": 3}})


def test_a_value_the_dataclass_refuses_keeps_its_own_message() -> None:
    with pytest.raises(ValueError, match="window must be >= 3"):
        RunConfig.from_dict({"watch": {"attention": {"window": 2}}})
