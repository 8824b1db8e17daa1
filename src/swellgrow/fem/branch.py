"""Branch switching where the stability check flips: ``after_instability = "branch"``.

At an onset found by the per-step check (:mod:`swellgrow.fem.stability`) and bisected
inside its step (``stable_until .. instability_time``), :class:`BranchSwitcher` puts the
state on the bifurcated branch and the time integration goes on from there:

* **the mode.**  The eigenvector of the drained frozen-growth tangent at the first
  unstable state of the bisection (SLEPc), its displacement part ``phi``, scaled so that
  its largest nodal displacement is 1 (``R0``) and signed so that its largest entry is
  positive.  At a later flip the modes already unstable before it are skipped (the
  eigenpair after the ``baseline`` lowest, see below).
* **what is perturbed.**  The displacement is an algebraic unknown of each step: the
  next Newton solve finds the equilibrium at the new time whatever its initial guess,
  and a perturbation of ``u`` alone returns to the symmetric root (an equilibrium past
  the onset too, only an unstable one).  The state's memory is the growth tensor (and,
  transient, the swelling).  So the perturbation moves the body along the mode by its
  growth, with its elastic state unchanged: ``u <- u + a phi`` and
  ``F^g <- F^g (I + a F^-1 Grad phi)``, which leaves ``F F^g^-1`` (hence ``F^e``, the
  stresses, ``J^e``, ``J^s``, ``q``, ``s`` and ``m``) exactly as it was.  It is the
  growth that a body whose dry reference were moved by ``a phi`` would have: a
  geometric imperfection in the shape of the critical mode (Koiter's), given to the
  state at the switch, not to the mesh.  In a confining medium, which does not grow,
  the displacement is perturbed alone (elastically): nodes whose growth a boundary
  condition holds (the medium's) keep it, as do the held displacements (symmetry
  planes, the pinned translation).
* **the response.**  The perturbed growth is then settled: the static (frozen-growth)
  equilibrium of ``u``, ``q``, ``s``, ``m`` with it (:func:`settle`).  Near the onset the
  nearly singular stiffness amplifies the imperfection to the bifurcated branch's
  amplitude, so the restart state is an equilibrium on the branch, not a perturbed
  symmetric state (a history that started from the latter let a later step's Newton
  fall back near the flat root in a test run of the film).
* **where.**  At ``stable_until``, the last state the bisection found stable, and the
  run is integrated again from there (BDF order 1, its history reset, so the multistep
  formula sees no jump).  From a state past the onset the first Newton step of the
  next time step would go along the unstable direction with either sign (the tangent
  is indefinite); from the stable side it follows the imperfect path, which passes the
  onset smoothly onto the branch of that sign.  The first step is the bisection's
  bracket, and grows from there.
* **the amplitude** ``a = FemOptions.branch_amplitude`` (``[solver] branch_amplitude``)
  is the largest nodal displacement of the perturbation, in units of ``R0``, so the same
  on every mesh; default :data:`BRANCH_AMPLITUDE`.  It must be at most :data:`SMALL`
  of the smallest surface cell (:func:`check_amplitude`).
* **later flips.**  The check goes on after a switch.  Its count of negative
  eigenvalues is compared with a **baseline**: 0 at first, lowered to the count of each
  check when that is lower; a count above the baseline is a new flip (a secondary
  bifurcation), bisected and switched the same way.  A flip that cannot be switched
  (no mode found, no progress since the last switch at the same time, or
  :data:`MAX_SWITCHES` reached) is recorded, its count becomes the baseline, and the
  run goes on from the step's own state, its note saying so.

The event log (``FemRun.events``) keeps the first onset as before (``instability_time``,
``stable_until``, ``instability_mode``), ``branch_time`` (the first switch), and
``branch_switches``: one entry per flip with the switch time, the bracket, the
amplitude, the mode (``mode_l`` and its wavelength for an axisymmetric sphere, the
strongest surface wave of a flat surface), the negative count and the mode's eigenvalue.
The state between steps (the baseline, the time of the last switch, their number) is in
the run's notes, which a checkpoint carries (:mod:`swellgrow.fem.resume`).
"""

