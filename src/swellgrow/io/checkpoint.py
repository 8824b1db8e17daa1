"""Checkpoint files of long runs: ``checkpoint.npz`` in the run's output folder.

It holds the integrator state (the last BDF history, the step size, statistics),
the states at the output times already reached, and the scenario and checkpoint
interval, so ``swellgrow run --resume DIR`` needs nothing else.  Written to a
temporary name and renamed, so a run killed while writing leaves the previous
checkpoint intact.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from swellgrow.errors import ParameterError
from swellgrow.io.jsonout import dumps

NAME = "checkpoint.npz"


def write_checkpoint(
    out_dir: Path, state: dict[str, Any], scenario_source: dict[str, Any], checkpoint_every: float
) -> Path:
    """Write ``state`` (from the model's ``on_checkpoint``) atomically; returns the path."""
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / NAME
    tmp = out_dir / (NAME + ".tmp.npz")
    np.savez(
        tmp,
        hist_t=np.asarray(state["hist_t"], dtype=float),
        hist_x=np.asarray(state["hist_x"], dtype=float),
        out_t=np.asarray(state["out_t"], dtype=float),
        out_x=np.asarray(state["out_x"], dtype=float).reshape(len(state["out_t"]), -1),
        h=float(state["h"]),
        J0=float(state["J0"]),
        burst=bool(state["burst"]),
        contact_time=float("nan") if state.get("contact_time") is None else state["contact_time"],
        stats=dumps(state["stats"]),
        numerics=dumps(state.get("numerics")),
        scenario=dumps(scenario_source),
        checkpoint_every=float(checkpoint_every),
    )
    os.replace(tmp, path)
    return path


def read_checkpoint(out_dir: Path) -> tuple[dict[str, Any], dict[str, Any], float]:
    """Read ``(state, scenario source, checkpoint interval)`` from a run folder."""
    path = Path(out_dir) / NAME
    try:
        with np.load(path, allow_pickle=False) as z:
            state = {
                "hist_t": z["hist_t"].tolist(),
                "hist_x": z["hist_x"],
                "out_t": z["out_t"].tolist(),
                "out_x": z["out_x"],
                "h": float(z["h"]),
                "J0": float(z["J0"]),
                "burst": bool(z["burst"]),
                "contact_time": None if np.isnan(z["contact_time"]) else float(z["contact_time"]),
                "stats": json.loads(str(z["stats"])),
            }
            if "numerics" in z.files:  # absent in checkpoints of earlier versions
                state["numerics"] = json.loads(str(z["numerics"]))
            scenario = json.loads(str(z["scenario"]))
            every = float(z["checkpoint_every"])
    except FileNotFoundError:
        raise ParameterError(f"{path}: no checkpoint to resume from") from None
    except (OSError, KeyError, ValueError) as exc:
        raise ParameterError(f"{path}: not a readable swellgrow checkpoint ({exc})") from None
    return state, scenario, every
