"""The state of the finite-element stepper between two steps: what a checkpoint holds.

:func:`swellgrow.fem.solve.solve_fem` carries from one accepted step to the next: the
time ``t``, the next step size ``h``, the index of the next output time, the BDF
history (the last accepted times and states, oldest first), the solver statistics,
the events, its notes (``J0``, the message of a passed instability and, with
``after_instability = "branch"``, the branch switcher's state: the baseline count of
negative eigenvalues, the time of the last switch and the number of switches,
:mod:`swellgrow.fem.branch`), the rows
recorded so far, the loading's state (a shell's burst and contact time) and the
pressure of the last solve (the start of a shell's secant iteration), and, with the
augmented Lagrangian's contact, its multipliers and the penalty in use.  That is all:
the Newton solves assemble their Jacobian afresh and the step coefficients and the
predictor are computed from the history at every step, so a run continued from a
:class:`StepperState` takes the very steps of the run never stopped, bit for bit in
serial.

Each rank keeps its own part of the states.  :func:`capture` gathers the *owned*
entries of every rank to rank 0 (the ghosts are copies of other ranks' owned entries,
restored by a scatter), with each rank's size and a digest of its mesh: a checkpoint
is continued on the same number of ranks and the same partition only
(:func:`restore` refuses any other), since DOLFINx numbers the dofs per partition.

:class:`Checkpoints` decides when: after the first accepted step at or past each
multiple of the interval.  Steps are not shortened to land on those times, so a run
with checkpoints takes the steps of the run without them.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from swellgrow.errors import ParameterError
from swellgrow.numerics import step_control

__all__ = [
    "FORMAT",
    "LATER_OPTIONS",
    "Checkpoints",
    "StepperState",
    "capture",
    "numerics",
    "restore",
]

#: The ``format`` of a finite-element checkpoint (:mod:`swellgrow.io.fem_checkpoint`).
FORMAT = "fem"


@dataclass
class StepperState:
    """What the time loop of ``solve_fem`` carries from one accepted step to the next.

    ``hist_x`` holds the local arrays of the rank (owned entries and ghosts); the
    containers are those of the running loop (not copies) until :func:`capture`.
    """

    t: float
    h: float
    i_out: int
    hist_t: list[float]
    hist_x: list[np.ndarray]
    stats: dict[str, Any]
    events: dict[str, Any]
    notes: dict[str, Any]
    times: list[float]
    rows: list[dict[str, float]]
    loading: dict[str, Any]
    pressure: float


def _owned(sol: Any) -> int:
    index_map = sol.V.dofmap.index_map
    return int(index_map.size_local * sol.V.dofmap.index_map_bs)


def _mesh_digest(sol: Any) -> str:
    """sha256 of this rank's mesh nodes: tells another mesh or partition apart."""
    x = np.ascontiguousarray(sol.body.mesh.geometry.x, dtype="<f8")
    return hashlib.sha256(x.tobytes()).hexdigest()


def numerics(sol: Any, t_end: float, outs: list[float]) -> dict[str, Any]:
    """The settings in effect that a checkpoint must share with the run resuming it.

    The options (defaults included: they may change between versions), the element
    pair, the number of unknowns and of ranks, the end and output times, and the step
    controller's :data:`~swellgrow.numerics.step_control.VERSION`.

    Parameters
    ----------
    sol
        The run's :class:`swellgrow.fem.solver.FemSolver`.
    t_end, outs
        The end time and the output times the stepper lands on (``t_end`` last).

    Returns
    -------
    dict
        Plain JSON values, as a checkpoint reads back (``inf`` spelt ``"inf"``).
    """
    opts = dataclasses.asdict(sol.options)
    opts["petsc_options"] = {str(k): v for k, v in dict(sol.options.petsc_options).items()}
    settings = dict(
        opts,
        element_pair=sol.element_pair,
        dofs=int(sol.dofs),
        ranks=int(sol.comm.size),
        t_end=float(t_end),
        output=[float(t) for t in outs],
        step_controller=step_control.VERSION,
    )
    # as a checkpoint's JSON reads back (tuples as lists, inf as "inf"): comparable
    return json.loads(json.dumps(_plain(settings), allow_nan=False))


