"""Strict JSON output: non-finite floats become the strings ``"inf"``, ``"-inf"``, ``"nan"``.

Python's default ``Infinity`` is not JSON; scenario files use the same ``"inf"``
spelling, so what swellgrow prints it can also read.  One definition,
:func:`swellgrow.models.base.strict_dumps`, which results use for their own
attributes too.
"""

from __future__ import annotations

from swellgrow.models.base import strict_dumps as dumps

__all__ = ["dumps"]