from __future__ import annotations

import math
from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
import dolfinx
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.fem import forms
from swellgrow.fem.kinematics import Kinematics
from swellgrow.fem.linear import release_factorization

__all__ = [
    "BRANCH_AMPLITUDE",
    "MAX_SWITCHES",
    "SMALL",
    "BranchSwitcher",
    "check_amplitude",
    "perturb",
    "settle",
    "surface_cell_size",
    "surface_wave",
]

#: The default perturbation amplitude (largest nodal displacement, units of ``R0``).
BRANCH_AMPLITUDE = 1e-4
#: The amplitude may be at most this fraction of the smallest surface cell.
SMALL = 0.1
#: Switches per run; a flip after as many is recorded and passed (module docstring).
MAX_SWITCHES = 8


def surface_cell_size(sol: Any) -> float:
    """The smallest size (diameter) of the surface facets of the dry reference mesh.

    Parameters
    ----------
    sol
        The run's :class:`swellgrow.fem.solver.FemSolver`.

    Returns
    -------
    float
        In units of ``R0``; ``inf`` for a body without surface facets.
    """
    body = sol.body
    mesh = body.mesh
    fdim = mesh.topology.dim - 1
    mesh.topology.create_entities(fdim)
    facets = body.facet_tags.find(body.boundaries["surface"])
    facets = facets[facets < mesh.topology.index_map(fdim).size_local]
    sizes = dolfinx.cpp.mesh.h(mesh._cpp_object, fdim, facets.astype(np.int32))
    local = float(np.min(sizes)) if sizes.size else math.inf
    return float(sol.comm.allreduce(local, op=MPI.MIN))


def check_amplitude(sol: Any, amplitude: float) -> float:
    """Refuse a perturbation amplitude that is not small against the surface cells.

    Parameters
    ----------
    sol
        The run's solver.
    amplitude
        ``FemOptions.branch_amplitude`` (units of ``R0``).

    Returns
    -------
    float
        The smallest surface cell size (:func:`surface_cell_size`).

    Raises
    ------
    ParameterError
        For an amplitude that is not finite and positive, or above :data:`SMALL` of
        the smallest surface cell.
    """
    a = amplitude
    if isinstance(a, bool) or not isinstance(a, int | float) or not (math.isfinite(a) and a > 0):
        raise ParameterError(f"branch_amplitude must be finite and > 0 (units of R0), got {a!r}")
    h = surface_cell_size(sol)
    if a > SMALL * h:
        raise ParameterError(
            f"branch_amplitude = {a:g} R0 is not small against the smallest surface cell of "
            f"this mesh ({h:.3g} R0): it must be at most {SMALL:g} of it, {SMALL * h:.3g} R0; "
            "lower [solver] branch_amplitude"
        )
    return h


def _unit_mode(sol: Any, mode: Any) -> np.ndarray:
    """The mode's local values scaled to a largest nodal displacement 1, signed.

    The sign makes the entry of largest magnitude positive (the first such on the rank
    of lowest number holding it), so that a switch does not depend on SLEPc's sign.
    """
    gdim = sol.kin.gdim
    values = np.asarray(mode.x.array, dtype=float)
    n_owned = mode.function_space.dofmap.index_map.size_local * gdim
    owned = values[:n_owned]
    nodal = np.linalg.norm(owned.reshape(-1, gdim), axis=1) if owned.size else np.zeros(1)
    largest = sol.comm.allreduce(float(nodal.max()) if nodal.size else 0.0, op=MPI.MAX)
    if not largest > 0.0:
        raise ConvergenceError("branch switch: the critical mode has no displacement")
    i = int(np.argmax(np.abs(owned))) if owned.size else 0
    mine = float(abs(owned[i])) if owned.size else -1.0
    best = sol.comm.allreduce((mine, sol.comm.rank), op=MPI.MAXLOC)
    sign = 1.0
    if sol.comm.rank == best[1]:
        sign = 1.0 if owned[i] >= 0.0 else -1.0
    sign = sol.comm.bcast(sign, root=best[1])
    return sign * values / largest


