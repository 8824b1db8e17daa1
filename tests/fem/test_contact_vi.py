"""Exact contact of flat axis-aligned walls (SNES VI bounds) against the penalty.

The default suite: the choice of the method, the bounds and their projection on a
level-0 mesh, and the tumor spheroid between plates (level 0, to day 2, a day into
contact): VI holds every surface node on or off the plates (no penetration, whatever
the penalty), its J/J0 is the penalty's k -> infinity limit (Richardson from k and 2k)
up to the two discretisations' difference in where they enforce contact (nodes against
quadrature points), Newton stays quadratic and the per-step stability check runs on
the inactive set.  Slow: that difference shrinks with the mesh, and the box (3D octant
in a rigid cube) goes past the penalty's Newton failure.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from swellgrow.errors import ParameterError
from swellgrow.fem.wall_bounds import CONTACT_METHODS, axis_of, contact_method
from swellgrow.scenario import parse_scenario

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "fem_ellipsoid_wall.toml"

PLATES = [((0.0, -2.0, 0.0), (0.0, 1.0, 0.0)), ((0.0, 2.0, 0.0), (0.0, -1.0, 0.0))]


def test_the_method_is_vi_for_flat_axis_aligned_walls_unless_a_penalty_is_asked_for():
    assert CONTACT_METHODS == ("vi", "penalty", "augmented")
    assert contact_method(None, PLATES, 0.0, 2) == "vi"
    # a given penalty or smoothing asks for the penalty (the wall studies give one)
    assert contact_method(None, PLATES, 0.0, 2, penalty=1e3) == "penalty"
    assert contact_method(None, PLATES, 0.0, 2, smoothing=1e-3) == "penalty"
    assert contact_method("penalty", PLATES, 0.0, 2) == "penalty"
    assert contact_method(None, (), 0.0, 2) == "penalty"  # no walls: nothing to bound
    # rounded or oblique walls cannot be bounds: the penalty, and "vi" is refused
    oblique = [((0.0, 0.0, 0.0), (0.6, 0.8, 0.0))]
    assert contact_method(None, PLATES, 0.5, 2) == "penalty"
    assert contact_method(None, oblique, 0.0, 2) == "penalty"
    out_of_plane = [((0.0, 0.0, 1.0), (0.0, 0.0, -1.0))]
    assert contact_method(None, out_of_plane, 0.0, 2) == "penalty"
    for walls, rho in ((PLATES, 0.5), (oblique, 0.0), (out_of_plane, 0.0)):
        with pytest.raises(ParameterError, match="flat walls normal to a mesh axis"):
            contact_method("vi", walls, rho, 2)
    with pytest.raises(ParameterError, match="no penalty"):
        contact_method("vi", PLATES, 0.0, 2, penalty=1e3)
    with pytest.raises(ParameterError, match="wall_contact must be one of"):
        contact_method("nitsche", PLATES, 0.0, 2)
    assert axis_of((0.0, -1.0, 0.0)) == (1, -1.0)
    assert axis_of((0.6, 0.8, 0.0)) is None


def test_bounds_hold_the_surface_nodes_behind_the_walls_and_nothing_else():
    from petsc4py import PETSc

    from swellgrow.fem.meshes import build_mesh
    from swellgrow.fem.solve import FemOptions, FemProblem, FemSolver, Wall
    from swellgrow.models.fem import fem_parameters
    from swellgrow.models.loading import ConstantPressure

    law, _, _ = fem_parameters(parse_scenario(tomllib.loads(EXAMPLE.read_text())))
    body = build_mesh("sphere", "axisymmetric", 0)
    w = 1.1
    walls = (Wall((0.0, -w), (0.0, 1.0)), Wall((0.0, w), (0.0, -1.0)))
    sol = FemSolver(FemProblem(law, 0.0, walls=walls), body, ConstantPressure(0.0), FemOptions())
    assert sol.contact == "vi" and sol.bounds is not None
    assert sol.wall_arguments["walls"] == ()  # the walls left the residual
    b = sol.bounds
    V = sol.V
    Vz, z_dofs = V.sub(0).sub(1).collapse()
    Z = dict(zip(np.asarray(z_dofs).ravel(), Vz.tabulate_dof_coordinates()[:, 1], strict=True))
    (lo, _), (up, _) = b.wall_dofs
    assert lo.size and lo.size == up.size  # the surface nodes, off the axis's pinned ones
    np.testing.assert_allclose(b.lower[lo], [-w - Z[d] for d in lo])
    np.testing.assert_allclose(b.upper[up], [w - Z[d] for d in up])
    bounded = np.zeros(b.lower.size, bool)
    bounded[lo] = bounded[up] = True
    assert np.all(b.lower[~bounded] == -PETSc.INFINITY)
    assert np.all(b.upper[~bounded] == PETSc.INFINITY)
    # a guess across a wall is projected onto it; the active set is where it sits
    x = np.zeros(b.lower.size)
    x[up] = b.upper[up] + 0.1
    assert b.project(x) == up.size
    assert b.violation(x) <= 0.0
    np.testing.assert_array_equal(b.active(x), np.sort(up[np.abs(b.upper[up]) > 1e-10]))
    # the stability check drops the active set's dofs (a state pressed onto the plates)
    from swellgrow.fem.stability import StabilityChecker

    sol.uniform_guess()
    assert b.project(sol.w.x.array) > 0
    active = sol.active_contact_dofs()
    assert active.size and np.isin(active, np.concatenate([lo, up])).all()
    checker = StabilityChecker(sol)
    kept, inactive = checker.kept_dofs("drained")[0], checker.inactive_dofs("drained")[0]
    assert np.isin(active, kept).all() and not np.isin(active, inactive).any()
    np.testing.assert_array_equal(np.setdiff1d(kept, active), inactive)


def test_bound_contact_refuses_a_bad_tolerance():
    from swellgrow.fem.contact import bound_contact

    with pytest.raises(ParameterError, match="tolerance"):
        bound_contact(None, None, None, [], tolerance=-1.0)


@pytest.fixture(scope="module")
def plates():
    """Tumor case A between plates, level 0, to day 2: VI and the penalty at k, 2k."""
    from swellgrow.figures.contact_study import run_contact

    kw = dict(level=0, t_end_days=2.0, dt_days=0.25)
    return (
        run_contact("plates", "vi", **kw),
        run_contact("plates", "penalty", penalty=1500.0, **kw),
        run_contact("plates", "penalty", penalty=3000.0, **kw),
    )


def test_vi_leaves_no_penetration_where_the_penalty_leaves_P_over_k(plates):
    vi, k1, k2 = plates
    for run in plates:
        assert run.complete, run.message
    touching = vi.contact_area > 0.0
    assert touching[-1] and not touching[1]  # in contact by day 2, free at day 0.25
    # the nodes stop on the plates exactly: no penetration beyond round-off
    assert np.max(vi.penetration) <= 1e-12, vi.penetration
    assert np.max(vi.penetration[touching]) >= -1e-12  # and they do touch
    # the penalty's penetration is about P/k: halved at 2k (measured 3.4e-3, 2.0e-3 R0)
    pen = [k.penetration[-1] for k in (k1, k2)]
    assert pen[1] > 0.0 and 1.3 < pen[0] / pen[1] < 2.5, pen
    # the wall pushes: a positive reaction (measured 9.5 G R0^2 at day 2)
    assert vi.reaction_force[-1] > 0.0 and vi.mean_pressure[-1] > 0.0


def test_vi_is_the_penalty_limit(plates):
    """J/J0 at day 2: VI against the Richardson limit of k = 1500, 3000.

    Measured (level 0): k = 1500 5.093190, k = 3000 5.093259, limit 5.093328; VI
    5.093530.  The limit is first order (k = 750 gives the same limit to 1e-6); VI
    differs from it by 4e-5 relative, the two discretisations' difference (VI holds the
    nodes, the stiff penalty the quadrature points of the surface facets), larger than
    the k = 3000 penalty's own error (1.4e-5) on this coarse mesh.
    """
    from swellgrow.figures.contact_study import richardson

    vi, k1, k2 = plates
    day = 2.0
    j1, j2, jv = (r.at(day, "J_over_J0") for r in (k1, k2, vi))
    limit = richardson(j1, j2)
    assert abs(jv - limit) / limit < 1e-4, (jv, limit, j1, j2)
    # the penalty approaches from below (its body sinks into the plates)
    assert j1 < j2 < limit
    # before contact the three runs are one
    np.testing.assert_allclose(vi.J_over_J0[:4], k2.J_over_J0[:4], rtol=1e-9)


def test_vi_newton_stays_quadratic_and_checks_stability(plates):
    vi, _, _ = plates
    s = vi.stats
    assert s["newton_failures"] == 0, s
    assert s["newton_iterations"] < 4 * s["solves"], s
    assert s["stability_checks"] == s["steps"] > 0, s  # the check ran at every step


@pytest.mark.slow
def test_vi_and_the_penalty_limit_come_together_under_refinement():
    """Level 1: the VI - penalty-limit difference of J/J0 at day 2 falls below level 0's."""
    from swellgrow.figures.contact_study import richardson, run_contact

    diff = []
    for level in (0, 1):
        kw = dict(level=level, t_end_days=2.0, dt_days=0.25)
        vi = run_contact("plates", "vi", **kw)
        k1 = run_contact("plates", "penalty", penalty=1500.0 * 2**level, **kw)
        k2 = run_contact("plates", "penalty", penalty=3000.0 * 2**level, **kw)
        for run in (vi, k1, k2):
            assert run.complete, run.message
        limit = richardson(k1.at(2.0, "J_over_J0"), k2.at(2.0, "J_over_J0"))
        diff.append(abs(vi.at(2.0, "J_over_J0") - limit) / limit)
        assert np.max(vi.penetration) <= 1e-12
    assert diff[1] < diff[0], diff


