"""The stability check of a finite-element equilibrium against closed forms and limits.

* the free-swollen stress-free sphere is stable: its lowest squared frequency (the
  ``l = 2`` spheroidal mode) converges under refinement, drained (conforming: from
  above) below undrained, and the tangent has exactly as many negative eigenvalues as
  constraint unknowns;
* Biot's limit: a disc swollen stress free and then compressed equibiaxially by growth
  (a homogeneous state the mesh represents exactly) turns unstable, undrained, where an
  incompressible neo-Hookean half-space does (Biot's equation solved numerically), with
  both roller variants; the conforming drained check meets it within 1.5 % on level 1
  and converges from the late side (slow: levels 1-3, and Q2-Q1's early flip);
* a sphere with a tangentially grown outer layer, milder than Biot's, stays stable;
* the chi 0.55, tau_g/tau_d = 100 sphere of examples/fem_sphere_axisymmetric.toml runs to
  t = 2.4 with no flip and follows the spherical model (slow: the full check along the
  run, the 3D octant, and level 2's known Newton failure);
* the plane-strain circle in a matrix stays stable to t = 4 (slow: G_c/G = 1, 10, 100 on
  levels 1-3).
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from dolfinx import fem
from scipy.special import expit

import swellgrow.fem.solve as fem_solve
from swellgrow.errors import ParameterError
from swellgrow.fem.meshes import build_mesh
from swellgrow.fem.solve import FemOptions, FemProblem, FemSolver, Wall
from swellgrow.fem.stability import (
    biot_equibiaxial_stretch,
    stability_check,
    surface_stretches,
)
from swellgrow.models.fem import fem_parameters
from swellgrow.models.loading import ConstantPressure
from swellgrow.physics.law import free_swelling_logit
from swellgrow.physics.ops import DIAGONAL
from swellgrow.scenario.load import parse_scenario

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "fem_sphere_axisymmetric.toml"


@pytest.fixture(scope="module")
def law_eps():
    """The law and ``eps`` of the example (chi = 0.55, eta = 0.9, K/G = 1e6)."""
    law, eps, _ = fem_parameters(parse_scenario(tomllib.loads(EXAMPLE.read_text())))
    return law, eps


def free_swollen(law, body) -> FemSolver:
    sol = FemSolver(FemProblem(law, 0.0), body, ConstantPressure(0.0), FemOptions())
    sol.initial_state()
    return sol


def free_stretch(law) -> float:
    """The free-swelling stretch ``(Je/phi)^(1/3)`` (eq:exact_uniform at F^g = I)."""
    phi = float(expit(free_swelling_logit(law)))
    q = float(law.mixing.mu(DIAGONAL, np.array(phi), law.chi)) / (law.g * phi)
    return (math.exp(q / law.k) / phi) ** (1.0 / 3.0)


def set_growth(sol: FemSolver, values) -> None:
    """``F^g`` components from ``values(X) -> (5, n)``, as the static problem's growth."""
    VG, dofs = sol.V.sub(4).collapse()
    g = fem.Function(VG)
    g.interpolate(values)
    sol.G_fixed.x.array[dofs] = g.x.array
    sol.w.x.array[dofs] = g.x.array


def continue_to(sol: FemSolver, growth, start: float, stop: float, steps: int) -> None:
    """Static equilibria along ``growth(p)`` from ``p = start`` to ``stop``."""
    for p in np.linspace(start, stop, steps + 1)[1:]:
        set_growth(sol, growth(p))
        assert sol._newton(sol.static_problem), f"no equilibrium at {p}"


