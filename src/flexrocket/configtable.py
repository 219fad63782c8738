"""Reading one table of a configuration file: unknown keys rejected with a did-you-mean,
missing required keys named, every value converted once at the edge (`units`).

Every error is a `ConfigError` whose message starts with the table's dotted path
(``motor.position: expected a length such as '3 mm', got '3 kg' (a mass)``).
"""

from __future__ import annotations

import difflib
from typing import Any

from .errors import ConfigError
from .units import KINDS, parse_integer, parse_quantity

REQUIRED = object()


def show(value: Any) -> str:
    # control characters (a newline) are escaped: an error message stays on one line
    return f"'{value}'" if isinstance(value, str) and value.isprintable() else repr(value)


def did_you_mean(key: str, allowed) -> str:
    close = difflib.get_close_matches(str(key), list(allowed), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


class ConfigTable:
    """A configuration table being read: rejects unknown keys, reports missing ones."""

    def __init__(self, value: Any, path: str, allowed: tuple[str, ...]):
        if not isinstance(value, dict):
            raise ConfigError(f"{path}: expected a table, got {show(value)}")
        for key in value:
            if key not in allowed:
                raise ConfigError(
                    f"{path}: unknown key {key!r}{did_you_mean(key, allowed)}; allowed keys: "
                    f"{', '.join(allowed)}")
        self.d = value
        self.path = path

    def has(self, key: str) -> bool:
        return key in self.d

    def _get(self, key: str, default: Any, what: str) -> Any:
        if key in self.d:
            return self.d[key]
        if default is REQUIRED:
            raise ConfigError(f"{self.path}: missing required key {key!r} ({what})")
        return default

    def quantity(self, key: str, kind: str, default: Any = REQUIRED) -> Any:
        _, example, noun = KINDS[kind]
        value = self._get(key, default, f"{noun} such as '{example}'")
        if value is default and key not in self.d:
            return value
        return parse_quantity(value, kind, f"{self.path}.{key}")

    def quantities(self, key: str, kind: str, count: int | None = None,
                   default: Any = REQUIRED) -> Any:
        """A list of quantities (``count`` of them, when given); a single value is a list of
        one."""
        _, example, noun = KINDS[kind]
        value = self._get(key, default, f"a list of {noun}s such as ['{example}', …]")
        if key not in self.d:
            return value
        items = value if isinstance(value, list) else [value]
        if count is not None and len(items) != count:
            raise ConfigError(f"{self.path}.{key}: expected {count} values, got {show(value)}")
        return tuple(parse_quantity(v, kind, f"{self.path}.{key}[{i}]")
                     for i, v in enumerate(items))

    def integer(self, key: str, minimum: int, default: Any = REQUIRED) -> Any:
        value = self._get(key, default, f"an integer >= {minimum}")
        if key not in self.d:
            return value
        return parse_integer(value, f"{self.path}.{key}", minimum)

    def number(self, key: str, default: Any = REQUIRED, *, minimum: float | None = None,
               exclusive: bool = False) -> Any:
        value = self._get(key, default, "a number")
        if key not in self.d:
            return value
        x = parse_quantity(value, "dimensionless", f"{self.path}.{key}")
        if minimum is not None and (x < minimum or (exclusive and x == minimum)):
            rel = ">" if exclusive else ">="
            raise ConfigError(f"{self.path}.{key}: expected a number {rel} {minimum:g}, got "
                              f"{show(value)}")
        return x

    def boolean(self, key: str, default: Any = REQUIRED) -> Any:
        value = self._get(key, default, "true or false")
        if key in self.d and not isinstance(value, bool):
            raise ConfigError(f"{self.path}.{key}: expected true or false, got {show(value)}")
        return value

    def string(self, key: str, default: Any = REQUIRED, choices: tuple[str, ...] | None = None
               ) -> Any:
        value = self._get(key, default, "a string")
        if key in self.d:
            if not isinstance(value, str) or not value.strip():
                raise ConfigError(f"{self.path}.{key}: expected a non-empty string, got "
                                  f"{show(value)}")
            if choices is not None and value not in choices:
                raise ConfigError(f"{self.path}.{key}: expected one of {', '.join(choices)}, "
                                  f"got {show(value)}{did_you_mean(value, choices)}")
        return value

    def strings(self, key: str, default: Any = REQUIRED) -> Any:
        value = self._get(key, default, "a list of strings")
        if key not in self.d:
            return value
        items = [value] if isinstance(value, str) else value
        if not isinstance(items, list) or not all(isinstance(v, str) and v for v in items):
            raise ConfigError(f"{self.path}.{key}: expected a list of strings, got {show(value)}")
        return tuple(items)

    def table(self, key: str) -> dict | None:
        value = self.d.get(key)
        if value is not None and not isinstance(value, dict):
            raise ConfigError(f"{self.path}.{key}: expected a table, got {show(value)}")
        return value

    def tables(self, key: str, keys: tuple[str, ...]) -> list[ConfigTable]:
        """An array of tables (``[[path.key]]``), each a `ConfigTable` checked for ``keys``;
        empty when absent."""
        value = self.d.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise ConfigError(f"{self.path}.{key}: expected [[{self.path}.{key}]] tables, got "
                              f"{show(value)}")
        return [ConfigTable(v, f"{self.path}.{key}[{k}]", keys) for k, v in enumerate(value)]


__all__ = ["REQUIRED", "ConfigTable", "did_you_mean", "show"]