def test_augmented_is_refused_nothing_and_keeps_the_penalty_for_rounded_walls():
    assert contact_method("augmented", PLATES, 0.5, 2) == "augmented"
    assert contact_method("augmented", PLATES, 0.0, 2, penalty=1e3) == "augmented"
    assert contact_method(None, PLATES, 0.5, 2) == "penalty"  # not the default


def _cavity(method, penalty, t_end_days=1.0, **kw):
    from swellgrow.figures.contact_study import run_contact

    return run_contact(
        "cavity",
        method,
        penalty=penalty,
        level=0,
        t_end_days=t_end_days,
        dt_days=0.1,
        smoothing=1e-3,
        after_instability="continue",
        **kw,
    )


def test_augmented_lagrangian_closes_the_cavity_to_its_tolerance_and_holds_it_full():
    """The sphere in the rigid spherical cavity (level 0) to day 1.2, past its filling.

    The penalty (k = 6e3, the walls study's level-0 run) lets the body in by about P/k;
    Uzawa's multipliers close the nodes' penetration to 1e-6 R0, and J/J0 is at most
    the cavity's volume but for the P2 facets' bulge between the nodes.  Once the cavity
    is full (day 1.0) Uzawa's update with k = 6e3 grows instead of contracting, and the
    run stopped at t = 1.036 tau_g; the penalty now grows there and the run goes on.
    """
    aug, pen = _cavity("augmented", 6e3, t_end_days=1.2), _cavity("penalty", 6e3)
    for run in (aug, pen):
        assert run.complete, run.message
    touching = aug.contact_area > 0.0
    assert touching[-1]
    assert np.max(aug.penetration) <= 1.5e-6, aug.penetration
    assert pen.penetration[-1] > 100 * max(aug.at(1.0, "penetration"), 1e-8), pen.penetration
    full = aug.days >= 1.0 - 1e-9
    assert np.all(np.abs(aug.J_over_J0[full] / aug.bound - 1.0) < 1e-5), aug.J_over_J0
    assert aug.stats["wall_penalty_increases"] >= 1
    assert aug.stats["wall_penalty"] == 6e3 * 4.0 ** aug.stats["wall_penalty_increases"]
    # the contact pressure (the residual's traction with the multipliers) rises towards
    # P_h once full: 0.23, 0.60, 0.82 of it at days 1.0-1.2 (measured)
    p = aug.mean_pressure[full] / aug.P_h
    assert np.all(np.diff(p) > 0) and 0.5 < p[-1] < 1.0, p