# ---------------------------------------------------------------- free swelling
def test_free_swollen_sphere_is_stable_with_a_converging_margin(law_eps):
    law, _ = law_eps
    lowest = []
    for ref in (0, 1, 2):
        sol = free_swollen(law, build_mesh("sphere", "axisymmetric", ref))
        drained = stability_check(sol, n=3, response="drained")
        undrained = stability_check(sol, n=3, response="undrained")
        for rep in (drained, undrained):
            assert rep.stable and rep.n_negative == 0
            # a stable saddle point: one negative eigenvalue per constraint unknown
            assert rep.inertia[0] == rep.n_constraint_negative
            assert rep.inertia[1] == 0
            assert rep.asymmetry < 1e-12
            assert rep.mode_l == 2  # the fundamental spheroidal mode of a free ball
            assert not rep.mesh_limited and rep.surface_cells == 16 * 2**ref // 2
        lowest.append((drained.eigenvalues[0], undrained.eigenvalues[0]))
    drained, undrained = np.array(lowest).T
    # the drained check is conforming (Rayleigh-Ritz on refined meshes): from above,
    # monotonically; the drained energy is the undrained one minimised over the
    # swelling, which the resolved meshes show (level 0 is 5e-4 stiff)
    assert np.all(np.diff(drained) < 0)
    assert drained[1:].max() < undrained[1:].min()
    for values in (drained, undrained):
        d1, d2 = abs(values[1] - values[0]), abs(values[2] - values[1])
        assert values[2] > 1.0
        assert d2 < 0.5 * d1 and d2 < 1e-3 * values[2]


def test_bad_arguments_are_refused(law_eps):
    law, _ = law_eps
    sol = free_swollen(law, build_mesh("sphere", "axisymmetric", 0))
    with pytest.raises(ParameterError, match="response"):
        stability_check(sol, response="wet")
    with pytest.raises(ParameterError, match="positive integer"):
        stability_check(sol, n=0)


def test_a_failing_eigen_solve_destroys_what_the_check_made(law_eps, monkeypatch):
    """The check's PETSc matrices are destroyed even when the eigen solve raises (they
    were left to Python's collector, whose timing differs between ranks)."""
    import dolfinx.fem.petsc

    import swellgrow.fem.stability as st

    law, _ = law_eps
    sol = free_swollen(law, build_mesh("sphere", "axisymmetric", 0))
    made, real = [], dolfinx.fem.petsc.assemble_matrix

    def recording(*args, **kwargs):
        made.append(real(*args, **kwargs))
        return made[-1]

    def failing(*args, **kwargs):
        assert all(A.handle != 0 for A in made)  # alive while the check runs
        raise RuntimeError("no eigenvalues")

    monkeypatch.setattr(dolfinx.fem.petsc, "assemble_matrix", recording)
    monkeypatch.setattr(st, "_smallest", failing)
    with pytest.raises(RuntimeError, match="no eigenvalues"):
        stability_check(sol)
    # (assemble_matrix may call itself through the patched name: the same matrix twice)
    assert len({id(A) for A in made}) == 2 and all(A.handle == 0 for A in made)
    sol.destroy()


def test_an_eigen_solve_that_finds_nothing_destroys_its_solver(law_eps, monkeypatch):
    """SLEPc converging no eigenvalue raises a ConvergenceError, and the solver (which
    holds the shift-and-invert factorisation) and the check's matrices are destroyed."""
    import dolfinx.fem.petsc
    from slepc4py import SLEPc

    from swellgrow.errors import ConvergenceError

    law, _ = law_eps
    sol = free_swollen(law, build_mesh("sphere", "axisymmetric", 0))
    made, real = [], dolfinx.fem.petsc.assemble_matrix
    solvers = []

    def recording(*args, **kwargs):
        made.append(real(*args, **kwargs))
        return made[-1]

    class NoneConverged(SLEPc.EPS):
        def create(self, comm=None):
            solvers.append(self)
            return super().create(comm)

        def getConverged(self):
            return 0

    monkeypatch.setattr(dolfinx.fem.petsc, "assemble_matrix", recording)
    monkeypatch.setattr(SLEPc, "EPS", NoneConverged)
    with pytest.raises(ConvergenceError, match="found no eigenvalue"):
        stability_check(sol)
    assert len(solvers) == 1 and solvers[0].handle == 0
    assert made and all(A.handle == 0 for A in made)
    sol.destroy()


