"""Typed settings from plain mappings: a TOML table or a JSON object onto a frozen dataclass.

One rule for every settings dataclass (``DDPGConfig``, ``EnvConfig``): each key must be a field,
each value must have the field's type (an int is accepted for a float, ``None`` only where the
field's type allows it, a list of ints for a tuple), and the dataclass then checks its ranges.
Errors are ``ConfigError`` naming the key (``where`` prefixes it, e.g. ``env.``).
"""

from __future__ import annotations

import dataclasses
import tomllib
import types
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar, Union, get_args, get_origin, get_type_hints

from ltlsynth.errors import ConfigError

__all__ = ["read_toml", "replace_from_mapping", "to_toml_lines"]

T = TypeVar("T")


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """The parsed TOML file ``path``; ConfigError naming it (``what``: "config file", "suite
    file") when it is missing, unreadable or not TOML."""
    try:
        return tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such {what}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read the {what}: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: {exc}") from None


def _optional(typ: Any) -> tuple[Any, bool]:
    """(the type without None, whether None is allowed) for ``X | None``."""
    if get_origin(typ) in (Union, types.UnionType):
        args = [a for a in get_args(typ) if a is not type(None)]
        return (args[0] if len(args) == 1 else typ), type(None) in get_args(typ)
    return typ, False


def _coerce(key: str, typ: Any, value: Any) -> Any:
    """``value`` checked against field type ``typ`` (ints accepted for floats)."""
    typ, nullable = _optional(typ)
    if value is None:
        ok = nullable
    elif typ is bool:
        ok = isinstance(value, bool)
    elif typ is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif typ is float:
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        try:
            value = float(value) if ok else value
        except OverflowError:
            raise ConfigError(f"config key {key!r}: {value} is too large for a float") from None
    elif typ is str:
        ok = isinstance(value, str)
    else:  # tuple[int, ...]
        ok = isinstance(value, list | tuple) and all(
            isinstance(v, int) and not isinstance(v, bool) for v in value
        )
        value = tuple(value) if ok else value
    if not ok:
        name = getattr(typ, "__name__", str(typ))
        raise ConfigError(
            f"config key {key!r}: expected {name}{' or none' if nullable else ''}, got {value!r}"
        )
    return value


def replace_from_mapping(
    base: T, data: Mapping[str, Any], *, where: str = "", skip: frozenset[str] = frozenset()
) -> T:
    """``base`` with the fields named in ``data`` replaced (type-checked, then validated by the
    dataclass); keys in ``skip`` are ignored; an unknown key is a ConfigError listing the valid
    ones."""
    hints = get_type_hints(type(base))
    valid = [f.name for f in dataclasses.fields(base)]  # type: ignore[arg-type]
    changes = {}
    for key, value in data.items():
        if key in skip:
            continue
        if key not in hints:
            raise ConfigError(f"unknown config key {where + key!r}; valid keys: {', '.join(valid)}")
        changes[key] = _coerce(where + key, hints[key], value)
    return dataclasses.replace(base, **changes)  # type: ignore[type-var]


def to_toml_lines(settings: Any) -> list[str]:
    """One ``key = value`` TOML line per field of dataclass ``settings`` (a None field is left
    out: TOML has no null, and leaving the key out means the same)."""
    lines = []
    for f in dataclasses.fields(settings):
        v = getattr(settings, f.name)
        if v is None:
            continue
        if isinstance(v, bool):
            text = "true" if v else "false"
        elif isinstance(v, str):
            text = f'"{v}"'
        elif isinstance(v, tuple):
            text = "[" + ", ".join(str(x) for x in v) + "]"
        else:
            text = repr(v)
        lines.append(f"{f.name} = {text}")
    return lines