def perturb(sol: Any, mode: Any, amplitude: float) -> float:
    """Move the solver's state ``sol.w`` along ``mode`` by ``amplitude`` (module docstring).

    ``u <- u + a phi`` and, in the body, ``F^g <- F^g (I + a F^-1 Grad phi)`` (its
    elastic state unchanged), ``phi`` the mode scaled to a largest nodal displacement 1.

    Parameters
    ----------
    sol
        The run's solver; ``sol.w`` is changed in place.
    mode
        The displacement of the critical mode (``StabilityReport.mode``).
    amplitude
        ``a``, units of ``R0``.

    Returns
    -------
    float
        The largest nodal displacement of the perturbation that was applied.
    """
    V, kin = sol.V, sol.kin
    w = sol.w
    Vu, u_map = V.sub(forms.field_index("u")).collapse()
    VG, g_map = V.sub(forms.field_index("G")).collapse()
    phi = fem.Function(Vu)
    phi.x.array[:] = _unit_mode(sol, mode)
    # the growth tensor that carries the displacement: F^g (I + a F^-1 Grad phi); the
    # hoop gradient phi_r/r on the axis is its limit (nodes on the axis are evaluated)
    axis = Kinematics(kin.dimension, kin.x, kin.out_of_plane_stretch, on_axis=True)
    u, G = (ufl.split(w)[forms.field_index(name)] for name in ("u", "G"))
    F = axis.deformation_gradient(u)
    Fg = axis.tensor(G)
    grown = Fg * (ufl.Identity(3) + amplitude * ufl.inv(F) * axis.grad_vector(phi))
    g_new = fem.Function(VG)
    g_new.interpolate(fem.Expression(axis.components_of(grown), VG.element.interpolation_points))
    held = _held_dofs(sol)
    g_map = np.asarray(g_map).ravel()
    # held growth: a medium's nodes (F^g = I there) and none else
    free = ~np.isin(g_map, held)
    new = w.x.array.copy()
    new[g_map[free]] = g_new.x.array[free]
    u_map = np.asarray(u_map).ravel()
    step = amplitude * phi.x.array
    step[np.isin(u_map, held)] = 0.0  # symmetry planes and the pinned translation
    new[u_map] += step
    w.x.array[:] = new
    w.x.scatter_forward()
    gdim = kin.gdim
    n_owned = Vu.dofmap.index_map.size_local * gdim
    nodal = np.linalg.norm(step[:n_owned].reshape(-1, gdim), axis=1)
    return float(sol.comm.allreduce(float(nodal.max()) if nodal.size else 0.0, op=MPI.MAX))


def settle(sol: Any, t: float, x_before: np.ndarray) -> float | None:
    """The equilibrium of the perturbed growth at time ``t``: the state's consistent response.

    The static (frozen-growth) problem from the perturbed state ``sol.w``: ``u``, ``q``,
    ``s`` and ``m`` (transient: ``m`` held) in equilibrium with the perturbed ``F^g``.
    Near the onset that equilibrium is far from the perturbation (the imperfection is
    amplified by the nearly singular stiffness, to the bifurcated branch's amplitude),
    so the history the stepper restarts from holds an equilibrium, and its predictor
    extrapolates along the branch.  When Newton fails the perturbed state is kept.

    Returns
    -------
    float or None
        The largest nodal displacement of the settled state from ``x_before`` (the
        state before the perturbation), or ``None`` when Newton failed.
    """
    perturbed = sol.w.x.array.copy()
    sol.G_fixed.x.array[:] = perturbed
    settled = sol._solve_loaded(sol.static_problem, t)
    release_factorization(sol.static_problem)  # its factor is not kept between settlings
    if not settled:
        sol.w.x.array[:] = perturbed
        return None
    Vu, u_map = sol.V.sub(forms.field_index("u")).collapse()
    u_map = np.asarray(u_map).ravel()
    gdim = sol.kin.gdim
    n_owned = Vu.dofmap.index_map.size_local * gdim
    du = (sol.w.x.array - x_before)[u_map[:n_owned]].reshape(-1, gdim)
    local = float(np.linalg.norm(du, axis=1).max()) if du.size else 0.0
    return float(sol.comm.allreduce(local, op=MPI.MAX))


