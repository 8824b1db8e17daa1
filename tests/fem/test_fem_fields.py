"""ParaView field files and the deformed-shape picture of a finite-element run.

The outputs are built by hand here (a small mesh, fields with known closed forms), so
the writer is tested independently of the solver: the files hold the fields and the
times written, interpolation into the files' spaces is exact, and the picture's
triangles cover exactly the deformed body (affine displacements map the mesh onto a
body of known area).  The last tests take the fields of real runs (the solver's
``output_fields``, an augmented-Lagrangian run's multipliers).
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import dolfinx_solver  # noqa: F401  (before dolfinx, as in every FEM module)

# isort: split
import basix.ufl
import numpy as np
import pytest
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI

from swellgrow.errors import ParameterError
from swellgrow.io.fem_fields import FieldWriter, deformed_section, deformed_shape_png

try:  # the real containers once the solver has landed; the same attributes either way
    from swellgrow.fem.meshes import BodyMesh
    from swellgrow.fem.solve import FemOutput
except ImportError:

    @dataclass(frozen=True)
    class BodyMesh:  # type: ignore[no-redef]
        mesh: Any
        facet_tags: Any
        boundaries: dict[str, int]
        dimension: str
        shape: str
        symmetry_fraction: float
        description: str

    @dataclass
    class FemOutput:  # type: ignore[no-redef]
        t: float
        row: dict[str, float] = field(default_factory=dict)
        fields: dict[str, Any] = field(default_factory=dict)
        body: Any = None
        wall_penalty: float | None = None


COMM = MPI.COMM_SELF


def _tags(domain, planes: dict[str, tuple[int, float]], surface_tag: int):
    """Facet tags: ``name -> (coordinate, value)`` planes, the rest of the boundary "surface"."""
    fdim = domain.topology.dim - 1
    domain.topology.create_connectivity(fdim, domain.topology.dim)
    boundary = mesh.exterior_facet_indices(domain.topology)
    values = np.full(len(boundary), surface_tag, dtype=np.int32)
    names = {"surface": surface_tag}
    for tag, (name, (k, c)) in enumerate(planes.items(), start=1):
        on = mesh.locate_entities_boundary(domain, fdim, lambda x, k=k, c=c: np.isclose(x[k], c))
        values[np.isin(boundary, on)] = tag
        names[name] = tag
    return mesh.meshtags(domain, fdim, boundary, values), names


def _half_section(comm=COMM, n: int = 4):
    """An axisymmetric "body": the rectangle 0 <= r <= 1, -1 <= z <= 1, in quadrilaterals."""
    domain = mesh.create_rectangle(
        comm, [[0.0, -1.0], [1.0, 1.0]], [n, 2 * n], mesh.CellType.quadrilateral
    )
    tags, names = _tags(domain, {"axis": (0, 0.0)}, surface_tag=9)
    return BodyMesh(domain, tags, names, "axisymmetric", "mesh", 1.0, "test rectangle")


def _octant(comm=COMM, n: int = 3, cell=mesh.CellType.hexahedron):
    domain = mesh.create_unit_cube(comm, n, n, n, cell)
    planes = {f"symmetry_{a}": (k, 0.0) for k, a in enumerate("xyz")}
    tags, names = _tags(domain, planes, surface_tag=9)
    return BodyMesh(domain, tags, names, "3d", "mesh", 0.125, "test cube")


def _fields(body, a: float, t: float = 0.0) -> dict[str, fem.Function]:
    """Fields of the shapes a run gives: u P2 (affine: u = a X), Js P1, Jg P2 (quadratic),
    Je P1, mu P1, stress 3x3 DG1, anisotropy DG0; each with a known closed form."""
    d = body.mesh
    gdim = d.geometry.dim
    out = {}
    out["u"] = fem.Function(fem.functionspace(d, ("Lagrange", 2, (gdim,))))
    out["u"].interpolate(lambda x: a * x[:gdim])
    for name, degree, expr in (
        ("Js", 1, lambda x: 1.0 + x[0] + t),
        ("Jg", 2, lambda x: 1.0 + x[0] ** 2 + t),
        ("Je", 1, lambda x: 1.0 - 0.1 * x[1]),
        ("mu", 1, lambda x: -0.3 + 0.0 * x[0]),
    ):
        out[name] = fem.Function(fem.functionspace(d, ("Lagrange", degree)))
        out[name].interpolate(expr)
    out["stress"] = fem.Function(fem.functionspace(d, ("DG", 1, (3, 3))))
    out["stress"].interpolate(lambda x: np.tile(x[0], (9, 1)) * np.arange(9.0)[:, None])
    out["anisotropy"] = fem.Function(fem.functionspace(d, ("DG", 0)))
    out["anisotropy"].interpolate(lambda x: 0.5 + 0.0 * x[0])
    return out


def _output(body, t: float, a: float = 0.1) -> FemOutput:
    return FemOutput(t=t, row={}, fields=_fields(body, a, t), body=body)


def _integral(f, comm=COMM) -> float:
    return comm.allreduce(fem.assemble_scalar(fem.form(ufl.inner(f, f) * ufl.dx)), op=MPI.SUM)


TIMES = (0.0, 0.3125, 0.71875)  # exact binary fractions: their doubles are searched for


def test_fields_are_written_per_element_with_every_time(tmp_path: Path):
    body = _half_section()
    with FieldWriter(tmp_path / "res") as writer:
        for t in TIMES:
            writer(_output(body, t))
        copies = writer.functions
        last = _fields(body, 0.1, TIMES[-1])
        # interpolation into the files' spaces is exact (nested spaces)
        for name in ("u", "Js", "Jg", "stress", "anisotropy"):
            assert _integral(copies[name]) == pytest.approx(_integral(last[name]), rel=1e-12)
            diff = copies[name] - last[name]
            assert _integral(diff) < 1e-24
    assert writer.files == {
        "fields_P2.bp": ["u", "Js", "Jg", "Je", "mu"],
        "fields_DG1.bp": ["stress", "anisotropy"],
    }
    index = json.loads((tmp_path / "res" / "fields.json").read_text())
    assert index["times"] == list(TIMES)
    assert index["files"]["fields_P2.bp"]["u"]["element"] == "P2 [2]"
    assert index["files"]["fields_DG1.bp"]["stress"]["element"] == "DG1 [3, 3]"
    units = {v["unit"] for f in index["files"].values() for v in f.values()}
    assert units == {"1"}
    for fname, members in writer.files.items():
        bp = tmp_path / "res" / fname
        assert (bp / "md.idx").is_file() and (bp / "data.0").stat().st_size > 0
        meta = (bp / "md.0").read_bytes()
        # the VTK schema ADIOS2 stores for ParaView names every field
        schema = meta[meta.index(b"<VTKFile") : meta.index(b"</VTKFile>")].decode()
        for n in members:
            assert f'<DataArray Name="{n}" />' in schema
        # each written time is in the step metadata, and a time not written is not
        for t in TIMES[1:]:
            assert struct.pack("<d", t) in meta
        assert struct.pack("<d", 0.59375) not in meta


def test_fields_read_back_with_adios2(tmp_path: Path):
    adios2 = pytest.importorskip("adios2")  # its Python bindings are not in the wheel
    body = _half_section()
    with FieldWriter(tmp_path) as writer:
        for t in TIMES:
            writer(_output(body, t))
    with adios2.FileReader(str(tmp_path / "fields_P2.bp")) as reader:
        steps = reader.num_steps()
        assert steps == len(TIMES)


def test_quadrature_state_is_projected_exactly_into_dg(tmp_path: Path):
    body = _half_section()
    d = body.mesh
    Q = fem.functionspace(d, basix.ufl.quadrature_element(d.basix_cell(), value_shape=(), degree=2))
    state = fem.Function(Q)
    # a linear field sampled at the quadrature points: its DG1 projection is that field
    pts = Q.element.interpolation_points
    expr = fem.Expression(1.0 + 2.0 * ufl.SpatialCoordinate(d)[0], pts)
    state.interpolate(expr)
    out = _output(body, 0.0)
    out.fields["anisotropy"] = state
    with FieldWriter(tmp_path, fields=("u", "anisotropy")) as writer:
        writer(out)
    exact = fem.Function(fem.functionspace(d, ("DG", 1)))
    exact.interpolate(lambda x: 1.0 + 2.0 * x[0])
    assert writer.files["fields_DG1.bp"] == ["anisotropy"]
    assert _integral(writer.functions["anisotropy"] - exact) < 1e-22


def test_writer_refuses_missing_fields_and_times_out_of_order(tmp_path: Path):
    body = _half_section()
    with pytest.raises(ParameterError, match="no field"):
        FieldWriter(tmp_path / "a", fields=("u", "nonexistent"))(_output(body, 0.0))
    with FieldWriter(tmp_path / "b") as writer:
        writer(_output(body, 1.0))
        with pytest.raises(ParameterError, match="does not follow"):
            writer(_output(body, 1.0))
    with pytest.raises(ParameterError, match="closed"):
        writer(_output(body, 2.0))


def _area(points: np.ndarray) -> float:
    """Total area of the triangles ``(n, 3, 2)``."""
    a, b, c = points[:, 0], points[:, 1], points[:, 2]
    signed = 0.5 * ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    return float(np.abs(signed).sum())


def _cover_counts(points: np.ndarray, lower, upper, n: int = 400) -> np.ndarray:
    """How many of the triangles contain each of ``n`` random points of a box: all 1 if
    they tile it (a quadrilateral cut into a bow-tie covers part of itself twice)."""
    sample = np.random.default_rng(0).uniform(lower, upper, size=(n, 2))
    a, b, c = (points[:, k][:, None, :] for k in range(3))
    p = sample[None, :, :]

    def cross(o, q, r):
        return (q - o)[..., 0] * (r - o)[..., 1] - (q - o)[..., 1] * (r - o)[..., 0]

    d1, d2, d3 = cross(a, b, p), cross(b, c, p), cross(c, a, p)
    inside = ((d1 > 0) & (d2 > 0) & (d3 > 0)) | ((d1 < 0) & (d2 < 0) & (d3 < 0))
    return inside.sum(axis=0)


def test_axisymmetric_picture_covers_the_deformed_section(tmp_path: Path):
    body = _half_section()
    a = 0.25  # u = a X: the section's area scales by (1 + a)^2
    out = _output(body, 0.5, a=a)
    section = deformed_section(out)
    assert section.kind == "cells" and section.mirror == (0,)
    assert _area(section.points) == pytest.approx(2.0 * (1 + a) ** 2, rel=1e-12)
    assert np.all(_cover_counts(section.points, (0, -1 - a), (1 + a, 1 + a)) == 1)
    assert section.points[..., 0].max() == pytest.approx(1 + a)
    # J^g at the corners: the vertex values 1 + r^2 + t of the field
    r = section.points[..., 0] / (1 + a)
    assert np.allclose(section.values, 1.0 + r**2 + 0.5)
    assert section.labels == ("$r/R_0$", "$z/R_0$")
    png = deformed_shape_png(out, tmp_path / "shape.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("cell", [mesh.CellType.hexahedron, mesh.CellType.tetrahedron])
def test_octant_picture_is_the_symmetry_plane_section(tmp_path: Path, cell):
    body = _octant(cell=cell)
    out = _output(body, 1.0, a=0.5)
    section = deformed_section(out)
    # the z = 0 facets, in x and y, mirrored about x = 0 and y = 0
    assert section.kind == "symmetry_z" and section.mirror == (0, 1)
    assert _area(section.points) == pytest.approx(1.5**2, rel=1e-12)
    assert np.all(_cover_counts(section.points, (0, 0), (1.5, 1.5)) == 1)
    assert deformed_shape_png(out, tmp_path / "octant.png").stat().st_size > 0


def test_body_without_symmetry_planes_is_drawn_as_its_surface(tmp_path: Path):
    domain = mesh.create_unit_cube(COMM, 2, 2, 2)
    tags, names = _tags(domain, {}, surface_tag=1)
    body = BodyMesh(domain, tags, names, "3d", "mesh", 1.0, "cube")
    out = _output(body, 0.0, a=0.0)
    section = deformed_section(out)
    # every boundary vertex of the 2 x 2 x 2 cube: 27 less the centre
    assert section.kind == "surface" and section.points.shape == (26, 3)
    assert deformed_shape_png(out, tmp_path / "cube.png").stat().st_size > 0


def test_missing_growth_field_is_an_error(tmp_path: Path):
    out = _output(_half_section(), 0.0)
    del out.fields["Jg"]
    with pytest.raises(ParameterError, match="Jg"):
        deformed_shape_png(out, tmp_path / "x.png")


_PARALLEL = """
import sys
sys.path.insert(0, {here!r})
import dolfinx_solver
import numpy as np
from mpi4py import MPI
import test_fem_fields as T
from swellgrow.io.fem_fields import FieldWriter, deformed_section, deformed_shape_png

