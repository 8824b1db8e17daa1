"""One typed reader for the TOML files of swellgrow: scenarios and analysis configurations.

:func:`read_toml` reads a file (UTF-8, a byte order mark allowed) and
:class:`TomlTable` gives typed access to one of its tables: numbers (with ranges,
``"inf"`` where allowed, integers beyond the float range refused), integers,
booleans, strings (optionally from a list of choices), lists and sub-tables.  It
remembers the keys read, so :meth:`TomlTable.finish` can name an unknown key (a
typo) instead of ignoring it.  Every problem is one line naming the file (if
given), the dotted key, the offending value and what is allowed; a subclass
chooses the exception type (``ScenarioError``, ``ConfigError``).
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

from swellgrow.errors import ParameterError
from swellgrow.scenario.units import float_or_none, short_repr

__all__ = ["TomlTable", "read_toml"]

# a key shown as is in a message; others (spaces, dots, quotes) are shown quoted
_PLAIN_KEY = re.compile(r"[A-Za-z0-9_]+")
_INF_WORDS = ("inf", "+inf", "infinity")


def read_toml(
    path: str | Path, what: str, error: type[Exception] = ParameterError
) -> dict[str, Any]:
    """Read the TOML file ``path`` (a ``what`` file, for messages); one-line ``error``.

    A UTF-8 byte order mark is accepted: editors on Windows write one, and it is
    not TOML; the data CSVs accept it too.
    """
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise error(f"{path}: {what} file not found (cannot read it)") from None
    except IsADirectoryError:
        raise error(f"{path}: is a directory, not a {what} file") from None
    except UnicodeDecodeError:
        raise error(f"{path}: not a UTF-8 text file") from None
    except OSError as exc:
        raise error(f"{path}: cannot read the {what} file ({exc.strerror})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: invalid TOML ({exc})") from None


def _hint(allowed: str | None) -> str:
    return f"; allowed: {allowed}" if allowed else ""


class TomlTable:
    """Typed access to one table of a TOML file, remembering which keys were read.

    Parameters
    ----------
    name
        The dotted key of the table (``""`` for the top level), the prefix of the
        keys in messages.
    table
        The parsed table; anything else is refused with a one-line message.
    where
        The file (or a label of the data), the first field of every message.
    """

    #: the exception raised for every problem
    error_type: ClassVar[type[Exception]] = ParameterError
    #: appended to "expected a number, got the string ..." (e.g. where physical units go)
    string_number_note: ClassVar[str] = ""

    def __init__(self, name: str, table: Any, *, where: str = "") -> None:
        self.where, self.name = where, name
        if not isinstance(table, Mapping):
            shown = f" ([{name}])" if name and _PLAIN_KEY.fullmatch(name.replace(".", "_")) else ""
            raise self.error(None, f"expected a table{shown}, got {short_repr(table)}")
        self.table = dict(table)
        self.used: set[str] = set()

    # --- messages -----------------------------------------------------------

    def key(self, key: str, index: int | None = None) -> str:
        """The dotted label of ``key`` (quoted if not a plain key), ``key[index]`` with one."""
        shown = key if _PLAIN_KEY.fullmatch(str(key)) else repr(key)
        if index is not None:
            shown = f"{shown}[{index}]"
        return f"{self.name}.{shown}" if self.name else shown

    def error(self, key: str | None, problem: str, index: int | None = None) -> Exception:
        """The one-line exception for ``problem`` at ``key`` (``None``: the table itself)."""
        label = self.key(key, index) if key is not None else (self.name or "top level")
        prefix = f"{self.where}: " if self.where else ""
        return self.error_type(f"{prefix}{label}: {problem}")

    # --- access ---------------------------------------------------------------

    def has(self, key: str) -> bool:
        return key in self.table

    def raw(self, key: str, default: Any = ...) -> Any:
        """The untyped value of ``key`` (``default`` if absent; required without one)."""
        if key not in self.table:
            if default is ...:
                raise self.error(key, "missing (required)")
            return default
        self.used.add(key)
        return self.table[key]

    def number(
        self,
        key: str,
        default: Any = ...,
        *,
        allow_inf: bool = False,
        low: float | None = None,
        high: float | None = None,
        low_open: bool = False,
        high_open: bool = False,
        allowed: str | None = None,
    ) -> Any:
        """A finite float in ``[low, high]`` (open ends with ``*_open``; ``"inf"`` if allowed)."""
        if key not in self.table:
            if default is ...:
                raise self.error(key, f"missing (required{_hint(allowed)})")
            return default
        return self.check_number(
            key,
            self.raw(key),
            None,
            allow_inf=allow_inf,
            low=low,
            high=high,
            low_open=low_open,
            high_open=high_open,
            allowed=allowed,
        )

    def check_number(
        self,
        key: str,
        value: Any,
        index: int | None = None,
        *,
        allow_inf: bool = False,
        low: float | None = None,
        high: float | None = None,
        low_open: bool = False,
        high_open: bool = False,
        allowed: str | None = None,
    ) -> float:
        """Check ``value`` (entry ``key``, element ``index`` of a list) as :meth:`number` does."""

        def error(problem: str) -> Exception:
            return self.error(key, problem, index)

        if isinstance(value, str) and value.strip().lower() in _INF_WORDS:
            if not allow_inf:
                raise error(f"'inf' is not allowed here{_hint(allowed)}")
            return math.inf
        if isinstance(value, str):
            raise error(
                f"expected a number, got the string {short_repr(value)}{_hint(allowed)}"
                + self.string_number_note,
            )
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise error(f"expected a number, got {short_repr(value)}{_hint(allowed)}")
        as_float = float_or_none(value)
        if as_float is None:  # an integer beyond the float range (TOML allows any size)
            raise error(
                f"an integer of {len(str(abs(value)))} digits is beyond the range of a "
                f"float{_hint(allowed)}",
            )
        value = as_float
        if math.isnan(value) or (math.isinf(value) and not allow_inf) or value == -math.inf:
            raise error(f"{short_repr(value)} is not allowed{_hint(allowed)}")
        bad_low = low is not None and (value < low or (low_open and value == low))
        bad_high = high is not None and (value > high or (high_open and value == high))
        if bad_low or bad_high:
            raise error(f"{short_repr(value)} is out of range{_hint(allowed)}")
        return value

    def boolean(self, key: str, default: Any = ...) -> Any:
        value = self.raw(key, default)
        if key in self.table and not isinstance(value, bool):
            raise self.error(key, f"expected true or false, got {short_repr(value)}")
        return value

    def integer(self, key: str, default: Any = ..., low: int = 1, high: int = 10**9) -> Any:
        """An integer (not a bool) from ``low`` to ``high``."""
        value = self.raw(key, default)
        if key not in self.table:
            return value
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise self.error(
                key, f"expected an integer from {low} to {high}, got {short_repr(value)}"
            )
        return value

    def string(self, key: str, choices: tuple[str, ...] | None = None, default: Any = ...) -> Any:
        """A string, one of ``choices`` if given."""
        if key not in self.table:
            if default is ...:
                what = f"one of {', '.join(choices)}" if choices else "required"
                raise self.error(key, f"missing ({what})")
            return default
        value = self.raw(key)
        if choices is None:
            if not isinstance(value, str):
                raise self.error(key, f"expected a string, got {short_repr(value)}")
        elif value not in choices:
            raise self.error(
                key,
                f"{short_repr(value)} is not one of " + ", ".join(repr(c) for c in choices),
            )
        return value

    def number_list(self, key: str, *, min_len: int = 1) -> list[float]:
        """A list of at least ``min_len`` finite numbers."""
        value = self.raw(key)
        if not isinstance(value, list) or len(value) < min_len:
            raise self.error(
                key, f"expected a list of at least {min_len} numbers, got {short_repr(value)}"
            )
        return [self.check_number(key, v, i) for i, v in enumerate(value)]

    def string_list(self, key: str, default: Any = ...) -> Any:
        """A non-empty list of strings."""
        value = self.raw(key, default)
        if key not in self.table:
            return value
        if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
            raise self.error(key, f"expected a non-empty list of strings, got {short_repr(value)}")
        return list(value)

    def sub(self, key: str, default: Any = ...) -> Any:
        """The sub-table ``key`` as a table of the same kind (``None`` for an absent optional)."""
        value = self.raw(key, default)
        if key not in self.table and value is None:
            return None
        return type(self)(self.key(key), value, where=self.where)

    def finish(self) -> None:
        """Refuse the first key that was never read (a typo, or a setting in the wrong table)."""
        unknown = sorted(set(self.table) - self.used)
        if unknown:
            known = ", ".join(sorted(self.used)) or "none"
            raise self.error(unknown[0], f"unknown key (keys used here: {known})")
