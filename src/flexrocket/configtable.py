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
    """A value as an error message quotes it.

    Parameters
    ----------
    value : object
        The offending configuration value.

    Returns
    -------
    str
        A printable string in single quotes, anything else (a string with control characters,
        a number, a list) as its ``repr``.
    """
    # control characters (a newline) are escaped: an error message stays on one line
    return f"'{value}'" if isinstance(value, str) and value.isprintable() else repr(value)


def did_you_mean(key: str, allowed) -> str:
    """The did-you-mean hint of an unknown key or choice.

    Parameters
    ----------
    key : str
        The unknown key (or value).
    allowed : iterable of str
        The known ones.

    Returns
    -------
    str
        ``" (did you mean 'x'?)"`` with the closest known name (`difflib`), or ``""`` when none
        is close.
    """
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
        """Whether the table gives ``key``.

        Parameters
        ----------
        key : str
            The key.

        Returns
        -------
        bool
            True when the key is present (whatever its value).
        """
        return key in self.d

    def _get(self, key: str, default: Any, what: str) -> Any:
        if key in self.d:
            return self.d[key]
        if default is REQUIRED:
            raise ConfigError(f"{self.path}: missing required key {key!r} ({what})")
        return default

    def quantity(self, key: str, kind: str, default: Any = REQUIRED) -> Any:
        """One physical quantity, in SI.

        Parameters
        ----------
        key : str
            The key.
        kind : str
            The quantity's kind, a key of `units.KINDS` (``length``, ``mass``, ``angle``, …).
        default : object
            Returned as is when the key is absent; `REQUIRED` (the default) makes a missing key
            an error.

        Returns
        -------
        float or object
            The value converted to SI (`units.parse_quantity`: [m], [kg], [rad], …), or
            ``default``.
        """
        _, example, noun = KINDS[kind]
        value = self._get(key, default, f"{noun} such as '{example}'")
        if value is default and key not in self.d:
            return value
        return parse_quantity(value, kind, f"{self.path}.{key}")

    def quantities(self, key: str, kind: str, count: int | None = None,
                   default: Any = REQUIRED) -> Any:
        """A list of quantities (``count`` of them, when given); a single value is a list of
        one.

        Parameters
        ----------
        key : str
            The key.
        kind : str
            The quantities' kind, a key of `units.KINDS`.
        count : int, optional
            The number of values required (None: any number).
        default : object
            Returned as is when the key is absent; `REQUIRED` makes a missing key an error.

        Returns
        -------
        tuple of float or object
            The values converted to SI, or ``default``.
        """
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
        """One integer (a float with an integral value is accepted).

        Parameters
        ----------
        key : str
            The key.
        minimum : int
            The smallest value allowed.
        default : object
            Returned as is (unchecked) when the key is absent; `REQUIRED` makes a missing key
            an error.

        Returns
        -------
        int or object
            The integer, or ``default``.
        """
        value = self._get(key, default, f"an integer >= {minimum}")
        if key not in self.d:
            return value
        return parse_integer(value, f"{self.path}.{key}", minimum)

    def number(self, key: str, default: Any = REQUIRED, *, minimum: float | None = None,
               exclusive: bool = False) -> Any:
        """One dimensionless number.

        Parameters
        ----------
        key : str
            The key.
        default : object
            Returned as is (unchecked) when the key is absent; `REQUIRED` makes a missing key
            an error.
        minimum : float, optional
            The lower bound (None: no bound).
        exclusive : bool
            The bound itself is not allowed (``> minimum`` rather than ``>= minimum``).

        Returns
        -------
        float or object
            The number, or ``default``.
        """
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
        """One ``true`` or ``false``.

        Parameters
        ----------
        key : str
            The key.
        default : object
            Returned as is when the key is absent; `REQUIRED` makes a missing key an error.

        Returns
        -------
        bool or object
            The value, or ``default``.
        """
        value = self._get(key, default, "true or false")
        if key in self.d and not isinstance(value, bool):
            raise ConfigError(f"{self.path}.{key}: expected true or false, got {show(value)}")
        return value

    def string(self, key: str, default: Any = REQUIRED, choices: tuple[str, ...] | None = None
               ) -> Any:
        """One non-empty string, optionally one of ``choices``.

        Parameters
        ----------
        key : str
            The key.
        default : object
            Returned as is (unchecked) when the key is absent; `REQUIRED` makes a missing key
            an error.
        choices : tuple of str, optional
            The values allowed (None: any non-empty string).

        Returns
        -------
        str or object
            The string, or ``default``.
        """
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
        """A list of non-empty strings; a single string is a list of one.

        Parameters
        ----------
        key : str
            The key.
        default : object
            Returned as is when the key is absent; `REQUIRED` makes a missing key an error.

        Returns
        -------
        tuple of str or object
            The strings, or ``default``.
        """
        value = self._get(key, default, "a list of strings")
        if key not in self.d:
            return value
        items = [value] if isinstance(value, str) else value
        if not isinstance(items, list) or not all(isinstance(v, str) and v for v in items):
            raise ConfigError(f"{self.path}.{key}: expected a list of strings, got {show(value)}")
        return tuple(items)

    def table(self, key: str) -> dict | None:
        """A sub-table, unchecked (its keys are not validated here).

        Parameters
        ----------
        key : str
            The key.

        Returns
        -------
        dict or None
            The sub-table as parsed, or None when absent.
        """
        value = self.d.get(key)
        if value is not None and not isinstance(value, dict):
            raise ConfigError(f"{self.path}.{key}: expected a table, got {show(value)}")
        return value

    def tables(self, key: str, keys: tuple[str, ...]) -> list[ConfigTable]:
        """An array of tables (``[[path.key]]``), each a `ConfigTable` checked for ``keys``;
        empty when absent.

        Parameters
        ----------
        key : str
            The key of the array.
        keys : tuple of str
            The keys allowed in each table.

        Returns
        -------
        list of ConfigTable
            One per table, its path ``path.key[i]``.
        """
        value = self.d.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise ConfigError(f"{self.path}.{key}: expected [[{self.path}.{key}]] tables, got "
                              f"{show(value)}")
        return [ConfigTable(v, f"{self.path}.{key}[{k}]", keys) for k, v in enumerate(value)]


__all__ = ["REQUIRED", "ConfigTable", "did_you_mean", "show"]
