"""Strict JSON output: non-finite floats become the strings ``"inf"``, ``"-inf"``, ``"nan"``.

Python's default ``Infinity`` is not JSON; scenario files use the same ``"inf"``
spelling, so what swellgrow prints it can also read.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np


def _clean(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_clean(v) for v in obj.tolist()]
    if isinstance(obj, np.generic):
        return _clean(obj.item())
    if isinstance(obj, float):
        if math.isnan(obj):
            return "nan"
        if math.isinf(obj):
            return "inf" if obj > 0 else "-inf"
    return obj


def dumps(obj: Any, **kwargs: Any) -> str:
    """Serialise ``obj`` as strict JSON (see module docstring)."""
    return json.dumps(_clean(obj), allow_nan=False, **kwargs)