#: ``FemOptions`` fields added after checkpoints were first written, with the value
#: that a checkpoint written without them ran with (so that it still resumes)
LATER_OPTIONS: dict[str, Any] = {"mass_lumping": False, "volume_stabilization": 0.0}


def _plain(obj: Any) -> Any:
    """``obj`` with the non-finite floats spelt as the checkpoint's JSON spells them."""
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_plain(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return "nan" if math.isnan(obj) else ("inf" if obj > 0 else "-inf")
    return obj


def capture(
    sol: Any, state: StepperState, settings: dict[str, Any], series: Sequence[str]
) -> dict[str, Any]:
    """A checkpoint's content: plain arrays and numbers (collective: every rank calls it).

    Rank 0 gets every rank's owned entries of the history, concatenated in rank
    order; the other ranks get the same dictionary with an empty ``hist_x``.
    ``series``: the names of a row's values, in the order they are saved.

    Parameters
    ----------
    sol
        The run's :class:`swellgrow.fem.solver.FemSolver`.
    state
        The stepper's state after an accepted step.
    settings
        The run's :func:`numerics`.
    series
        The names of the values of each row in ``state.rows``.

    Returns
    -------
    dict
        The members :func:`swellgrow.io.fem_checkpoint.fem_members` writes.
    """
    n = _owned(sol)
    owned = np.array([x[:n] for x in state.hist_x], dtype=float).reshape(len(state.hist_x), n)
    hist_x, sizes = _gather_owned(sol.comm, owned)
    digests = sol.comm.gather(_mesh_digest(sol), root=0)
    if sol.comm.rank != 0:
        digests = []
    contact = _capture_contact(sol)
    return dict(
        **contact,
        format=FORMAT,
        t=float(state.t),
        h=float(state.h),
        i_out=int(state.i_out),
        hist_t=[float(t) for t in state.hist_t],
        hist_x=hist_x,
        rank_sizes=np.asarray(sizes, dtype=np.int64),
        mesh_digests=list(digests),
        stats=dict(state.stats),
        # deep copies: the running loop changes nested entries (a branch's state) later
        events=copy.deepcopy(state.events),
        notes=copy.deepcopy(state.notes),
        out_t=[float(t) for t in state.times],
        out_fields=list(series),
        out_rows=np.array([[r[k] for k in series] for r in state.rows], dtype=float).reshape(
            len(state.rows), len(series)
        ),
        loading=dict(state.loading),
        pressure=float(state.pressure),
        numerics=dict(settings),
    )


def _gather_owned(comm: Any, owned: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """Every rank's owned columns of ``owned`` (rows x owned entries), concatenated in
    rank order on rank 0, with each rank's size (collective); other ranks get no
    columns and no sizes."""
    parts = comm.gather(owned, root=0)
    sizes = comm.gather(owned.shape[1], root=0)
    if comm.rank != 0:
        return np.zeros((owned.shape[0], 0)), []
    return np.concatenate(parts, axis=1), sizes


def _rank_columns(values: Any, sizes: Sequence[int], rank: int) -> np.ndarray:
    """The columns of ``values`` that rank ``rank`` owns (:func:`_gather_owned`'s order)."""
    sizes = [int(n) for n in np.asarray(sizes)]
    offset = sum(sizes[:rank])
    return np.asarray(values, dtype=float)[:, offset : offset + sizes[rank]]


def _capture_contact(sol: Any) -> dict[str, Any]:
    """The augmented Lagrangian's multipliers, gathered like the history, and its
    penalty (collective; nothing without multipliers)."""
    mult = sol.multipliers
    if mult is None:
        return {}
    values, sizes = _gather_owned(sol.comm, mult.owned_values())
    return dict(
        contact_multipliers=values,
        contact_sizes=np.asarray(sizes, dtype=np.int64),
        wall_penalty=float(mult.k.value),
    )


def _contact_problem(sol: Any, saved: dict[str, Any]) -> str | None:
    """Why the checkpoint's multipliers do not fit this run (``None``: they do)."""
    mult, has = sol.multipliers, "contact_multipliers" in saved
    if mult is None:
        return "the checkpoint holds contact multipliers this run does not have" if has else None
    if not has:
        return (
            "the checkpoint holds no contact multipliers but this run's walls have them "
            "(written before they were checkpointed): run the scenario again from the start"
        )
    values = np.asarray(saved["contact_multipliers"])
    sizes = [int(n) for n in np.asarray(saved["contact_sizes"])]
    n_own = mult.owned_values().shape[1]
    if values.shape[0] != len(mult.fields) or sizes[sol.comm.rank] != n_own:
        return (
            f"rank {sol.comm.rank}: the checkpoint's contact multipliers ({values.shape[0]} "
            f"obstacles, {sizes[sol.comm.rank]} owned) are not this run's "
            f"({len(mult.fields)}, {n_own})"
        )
    return None


def _restore_contact(sol: Any, saved: dict[str, Any]) -> None:
    """Set the checkpoint's multipliers, penalty and update counts into ``sol``."""
    mult = sol.multipliers
    if mult is None:
        return
    rank = sol.comm.rank
    mult.set_owned_values(_rank_columns(saved["contact_multipliers"], saved["contact_sizes"], rank))
    mult.k.value = float(saved["wall_penalty"])
    mult.iterations = int(saved["stats"].get("uzawa_updates", 0))
    mult.penalty_increases = int(saved["stats"].get("wall_penalty_increases", 0))


def _refuse(sol: Any, problem: str | None) -> None:
    """Raise on every rank if any rank found ``problem`` (no rank is left waiting)."""
    first = next((p for p in sol.comm.allgather(problem) if p), None)
    if first is not None:
        raise ParameterError(f"resume: {first}")


def restore(
    sol: Any, saved: dict[str, Any], settings: dict[str, Any], series: Sequence[str]
) -> StepperState:
    """The :class:`StepperState` of a checkpoint, its states set into ``sol``.

    Parameters
    ----------
    sol
        The :class:`swellgrow.fem.solver.FemSolver` of the resuming run (its mesh
        built from the checkpoint's scenario).
    saved
        The checkpoint's content (as :func:`capture` made it, read back by
        :func:`swellgrow.io.checkpoint.read_checkpoint`).
    settings
        This run's :func:`numerics`.
    series
        The names of a row's values this version records.

    Raises
    ------
    ParameterError
        On every rank, for a checkpoint of another number of ranks or partition,
        another mesh, other settings, or output rows that are not this run's.
    """
    comm = sol.comm
    sizes = [int(s) for s in np.asarray(saved.get("rank_sizes", []))]
    problem = None
    if saved.get("format") != FORMAT:
        problem = f"not a finite-element checkpoint (format {saved.get('format')!r})"
    elif len(sizes) != comm.size:
        problem = (
            f"the checkpoint was written by {len(sizes)} MPI rank(s), this run has "
            f"{comm.size}: a finite-element checkpoint continues on the same number of "
            "ranks only (the dofs are numbered per partition)"
        )
    _refuse(sol, problem)
    # options added after a checkpoint was written had these values before them
    old = {**LATER_OPTIONS, **(saved.get("numerics") or {})}
    diff = [f"{k} {old.get(k)!r} -> {v!r}" for k, v in settings.items() if old.get(k) != v]
    if diff:
        problem = (
            "the checkpoint was written with other settings (" + ", ".join(diff) + "): "
            "another mesh, other options or a swellgrow with other defaults; continuing "
            "would not give that run's result: run the scenario again from the start"
        )
    elif sizes[comm.rank] != _owned(sol) or saved["mesh_digests"][comm.rank] != _mesh_digest(sol):
        problem = (
            f"rank {comm.rank}: the checkpoint holds another mesh or partition "
            f"({sizes[comm.rank]} owned unknowns, this run {_owned(sol)})"
        )
    elif list(saved["out_fields"]) != list(series):
        problem = f"the checkpoint records {saved['out_fields']!r}, this version {list(series)!r}"
    elif (contact := _contact_problem(sol, saved)) is not None:
        problem = contact
    else:
        outs, i_out, t = settings["output"], int(saved["i_out"]), float(saved["t"])
        expected = [0.0, *outs[:i_out]]
        between = i_out < len(outs) and expected[-1] <= t < outs[i_out]
        if [float(t) for t in saved["out_t"]] != expected or not between:
            waits = outs[i_out] if i_out < len(outs) else None
            problem = (
                f"the checkpoint at t = {t!r} holds outputs at {list(saved['out_t'])} and "
                f"waits for the one at {waits!r}; this run's output times are {outs}"
            )
    _refuse(sol, problem)
    n = _owned(sol)
    hist_x = []
    for row in _rank_columns(saved["hist_x"], sizes, comm.rank):
        sol.w.x.array[:n] = row
        sol.w.x.scatter_forward()  # the ghosts: copies of other ranks' owned entries
        hist_x.append(sol.w.x.array.copy())
    _restore_contact(sol, saved)
    rows = [dict(zip(series, map(float, r), strict=True)) for r in np.asarray(saved["out_rows"])]
    return StepperState(
        t=float(saved["t"]),
        h=float(saved["h"]),
        i_out=int(saved["i_out"]),
        hist_t=[float(t) for t in saved["hist_t"]],
        hist_x=hist_x,
        stats=dict(saved["stats"]),
        events=copy.deepcopy(dict(saved["events"])),
        notes=copy.deepcopy(dict(saved["notes"])),
        times=[float(t) for t in saved["out_t"]],
        rows=rows,
        loading=dict(saved["loading"]),
        pressure=float(saved["pressure"]),
    )


class Checkpoints:
    """When a run hands its state to ``on_checkpoint``: the first step at or past ``k every``.

    Parameters
    ----------
    every
        The interval (units of ``tau_g``), or ``None`` for no checkpoints.
    on_checkpoint
        Called (on every rank) with ``dict(state=..., partial=...)``: the content of
        :func:`capture` and the run so far (a ``FemRun``, ``complete = False``).
    sol, settings
        The solver and its :func:`numerics`.
    series
        The names of a row's values (:func:`capture`).
    """

    def __init__(
        self,
        every: float | None,
        on_checkpoint: Callable[[dict[str, Any]], None] | None,
        sol: Any,
        settings: dict[str, Any],
        series: Sequence[str],
    ) -> None:
        self.every = every
        self.series = tuple(series)
        self.on_checkpoint = on_checkpoint
        self.sol, self.settings = sol, settings
        self.next = math.inf
        if every is not None:
            sol.stats.setdefault("checkpoints", 0)

    def start(self, t: float) -> None:
        """Schedule the first checkpoint after ``t`` (0, or a resumed run's time)."""
        if self.every is not None and self.on_checkpoint is not None:
            self.next = (math.floor(t / self.every + 1e-12) + 1) * self.every

    def after_step(self, state: StepperState, partial: Callable[[str], Any]) -> None:
        """Hand over the state if a checkpoint time is reached (not after the last step)."""
        if state.t < self.next * (1 - 1e-12) or state.i_out >= len(self.settings["output"]):
            return
        assert self.on_checkpoint is not None
        state.stats["checkpoints"] += 1
        run = partial(f"checkpoint at t = {state.t:.6g} tau_g")  # also times the run so far
        content = capture(self.sol, state, self.settings, self.series)
        self.on_checkpoint(dict(state=content, partial=run))
        self.start(state.t)