def _tangent_matrix(sol: FemSolver):
    from dolfinx.fem.petsc import assemble_matrix

    from swellgrow.fem.stability import _tangent_form

    K = assemble_matrix(fem.form(_tangent_form(sol, "drained")))
    K.assemble()
    return K


def test_the_tangent_includes_the_walls_penalty_stiffness(law_eps):
    # the free-swollen sphere (stretch lam) between plates z = +-0.9 lam: in contact on
    # the caps Z > 0.9 of the dry unit sphere.  The walls add the Hessian of the penalty
    # energy, k (n . du)(n . v) on the contact set: symmetric, positive semi-definite,
    # and on the axial translation e_z it is k times the weighted contact area (weight r,
    # two caps of area 2 pi (1 - Z0) each): 2 k (1 - Z0)
    law, _ = law_eps
    body = build_mesh("sphere", "axisymmetric", 0)
    lam, z0, k = free_stretch(law), 0.9, 50.0
    states = {}
    for name, wall in (("free", None), ("contact", z0 * lam), ("apart", 1.2 * lam)):
        walls = (
            () if wall is None else (Wall((0.0, wall), (0.0, -1.0)), Wall((0.0, -wall), (0.0, 1.0)))
        )
        sol = FemSolver(
            FemProblem(law, 0.0, walls=walls),
            body,
            ConstantPressure(0.0),
            FemOptions(wall_penalty=k),
        )
        sol.uniform_guess()  # the same state for all three: only the walls differ
        states[name] = (sol, _tangent_matrix(sol))
    sol, K0 = states["free"]
    D = states["contact"][1].copy()
    D.axpy(-1.0, K0)
    apart = states["apart"][1].copy()
    apart.axpy(-1.0, K0)
    assert apart.norm() <= 1e-14 * K0.norm()  # walls out of reach change nothing
    Dt = D.copy()
    Dt.transpose()
    Dt.axpy(-1.0, D)
    assert D.norm() > 0.0 and Dt.norm() <= 1e-12 * D.norm()
    # semi-definite: the quadratic form of random vectors and of the axial translation
    x = D.createVecRight()
    y = D.createVecLeft()
    rng = np.random.default_rng(3)
    for _ in range(5):
        x.array[:] = rng.standard_normal(x.local_size)
        D.mult(x, y)
        assert y.dot(x) >= -1e-12 * D.norm() * x.norm() ** 2
    _, dofs_z = sol.V.sub(0).sub(1).collapse()
    x.set(0.0)
    x.array[np.asarray(dofs_z)] = 1.0
    D.mult(x, y)
    # the contact edge cuts the coarse facets (the law's kink inside them): measured -5.1 %
    # on level 0, +5.2 % on level 1, +2.0 % on level 2 (first order, not monotone)
    np.testing.assert_allclose(y.dot(x), 2.0 * k * (1.0 - z0), rtol=0.08)
    # and a check along a run now includes the contact (it used to refuse walls)
    rep = stability_check(states["contact"][0], count_only=True)
    assert rep.inertia[1] == 0


# ---------------------------------------------------------------- Biot's limit
def test_biot_equation_gives_the_known_thresholds():
    lam = biot_equibiaxial_stretch()
    xi = lam**3
    assert xi**3 + xi**2 + 3 * xi - 1 == pytest.approx(0.0, abs=1e-12)
    # equibiaxial and plane-strain critical stretches of the literature, to 3 digits
    assert lam == pytest.approx(0.666, abs=1e-3)
    assert math.sqrt(xi) == pytest.approx(0.544, abs=1e-3)


