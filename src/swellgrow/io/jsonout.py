"""Strict JSON output: non-finite floats become the strings ``"inf"``, ``"-inf"``, ``"nan"``.

Python's default ``Infinity`` is not JSON; scenario files use the same ``"inf"``
spelling, so what swellgrow prints it can also read.  One definition,
:func:`swellgrow.models.base.strict_dumps`, which results use for their own
attributes too.
"""

from __future__ import annotations

from typing import Any

from swellgrow.models.base import strict_dumps as dumps

__all__ = ["dumps", "dumps_lines"]


def dumps_lines(obj: dict[str, Any]) -> str:
    """Strict JSON of a table with one line per top-level key, each value on one line.

    The result files' layout: ``json.dumps(indent=1)`` puts every number of a
    series on a line of its own (a run summary of 41 output times took
    thousands of lines); a single line is unreadable.  One key per line keeps a
    summary greppable (``grep '"stats"' summary.json``) and diffs per quantity.
    """
    if not obj:
        return "{}"
    items = [f"{dumps(str(key))}: {dumps(value)}" for key, value in obj.items()]
    return "{" + ",\n ".join(items) + "}"
