"""Turning (composed) config mappings into validated dataclasses.

Config groups become settings dataclasses through :func:`build`, so an unknown key or a
value of the wrong type fails before anything runs, with the dotted key in the message;
the few keys that are not a dataclass's (a command's top-level keys, a stage's sections)
are checked with :func:`reject_unknown`.
"""

from __future__ import annotations

import dataclasses
import sys
import types
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

from quadcurr.errors import ConfigError

T = TypeVar("T")


def to_plain(cfg: Any) -> Any:
    """An OmegaConf node (or anything) as plain dicts/lists, resolving interpolations."""
    omegaconf = sys.modules.get("omegaconf")
    if omegaconf is None:  # nothing imported it, so cfg is no OmegaConf node: a deployed policy stays light
        return cfg
    if isinstance(cfg, (omegaconf.DictConfig, omegaconf.ListConfig)):
        return omegaconf.OmegaConf.to_container(cfg, resolve=True)
    return cfg


def build(cls: type[T], values: Mapping[str, Any] | None, prefix: str) -> T:
    """Instantiate dataclass ``cls`` from ``values``; nested dataclass fields recurse.

    Missing keys take the dataclass default; unknown keys and uncoercible values raise
    :class:`ConfigError` naming ``prefix.key``; a class's renamed keys are translated by its
    ``upgrade_old_keys(values, prefix)``. Range checks live in each class's
    ``__post_init__``, which receives ``prefix`` through :func:`check`.
    """
    values = to_plain(values) or {}
    if not isinstance(values, Mapping):
        raise ConfigError(prefix, f"expected a mapping, got {type(values).__name__}")
    upgrade = getattr(cls, "upgrade_old_keys", None)  # a class whose keys were renamed (quadcurr/renamed.py)
    if upgrade is not None:
        values = upgrade(dict(values), prefix)
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    reject_unknown(values, set(fields), prefix)
    kwargs: dict[str, Any] = {}
    for name, value in values.items():
        kwargs[name] = _coerce(hints[name], value, f"{prefix}.{name}")
    try:
        obj = cls(**kwargs)
    except TypeError as exc:  # a required field is missing
        raise ConfigError(prefix, str(exc)) from None
    except FieldError as exc:
        raise ConfigError(f"{prefix}.{exc.field}", exc.message) from None
    return obj


def reject_unknown(values: Mapping[str, Any], known: set[str], prefix: str) -> None:
    """Raise :class:`ConfigError` naming the first key of ``values`` not in ``known``."""
    unknown = sorted(set(values) - known)
    if unknown:
        key = f"{prefix}.{unknown[0]}" if prefix else unknown[0]
        raise ConfigError(key, f"unknown key (known: {', '.join(sorted(known))})")


def _coerce(hint: Any, value: Any, key: str) -> Any:
    origin = typing.get_origin(hint)
    if dataclasses.is_dataclass(hint):
        return build(hint, value, key)
    if origin is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(key, f"expected a list, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(args[0], v, f"{key}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise ConfigError(key, f"expected {len(args)} values, got {len(value)}")
        return tuple(_coerce(a, v, f"{key}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
    if origin is dict:
        if not isinstance(value, Mapping):
            raise ConfigError(key, f"expected a mapping, got {value!r}")
        item = typing.get_args(hint)[1]
        return {str(k): _coerce(item, v, f"{key}.{k}") for k, v in value.items()}
    if origin is typing.Literal:
        allowed = typing.get_args(hint)
        if value not in allowed:
            raise ConfigError(key, f"must be one of {', '.join(map(repr, allowed))}, got {value!r}")
        return value
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        if value is None:
            return None
        return _coerce(args[0], value, key)
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(key, f"expected a number, got {value!r}")
        return float(value)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(key, f"expected an integer, got {value!r}")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(key, f"expected true or false, got {value!r}")
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(key, f"expected a string, got {value!r}")
        return value
    return value


class FieldError(Exception):
    """Raised by a dataclass's ``__post_init__``; :func:`build` adds the key's prefix."""

    def __init__(self, field: str, message: str) -> None:
        self.field, self.message = field, message
        super().__init__(f"{field}: {message}")


def check(condition: bool, field: str, message: str) -> None:
    """Reject field ``field`` (relative to the dataclass being validated) unless true."""
    if not condition:
        raise FieldError(field, message)


def check_positive_or_null(value: float | None, field: str) -> None:
    """Reject an optional setting that is set but not positive."""
    check(value is None or value > 0, field, f"must be positive or null, got {value}")
