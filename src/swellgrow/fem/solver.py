"""The finite-element problem of one run: spaces, forms, boundary conditions and Newton.

:class:`FemSolver` builds the mixed space of :data:`swellgrow.fem.forms.FIELDS` (and a
medium's pressure) with the element pair of :func:`swellgrow.fem.problem.element_pair`,
the residuals and exact Jacobians of the step and of the static (frozen-growth) problem,
and solves them with PETSc SNES; :func:`swellgrow.fem.solve.solve_fem` steps it in time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
import basix.ufl
import dolfinx
import dolfinx.fem.petsc
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from swellgrow.errors import ConvergenceError, ParameterError
from swellgrow.fem import forms, linear
from swellgrow.fem.augmented import WallMultipliers
from swellgrow.fem.callbacks import weak_method
from swellgrow.fem.contact import default_wall_penalty
from swellgrow.fem.kinematics import Kinematics
from swellgrow.fem.problem import (
    PETSC_DEFAULTS,
    FemOptions,
    FemProblem,
    check_problem,
    element_pair,
    free_swelling_stretch,
    wall_planes,
)
from swellgrow.fem.wall_bounds import VI_PETSC_OPTIONS, WallBounds, contact_method
from swellgrow.physics.walls import check_wall_rounding

__all__ = ["FemSolver"]


class FemSolver:
    """The discrete problem on one mesh: spaces, forms, Newton solvers and the stepper."""

    def __init__(self, problem: FemProblem, body: Any, loading: Any, options: FemOptions):
        check_problem(problem, body)
        law = problem.law
        self.problem, self.body, self.loading, self.options = problem, body, loading, options
        ds_surface = self._spaces(problem, body, options)
        kin, V = self.kin, self.V

        nf = len(forms.FIELDS)
        _, _, s_n, _, G_n = ufl.split(self.w_n)[:nf]
        _, _, s_nm1, _, G_nm1 = ufl.split(self.w_nm1)[:nf]
        _, _, s, _, G = ufl.split(self.w)[:nf]
        c0, c1, c2 = self.c
        G_dot = c0 * G + c1 * G_n + c2 * G_nm1
        s_dot = c0 * s + c1 * s_n + c2 * s_nm1
        tests = ufl.TestFunction(V)
        # forms.residual works in 3-vectors: a 2D wall's point and normal get a zero third
        walls = wall_planes(problem.walls)
        check_wall_rounding([n for _, n in walls], problem.wall_rounding)
        penalty = self._contact_method(walls)
        common = dict(
            eps_over_g=self.eps_over_g,
            transient=problem.transient,
            pressure=self.pressure,
            ds_surface=ds_surface,
            dx=self.dx_body,
            walls=() if self.contact == "vi" else walls,
            ds_walls=ds_surface,
            wall_penalty=penalty,
            wall_smoothing=options.wall_smoothing,
            wall_rounding=problem.wall_rounding,
            surface_tension=problem.surface_tension,
            wall_multipliers=self.multipliers and self.multipliers.fields,
            lumped_weight=self._lumped_weight() if options.mass_lumping else None,
            volume_stabilization=options.volume_stabilization,
        )
        #: the walls' part of the residual's arguments (the stability check's tangent
        #: includes the contact's penalty stiffness; none for "vi": no wall term)
        self.wall_arguments = {
            key: common[key] for key in common if key.startswith("wall") or key == "ds_walls"
        }
        self.G_fixed = fem.Function(V)  # only its G and m parts are used
        _, _, _, m_fixed, G_fix = ufl.split(self.G_fixed)[:nf]
        # a given flux (eq:flux_Bc) enters the mass balance's weak form as + j dm / g
        m_test = ufl.split(tests)[3]
        flux_form = sum(
            (float(j) / law.g) * m_test * kin.weight * self.ds(body.boundaries[name])
            for name, j in problem.fluxes
        )
        F_step = forms.residual(law, kin, self.w, tests, G_dot=G_dot, s_dot=s_dot, **common)
        if problem.fluxes:
            F_step = F_step + flux_form
        F_static = forms.residual(
            law,
            kin,
            self.w,
            tests,
            G_dot=None,
            s_dot=None,
            static=True,
            G_fixed=G_fix,
            m_fixed=m_fixed,
            **common,
        )
        if problem.fluxes and not problem.transient:  # transient: m is given at t = 0
            F_static = F_static + flux_form
        medium_form = self.medium_residual(tests)
        if medium_form is not None:
            F_step, F_static = F_step + medium_form, F_static + medium_form
        # Dirichlet conditions: the chemical potential on the surface, symmetry planes
        self.bcs = self._boundary_conditions()
        self._petsc = opts = self._linear_options(V)
        du = ufl.TrialFunction(V)

        def newton(F: Any, prefix: str) -> Any:
            J = ufl.derivative(F, self.w, du)
            return dolfinx.fem.petsc.NonlinearProblem(
                F, self.w, bcs=self.bcs, J=J, petsc_options_prefix=prefix, petsc_options=opts
            )

        self.step_problem = newton(F_step, "swellgrow_step_")
        self.static_problem = newton(F_static, "swellgrow_static_")
        for nl in (self.step_problem, self.static_problem):
            nl.solver.setConvergenceTest(weak_method(self._converged))
        self.bounds = self._attach_bounds(walls)
        self._bookkeeping(problem, law, kin)
        self.linear_setup = [linear.IterativeSetup(self, nl) for nl in self._iterative_problems()]

    def _spaces(self, problem: FemProblem, body: Any, options: FemOptions) -> Any:
        """The kinematics, the mixed space and its functions, constants and measures.

        Returns the measure of the body's surface.
        """
        law = problem.law
        self.law = law
        mesh = body.mesh
        self.comm = mesh.comm
        regions = dict(getattr(body, "regions", None) or {})
        self.has_medium = "medium" in regions
        if self.has_medium != (problem.medium is not None):
            raise ParameterError(
                "a mesh with cells named 'medium' needs FemProblem.medium (the confining "
                "material), and a medium needs them"
                + (f"; the mesh's cell groups are {sorted(regions)}" if regions else "")
            )
        if self.has_medium and "body" not in regions:
            raise ParameterError(
                f"a mesh with a medium names the growing cells 'body'; it has {sorted(regions)}"
            )
        self.free_phi, self.free_q, self.free_stretch = free_swelling_stretch(law)
        self.kin = kin = Kinematics(
            body.dimension, ufl.SpatialCoordinate(mesh), out_of_plane_stretch=self.free_stretch
        )
        gdim = mesh.geometry.dim
        if gdim != kin.gdim:
            raise ParameterError(f"a {body.dimension} run needs a {kin.gdim}D mesh, got {gdim}D")
        cell = mesh.basix_cell()
        self.element_pair = element_pair(options.element_pair, cell)
        P2 = basix.ufl.element("Lagrange", cell, 2, shape=(gdim,))
        P1 = basix.ufl.element("Lagrange", cell, 1)
        PG = basix.ufl.element("Lagrange", cell, 1, shape=(len(kin.components),))
        if self.element_pair == "Q2-P1disc":
            Pq = basix.ufl.element(basix.ElementFamily.DPC, cell, 1, discontinuous=True)
        else:
            Pq = P1
        elements = [P2, Pq, P1, P1, PG] + ([Pq] if self.has_medium else [])
        self.V = V = fem.functionspace(mesh, basix.ufl.mixed_element(elements))
        self.w = fem.Function(V, name="state")
        self.w_n = fem.Function(V)
        self.w_nm1 = fem.Function(V)
        self.c = [fem.Constant(mesh, 0.0) for _ in range(3)]
        self.eps_over_g = fem.Constant(mesh, problem.eps / law.g)
        self.pressure = fem.Constant(mesh, 0.0)
        ft = body.facet_tags
        self.ds = ufl.Measure("ds", domain=mesh, subdomain_data=ft)
        self.dx = ufl.Measure(
            "dx",
            domain=mesh,
            subdomain_data=getattr(body, "cell_tags", None) if self.has_medium else None,
            metadata={"quadrature_degree": options.quadrature_degree},
        )
        #: the growing body's cells (every cell without a medium)
        self.dx_body = self.dx(regions["body"]) if self.has_medium else self.dx
        self.dx_medium = self.dx(regions["medium"]) if self.has_medium else None
        return self.ds(body.boundaries["surface"])

    def _lumped_weight(self) -> Any:
        """The weight of the lumped terms: the cell mean of ``r`` (axisymmetric), else 1.

        The vertex rule samples the weight at the nodes, where ``r`` vanishes on the
        axis; its value at the cell's centre (exact for straight cells) keeps every
        node's lumped mass positive.
        """
        if self.kin.dimension != "axisymmetric":
            return 1.0
        D0 = fem.functionspace(self.body.mesh, ("Discontinuous Lagrange", 0))
        r_cell = fem.Function(D0, name="r_cell")
        r_cell.interpolate(lambda X: X[0])
        return r_cell

    def _bookkeeping(self, problem: FemProblem, law: Any, kin: Kinematics) -> None:
        """The differential dofs (error control), the averages' forms and the statistics."""
        V, nf = self.V, len(forms.FIELDS)
        # differential dofs (error control) and the owned range of the local array
        n_owned = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
        diff = [np.asarray(V.sub(forms.field_index("G")).collapse()[1]).ravel()]
        if problem.transient:
            diff.append(np.asarray(V.sub(forms.field_index("s")).collapse()[1]).ravel())
        idx = np.sort(np.concatenate(diff))
        self.diff_dofs = idx[idx < n_owned]
        self.n_diff = self.comm.allreduce(self.diff_dofs.size, op=MPI.SUM)
        self.dofs = V.dofmap.index_map.size_global * V.dofmap.index_map_bs
        # volume averages (eq:spatialaverage): integrals weighted by the reference volume
        u, q, s_, m, Gf = ufl.split(self.w)[:nf]
        cst = forms.constitutive(law, kin, u, q, s_, Gf)
        self.cst = cst
        wt = kin.weight
        dxb = self.dx_body
        self._forms = {
            "V": fem.form(1.0 * wt * dxb),
            "J": fem.form(cst.J * wt * dxb),
            "Js": fem.form(cst.Js * wt * dxb),
            "Jg": fem.form(cst.Jg * wt * dxb),
            "JgGamma": fem.form(cst.Jg * cst.gamma * wt * dxb),
        }
        self.V0 = self._integral("V")
        self.stats = dict(
            dofs=self.dofs,
            element_pair=self.element_pair,
            ranks=self.comm.size,
            steps=0,
            rejected=0,
            newton_failures=0,
            newton_iterations=0,
            solves=0,
            stability_checks=0,
            pressure_iterations=0,
            wall_time=0.0,
        )

    # ------------------------------------------------------------------ linear solver
    def _linear_options(self, V) -> dict:
        """The Newton solvers' PETSc options; sets :attr:`linear` (``"direct"`` or
        ``"iterative"``, :func:`swellgrow.fem.linear.linear_method`)."""
        size = V.dofmap.index_map.size_global * V.dofmap.index_map_bs
        self.linear = linear.linear_method(self.options.linear, size, self.contact)
        base = dict(PETSC_DEFAULTS, **self.contact_petsc)
        return linear.linear_options(self.linear, base, dict(self.options.petsc_options))

    def _iterative_problems(self) -> tuple:
        """The Newton problems whose fieldsplit is to be set up (none for ``"direct"``)."""
        self.stats["linear"] = self.linear
        if self.linear != "iterative":
            return ()
        self.stats["krylov_iterations"] = 0
        return (self.step_problem, self.static_problem)

    # ------------------------------------------------------------------ contact
    def _contact_method(self, walls: Sequence[tuple[Any, Any]]) -> Any:
        """Set :attr:`contact` and :attr:`multipliers`; return the walls' penalty (a
        float, ``None`` for ``"vi"``, the multipliers' ``fem.Constant`` for ``"augmented"``).

        ``"vi"``: exact bounds (:mod:`swellgrow.fem.wall_bounds`), no penalty (``None``);
        ``"penalty"`` and ``"augmented"``: ``FemOptions.wall_penalty``, by default ``1e3``
        over the smallest cell size (:func:`swellgrow.fem.contact.default_wall_penalty`);
        ``"augmented"`` also creates the multipliers (:mod:`swellgrow.fem.augmented`).
        """
        o = self.options
        self.contact = contact_method(
            o.wall_contact,
            walls,
            self.problem.wall_rounding,
            self.body.mesh.geometry.dim,
            penalty=o.wall_penalty,
            smoothing=o.wall_smoothing,
        )
        #: PETSc options the contact method needs (merged under the user's)
        self.contact_petsc = VI_PETSC_OPTIONS if self.contact == "vi" else {}
        #: the augmented Lagrangian's multipliers (``None`` for the other methods)
        self.multipliers = None
        if self.contact == "vi" or not walls:
            return o.wall_penalty
        penalty = default_wall_penalty(self.body) if o.wall_penalty is None else o.wall_penalty
        if self.contact == "augmented":
            self.multipliers = WallMultipliers(
                self.body.mesh,
                self.body,
                walls,
                self.problem.wall_rounding,
                penalty,
                o.wall_tolerance,
            )
            return self.multipliers.k  # grown by Uzawa where it does not contract
        return penalty

    def _uzawa(self, nl) -> bool:
        """Uzawa's iteration on the converged state of ``nl`` (augmented Lagrangian,
        :meth:`swellgrow.fem.augmented.WallMultipliers.iterate`)."""
        u = self.w.sub(forms.field_index("u"))
        return self.multipliers.iterate(u.collapse, lambda: self._newton_once(nl), self.stats)

    def contact_snapshot(self) -> Any:
        """The augmented Lagrangian's multipliers and penalty (``None`` without), for
        :meth:`restore_contact`: a step that fails or is rejected undoes its updates."""
        return None if self.multipliers is None else self.multipliers.snapshot()

    def restore_contact(self, saved: Any, penalty: bool = False) -> None:
        """Put back a :meth:`contact_snapshot` (nothing for ``None``; the penalty too if
        ``penalty``: :meth:`swellgrow.fem.augmented.WallMultipliers.restore`)."""
        if saved is not None:
            self.multipliers.restore(saved, penalty=penalty)

    def _attach_bounds(self, walls: Sequence[tuple[Any, Any]]) -> WallBounds | None:
        """The walls' bounds on both Newton solvers (``None`` for the penalty)."""
        if self.contact != "vi":
            return None
        bounds = WallBounds(self.V, self.body, walls, self.bcs)
        for nl in (self.step_problem, self.static_problem):
            bounds.attach(nl.solver, nl.x)
        return bounds

    def active_contact_dofs(self) -> np.ndarray:
        """Local dofs of the current state held on a wall (empty for the penalty)."""
        if self.bounds is None:
            return np.zeros(0, dtype=np.int64)
        return self.bounds.active(self.w.x.array)

    # ------------------------------------------------------------------ helpers
    def medium_residual(self, tests) -> Any:
        """The medium's residual form with test function ``tests`` (``None`` without one)."""
        if not self.has_medium:
            return None
        return forms.medium_residual(
            self.problem.medium,
            self.kin,
            self.w,
            tests,
            stretch=self.free_stretch,
            k=self.law.k,
            dx=self.dx_medium,
        )

    def _region_dofs(self) -> tuple[np.ndarray, np.ndarray]:
        """Local dofs of the mixed space touching only medium cells, and only body cells.

        Assembled (each dof's basis integrated over the body's and over the medium's
        cells), so that a dof on a process boundary is classified by every cell around
        it, whichever rank holds them.
        """
        mesh, V = self.body.mesh, self.V
        D0 = fem.functionspace(mesh, ("Discontinuous Lagrange", 0))
        chi = fem.Function(D0)
        body_cells = self.body.cell_tags.find(self.body.regions["body"])
        chi.x.array[D0.dofmap.list[body_cells, 0]] = 1.0
        chi.x.scatter_forward()
        # the diagonal of a mass matrix, not the integral of each basis function: the
        # discontinuous P1 basis of Q2-P1disc has functions of zero mean
        v, w = ufl.split(ufl.TestFunction(V)), ufl.split(ufl.TrialFunction(V))
        probe = sum(v[i] * w[i] for i in (1, 2, 3, 5)) + sum(
            v[4][j] * w[4][j] for j in range(len(self.kin.components))
        )
        dx = ufl.Measure("dx", domain=mesh, metadata={"quadrature_degree": 2})
        touch = []
        for weight in (chi, 1.0 - chi):
            A = dolfinx.fem.petsc.assemble_matrix(fem.form(weight * probe * dx))
            A.assemble()
            diagonal = fem.Function(V)
            A.getDiagonal(diagonal.x.petsc_vec)
            diagonal.x.scatter_forward()
            A.destroy()
            touch.append(diagonal.x.array > 0.0)
        in_body, in_medium = touch
        return np.flatnonzero(in_medium & ~in_body), np.flatnonzero(in_body & ~in_medium)

    def _medium_conditions(self) -> list:
        """Fix the body's fields off the body, and the medium's ``p`` off the medium.

        The body's equations are integrated over its own cells only, so a node of the
        medium alone has none: its ``q``, ``s``, ``m`` and ``F^g`` are held at the
        free-swollen values (what the output fields then show: no swelling or growth
        there); likewise the medium's ``p`` at a node of the body alone.  Interface nodes
        keep both sets of unknowns, so the pressure may jump across the interface.
        """
        medium_only, body_only = self._region_dofs()
        V, law, sub = self.V, self.law, forms.field_index
        mu = self.problem.mu_surface if self.problem.mu_surface is not None else 0.0
        held = [
            (V.sub(sub(name)), value, medium_only)
            for name, value in (("q", 0.0), ("s", -math.log(self.free_phi)), ("m", mu / law.g))
        ]
        held.append((V.sub(sub(forms.MEDIUM_FIELD)), 0.0, body_only))
        for j, value in enumerate(self.kin.identity_components()):
            held.append((V.sub(sub("G")).sub(j), value, medium_only))
        bcs = []
        for sub, value, candidates in held:
            dofs = np.intersect1d(np.asarray(sub.collapse()[1]).ravel(), candidates)
            bcs.append(
                fem.dirichletbc(dolfinx.default_scalar_type(value), dofs.astype(np.int32), sub)
            )
        return bcs

    def _integral(self, key: str) -> float:
        return self.comm.allreduce(fem.assemble_scalar(self._forms[key]), op=MPI.SUM)

    def _boundary_conditions(self) -> list:
        V, body, mesh = self.V, self.body, self.body.mesh
        fdim = mesh.topology.dim - 1
        ft = body.facet_tags
        bcs = []
        if self.problem.mu_surface is not None:
            m_surf = self.problem.mu_surface / self.law.g
            facets = ft.find(body.boundaries["surface"])
            Vm = V.sub(forms.field_index("m"))
            dofs = fem.locate_dofs_topological(Vm, fdim, facets)
            bcs.append(fem.dirichletbc(dolfinx.default_scalar_type(m_surf), dofs, Vm))
        gdim = mesh.geometry.dim
        constrained: set[int] = set()
        normal_component = {
            "axis": 0,
            "symmetry_x": 0,
            "symmetry_y": 1,
            "symmetry_z": 2,
            "bottom": gdim - 1,
            "left": 0,
            "right": 0,
            "front": 1,
            "back": 1,
        }
        for name, tag in body.boundaries.items():
            comp = normal_component.get(name)
            if comp is None or comp >= gdim or tag == body.boundaries["surface"]:
                continue
            Vc = V.sub(forms.field_index("u")).sub(comp)
            facets = ft.find(tag)
            dofs = fem.locate_dofs_topological(Vc, fdim, facets)
            # a roller holds its plane where the free-swollen body puts it, so that the
            # free-swollen state is stress-free (a plane through the origin stays put)
            plane = self._plane(name, comp, facets)
            shift = (self.free_stretch - 1.0) * plane
            bcs.append(fem.dirichletbc(dolfinx.default_scalar_type(shift), dofs, Vc))
            constrained.add(comp)
        # a rigid translation no boundary condition fixes (the axial one of an
        # axisymmetric half-disc) leaves the tangent singular: pin it at one node
        for comp in sorted(set(range(gdim)) - constrained):
            self._pin(bcs, comp)
        if self.has_medium:
            bcs.extend(self._medium_conditions())
        return bcs

    def _plane(self, name: str, comp: int, facets: np.ndarray) -> float:
        """The coordinate ``X_comp`` of the plane a roller boundary lies in (dry reference).

        Raises
        ------
        ParameterError
            When the boundary's facets do not lie in one plane ``X_comp = const``.
        """
        mesh = self.body.mesh
        fdim = mesh.topology.dim - 1
        mesh.topology.create_connectivity(fdim, 0)
        if facets.size:
            mid = dolfinx.mesh.compute_midpoints(mesh, fdim, facets)[:, comp]
            lo, hi = float(mid.min()), float(mid.max())
        else:
            lo, hi = math.inf, -math.inf
        lo = self.comm.allreduce(lo, op=MPI.MIN)
        hi = self.comm.allreduce(hi, op=MPI.MAX)
        if not math.isfinite(lo):
            return 0.0
        x = mesh.geometry.x[:, comp]
        scale = self.comm.allreduce(float(np.abs(x).max()) if x.size else 0.0, op=MPI.MAX)
        if hi - lo > 1e-9 * max(scale, 1.0):
            axis = "xyz"[comp]
            raise ParameterError(
                f"boundary {name!r} holds u_{axis} and must lie in a plane {axis} = const; "
                f"its facets span {axis} = {lo:.6g} to {hi:.6g}"
            )
        return 0.5 * (lo + hi)

    def _pin(self, bcs: list, comp: int) -> None:
        """Fix displacement component ``comp`` at the node nearest the body's centroid."""
        mesh, V = self.body.mesh, self.V
        x = mesh.geometry.x[:, : mesh.geometry.dim]
        n_local = mesh.geometry.index_map().size_local
        centre = self.comm.allreduce(x[:n_local].sum(axis=0), op=MPI.SUM)
        centre = centre / self.comm.allreduce(n_local, op=MPI.SUM)
        d = np.linalg.norm(x[:n_local] - centre, axis=1) if n_local else np.array([np.inf])
        best = self.comm.allreduce((float(d.min()), self.comm.rank), op=MPI.MINLOC)
        point = self.comm.bcast(
            x[int(np.argmin(d))] if self.comm.rank == best[1] else None, root=best[1]
        )
        Vc = V.sub(forms.field_index("u")).sub(comp)
        Vcc, _ = Vc.collapse()
        dofs = fem.locate_dofs_geometrical(
            (Vc, Vcc), lambda X: np.linalg.norm(X[: len(point)].T - point, axis=1) < 1e-12
        )
        zero = fem.Function(Vcc)
        bcs.append(fem.dirichletbc(zero, dofs, Vc))

    def destroy(self) -> None:
        """Destroy the solver's PETSc objects now: its SNES, matrices and factorisations.

        Collective: under MPI every rank calls it at the same point of the program, as
        :func:`swellgrow.fem.solve.solve_fem` does after its run.  Left to Python's
        collector, which runs at different times on different ranks, the destruction of
        a parallel MUMPS factorisation (itself collective) can meet another collective
        operation on the other rank and hang.  The solver cannot solve afterwards; its
        functions (``w``) keep their values.  Calling it twice does nothing more.
        """
        for setup in self.linear_setup:
            setup.destroy()
        self.linear_setup = []
        if self.bounds is not None:
            self.bounds.destroy()
        for nl in (self.step_problem, self.static_problem):
            for obj in (nl.solver, nl.A, nl.P_mat, nl.b, nl.x):
                if obj is not None:
                    obj.destroy()

    def averages(self) -> dict[str, float]:
        """Volume averages of the current state (reference-volume weighted)."""
        jbar = self._integral("J") / self.V0
        jg = self._integral("Jg")
        return dict(
            J_bar=jbar,
            Js_mean=self._integral("Js") / self.V0,
            Jg_mean=jg / self.V0,
            growth_rate_mean=self._integral("JgGamma") / jg,
        )

    def _converged(self, snes, it: int, norms) -> int:
        """SNES convergence test: the residual tests, or an update far below the error weight.

        The residual of a nearly incompressible body (K/G up to 1e6) stagnates at a
        round-off floor that depends on the mesh and the state, so an absolute residual
        tolerance alone either stops too early or never.  Newton has converged also when
        its last correction is below ``1e-2`` of the step's error weight
        ``atol + rtol |x|`` (RMS over all unknowns): the error left is then of the order
        of that correction squared.
        """
        _, _, fnorm = norms
        rtol, atol, _, max_it = snes.getTolerances()
        if not math.isfinite(fnorm):
            return -4  # DIVERGED_FNORM_NAN
        if it == 0:
            self._f0 = fnorm
            if self.bounds is not None:
                self._x_prev = snes.getSolution().getArray(readonly=True).copy()
            return 2 if fnorm <= atol else 0
        if fnorm <= atol:
            return 2  # CONVERGED_FNORM_ABS
        if fnorm <= rtol * self._f0:
            return 3  # CONVERGED_FNORM_RELATIVE
        x = snes.getSolution().getArray(readonly=True)
        if self.bounds is None:
            dx = snes.getSolutionUpdate().getArray(readonly=True)
        else:  # the projected step of the active-set method: the change of the iterate
            dx = x - self._x_prev
            self._x_prev = x.copy()
        o = self.options
        local = float(np.sum((dx / (o.atol + o.rtol * np.abs(x))) ** 2))
        total = self.comm.allreduce(local, op=MPI.SUM)
        if math.sqrt(total / max(self.dofs, 1)) < 1e-2:
            return 4  # CONVERGED_SNORM_RELATIVE
        return -5 if it >= max_it else 0  # DIVERGED_MAX_IT

    def _newton(self, nl) -> bool:
        """One Newton solve of ``nl`` (and, augmented, Uzawa's iteration around it)."""
        ok = self._newton_once(nl)
        if ok and self.multipliers is not None:
            ok = self._uzawa(nl)
        return ok

    def _newton_once(self, nl) -> bool:
        self.stats["solves"] += 1
        if self.bounds is not None:  # a predictor or a guess across a wall: onto it
            self.bounds.project(self.w.x.array)
        try:
            nl.solve()
        except RuntimeError:  # pragma: no cover - PETSc errors surface as converged < 0
            return False
        snes = nl.solver
        self.stats["newton_iterations"] += snes.getIterationNumber()
        ok = snes.getConvergedReason() > 0
        if ok:
            ok = bool(self.comm.allreduce(np.all(np.isfinite(self.w.x.array)), op=MPI.LAND))
        return ok

    def _solve_loaded(self, nl, t: float) -> bool:
        """Newton at time ``t`` with the loading's pressure, iterated when it follows ``J``."""
        loading = self.loading
        if loading.shell is None:
            self.pressure.value = float(np.real(loading.pressure(t, 1.0)))
            return self._newton(nl)
        # a shell's pressure depends on the body volume: secant iteration on P
        start = self.w.x.array.copy()
        p0 = float(self.pressure.value)
        self.pressure.value = p0
        if not self._newton(nl):
            return False
        r0 = float(np.real(loading.pressure(t, self.averages()["J_bar"]))) - p0
        p1 = p0 + r0
        for _ in range(40):
            self.stats["pressure_iterations"] += 1
            if abs(r0) <= 1e-10 * (1.0 + abs(p0)):
                return True
            self.pressure.value = p1
            if not self._newton(nl):
                self.w.x.array[:] = start
                return False
            r1 = float(np.real(loading.pressure(t, self.averages()["J_bar"]))) - p1
            if r1 == r0:
                return abs(r1) <= 1e-10 * (1.0 + abs(p1))
            p0, p1, r0 = p1, p1 - r1 * (p1 - p0) / (r1 - r0), r1
        return False

    # ------------------------------------------------------------------ initial state
    def uniform_guess(self) -> None:
        """The uniform free-swelling state with ``F^g = I`` (exact without consumption/load)."""
        law, kin = self.law, self.kin
        phi, q, stretch = self.free_phi, self.free_q, self.free_stretch
        w = self.w
        Vu, _ = self.V.sub(forms.field_index("u")).collapse()
        u = fem.Function(Vu)
        u.interpolate(lambda X: (stretch - 1.0) * X[: kin.gdim])
        w.sub(forms.field_index("u")).interpolate(u)
        mu0 = self.problem.mu_surface if self.problem.mu_surface is not None else 0.0
        values = [("q", q), ("s", -math.log(phi)), ("m", mu0 / law.g)]
        if self.has_medium:
            # the medium is stress-free in the free-swollen state
            values.append((forms.MEDIUM_FIELD, 0.0))
        for name, value in values:
            i = forms.field_index(name)
            Vi, _ = self.V.sub(i).collapse()
            f = fem.Function(Vi)
            # interpolated, not set dof by dof: the dofs of the discontinuous P1 of
            # Q2-P1disc are not point values
            f.interpolate(lambda X, value=value: np.full(X.shape[1], value))
            w.sub(i).interpolate(f)
        VG, _ = self.V.sub(forms.field_index("G")).collapse()
        g = fem.Function(VG)
        eye = np.array(kin.identity_components())
        g.interpolate(lambda X: np.tile(eye[:, None], (1, X.shape[1])))
        w.sub(forms.field_index("G")).interpolate(g)
        w.x.scatter_forward()

    def initial_state(self) -> None:
        """Consistent state at ``t = 0`` by continuation in the consumption and the load."""
        self.uniform_guess()
        self.G_fixed.x.array[:] = self.w.x.array
        if self.problem.transient:
            Vm, dofs = self.V.sub(forms.field_index("m")).collapse()
            self.G_fixed.x.array[dofs] = self.problem.mu_initial / self.law.g
        loading = self.loading
        shell = loading.shell is not None
        p_target = 0.0 if shell else float(np.real(loading.pressure(0.0, 1.0)))
        eps_target = self.problem.eps / self.law.g
        done, step = 0.0, 1.0
        good, good_contact = self.w.x.array.copy(), self.contact_snapshot()
        while done < 1.0:
            theta = min(1.0, done + step)
            self.eps_over_g.value = theta * eps_target
            self.pressure.value = theta * p_target
            if self._newton(self.static_problem):
                done, good = theta, self.w.x.array.copy()
                good_contact = self.contact_snapshot()
                step *= 2.0
            else:
                self.w.x.array[:] = good
                self.restore_contact(good_contact)
                step *= 0.25
                if step < 1e-6:
                    raise ConvergenceError(
                        f"fem: no consistent initial state (continuation stopped at "
                        f"{done:.3g} of the consumption and load)",
                        time=0.0,
                    )
        self.eps_over_g.value = eps_target
        # solved again only where a branch switch settles: its factor is not kept
        linear.release_factorization(self.static_problem)