def compressed_disc(law, ref: int, variant: str, pair: str | None = None, **options):
    """A disc (axisymmetric slab, 1 wide and 0.5 thick) on a sliding base, and its growth.

    ``variant = "free"``: the side roller where the free-swollen disc puts it (the
    solver's default, radius ``lambda_f``) and in-plane growth ``g``; ``"dry"``: the
    roller held at the dry radius and in-plane growth ``c g``, ``c = 1/lambda_f``.  Both
    make the swollen state stress free at ``g = 1`` and compress it equibiaxially by
    ``1/g`` (relative to the swollen state) for ``g > 1``: the same elastic state on
    current bodies of widths ``lambda_f`` and 1.  Returns the solver at ``g = 1`` and
    ``go(g0, g1)``, the static continuation from ``g0`` to ``g1``.  ``options``: more
    :class:`FemOptions` fields.
    """
    body = build_mesh("slab", "axisymmetric", ref, size=(1.0, 1.0, 0.5), grading=1.0)
    options = FemOptions(element_pair=pair, **options)
    c = 1.0
    if variant == "dry":
        plane = FemSolver._plane
        FemSolver._plane = lambda self, *args: 0.0
        try:
            sol = FemSolver(FemProblem(law, 0.0), body, ConstantPressure(0.0), options)
        finally:
            FemSolver._plane = plane
        c = 1.0 / free_stretch(law)
    else:
        sol = FemSolver(FemProblem(law, 0.0), body, ConstantPressure(0.0), options)
    sol.initial_state()
    sol.uniform_guess()
    if variant == "dry":  # u_r = 0 (side held), u_z = the free stretch
        Vu, _ = sol.V.sub(0).collapse()
        u = fem.Function(Vu)
        u.interpolate(lambda X: np.vstack([0.0 * X[0], (1.0 / c - 1.0) * X[1]]))
        sol.w.sub(0).interpolate(u)

    def growth(g):
        def values(X):
            a = np.full(X.shape[1], c * g)
            return np.vstack([a, 0 * X[0], 0 * X[0], np.ones(X.shape[1]), a])

        return values

    def go(g0: float, g1: float) -> None:
        continue_to(sol, growth, g0, g1, max(1, int(abs(g1 - g0) / 0.05)))

    go(1.0, 1.0)
    return sol, go


@pytest.mark.parametrize(
    "variant, response", [("free", "undrained"), ("free", "drained"), ("dry", "drained")]
)
def test_equibiaxially_compressed_disc_loses_stability_at_biot_threshold(
    law_eps, variant, response
):
    """Stable at 1.5 % less compression than Biot's equibiaxial stretch, unstable at 1.5 %
    more.  The undrained response is incompressible neo-Hookean in ``Fe`` (Biot's own
    question); the drained check (conforming, flipping late) meets it within 1.3 % at
    level 1, converging (the slow test below)."""
    law, _ = law_eps
    sol, go = compressed_disc(law, 1, variant)
    assert sol.element_pair == "Q2-P1disc"  # the default on quadrilaterals
    assert stability_check(sol, n=2, response=response).stable
    biot = biot_equibiaxial_stretch()
    g_stable, g_unstable = 1.0 / (1.015 * biot), 1.0 / (0.985 * biot)
    go(1.0, g_stable)
    stable = stability_check(sol, n=2, response=response)
    go(g_stable, g_unstable)
    unstable = stability_check(sol, n=2, response=response)
    assert stable.stable and stable.eigenvalues[0] > 0
    assert not unstable.stable and unstable.n_negative >= 1
    assert unstable.eigenvalues[0] < 0  # the lowest eigenvalue found is the negative one


def _disc_threshold(law, ref: int, variant: str, response: str, pair=None) -> float:
    """The elastic stretch ``1/g`` at which the compressed disc's check flips (bisection)."""
    sol, go = compressed_disc(law, ref, variant, pair)
    lo, hi = 1.0, 1.0 / (0.9 * biot_equibiaxial_stretch())
    good = (sol.w.x.array.copy(), lo)
    while hi - lo > 2e-4:
        mid = 0.5 * (lo + hi)
        sol.w.x.array[:] = good[0]
        go(good[1], mid)
        if stability_check(sol, count_only=True, response=response).stable:
            lo, good = mid, (sol.w.x.array.copy(), mid)
        else:
            hi = mid
    return 2.0 / (lo + hi)


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["free", "dry"])
def test_drained_disc_threshold_converges_from_the_late_side(law_eps, variant):
    """Levels 1-3 (measured: free 0.6595, 0.6617, 0.6621; dry 0.6573, 0.6617, 0.6620)."""
    law, _ = law_eps
    biot = biot_equibiaxial_stretch()
    flips = np.array([_disc_threshold(law, ref, variant, "drained") for ref in (1, 2, 3)])
    print(variant, flips)
    assert np.all(flips < biot)  # conforming: never before the continuum
    assert np.all(np.diff(flips) > 0)  # monotonically towards it
    assert abs(flips[0] / biot - 1) < 0.015 and np.all(abs(flips[1:] / biot - 1) < 0.01)