def test_uzawa_grows_the_penalty_only_where_an_update_does_not_contract():
    """The update rule of ``WallMultipliers`` on a level-0 sphere against one plane: a
    penetration that stays (no contraction) multiplies k by PENALTY_GROWTH, one that
    falls does not; a snapshot restores the multipliers but keeps the grown penalty."""
    from dolfinx import fem

    from swellgrow.fem.augmented import PENALTY_GROWTH, RELAXATION, WallMultipliers
    from swellgrow.fem.meshes import build_mesh

    body = build_mesh("sphere", "axisymmetric", 0)
    mesh = body.mesh
    wall = (np.array([0.0, 0.9, 0.0]), np.array([0.0, -1.0, 0.0]))  # z <= 0.9
    k0 = 1e3
    mult = WallMultipliers(mesh, body, [wall], 0.0, k0, tolerance=1e-9)
    u = fem.Function(fem.functionspace(mesh, ("Lagrange", 2, (2,))))
    lam = mult.fields[0]
    # the top node (X_z = 1) sits 0.1 behind the wall; the others are clear
    mult.begin()
    assert mult.update(u) == pytest.approx(0.1)
    assert np.max(lam.x.array) == pytest.approx(RELAXATION * k0 * 0.1)
    assert float(mult.k.value) == k0
    saved = mult.snapshot()
    u.x.array[1::2] = -0.075  # the penetration falls to a quarter: contracts
    mult.update(u)
    assert float(mult.k.value) == k0 and mult.penalty_increases == 0
    mult.update(u)  # the same penetration again: no contraction, the penalty grows
    assert float(mult.k.value) == PENALTY_GROWTH * k0 and mult.penalty_increases == 1
    mult.restore(saved)  # the multipliers back, the grown penalty kept
    assert np.array_equal(lam.x.array, saved[0][0])
    assert float(mult.k.value) == PENALTY_GROWTH * k0
    mult.restore(saved, penalty=True)  # the penalty too
    assert float(mult.k.value) == k0
    # a new solve: its first update is not compared with the previous solve's last one
    mult.update(u)  # the sequence restarted at the growth: not judged
    mult.begin()
    mult.update(u)  # the same move, but the first of a new solve: not judged either
    assert mult.penalty_increases == 1 and float(mult.k.value) == k0
    mult.update(u)  # the second of the solve, no contraction: judged, grows
    assert mult.penalty_increases == 2


