"""Typed configuration: YAML files of paper parameters loaded into dataclasses.

Configs are dataclasses read with Drake's `yaml_load_typed` (unknown keys rejected). Command-line
overrides `--set dotted.key=value` are merged by the same loader, so an unknown key or a value of
the wrong type fails there, naming the key. Each config dataclass has `validate()` raising
`ConfigError("dotted.key: message")` for values the control laws cannot take.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any, Iterable, TypeVar

import numpy as np
import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

T = TypeVar("T")


class ConfigError(ValueError):
    """An invalid configuration; the message starts with the offending dotted key."""


def load_config(schema: type[T], path: Path, child_name: str | None = None) -> T:
    """Loads `path` (YAML) into a new `schema` instance; unknown keys are an error."""
    try:
        return yaml_load_typed(schema=schema, filename=str(path), child_name=child_name,
                               defaults=schema())
    except (RuntimeError, AssertionError, TypeError, ValueError, KeyError) as e:  # Drake yaml errors
        raise ConfigError(f"{path.name}: {e}") from e


def _nest(dotted: str, value: Any) -> dict:
    keys = dotted.split(".")
    out: dict = {}
    cur = out
    for k in keys[:-1]:
        cur = cur.setdefault(k, {})
    cur[keys[-1]] = value
    return out


def _merge(a: dict, b: dict) -> dict:
    for k, v in b.items():
        if isinstance(v, dict) and isinstance(a.get(k), dict):
            _merge(a[k], v)
        else:
            a[k] = v
    return a


def _check_key_path(cfg: Any, dotted: str) -> None:
    """Raises ConfigError if `dotted` does not name a field of the dataclass tree `cfg`."""
    obj = cfg
    walked = []
    for key in dotted.split("."):
        walked.append(key)
        if not dataclasses.is_dataclass(obj):
            raise ConfigError(f"{'.'.join(walked)}: unknown key ({'.'.join(walked[:-1])} has no sub-keys)")
        names = [f.name for f in dataclasses.fields(obj)]
        if key not in names:
            raise ConfigError(
                f"{'.'.join(walked)}: unknown key; valid keys here: {', '.join(names)}")
        obj = getattr(obj, key)


def apply_overrides(cfg: T, overrides: Iterable[str]) -> T:
    """Returns a copy of `cfg` with `dotted.key=value` overrides applied (values parsed as YAML)."""
    merged: dict = {}
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected dotted.key=value")
        key, text = item.split("=", 1)
        key = key.strip()
        if not key:
            raise ConfigError(f"--set {item!r}: empty key")
        _check_key_path(cfg, key)
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise ConfigError(f"{key}: cannot parse value {text!r}: {e}") from e
        _merge(merged, _nest(key, value))
    if not merged:
        return cfg
    try:
        return yaml_load_typed(schema=type(cfg), data=yaml.safe_dump(merged), defaults=cfg)
    except (RuntimeError, AssertionError, TypeError, ValueError, KeyError) as e:
        raise ConfigError(f"--set {', '.join(overrides)}: {e}") from e


def dump_config(cfg: Any) -> str:
    """The resolved configuration as YAML text."""
    return yaml_dump_typed(cfg)


def config_to_dict(cfg: Any) -> dict:
    """The resolved configuration as plain Python data (for summary.json)."""
    return yaml.safe_load(yaml_dump_typed(cfg))


def require_positive(key: str, value: float) -> None:
    """ConfigError unless `value` is finite and > 0."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ConfigError(f"{key}: must be > 0 (got {value})")


def require_nonnegative(key: str, value: float) -> None:
    """ConfigError unless `value` is finite and >= 0."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        raise ConfigError(f"{key}: must be >= 0 (got {value})")


def require_finite(key: str, values: Iterable[float] | float) -> None:
    """ConfigError unless every value is finite."""
    vals = [values] if isinstance(values, (int, float)) else list(values)
    for v in vals:
        if not math.isfinite(float(v)):
            raise ConfigError(f"{key}: must be finite (got {values})")


def require_choice(key: str, value: Any, choices: Iterable[Any]) -> None:
    """ConfigError("key: must be one of a, b (got …)") unless `value` is one of `choices`."""
    choices = tuple(choices)
    if value not in choices:
        raise ConfigError(f"{key}: must be one of {', '.join(map(str, choices))} (got {value!r})")


def require_vector(key: str, v: Any, n: int) -> np.ndarray:
    """`v` as n finite floats, or ConfigError("key: must be n numbers / finite (got …)")."""
    try:
        a = np.asarray(v, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ConfigError(f"{key}: must be {n} numbers (got {v!r})") from None
    if a.shape != (n,):
        raise ConfigError(f"{key}: must be {n} numbers (got {v!r})")
    if not np.all(np.isfinite(a)):
        raise ConfigError(f"{key}: must be finite (got {v!r})")
    return a