@pytest.mark.slow
def test_undrained_disc_threshold_is_biot_on_every_level(law_eps):
    """Q2-P1disc, the free-swollen roller (measured 0.6651 on levels 1-3); the Taylor-Hood
    pair flips before Biot's, in grid-scale modes (measured 0.742, docs/fem.md)."""
    law, _ = law_eps
    biot = biot_equibiaxial_stretch()
    for ref in (1, 2, 3):
        assert _disc_threshold(law, ref, "free", "undrained") == pytest.approx(biot, rel=3e-3)
    assert _disc_threshold(law, 1, "free", "undrained", "Q2-Q1") > 1.1 * biot


# ---------------------------------------------------------------- a grown layer
def test_tangentially_grown_layer_stays_stable_while_milder_than_biot(law_eps):
    """``F^g = e_R e_R + lam (I - e_R e_R)`` in ``R > 0.9`` of the dry unit sphere.

    The layer's hoop stretch falls from 1 to 0.80 at ``lam = 1.35``, short of Biot's
    0.666 for a layer as stiff as its substrate: the continuum is stable.  The mixed
    drained check of the Taylor-Hood pair flipped here in the graded mesh's shortest
    surface wave before ``lam = 1.4``; the conforming drained check and the Q2-P1disc
    undrained one must not.  (Newton finds no equilibrium on this mesh past
    ``lam = 1.36``, with both checks still stable: docs/fem.md, known limits.)"""
    law, _ = law_eps
    sol = free_swollen(law, build_mesh("sphere", "axisymmetric", 1))

    def growth(lam):
        def f(X):
            R = np.maximum(np.hypot(X[0], X[1]), 1e-14)
            nr, nz = X[0] / R, X[1] / R
            g = np.where(R > 0.9, lam, 1.0)
            off = (1 - g) * nr * nz
            return np.vstack([g + (1 - g) * nr * nr, off, off, g + (1 - g) * nz * nz, g])

        return f

    hoop = [surface_stretches(sol)["hoop"]]
    for lam0, lam1 in ((1.0, 1.25), (1.25, 1.3), (1.3, 1.35)):
        continue_to(sol, growth, lam0, lam1, 5)
        for response in ("drained", "undrained"):
            rep = stability_check(sol, n=1, response=response)
            assert rep.stable and rep.eigenvalues[0] > 0
        hoop.append(surface_stretches(sol)["hoop"])
    assert np.all(np.diff(hoop) < 0)  # the layer is compressed in the surface
    assert biot_equibiaxial_stretch() < hoop[-1] < 0.81


# ---------------------------------------------------------------- the example run
def _run_with_checks(law, eps, ref, t_end, outputs):
    """``solve_fem`` of the example with :func:`stability_check` at each output."""
    made: list[FemSolver] = []

    class Recording(FemSolver):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            made.append(self)

    found = {}

    def on_output(out):
        if out.t > 0:
            sol = made[-1]
            found[round(out.t, 6)] = (stability_check(sol, n=2), surface_stretches(sol))

    saved = fem_solve.FemSolver
    fem_solve.FemSolver = Recording  # the hook solve_fem lacks (see the module's report)
    try:
        fem_solve.solve_fem(
            FemProblem(law, eps),
            build_mesh("sphere", "axisymmetric", ref),
            ConstantPressure(0.0),
            t_end=t_end,
            output_times=outputs,
            on_output=on_output,
            # the checks are this test's own, at the outputs: the run's per-step check
            # would stop it at the first flip
            options=FemOptions(check_stability=False),
        )
    finally:
        fem_solve.FemSolver = saved
    return found