comm = MPI.COMM_WORLD
body = T._half_section(comm, n=6)
with FieldWriter({folder!r}) as w:
    for t in T.TIMES:
        w(T._output(body, t, a=0.25))
    norm = T._integral(w.functions["Jg"], comm)
section = deformed_section(T._output(body, 1.0, a=0.25))
png = deformed_shape_png(T._output(body, 1.0, a=0.25), {folder!r} + "/shape.png")
cells = comm.gather(body.mesh.topology.index_map(2).size_local, root=0)
if comm.rank == 0:
    print(comm.size, repr(T._area(section.points)), repr(norm), png is not None, *cells)
else:
    assert section is None and png is None
"""


def test_two_ranks_write_the_same_files_and_picture(tmp_path: Path, run_mpi):
    here = str(Path(__file__).resolve().parent)
    results = {}
    for n in (1, 2):
        folder = str(tmp_path / f"np{n}")
        out = run_mpi(_PARALLEL.format(here=here, folder=folder), nprocs=n).split()
        results[n] = out
        index = json.loads((tmp_path / f"np{n}" / "fields.json").read_text())
        assert index["times"] == list(TIMES)
        assert (tmp_path / f"np{n}" / "shape.png").stat().st_size > 0
        assert (tmp_path / f"np{n}" / "fields_P2.bp" / "data.0").is_file()
    size, area, norm, png, *cells = results[2]
    assert size == "2" and png == "True" and len(cells) == 2 and min(map(int, cells)) > 0
    # each rank sent only its own cells: none lost or drawn twice
    assert float(area) == pytest.approx(2.0 * 1.25**2, rel=1e-12)
    assert float(norm) == pytest.approx(float(results[1][2]), rel=1e-12)


def test_fields_of_a_real_run(tmp_path: Path):
    # fast diffusion: uniform growth, so the written J^g is the run's mean J^g everywhere
    from swellgrow.scenario import parse_scenario
    from swellgrow.solve import solve

    scn = parse_scenario(
        {
            "model": "fem",
            "material": {"chi": 0.55, "G_over_mustar": 4e-5, "K_over_G": 1e6, "eta": 0.9},
            "diffusion": {"tau_g_over_tau_d": "inf"},
            "geometry": {"shape": "sphere", "dimension": "axisymmetric", "refinement": 0},
            "time": {"t_end": 0.1, "output": [0.0, 0.05, 0.1]},
        }
    )
    last = {}
    with FieldWriter(tmp_path) as writer:

        def on_output(out):
            writer(out)
            last["out"] = out

        res = solve(scn, on_output=on_output)
        jg = writer.functions["Jg"].x.array
    assert writer.times == pytest.approx([0.0, 0.05, 0.1])
    assert set(sum(writer.files.values(), [])) == {
        "u",
        "Js",
        "Jg",
        "Je",
        "mu",
        "q",
        "stress",
        "anisotropy",
    }
    assert np.allclose(jg, res.Jg_mean[-1], rtol=1e-8)
    section = deformed_section(last["out"])
    # stress-free uniform swelling and growth (J^e = 1): the pole of the dry unit sphere
    # moves to z = (Js Jg)^(1/3)
    z_top = section.points[..., 1].max()
    assert z_top == pytest.approx((res.Js_mean[-1] * res.Jg_mean[-1]) ** (1 / 3), rel=1e-6)


def test_axisymmetric_fields_are_finite_on_the_axis():
    """The hoop stretch at nodes on the axis is its limit du_r/dr, not 0/0 (no NaN in files).

    The free-swollen sphere is stress-free: the stress field is zero to round-off
    everywhere, the axis included.
    """
    from swellgrow.fem.meshes import build_mesh
    from swellgrow.fem.solve import FemOptions, FemProblem, FemSolver, output_fields
    from swellgrow.models.loading import ConstantPressure
    from swellgrow.physics.law import Law

    law = Law(chi=0.55, g=4e-5, k=1e4)
    body = build_mesh("sphere", "axisymmetric", 0)
    sol = FemSolver(FemProblem(law, 0.0), body, ConstantPressure(0.0), FemOptions())
    sol.initial_state()
    fields = output_fields(sol)
    for name, f in fields.items():
        assert np.all(np.isfinite(f.x.array)), name
    assert np.abs(fields["stress"].x.array).max() < 1e-8


def test_contact_multipliers_are_fields_and_their_penalty_is_not(tmp_path: Path):
    """An augmented-Lagrangian run's outputs carry its multipliers as fields (written
    like any other) and the penalty they go with as ``FemOutput.wall_penalty``, so that
    every entry of ``fields`` is a function a writer can take (a number there made the
    writer fail with an AttributeError instead of naming the field)."""
    from swellgrow.fem.contact import output_multipliers
    from swellgrow.fem.meshes import build_mesh
    from swellgrow.fem.solve import FemOptions, FemProblem, Wall, solve_fem
    from swellgrow.models.loading import ConstantPressure
    from swellgrow.physics.law import Law

    L = 3.0  # a spherical cavity the free-swollen body (radius 1.94) does not reach
    walls = (Wall((0.0, -L), (0.0, 1.0)), Wall((0.0, L), (0.0, -1.0)), Wall((L, 0.0), (-1.0, 0.0)))
    body = build_mesh("sphere", "axisymmetric", 0)
    outputs = []
    with FieldWriter(tmp_path, fields=("u", "wall_multiplier_0")) as writer:

        def keep(out):
            outputs.append(out)
            writer(out)

        solve_fem(
            FemProblem(Law(chi=0.55, g=4e-5, k=1e4), 0.0, walls=walls, wall_rounding=L),
            body,
            ConstantPressure(0.0),
            t_end=0.01,
            output_times=[0.0, 0.01],
            options=FemOptions(wall_contact="augmented", wall_penalty=2e3),
            on_output=keep,
        )
    assert [out.t for out in outputs] == pytest.approx([0.0, 0.01])
    for out in outputs:
        assert all(isinstance(f, fem.Function) for f in out.fields.values())
        assert out.wall_penalty == 2e3
        lams, k = output_multipliers(out)
        assert k == 2e3 and [lam.name for lam in lams] == ["wall_multiplier_0"]
    assert writer.times == pytest.approx([0.0, 0.01])
    assert "wall_multiplier_0" in writer.functions
    with pytest.raises(ParameterError, match="wall_penalty"):
        FieldWriter(tmp_path / "k", fields=("wall_penalty",))(outputs[-1])
    # multipliers without the penalty they go with cannot be post-processed
    bare = FemOutput(0.0, {}, dict(outputs[-1].fields), body)
    with pytest.raises(ParameterError, match="no wall_penalty"):
        output_multipliers(bare)
    assert output_multipliers(FemOutput(0.0, {}, {"u": outputs[-1].fields["u"]}, body), 5.0) == (
        None,
        5.0,
    )