def test_a_failed_attempt_undoes_its_multiplier_updates(monkeypatch):
    """A step attempt that fails leaves no trace in the augmented Lagrangian's
    multipliers: the retry starts from the multipliers the failed attempt started from
    (here the failing attempt leaves them shifted by 1e3 G)."""
    from swellgrow.fem.solver import FemSolver

    real = FemSolver._solve_loaded
    entry = []  # the multipliers at the start of each step attempt (t > 0)

    def flaky(self, nl, t):
        if t <= 0.0:
            return real(self, nl, t)
        entry.append([lam.x.array.copy() for lam in self.multipliers.fields])
        if len(entry) == 2:  # the second attempt fails after changing the multipliers
            for lam in self.multipliers.fields:
                lam.x.array[:] += 1e3
            return False
        return real(self, nl, t)

    monkeypatch.setattr(FemSolver, "_solve_loaded", flaky)
    run = _cavity("augmented", 6e3, t_end_days=0.1)
    assert run.complete, run.message
    assert run.stats["newton_failures"] >= 1
    assert len(entry) > 2
    for failed, retry in zip(entry[1], entry[2], strict=True):
        assert np.array_equal(failed, retry)


@pytest.mark.slow
def test_augmented_penetration_does_not_depend_on_k():
    """The penalty's give halves with k doubled; the augmented Lagrangian's stays at tol."""
    runs = {(m, k): _cavity(m, k) for m in ("penalty", "augmented") for k in (3e3, 6e3)}
    for run in runs.values():
        assert run.complete, run.message
    p3, p6 = (runs["penalty", k].penetration.max() for k in (3e3, 6e3))
    assert 1.4 < p3 / p6 < 2.6, (p3, p6)
    for k in (3e3, 6e3):
        assert runs["augmented", k].penetration.max() <= 1.5e-6