def test_example_sphere_is_stable_at_t1(law_eps):
    law, eps = law_eps
    found = _run_with_checks(law, eps, 1, 1.0, [1.0])
    rep, stretch = found[1.0]
    assert rep.stable and rep.mode_l == 2
    assert stretch["hoop"] > biot_equibiaxial_stretch()


def test_example_runs_to_t_2_4_with_no_flip_and_follows_the_spherical_model():
    """``swellgrow run`` of the example as shipped (level 1, t_end = 2.4): complete, no
    instability event, and J/J0 within 0.5 % of the spherical model at every output (the
    1D onset is at 2.47, in waves far shorter than the mesh's 16 surface cells)."""
    from swellgrow.models.fem import solve_fem_scenario
    from swellgrow.solve import solve

    scn = parse_scenario(tomllib.loads(EXAMPLE.read_text()))
    assert scn.time.t_end == 2.4
    res = solve_fem_scenario(scn)
    assert res.complete and res.events["instability_time"] is None
    assert res.stats["stability_checks"] == res.stats["steps"]
    src = tomllib.loads(EXAMPLE.read_text())
    src["model"] = "spherical"
    src.pop("geometry")
    sph = solve(parse_scenario(src))
    np.testing.assert_allclose(res.t, sph.t)
    assert np.max(np.abs(res.J_over_J0 / sph.J_over_J0 - 1.0)) < 5e-3


@pytest.mark.slow
def test_example_sphere_is_stable_along_the_run(law_eps):
    """The full check (eigenvalues, mode) along the run on level 1: stable to t = 2.4, the
    lowest mode the l = 2 spheroidal one, while the rim is compressed more and more."""
    law, eps = law_eps
    times = [1.0, 1.4, 1.8, 2.0, 2.2, 2.4]
    found = _run_with_checks(law, eps, 1, 2.4, times)
    hoop = [found[t][1]["hoop"] for t in times]
    assert np.all(np.diff(hoop) < 0)  # the rim is compressed more and more
    for t in times:
        rep, _ = found[t]
        assert rep.stable and rep.mode_l == 2 and rep.eigenvalues[0] > 5.0, (t, rep)


@pytest.mark.slow
def test_octant_of_the_example_runs_to_t_2_4_with_no_flip():
    """The 3D octant at level 1 (29,798 unknowns; measured 583 s at load 4)."""
    from swellgrow.models.fem import solve_fem_scenario

    src = tomllib.loads(EXAMPLE.read_text())
    src["geometry"]["dimension"] = "3d"
    src["time"] = {"t_end": 2.4, "output": [0.0, 1.0, 2.0, 2.4]}
    res = solve_fem_scenario(parse_scenario(src))
    assert res.complete and res.events["instability_time"] is None


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="level 2: Newton fails at t = 2.369 in a discrete mode at the poles, with both "
    "frozen-growth tangents stable (docs/fem.md, known limits)",
)
def test_level_2_of_the_example_runs_to_t_2_4():
    from swellgrow.models.fem import solve_fem_scenario

    src = tomllib.loads(EXAMPLE.read_text())
    src["geometry"]["refinement"] = 2
    res = solve_fem_scenario(parse_scenario(src))
    assert res.complete and res.events["instability_time"] is None


def _circle_in_matrix(gc_over_g: float, level: int):
    """The plane-strain circle of examples/fem/inclusion_plane_strain.toml (aspect 1)."""
    from swellgrow.models.fem import solve_fem_scenario

    path = EXAMPLE.parent / "fem" / "inclusion_plane_strain.toml"
    src = tomllib.loads(path.read_text())
    src["geometry"]["options"]["aspect"] = 1.0
    src["geometry"]["refinement"] = level
    src["geometry"]["medium"]["Gc_over_G"] = gc_over_g
    return solve_fem_scenario(parse_scenario(src, base_dir=path.parent))


