"""The members of a finite-element checkpoint, and their validation.

A ``model = "fem"`` run's ``checkpoint.npz`` is written and read like the 1D models'
(:mod:`swellgrow.io.checkpoint`: one file, written to a temporary name, fsynced and
renamed; a sha256 over a canonical serialisation of every member, checked before
anything else is read).  Its content is the stepper's state of
:func:`swellgrow.fem.resume.capture`: the BDF history (times, and every rank's owned
entries of the states, concatenated in rank order, with each rank's size and a digest
of its mesh), the time, the next step size, the next output, the statistics, the
events, the notes (``J0``, a passed instability's message), the rows recorded so far,
the loading's state, the last pressure, the settings in effect, the scenario, the
checkpoint interval and the field files' segment (:class:`swellgrow.io.fem_fields.FieldWriter`).

No DOLFINx here: the file is checked before a mesh is built.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from swellgrow.errors import ParameterError
from swellgrow.io.jsonout import dumps, json_texts

__all__ = ["FEM_ARRAYS", "FEM_CONTACT", "FEM_JSON", "FEM_REQUIRED", "fem_members", "validate_fem"]

#: Members holding JSON text.
FEM_JSON = ("stats", "events", "notes", "loading", "numerics", "scenario", "out_fields")
#: Members holding arrays or numbers.
FEM_ARRAYS = (
    "t",
    "h",
    "i_out",
    "hist_t",
    "hist_x",
    "rank_sizes",
    "mesh_digests",
    "out_t",
    "out_rows",
    "pressure",
    "checkpoint_every",
    "field_segment",
)
FEM_REQUIRED = ("format", *FEM_JSON, *FEM_ARRAYS)
#: Members of a run with the augmented Lagrangian's contact only (all or none): the
#: multipliers' owned entries (obstacles x every rank's, in rank order), their sizes
#: per rank and the penalty in use.
FEM_CONTACT = ("contact_multipliers", "contact_sizes", "wall_penalty")


def fem_members(
    state: dict[str, Any], scenario_source: dict[str, Any], checkpoint_every: float
) -> dict[str, np.ndarray]:
    """The arrays of the file (the checksum is added by the writer).

    Parameters
    ----------
    state
        The content of :func:`swellgrow.fem.resume.capture` (rank 0's, with every
        rank's history), with ``field_segment`` (default 0).
    scenario_source
        The scenario's source table (a resume runs it).
    checkpoint_every
        The interval (units of ``tau_g``).

    Returns
    -------
    dict of str to numpy.ndarray
        One array per member of :data:`FEM_REQUIRED` (and of :data:`FEM_CONTACT` when
        ``state`` has them).
    """
    contact = {}
    if "contact_multipliers" in state:
        contact = dict(
            contact_multipliers=np.asarray(state["contact_multipliers"], dtype=float),
            contact_sizes=np.asarray(state["contact_sizes"], dtype=np.int64),
            wall_penalty=np.asarray(float(state["wall_penalty"])),
        )
    return dict(
        **contact,
        format=np.asarray(str(state["format"])),
        **{name: np.asarray(dumps(state[name])) for name in FEM_JSON if name != "scenario"},
        scenario=np.asarray(dumps(scenario_source)),
        t=np.asarray(float(state["t"])),
        h=np.asarray(float(state["h"])),
        i_out=np.asarray(int(state["i_out"]), dtype=np.int64),
        hist_t=np.asarray(state["hist_t"], dtype=float),
        hist_x=np.asarray(state["hist_x"], dtype=float),
        rank_sizes=np.asarray(state["rank_sizes"], dtype=np.int64),
        mesh_digests=np.asarray([str(d) for d in state["mesh_digests"]], dtype="U64"),
        out_t=np.asarray(state["out_t"], dtype=float),
        out_rows=np.asarray(state["out_rows"], dtype=float),
        pressure=np.asarray(float(state["pressure"])),
        checkpoint_every=np.asarray(float(checkpoint_every)),
        field_segment=np.asarray(int(state.get("field_segment", 0)), dtype=np.int64),
    )


def _scalar(members: dict[str, np.ndarray], name: str, kind: str) -> float:
    value = members[name]
    if value.shape != () or value.dtype.kind not in kind:
        raise ParameterError(f"{name} is not a number of kind {kind!r}")
    return value.item()


def _contact_members(members: dict[str, np.ndarray], ranks: int) -> dict[str, Any]:
    """The :data:`FEM_CONTACT` members, checked (all or none; ``{}`` for none)."""
    present = [name for name in FEM_CONTACT if name in members]
    if not present:
        return {}
    if len(present) != len(FEM_CONTACT):
        raise ParameterError(f"contact members {present} without the others of {FEM_CONTACT}")
    values, sizes = members["contact_multipliers"], members["contact_sizes"]
    if sizes.dtype.kind != "i" or sizes.shape != (ranks,) or np.any(sizes < 0):
        raise ParameterError("contact_sizes is not a list of sizes, one per rank")
    if (
        values.dtype.kind != "f"
        or values.ndim != 2
        or values.shape[0] < 1
        or values.shape[1] != int(sizes.sum())
        or not np.all(np.isfinite(values))
        or np.any(values < 0)
    ):
        raise ParameterError(
            f"contact_multipliers has shape {values.shape}, not (obstacles, "
            f"{int(sizes.sum())}), or is not finite and >= 0"
        )
    penalty = _scalar(members, "wall_penalty", "f")
    if not (math.isfinite(penalty) and penalty > 0):
        raise ParameterError(f"wall_penalty = {penalty!r} is not finite and positive")
    return dict(contact_multipliers=values, contact_sizes=sizes, wall_penalty=penalty)


def validate_fem(
    members: dict[str, np.ndarray],
) -> tuple[dict[str, Any], dict[str, Any], float]:
    """Check a finite-element checkpoint's members; ``(state, scenario, interval)``.

    Catches a well-formed file no run can have written: shapes that do not fit
    together (history, ranks, rows), times that are not finite and increasing, a
    step size or interval that is not positive, statistics or settings that are not
    tables.  Whether it continues *this* run (same mesh, ranks, settings) is
    :func:`swellgrow.fem.resume.restore`'s to check.

    Parameters
    ----------
    members
        The file's arrays, its checksum already checked and removed.

    Returns
    -------
    tuple
        ``(state, scenario source, checkpoint interval)``.

    Raises
    ------
    ParameterError
        Saying which member is wrong.
    """
    missing = [name for name in FEM_REQUIRED if name not in members]
    if missing:
        raise ParameterError(f"missing {', '.join(missing)}")
    texts = json_texts(members, FEM_JSON)
    for name in ("stats", "events", "notes", "loading", "numerics", "scenario"):
        if not isinstance(texts[name], dict):
            raise ParameterError(f"{name} is not a table")
    t, h = _scalar(members, "t", "f"), _scalar(members, "h", "f")
    every = _scalar(members, "checkpoint_every", "f")
    i_out, segment = _scalar(members, "i_out", "i"), _scalar(members, "field_segment", "i")
    pressure = _scalar(members, "pressure", "f")
    for name, v in (("h", h), ("checkpoint_every", every)):
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(f"{name} = {v!r} is not finite and positive")
    if not (math.isfinite(t) and t > 0 and math.isfinite(pressure)):
        raise ParameterError(f"t = {t!r} or pressure = {pressure!r} is not finite (t > 0)")
    if i_out < 0 or segment < 0:
        raise ParameterError("i_out or field_segment is negative")
    hist_t, hist_x = members["hist_t"], members["hist_x"]
    if hist_t.dtype.kind != "f" or hist_t.ndim != 1 or not 1 <= hist_t.size <= 3:
        raise ParameterError(f"hist_t has shape {hist_t.shape}, not (1 to 3,)")
    if not (np.all(np.isfinite(hist_t)) and np.all(np.diff(hist_t) > 0) and hist_t[-1] == t):
        raise ParameterError("hist_t is not finite, strictly increasing and ending at t")
    sizes = members["rank_sizes"]
    if sizes.dtype.kind != "i" or sizes.ndim != 1 or sizes.size == 0 or np.any(sizes < 0):
        raise ParameterError("rank_sizes is not a list of sizes, one per rank")
    shape = (hist_t.size, int(sizes.sum()))
    if hist_x.dtype.kind != "f" or hist_x.shape != shape or not np.all(np.isfinite(hist_x)):
        raise ParameterError(f"hist_x has shape {hist_x.shape}, not {shape}, or is not finite")
    digests = members["mesh_digests"]
    if digests.dtype.kind != "U" or digests.shape != sizes.shape:
        raise ParameterError("mesh_digests is not one text per rank")
    out_t, rows, fields = members["out_t"], members["out_rows"], texts["out_fields"]
    if out_t.dtype.kind != "f" or out_t.ndim != 1 or out_t.size != i_out + 1:
        raise ParameterError(f"out_t has shape {out_t.shape}, not ({i_out + 1},)")
    if not (np.all(np.isfinite(out_t)) and np.all(np.diff(out_t) > 0) and out_t[-1] <= t):
        raise ParameterError("out_t is not finite, increasing and up to t")
    if (
        not isinstance(fields, list)
        or rows.dtype.kind != "f"
        or rows.shape
        != (
            out_t.size,
            len(fields),
        )
    ):
        raise ParameterError(f"out_rows has shape {rows.shape}, not one row per output time")
    state = dict(
        **_contact_members(members, sizes.size),
        format=str(members["format"]),
        t=t,
        h=h,
        i_out=int(i_out),
        hist_t=hist_t.tolist(),
        hist_x=hist_x,
        rank_sizes=sizes,
        mesh_digests=[str(d) for d in digests],
        out_t=out_t.tolist(),
        out_rows=rows,
        out_fields=fields,
        pressure=pressure,
        field_segment=int(segment),
        **{name: texts[name] for name in ("stats", "events", "notes", "loading", "numerics")},
    )
    return state, texts["scenario"], float(every)