def _rigid_capsule(bound, days):
    """The spherical model's pressure (units of G) of tumor case A in a nearly rigid
    medium around a cavity of volume ``bound`` times the body's, at ``days``."""
    from swellgrow.figures.contact_study import SECONDS_PER_DAY
    from swellgrow.figures.tumor import tumor_groups, tumor_scenario
    from swellgrow.models.registry import get_model

    _, grp = tumor_groups("tumor")
    tau_day = float(grp.tau_g) / SECONDS_PER_DAY
    src = tumor_scenario("A", [float(d) / tau_day for d in days])
    shell = {"Gc_over_G": 1e4, "B_over_A": "inf", "n": 0.0, "Jc_over_J0": float(bound)}
    src["loading"] = {"shell": shell}
    res = get_model("spherical").solve(parse_scenario(src))
    assert res.complete, res.message
    return np.asarray(res.pressure)


@pytest.mark.slow
def test_augmented_lagrangian_holds_the_full_cavity_to_homeostasis():
    """The full cavity to day 3: J/J0 stays at the cavity's volume (the bound asked for
    is 0.5 %; 1e-5 here), the nodes' penetration at the tolerance, the growth rate
    falls to nothing and the contact pressure reaches the homeostatic one, within 1e-3
    of the 1D capsule's (measured: 1.00222 against 1.00209 P_h at day 3).  Started at
    k = 6e3 (grown where Uzawa stalled) and at k = 6e4, the runs agree to about the
    closing tolerance: the result does not depend on k."""
    runs = {k: _cavity("augmented", k, t_end_days=3.0) for k in (6e3, 6e4)}
    for run in runs.values():
        assert run.complete, run.message
        full = run.days >= 1.0 - 1e-9
        assert np.all(np.abs(run.J_over_J0[full] / run.bound - 1.0) < 1e-5)
        assert np.max(run.penetration) <= 1.5e-6
        assert run.growth_rate_mean[-1] < 1e-3 * run.growth_rate_mean[0]
    a, b = runs[6e3], runs[6e4]
    # the contact pressure reaches the homeostatic one, as in the 1D capsule
    # (a nearly rigid medium, G_c/G = 1e4, around a cavity of the same volume)
    capsule = _rigid_capsule(a.bound, a.days)
    for run in runs.values():
        assert run.mean_pressure[-1] / run.P_h == pytest.approx(1.0, abs=5e-3)
        assert run.mean_pressure[-1] / run.P_h == pytest.approx(capsule[-1] / run.P_h, abs=1e-3)
    assert np.allclose(a.J_over_J0, b.J_over_J0, rtol=1e-5, atol=0.0)
    # the growth rates to 2e-5 of the free one (measured: 5.3e-6)
    assert np.max(np.abs(a.growth_rate_mean - b.growth_rate_mean)) < 2e-5 * a.growth_rate_mean[0]


@pytest.mark.slow
def test_box_vi_fills_the_cube_exactly_then_its_symmetric_state_loses_stability():
    """The octant in the rigid cube (level 0), VI: the box's known stop, recorded.

    Measured: the cube filled to 0.08 % of its volume (the penalty passed it by 5 %),
    P/P_h 0.26 (the penalty's 0.13 where its Newton failed), then the per-step check
    flips at t = 1.7296 tau_g (day 1.785, -176 G/R0^2): P/P_h 0.9 is not reached by a
    symmetric run (docs/fem.md, "Walls: exact contact and the penalty").
    """
    from swellgrow.figures.contact_study import run_contact

    box = run_contact("box", "vi", level=0, t_end_days=1.9, dt_days=0.1)
    assert not box.complete and "lost stability" in box.message, box.message
    assert np.max(box.penetration) <= 1e-12
    assert box.bound == pytest.approx(4.271, rel=1e-3)
    assert 1.0 < np.max(box.J_over_J0) / box.bound < 1.005
    assert np.nanmax(box.mean_pressure) / box.P_h > 0.2