def test_circle_in_a_matrix_is_stable_to_t_4():
    """The 1D mode analysis of the confined circle says it stays stable; the mixed check
    flipped at t = 3.11 on level 1 (2.88, 2.73 on levels 2, 3)."""
    res = _circle_in_matrix(10.0, 1)
    assert res.complete and res.t[-1] == 4.0 and res.events["instability_time"] is None


@pytest.mark.slow
@pytest.mark.parametrize("level", [1, 2, 3])
@pytest.mark.parametrize("gc_over_g", [1.0, 10.0, 100.0])
def test_circle_in_a_matrix_is_stable_to_t_4_on_every_level(gc_over_g, level):
    res = _circle_in_matrix(gc_over_g, level)
    assert res.complete and res.t[-1] == 4.0 and res.events["instability_time"] is None


MPI_SCRIPT = """
import dolfinx_solver  # noqa: F401
import tomllib
from mpi4py import MPI
from swellgrow.fem.meshes import build_mesh
from swellgrow.fem.solve import FemOptions, FemProblem, FemSolver, Wall
from swellgrow.fem.stability import stability_check
from swellgrow.models.fem import fem_parameters
from swellgrow.models.loading import ConstantPressure
from swellgrow.scenario.load import parse_scenario
law, _, _ = fem_parameters(parse_scenario(tomllib.loads(open({path!r}).read())))
sol = FemSolver(FemProblem(law, 0.0), build_mesh("sphere", "axisymmetric", 1),
                ConstantPressure(0.0), FemOptions())
sol.initial_state()
r = stability_check(sol, n=2)
if MPI.COMM_WORLD.rank == 0:
    print("RESULT", r.stable, repr(float(r.eigenvalues[0])), r.inertia[0], r.mode_l)
"""


def test_parallel_check_equals_serial(law_eps, run_mpi):
    law, _ = law_eps
    serial = stability_check(free_swollen(law, build_mesh("sphere", "axisymmetric", 1)), n=2)
    out = run_mpi(MPI_SCRIPT.format(path=str(EXAMPLE)), nprocs=2)
    line = next(ln for ln in out.splitlines() if ln.startswith("RESULT"))
    _, stable, value, negative, ell = line.split()
    assert stable == "True" and int(ell) == serial.mode_l
    assert int(negative) == serial.inertia[0]
    assert float(value) == pytest.approx(serial.eigenvalues[0], rel=1e-8)


LEAK_SCRIPT = """
import dolfinx_solver  # noqa: F401
import resource
from mpi4py import MPI
from swellgrow.fem.meshes import build_mesh
from swellgrow.fem.solve import FemOptions, FemProblem, FemSolver, Wall
from swellgrow.fem.stability import stability_check
from swellgrow.models.loading import ConstantPressure
from swellgrow.physics.law import Law
sol = FemSolver(FemProblem(Law(chi=0.55, g=4e-5, k=1e6), 0.0), build_mesh("sphere", "3d", 0),
                ConstantPressure(0.0), FemOptions())
sol.initial_state()
stability_check(sol, count_only=True)
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
for _ in range(20):
    stability_check(sol, count_only=True)
grown = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
worst = MPI.COMM_WORLD.allreduce(grown, op=MPI.MAX)
if MPI.COMM_WORLD.rank == 0:
    print("GROWTH_MB", worst)
"""


def test_parallel_checks_free_their_factorisations(run_mpi):
    """20 checks at np = 2 keep the memory flat (a kept MUMPS factor grew it ~10 MB a check)."""
    out = run_mpi(LEAK_SCRIPT, nprocs=2)
    growth = float(next(ln for ln in out.splitlines() if ln.startswith("GROWTH_MB")).split()[1])
    assert growth < 60.0, f"the resident memory grew by {growth:.0f} MB over 20 checks"
