"""Configuration dataclasses from plain data (JSON, TOML): one recursive `from_dict` for all.

Every configuration of the package (the world's `SoccerConfig`, a run's `RunConfig` and each of
its sections) is a frozen dataclass saved with `dataclasses.asdict`. `from_dict` rebuilds any of
them from that form, reading the fields' type hints: a nested dataclass comes back from its
table, a tuple from a list (JSON and TOML have no tuples). An unknown key is refused by name, so
a typo in a TOML file or a ``--set`` flag never passes silently.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

__all__ = ["from_dict"]

T = TypeVar("T")


def from_dict(cls: type[T], data: Mapping[str, Any], where: str = "") -> T:
    """Rebuild the dataclass `cls` from `data` (as `dataclasses.asdict` wrote it); `where`
    prefixes the names in error messages (``"dqn."``)."""
    if not isinstance(data, Mapping):
        raise ValueError(
            f"{where.rstrip('.') or cls.__name__} must be a table of settings, got {data!r}"
        )
    hints = typing.get_type_hints(cls)
    known = [f.name for f in dataclasses.fields(cls) if f.init]
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise ValueError(f"unknown setting {where + unknown[0]!r}; known: {sorted(known)}")
    kwargs = {key: _value(hints[key], value, f"{where}{key}") for key, value in data.items()}
    try:
        return cls(**kwargs)
    except TypeError as err:
        raise ValueError(f"bad {where.rstrip('.') or cls.__name__} settings: {err}") from err


def _value(hint: Any, value: Any, where: str) -> Any:
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        return from_dict(hint, value, f"{where}.")
    if _is_tuple(hint) and isinstance(value, list):
        value = tuple(value)
    _check(hint, value, where)
    return value


_KINDS = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}


def _check(hint: Any, value: Any, where: str) -> None:
    """Refuse, by name, a `value` that is not of the plain kind `hint` says (a bool, an int, a
    number, a string, one of a Literal's values, None where optional, and tuples of those,
    element by element): ``--set dqn.frames=abc`` says so instead of failing in a comparison
    deep inside. Hints of other forms are left to the dataclass."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return
        members = [a for a in args if a is not type(None)]
        if len(members) != 1:
            return
        hint = members[0]
        origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is typing.Literal:
        if value not in args:
            raise ValueError(f"{where} must be one of {list(args)}, got {value!r}")
    elif origin is tuple:
        if not isinstance(value, tuple):
            raise ValueError(f"{where} must be a list, got {value!r}")
        kinds = args[:1] * len(value) if len(args) == 2 and args[1] is Ellipsis else args
        if len(kinds) != len(value):
            raise ValueError(f"{where} must have {len(kinds)} values, got {list(value)!r}")
        for k, (kind, item) in enumerate(zip(kinds, value, strict=True)):
            _check(kind, item, f"{where}[{k}]")
    elif hint in _KINDS and not _is_kind(hint, value):
        raise ValueError(f"{where} must be {_KINDS[hint]}, got {value!r}")


def _is_kind(hint: type, value: Any) -> bool:
    """`value` is a `hint` (an int counts as a number; a bool is neither an int nor a number)."""
    if hint is float:
        return isinstance(value, int | float) and not isinstance(value, bool)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, hint)


def _is_tuple(hint: Any) -> bool:
    """`hint` is a tuple type, or an optional one (``tuple[str, ...] | None``)."""
    if typing.get_origin(hint) is tuple or hint is tuple:
        return True
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        return any(_is_tuple(h) for h in typing.get_args(hint))
    return False
