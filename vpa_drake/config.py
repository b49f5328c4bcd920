"""Typed configuration from YAML: dataclasses filled from `yaml.safe_load` with every key and type checked.

`load_typed(Schema, path)` reads a YAML mapping into the dataclass `Schema`, recursing into nested dataclasses;
an unknown key, a wrong type (a string where a number belongs, a bool for an int), a non-finite number or a
YAML alias (the "billion laughs" shape) is an `InputError` naming the file and the key. Missing keys take the
dataclass defaults; the caller's data is never modified.

`load_recipe(Schema, path, overrides)` does the same for a training recipe, which may name a `base` recipe that it
refines (keys replace the base's, mappings merged key by key), with the command line's flags (`overrides`, a
mapping of the recipe's shape) merged on top, and its counts and rates within `validation.CONFIG_BOUNDS`.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from pathlib import Path

import yaml

from vpa_drake.errors import InputError
from vpa_drake.validation import check_config_bounds, check_yaml_text

# A config file larger than this is refused unread (bytes): every recipe is a few kB.
MAX_CONFIG_BYTES = 1_000_000


class _NoAliasLoader(yaml.SafeLoader):
    """yaml.SafeLoader that refuses anchors and aliases (no config needs them; they allow exponential blow-up)."""

    def compose_node(self, parent, index):  # noqa: D102 - SafeLoader's hook
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.YAMLError(f"YAML aliases are not allowed (line {event.start_mark.line + 1})")
        return super().compose_node(parent, index)


def read_yaml(path: str | Path) -> typing.Any:
    """The YAML document at `path` (safe loader, no aliases, bounded size); errors name the file."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"config file not found: {path}")
    if path.stat().st_size > MAX_CONFIG_BYTES:
        raise InputError(f"{path}: {path.stat().st_size} bytes is too large for a config file")
    try:
        text = path.read_text()
        check_yaml_text(text, path)  # tags (!!python/...) and deep nesting refused before anything is built
        return yaml.load(text, Loader=_NoAliasLoader)  # noqa: S506 - a SafeLoader subclass
    except (yaml.YAMLError, UnicodeDecodeError) as err:
        raise InputError(f"{path}: not valid YAML: {str(err).splitlines()[0]}") from None


def from_data(schema: type, data: typing.Any, where: str) -> typing.Any:
    """An instance of dataclass `schema` from plain data (mapping), every key and type checked."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a mapping, got {type(data).__name__}")
    hints = typing.get_type_hints(schema)
    names = [f.name for f in dataclasses.fields(schema) if f.init]
    unknown = sorted(str(k) for k in set(data) - set(names))
    if unknown:
        raise InputError(f"{where}: unknown key(s) {unknown} (known: {sorted(names)})")
    required = [
        f.name
        for f in dataclasses.fields(schema)
        if f.init and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    ]
    missing = [name for name in required if name not in data]
    if missing:
        raise InputError(f"{where}: missing required key(s) {missing}")
    kwargs = {key: value_of(hints[key], value, f"{where}.{key}") for key, value in data.items()}
    try:
        return schema(**kwargs)
    except (ValueError, TypeError) as err:
        raise InputError(f"{where}: {err}") from None


def value_of(hint: typing.Any, value: typing.Any, where: str) -> typing.Any:
    """`value` checked (and converted where lossless: int -> float, list -> tuple) against the type `hint`."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if dataclasses.is_dataclass(hint):
        return from_data(hint, value, where)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in (a for a in args if a is not type(None)):
            try:
                return value_of(arg, value, where)
            except InputError as err:
                errors.append(str(err))
        raise InputError(errors[0] if len(errors) == 1 else f"{where}: {value!r} matches none of {args}")
    if origin is typing.Literal:
        if value not in args:
            raise InputError(f"{where}: must be one of {list(args)}, got {value!r}")
        return value
    if origin in (tuple, list):
        if not isinstance(value, (list, tuple)):
            raise InputError(f"{where}: expected a list, got {type(value).__name__}")
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise InputError(f"{where}: expected {len(args)} values, got {len(value)}")
            return tuple(value_of(a, v, f"{where}[{i}]") for i, (a, v) in enumerate(zip(args, value, strict=False)))
        item = args[0] if args else typing.Any
        items = [value_of(item, v, f"{where}[{i}]") for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if origin is dict:
        if not isinstance(value, dict):
            raise InputError(f"{where}: expected a mapping, got {type(value).__name__}")
        key_type, value_type = args or (typing.Any, typing.Any)
        return {value_of(key_type, k, f"{where}"): value_of(value_type, v, f"{where}.{k}") for k, v in value.items()}
    if hint is typing.Any:
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise InputError(f"{where}: expected true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(f"{where}: expected an integer, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(f"{where}: expected a number, got {value!r}")
        if not math.isfinite(value):
            raise InputError(f"{where}: must be finite, got {value!r}")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise InputError(f"{where}: expected a string, got {value!r}")
        return value
    if hint is Path:
        if isinstance(value, Path):
            return value
        if not isinstance(value, str) or not value:
            raise InputError(f"{where}: expected a path, got {value!r}")
        return Path(value)
    raise InputError(f"{where}: unsupported config type {hint!r}")


def load_typed(schema: type, path: str | Path) -> typing.Any:
    """Read the YAML file `path` into dataclass `schema` (missing keys: the defaults)."""
    return from_data(schema, read_yaml(path), str(path))


def load_recipe(schema: type, path: str | Path, overrides: dict | None = None) -> typing.Any:
    """Dataclass `schema` from the recipe at `path` and its chain of `base` recipes (`recipe_data`), `overrides`
    (e.g. the command line's flags, in the recipe's shape) merged on top; every key, type and bound checked."""
    config = from_data(schema, merged(recipe_data(path), overrides or {}), str(path))
    check_config_bounds(config, str(path))
    return config


def recipe_data(path: str | Path) -> dict:
    """The mapping of the recipe at `path` merged over its chain of `base` recipes: a recipe may name in `base` the
    path (relative to itself) of the one it refines; its keys replace the base's, mappings merged key by key."""
    return _recipe_data(Path(path), ())


def _recipe_data(path: Path, seen: tuple[Path, ...]) -> dict:
    if not path.is_file():
        raise InputError(f"recipe not found: {path}")
    if path.resolve() in seen:
        raise InputError(f"{path}: base recipes form a cycle ({' -> '.join(str(p) for p in seen)})")
    data = read_yaml(path) or {}
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a mapping, got {type(data).__name__}")
    base = data.pop("base", None)
    if base is None:
        return data
    if not isinstance(base, str) or not base:
        raise InputError(f"{path}: base: expected the path of a recipe YAML, got {base!r}")
    return merged(_recipe_data(path.parent / base, (*seen, path.resolve())), data)


def merged(base: dict, override: dict) -> dict:
    """`override` over `base` (neither modified): nested mappings merged key by key, anything else (lists
    included) replaced."""
    out = dict(base)
    for key, value in override.items():
        out[key] = merged(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out
