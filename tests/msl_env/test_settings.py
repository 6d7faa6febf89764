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


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"dqn": {"frames": "abc"}}, r"dqn\.frames must be an integer, got 'abc'"),
        ({"dqn": {"frames": 3.5}}, r"dqn\.frames must be an integer, got 3\.5"),
        ({"dqn": {"frames": True}}, r"dqn\.frames must be an integer, got True"),
        ({"dqn": {"lr": "fast"}}, r"dqn\.lr must be a number, got 'fast'"),
        ({"dqn": {"stop_at": "x"}}, r"dqn\.stop_at must be a number, got 'x'"),
        ({"watch": {"hindsight": "yes"}}, r"watch\.hindsight must be true or false, got 'yes'"),
        ({"watch": {"suppression": {"bound": "cap"}}}, r"bound must be one of \['clamp'"),
        ({"dqn": {"hidden": [64, "wide"]}}, r"dqn\.hidden\[1\] must be an integer, got 'wide'"),
        ({"practice": {"start_distance": [1.0]}}, r"start_distance must have 2 values"),
        ({"behaviors": ["pass", 3]}, r"behaviors\[1\] must be a string, got 3"),
        ({"behaviors": "pass"}, r"behaviors must be a list, got 'pass'"),
        ({"stop_after": 7}, r"stop_after must be a string, got 7"),
    ],
)
def test_a_value_of_the_wrong_kind_is_refused_by_name(data, message) -> None:
    with pytest.raises(ValueError, match=message):
        RunConfig.from_dict(data)


def test_an_int_is_a_number_and_none_is_allowed_where_optional() -> None:
    config = RunConfig.from_dict({"dqn": {"lr": 1, "stop_at": None}})
    assert config.dqn.lr == 1 and config.dqn.stop_at is None