def _held_dofs(sol: Any) -> np.ndarray:
    """Local dofs of the mixed space that a Dirichlet condition holds."""
    parts = [np.asarray(bc.dof_indices()[0]) for bc in sol.bcs]
    return np.unique(np.concatenate(parts)) if parts else np.zeros(0, dtype=np.int32)


def surface_wave(sol: Any, mode: Any) -> float | None:
    """The wavelength (dry lengths, ``R0``) of the strongest wave of a flat surface's mode.

    For a plane-strain body whose surface is flat (a film's top: its height varies by
    less than a tenth of its length), the normal (``y``) displacement of the mode on
    the surface nodes against ``x``, projected on ``cos(n pi (x - x_0)/W)``, ``n >= 1``
    up to the nodes' Nyquist limit: ``2 W/n`` of the strongest.  ``None`` otherwise
    (an axisymmetric sphere reports ``mode_l`` instead).
    """
    if sol.kin.dimension != "plane_strain":
        return None
    body = sol.body
    mesh = body.mesh
    Vu = mode.function_space
    facets = body.facet_tags.find(body.boundaries["surface"])
    dofs = fem.locate_dofs_topological(Vu, mesh.topology.dim - 1, facets)
    dofs = dofs[dofs < Vu.dofmap.index_map.size_local]
    X = Vu.tabulate_dof_coordinates()[dofs, :2]
    uy = mode.x.array.reshape(-1, 2)[dofs, 1]
    data = np.vstack(sol.comm.allgather(np.column_stack([X, uy])))
    if len(data) < 4:
        return None
    x, y, uy = data[:, 0], data[:, 1], data[:, 2]
    width = float(np.ptp(x))
    if not width > 0 or np.ptp(y) > 0.1 * width:
        return None
    order = np.argsort(x)
    x, uy = x[order] - x.min(), uy[order]
    keep = np.concatenate([[True], np.diff(x) > 1e-12 * width])
    x, uy = x[keep], uy[keep]
    ns = np.arange(1, max(2, len(x) // 2) + 1)
    coef = [abs(np.trapezoid(uy * np.cos(n * np.pi * x / width), x)) for n in ns]
    return float(2.0 * width / ns[int(np.argmax(coef))])


class BranchSwitcher:
    """The branch switches of one run (module docstring): baseline, switches, records.

    Parameters
    ----------
    sol
        The run's solver.
    checker
        The run's :class:`~swellgrow.fem.stability.StabilityChecker` of ``sol``.
    amplitude
        ``FemOptions.branch_amplitude`` (checked: :func:`check_amplitude`).
    notes, events
        The run's notes (its ``"branch"`` entry is this object's state, carried by a
        checkpoint) and events (the records), both changed in place.
    """

    def __init__(
        self, sol: Any, checker: Any, amplitude: float, notes: dict[str, Any], events: dict
    ) -> None:
        self.sol, self.checker = sol, checker
        self.cell = check_amplitude(sol, amplitude)
        self.amplitude = float(amplitude)
        self.notes, self.events = notes, events
        notes.setdefault("branch", {"baseline": 0, "last_switch": None, "switches": 0})
        events.setdefault("branch_time", None)
        events.setdefault("branch_switches", [])

    @property
    def baseline(self) -> int:
        """Negative eigenvalues the run already carries (a count above it is a flip)."""
        return int(self.notes["branch"]["baseline"])

    def flipped(self, count: int) -> bool:
        """Whether a check's negative count is a new flip; a lower count lowers the baseline."""
        state = self.notes["branch"]
        if count < state["baseline"]:
            state["baseline"] = int(count)
        return count > state["baseline"]

    def switch(
        self,
        *,
        t: float,
        lo: float,
        hi: float,
        x_lo: np.ndarray | None,
        x_hi: np.ndarray,
        x_end: np.ndarray,
        lost: Any,
    ) -> tuple[float, float] | None:
        """Handle a flip bisected to ``(lo, hi]`` in the step that ended at ``t``.

        Parameters
        ----------
        t
            The end of the step on which the count rose above the baseline.
        lo, hi, x_lo, x_hi
            The bracket of the bisection and its states (``x_lo`` stable, ``None`` if
            there is no state before the step).
        x_end
            The step's own state.
        lost
            ``lost(rep, lo, hi, t) -> str``: the sentence that names the onset.

        Returns
        -------
        tuple or None
            ``(t_restart, h_restart)`` with ``sol.w`` the perturbed state at
            ``t_restart = lo``; ``None`` when the flip is passed (``sol.w`` is ``x_end``).
        """
        sol, state = self.sol, self.notes["branch"]
        b = self.baseline
        sol.w.x.array[:] = x_hi
        try:
            rep = self.checker.check(n=b + 1, mode_index=b)
        except ConvergenceError:
            rep = self.checker.check(count_only=True)
        events = self.events
        if events.get("instability_time") is None:
            events.update(instability_time=hi, stable_until=lo, instability_mode=rep.mode_l)
        wave = rep.wavelength_dry
        if wave is None and rep.mode is not None:
            wave = surface_wave(sol, rep.mode)
        record: dict[str, Any] = dict(
            stable_until=lo,
            instability_time=hi,
            n_negative=int(rep.n_negative),
            baseline=b,
            mode_l=rep.mode_l,
            wavelength_dry=wave,
            eigenvalue=(float(rep.eigenvalues[min(b, len(rep.eigenvalues) - 1)])
                        if len(rep.eigenvalues) else None),
        )  # fmt: skip
        text = lost(rep, lo, hi, t)
        if state["switches"]:
            text = text.replace(
                "the symmetric solution lost stability",
                f"a negative eigenvalue appeared over the baseline of {b} after the last switch",
            )
        last = state["last_switch"]
        why = None
        if rep.mode is None:
            why = "the eigensolver found no mode"
        elif x_lo is None or (last is not None and lo <= last):
            why = "no stable state after the last switch to start from"
        elif state["switches"] >= MAX_SWITCHES:
            why = f"{MAX_SWITCHES} switches made"
        if why is None:
            sol.w.x.array[:] = x_lo
            applied = perturb(sol, rep.mode, self.amplitude)
            response = settle(sol, lo, x_lo)
            record.update(t=lo, amplitude=applied, response=response, switched=True)
            state["last_switch"] = lo
            state["switches"] += 1
            if events.get("branch_time") is None:
                events["branch_time"] = lo
            where = "" if wave is None else f", wavelength {wave:.4g} R0 (dry)"
            note = (
                f"{text}; switched to the bifurcated branch at t = {lo:.6g} tau_g along that "
                f"mode (eigenpair {b + 1} of the tangent{where}), perturbation amplitude "
                f"{applied:.3g} R0 in u with F^g carrying it, "
                + ("unsettled" if response is None else f"settled to {response:.3g} R0")
                + " (after_instability = 'branch')"
            )
        else:
            sol.w.x.array[:] = x_end
            state["baseline"] = int(rep.n_negative)
            record.update(t=t, amplitude=0.0, switched=False)
            note = (
                f"{text}; not switched ({why}): the run went on from t = {t:.6g} with "
                f"{rep.n_negative} negative eigenvalue(s), its results after that on an "
                "unstable branch"
            )
        events["branch_switches"] = [*events["branch_switches"], record]
        old = self.notes.get("branch_note")
        self.notes["branch_note"] = note if not old else f"{old}; then {note.removeprefix('fem: ')}"
        if why is not None:
            return None
        return lo, max(hi - lo, 1e-6)
