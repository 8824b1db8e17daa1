"""The reference bodies of the FEM model: volumes, boundaries, grading, cell validity.

Closed forms: the ball's volume (4 pi/3, the axisymmetric half-disc weighted by 2 pi r),
the octant's pi/6, an ellipsoid's 4 pi abc/3, the half ellipse's perimeter through the
complete elliptic integral; boundary measures of the tagged facets; the geometric
progression of the radial layers; a positive Jacobian everywhere in every cell.
"""

from __future__ import annotations

import json
import math

import pytest

pytest.importorskip("dolfinx_solver")

import dolfinx_solver  # noqa: F401, E402  (must precede dolfinx)

# isort: split
import dolfinx  # noqa: E402
import gmsh  # noqa: E402
import numpy as np  # noqa: E402
import ufl  # noqa: E402
from mpi4py import MPI  # noqa: E402
from scipy.special import ellipe  # noqa: E402

from swellgrow.errors import ParameterError  # noqa: E402
from swellgrow.fem.meshes import DEFAULT_GRADING, BodyMesh, build_mesh  # noqa: E402

_CACHE: dict[tuple, BodyMesh] = {}


def body(shape: str, dimension: str, refinement: int = 0, **kw) -> BodyMesh:
    """``build_mesh`` memoised over this module (the meshes are reused by many tests)."""
    key = (shape, dimension, refinement, tuple(sorted((k, str(v)) for k, v in kw.items())))
    if key not in _CACHE:
        _CACHE[key] = build_mesh(shape, dimension, refinement, **kw)
    return _CACHE[key]


def volume(b: BodyMesh) -> float:
    """The body's reference volume; axisymmetric: the solid of revolution, int 2 pi r dx."""
    x = ufl.SpatialCoordinate(b.mesh)
    weight = 2.0 * math.pi * x[0] if b.dimension == "axisymmetric" else 1.0
    form = dolfinx.fem.form(weight * ufl.dx(domain=b.mesh))
    return b.mesh.comm.allreduce(dolfinx.fem.assemble_scalar(form), op=MPI.SUM)


def measure(b: BodyMesh, name: str) -> float:
    """Length (2D) or area (3D) of the facets tagged ``name``, unweighted."""
    ds = ufl.Measure("ds", domain=b.mesh, subdomain_data=b.facet_tags)
    form = dolfinx.fem.form(1.0 * ds(b.boundaries[name]))
    return b.mesh.comm.allreduce(dolfinx.fem.assemble_scalar(form), op=MPI.SUM)


def jacobian_determinants(msh: dolfinx.mesh.Mesh) -> np.ndarray:
    """det J at the reference cell's vertices and midpoint, ``(n_cells, n_points)``."""
    element = msh.ufl_domain().ufl_coordinate_element().basix_element
    ref = np.asarray(element.points)  # includes the vertices (and mid-nodes if degree 2)
    points = np.vstack([ref, ref.mean(axis=0)])
    dphi = element.tabulate(1, points)[1:, :, :, 0]  # (tdim, n_points, n_dofs)
    tdim = msh.topology.dim
    dofmap = msh.geometry.dofmaps[0] if hasattr(msh.geometry, "dofmaps") else msh.geometry.dofmap
    x = msh.geometry.x[dofmap][:, :, :tdim]  # (n_cells, n_dofs, gdim)
    jac = np.einsum("dpn,cng->cpgd", dphi, x)
    return np.linalg.det(jac)


def vertex_nodes(msh: dolfinx.mesh.Mesh) -> np.ndarray:
    """Geometry node indices of the mesh vertices (not the mid-edge nodes of degree 2)."""
    msh.topology.create_connectivity(0, msh.topology.dim)
    n = msh.topology.index_map(0).size_local
    return dolfinx.mesh.entities_to_geometry(msh, 0, np.arange(n, dtype=np.int32)).ravel()


# ---------------------------------------------------------------- the sphere --------------


def test_axisymmetric_half_disc_volume_and_boundaries():
    b = body("sphere", "axisymmetric", 1)
    assert b.mesh.topology.cell_type == dolfinx.mesh.CellType.quadrilateral
    assert b.symmetry_fraction == 1.0
    assert set(b.boundaries) == {"surface", "axis"}
    assert volume(b) == pytest.approx(4 * math.pi / 3, rel=1e-5)
    assert measure(b, "surface") == pytest.approx(math.pi, rel=1e-5)
    assert measure(b, "axis") == pytest.approx(2.0, rel=1e-12)
    x = b.mesh.geometry.x
    assert x[:, 0].min() >= -1e-14  # r >= 0: the half-disc, not the disc


@pytest.mark.parametrize(("degree", "rate"), [(1, 3.5), (2, 12.0)])
def test_axisymmetric_volume_converges_with_refinement(degree, rate):
    # straight cells: O(h^2) (each level / 4); curved (degree 2): O(h^4) (/ 16)
    errors = [
        abs(
            volume(body("sphere", "axisymmetric", level, geometry_degree=degree))
            / (4 * math.pi / 3)
            - 1
        )
        for level in (0, 1, 2)
    ]
    assert errors[0] / errors[1] > rate and errors[1] / errors[2] > rate, errors


def test_plane_strain_quarter_disc():
    b = body("sphere", "plane_strain", 1)
    assert b.mesh.topology.cell_type == dolfinx.mesh.CellType.quadrilateral
    assert b.symmetry_fraction == 0.25
    assert set(b.boundaries) == {"surface", "symmetry_x", "symmetry_y"}
    assert volume(b) == pytest.approx(math.pi / 4, rel=1e-5)
    assert measure(b, "surface") == pytest.approx(math.pi / 2, rel=1e-5)
    assert measure(b, "symmetry_x") == pytest.approx(1.0, rel=1e-12)
    assert measure(b, "symmetry_y") == pytest.approx(1.0, rel=1e-12)
    x = b.mesh.geometry.x
    assert x[:, :2].min() >= -1e-14


def test_octant_of_the_ball_in_hexahedra():
    b = body("sphere", "3d", 0)
    assert b.mesh.topology.cell_type == dolfinx.mesh.CellType.hexahedron
    assert b.symmetry_fraction == 0.125
    assert set(b.boundaries) == {"surface", "symmetry_x", "symmetry_y", "symmetry_z"}
    assert volume(b) == pytest.approx(math.pi / 6, rel=3e-4)
    assert measure(b, "surface") == pytest.approx(math.pi / 2, rel=3e-4)
    for plane in ("symmetry_x", "symmetry_y", "symmetry_z"):
        assert measure(b, plane) == pytest.approx(math.pi / 4, rel=3e-4)
        # the symmetry plane's facets lie in it
        axis = "xyz".index(plane[-1])
        facets = b.facet_tags.find(b.boundaries[plane])
        nodes = dolfinx.mesh.entities_to_geometry(b.mesh, 2, facets)
        assert np.abs(b.mesh.geometry.x[nodes.ravel(), axis]).max() < 1e-14
    # one level finer: the error falls by about 2^4 (curved hexahedra)
    fine = body("sphere", "3d", 1)
    assert abs(volume(fine) / (math.pi / 6) - 1) < abs(volume(b) / (math.pi / 6) - 1) / 10


@pytest.mark.parametrize("dimension", ["axisymmetric", "plane_strain", "3d"])
def test_every_exterior_facet_tagged_once_and_surface_on_the_sphere(dimension):
    b = body("sphere", dimension, 0)
    msh, tdim = b.mesh, b.mesh.topology.dim
    msh.topology.create_connectivity(tdim - 1, tdim)
    exterior = dolfinx.mesh.exterior_facet_indices(msh.topology)
    assert np.array_equal(np.sort(b.facet_tags.indices), exterior)
    assert sorted(set(b.facet_tags.values)) == sorted(b.boundaries.values())
    nodes = dolfinx.mesh.entities_to_geometry(
        msh, tdim - 1, b.facet_tags.find(b.boundaries["surface"])
    )
    radius = np.linalg.norm(msh.geometry.x[nodes.ravel()], axis=1)
    assert np.allclose(radius, 1.0, atol=1e-12)


@pytest.mark.parametrize("dimension", ["axisymmetric", "plane_strain", "3d"])
@pytest.mark.parametrize("degree", [1, 2])
def test_no_inverted_cells(dimension, degree):
    det = jacobian_determinants(body("sphere", dimension, 0, geometry_degree=degree).mesh)
    sign = np.sign(det[:, :1])
    # one orientation inside each cell (a valid, not folded, map) and no degenerate corner
    assert np.all(det * sign > 0)
    # the worst cells sit where the core's corner meets the ring (measured at level 0:
    # 0.39 in 2D, 0.15 for curved hexahedra; it rises with refinement)
    quality = (det * sign).min(axis=1) / (det * sign).max(axis=1)
    assert quality.min() > (0.3 if dimension != "3d" else 0.12), quality.min()


@pytest.mark.parametrize("grading", [None, 1.0, 30.0])
def test_radial_layers_shrink_geometrically_towards_the_surface(grading):
    level = 1
    b = body("sphere", "axisymmetric", level, grading=grading)
    x = b.mesh.geometry.x
    # the vertices on the equator z = 0 (geometry degree 2 puts mid-edge nodes there too)
    vertices = vertex_nodes(b.mesh)
    r = np.sort(x[vertices][np.abs(x[vertices, 1]) < 1e-12, 0])
    h = np.diff(r)
    n = 2 ** (level + 1)
    ring = h[n:]  # the n core cells come first
    assert ring.size == 3 * n
    g = DEFAULT_GRADING if grading is None else grading
    assert ring[0] / ring[-1] == pytest.approx(g, rel=1e-6)
    assert np.allclose(ring[1:] / ring[:-1], g ** (-1 / (ring.size - 1)), rtol=1e-6)
    # the outermost cell is also about ``grading`` times smaller than the central ones
    assert h[0] / h[-1] == pytest.approx(g, rel=0.35)


def test_octant_radial_grading_along_an_axis():
    b = body("sphere", "3d", 0, grading=20.0)
    x = b.mesh.geometry.x
    vertices = vertex_nodes(b.mesh)
    on_axis = np.abs(x[vertices, 1:]).max(axis=1) < 1e-12
    h = np.diff(np.sort(x[vertices][on_axis, 0]))
    assert h[2] / h[-1] == pytest.approx(20.0, rel=1e-6)  # 2 core cells, then the ring


# ---------------------------------------------------------------- ellipsoids and slabs ----


def test_axisymmetric_ellipsoid():
    a, c = 1.5, 0.5
    b = body("ellipsoid", "axisymmetric", 1, semi_axes=(a, 7.0, c))  # b unused in axisym
    assert volume(b) == pytest.approx(4 * math.pi / 3 * a * a * c, rel=1e-5)
    # half the ellipse's perimeter: 2 a E(1 - c^2/a^2)
    assert measure(b, "surface") == pytest.approx(2 * a * ellipe(1 - (c / a) ** 2), rel=1e-5)
    assert measure(b, "axis") == pytest.approx(2 * c, rel=1e-12)
    det = jacobian_determinants(b.mesh)
    assert np.all(det * np.sign(det[:, :1]) > 0)  # the affine map keeps every cell valid


def test_plane_strain_ellipse_and_3d_ellipsoid():
    a, bb, c = 1.2, 0.8, 0.6
    quarter = body("ellipsoid", "plane_strain", 1, semi_axes=(a, bb, c))
    assert volume(quarter) == pytest.approx(math.pi * a * bb / 4, rel=1e-5)
    assert measure(quarter, "symmetry_x") == pytest.approx(bb, rel=1e-12)
    assert measure(quarter, "symmetry_y") == pytest.approx(a, rel=1e-12)
    octant = body("ellipsoid", "3d", 0, semi_axes=(a, bb, c))
    assert volume(octant) == pytest.approx(math.pi * a * bb * c / 6, rel=3e-4)
    assert measure(octant, "symmetry_z") == pytest.approx(math.pi * a * bb / 4, rel=3e-4)


def test_sphere_refuses_semi_axes_and_slab_refuses_path():
    with pytest.raises(ParameterError, match="semi_axes"):
        build_mesh("sphere", "3d", 0, semi_axes=(1.0, 2.0, 1.0))
    with pytest.raises(ParameterError, match="path"):
        build_mesh("slab", "3d", 0, path="x.msh")


@pytest.mark.parametrize("dimension", ["plane_strain", "axisymmetric", "3d"])
def test_slab(dimension):
    width, depth, thick = 2.0, 0.5, 0.25
    b = body("slab", dimension, 0, size=(width, depth, thick), grading=5.0)
    tdim = b.mesh.topology.dim
    x = b.mesh.geometry.x
    assert b.symmetry_fraction == 1.0
    assert b.boundaries["surface"] == b.boundaries["top"]
    extent = [width, depth, thick] if tdim == 3 else [width, thick]
    assert np.allclose(x[:, :tdim].max(axis=0), extent) and np.allclose(x.min(axis=0), 0)
    cross = width * (depth if tdim == 3 else 1.0)
    if dimension == "axisymmetric":  # a disc of radius W and thickness H
        assert volume(b) == pytest.approx(math.pi * width**2 * thick, rel=1e-12)
    else:
        assert volume(b) == pytest.approx(cross * thick, rel=1e-12)
    assert measure(b, "top") == pytest.approx(cross, rel=1e-12)
    assert measure(b, "bottom") == pytest.approx(cross, rel=1e-12)
    names = {"left", "right", "top", "bottom", "surface"}
    if dimension == "axisymmetric":
        names.add("axis")
        assert b.boundaries["axis"] == b.boundaries["left"]
    names |= {"front", "back"} if tdim == 3 else set()
    assert set(b.boundaries) == names
    # layers through the thickness: geometric, 5:1, the thinnest at the top
    z = np.unique(np.round(x[:, tdim - 1], 12))
    h = np.diff(z)
    assert h[0] / h[-1] == pytest.approx(5.0, rel=1e-6)
    assert np.all(np.diff(h) < 0)


# ---------------------------------------------------------------- arguments -----------------


@pytest.mark.parametrize(
    ("args", "kwargs", "name"),
    [
        (("cube", "3d"), {}, "shape"),
        (("sphere", "2d"), {}, "dimension"),
        (("sphere", "3d", -1), {}, "refinement"),
        (("sphere", "3d", 1.0), {}, "refinement"),
        (("sphere", "3d", True), {}, "refinement"),
        (("sphere", "3d", 99), {}, "refinement"),
        (("ellipsoid", "3d"), {"semi_axes": (1.0, 0.0, 1.0)}, "semi_axes"),
        (("ellipsoid", "3d"), {"semi_axes": (1.0, 1.0)}, "semi_axes"),
        (("ellipsoid", "3d"), {"semi_axes": "abc"}, "semi_axes"),
        (("slab", "3d"), {"size": (1.0, math.inf, 1.0)}, "size"),
        (("slab", "3d"), {"size": (1.0, -1.0, 1.0)}, "size"),
        (("sphere", "3d"), {"grading": 0.5}, "grading"),
        (("sphere", "3d"), {"grading": math.nan}, "grading"),
        (("sphere", "3d"), {"grading": "10"}, "grading"),
        (("sphere", "3d"), {"geometry_degree": 3}, "geometry_degree"),
        (("sphere", "3d"), {"comm": "world"}, "comm"),
        (("mesh", "3d"), {}, "path"),
        (("slab", "3d"), {"semi_axes": (2.0, 1.0, 1.0)}, "semi_axes"),
        (("ellipsoid", "3d"), {"size": (2.0, 1.0, 1.0)}, "size"),
        (("slab", "3d", 2), {"size": (10.0, 10.0, 0.01)}, "size"),
    ],
)
def test_invalid_arguments_are_named(args, kwargs, name):
    with pytest.raises(ParameterError, match=name):
        build_mesh(*args, **kwargs)


def test_a_callers_gmsh_session_is_left_as_it_was():
    own = not gmsh.isInitialized()
    if own:
        gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.model.add("callers-model")
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.geo.addPoint(0.3, 0.0, 0.0)
        gmsh.model.geo.synchronize()
        build_mesh("sphere", "plane_strain", 0)
        assert gmsh.isInitialized()
        assert gmsh.model.getCurrent() == "callers-model"
        assert gmsh.model.getEntities(0) == [(0, 1)]
        assert "callers-model" in gmsh.model.list() and len(gmsh.model.list()) >= 1
    finally:
        if own:
            gmsh.finalize()
        else:
            gmsh.model.setCurrent("callers-model")
            gmsh.model.remove()


def test_a_gmsh_failure_is_a_parameter_error_and_cleans_up(monkeypatch):
    from swellgrow.fem import gmsh_shapes

    def fail(self, degree):
        raise Exception("boom")  # what the gmsh API raises

    monkeypatch.setattr(gmsh_shapes.BlockModel, "build", fail)
    was = gmsh.isInitialized()
    with pytest.raises(ParameterError, match=r"meshing the sphere \(3d\): gmsh failed \(boom\)"):
        build_mesh("sphere", "3d", 0)
    assert gmsh.isInitialized() == was


# ---------------------------------------------------------------- gmsh files ---------------


def _write_msh(path, *, groups=("surface", "symmetry_y"), cells=True, dim=2, z=0.0):
    """A unit square of triangles (or a unit cube of tetrahedra) with named boundaries."""
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("file")
        occ = gmsh.model.occ
        tag = occ.addRectangle(0, 0, z, 1, 1) if dim == 2 else occ.addBox(0, 0, 0, 1, 1, 1)
        occ.synchronize()
        boundary = [t for _, t in gmsh.model.getBoundary([(dim, tag)], oriented=False)]
        # the first boundary entity (the bottom y = 0 side of the square) is "symmetry_y",
        # the others "surface"; an empty name makes an unnamed group
        by_name = {"symmetry_y": boundary[:1], "surface": boundary[1:]}
        for name in groups:
            gmsh.model.addPhysicalGroup(dim - 1, by_name.get(name, boundary[1:]), name=name)
        if cells:
            gmsh.model.addPhysicalGroup(dim, [tag], name="body")
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.5)
        gmsh.model.mesh.generate(dim)
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
    return path


def test_msh_file_round_trip(tmp_path):
    path = _write_msh(tmp_path / "square.msh")
    b = build_mesh("mesh", "plane_strain", path=path)
    assert b.shape == "mesh" and b.dimension == "plane_strain"
    assert set(b.boundaries) == {"surface", "symmetry_y"}
    assert b.symmetry_fraction == 0.5  # one symmetry plane
    assert volume(b) == pytest.approx(1.0, rel=1e-12)
    assert measure(b, "surface") == pytest.approx(3.0, rel=1e-12)
    assert measure(b, "symmetry_y") == pytest.approx(1.0, rel=1e-12)
    assert "square.msh" in b.description
    axisym = build_mesh("mesh", "axisymmetric", path=str(path))
    assert volume(axisym) == pytest.approx(math.pi, rel=1e-12)  # a cylinder of radius 1


@pytest.mark.parametrize(
    ("kwargs", "dimension", "found"),
    [
        ({"groups": ("symmetry_y",)}, "plane_strain", "no physical group 'surface'"),
        ({"groups": ("surface", "")}, "plane_strain", "needs a name"),
        ({"cells": False}, "plane_strain", "no physical group of 2D cells"),
        ({}, "3d", "2-dimensional"),
        ({"dim": 3}, "plane_strain", "3-dimensional"),
        ({"z": 0.5}, "plane_strain", "z = 0"),
    ],
)
def test_msh_file_refusals(tmp_path, kwargs, dimension, found):
    path = _write_msh(tmp_path / "bad.msh", **kwargs)
    with pytest.raises(ParameterError, match=found):
        build_mesh("mesh", dimension, path=path)


def test_msh_file_missing_or_unreadable(tmp_path):
    with pytest.raises(ParameterError, match="no such file"):
        build_mesh("mesh", "3d", path=tmp_path / "absent.msh")
    junk = tmp_path / "junk.msh"
    junk.write_text("$MeshFormat\nnot a mesh\n")
    with pytest.raises(ParameterError, match="junk.msh"):
        build_mesh("mesh", "3d", path=junk)
    with pytest.raises(ParameterError, match="refinement"):
        build_mesh("mesh", "3d", 2, path=junk)


# ---------------------------------------------------------------- parallel ----------------

_PARALLEL = """
import json
import dolfinx_solver
import dolfinx, ufl, math
from mpi4py import MPI
from swellgrow.fem.meshes import build_mesh
out = {}
for shape, dim, level in (("sphere", "axisymmetric", 1), ("sphere", "3d", 0)):
    b = build_mesh(shape, dim, level)
    x = ufl.SpatialCoordinate(b.mesh)
    w = 2 * math.pi * x[0] if dim == "axisymmetric" else 1.0
    ds = ufl.Measure("ds", domain=b.mesh, subdomain_data=b.facet_tags)
    v = dolfinx.fem.assemble_scalar(dolfinx.fem.form(w * ufl.dx(domain=b.mesh)))
    s = dolfinx.fem.assemble_scalar(dolfinx.fem.form(1.0 * ds(b.boundaries["surface"])))
    local = b.mesh.topology.index_map(b.mesh.topology.dim).size_local
    out[dim] = [b.mesh.comm.allreduce(v), b.mesh.comm.allreduce(s), b.mesh.comm.allgather(local)]
from swellgrow.errors import ParameterError
try:  # a refusal found on rank 0 must reach every rank, not leave rank 1 waiting
    build_mesh("mesh", "3d", path="/nonexistent/body.msh")
except ParameterError as err:
    out["refused"] = MPI.COMM_WORLD.allgather(str(err))
if MPI.COMM_WORLD.rank == 0:
    print("RESULT", json.dumps(out))
"""


def test_two_ranks_mesh_the_same_body(run_mpi):
    out = run_mpi(_PARALLEL, nprocs=2, timeout=120)
    line = next(ln for ln in out.splitlines() if ln.startswith("RESULT"))
    result = json.loads(line.removeprefix("RESULT"))
    for dim, level in (("axisymmetric", 1), ("3d", 0)):
        b = body("sphere", dim, level)
        vol, surf, per_rank = result[dim]
        assert vol == pytest.approx(volume(b), rel=1e-12)
        assert surf == pytest.approx(measure(b, "surface"), rel=1e-12)
        # distributed: both ranks own cells, and together all of them
        assert min(per_rank) > 0
        assert sum(per_rank) == b.mesh.topology.index_map(b.mesh.topology.dim).size_global
    assert len(result["refused"]) == 2 and all("no such file" in m for m in result["refused"])


# ---------------------------------------------------------------- surface-resolved ---------


def surface_facets(b: BodyMesh) -> np.ndarray:
    return b.facet_tags.find(b.boundaries["surface"])


def outer_layer_aspect(b: BodyMesh) -> np.ndarray:
    """Tangential length / normal thickness of each cell on the surface (from vertices).

    A surface facet's two vertices give the length along the surface; the cell's two
    other vertices lie on the next layer, and their mean distance from the surface
    (radius 1, or the slab's top) is its thickness.
    """
    msh, tdim = b.mesh, b.mesh.topology.dim
    msh.topology.create_connectivity(tdim - 1, tdim)
    msh.topology.create_connectivity(tdim, 0)
    msh.topology.create_connectivity(tdim - 1, 0)
    f2c, c2v, f2v = (msh.topology.connectivity(*d) for d in ((1, 2), (2, 0), (1, 0)))
    x = msh.geometry.x
    v_nodes = vertex_nodes(msh)
    top = x[:, 1].max() if b.shape == "slab" else None

    def depth(p):
        return top - p[:, 1] if b.shape == "slab" else 1.0 - np.linalg.norm(p[:, :2], axis=1)

    ratios = []
    for f in surface_facets(b):
        fv = f2v.links(f)
        (cell,) = f2c.links(f)
        inner = [v for v in c2v.links(cell) if v not in fv]
        along = np.linalg.norm(x[v_nodes[fv[0]]] - x[v_nodes[fv[1]]])
        ratios.append(along / depth(x[v_nodes[inner]]).mean())
    return np.asarray(ratios)


@pytest.mark.parametrize(("dimension", "cells"), [("axisymmetric", 64), ("plane_strain", 42)])
def test_surface_resolved_disc(dimension, cells):
    b = body("sphere", dimension, 1, surface_cells=cells)
    assert b.mesh.topology.cell_type == dolfinx.mesh.CellType.quadrilateral
    quarter = dimension == "plane_strain"
    exact = math.pi / 4 if quarter else 4 * math.pi / 3
    assert volume(b) == pytest.approx(exact, rel=1e-6)
    assert measure(b, "surface") == pytest.approx(math.pi / (2 if quarter else 1), rel=1e-6)
    names = {"surface", "symmetry_x", "symmetry_y"} if quarter else {"surface", "axis"}
    assert set(b.boundaries) == names
    if quarter:
        assert measure(b, "symmetry_x") == pytest.approx(1.0, rel=1e-12)
        assert measure(b, "symmetry_y") == pytest.approx(1.0, rel=1e-12)
    else:
        assert measure(b, "axis") == pytest.approx(2.0, rel=1e-12)
    assert b.mesh.geometry.x[:, 0].min() >= -1e-14
    # every exterior facet tagged once; the surface facets lie on the sphere
    msh = b.mesh
    msh.topology.create_connectivity(1, 2)
    assert np.array_equal(
        np.sort(b.facet_tags.indices), dolfinx.mesh.exterior_facet_indices(msh.topology)
    )
    assert surface_facets(b).size == cells
    nodes = dolfinx.mesh.entities_to_geometry(msh, 1, surface_facets(b))
    assert np.allclose(np.linalg.norm(msh.geometry.x[nodes.ravel()], axis=1), 1.0, atol=1e-12)
    aspect = outer_layer_aspect(b)
    assert 0.5 <= aspect.min() and aspect.max() <= 2.0, (aspect.min(), aspect.max())
    det = jacobian_determinants(msh) * np.sign(jacobian_determinants(msh)[:, :1])
    assert np.all(det > 0)  # no folded cell, core included
    # and no cell near-degenerate (a recombined pair of triangles along the layer's arc
    # has a 180 degree corner there, det -> 0; measured 0.32-0.33 here)
    assert (det.min(axis=1) / det.max(axis=1)).min() > 0.25


def test_surface_resolved_core_is_coarser_than_the_surface():
    """A coarse core: far fewer cells than a uniform mesh of the surface cell size."""
    cells = 200
    b = body("sphere", "axisymmetric", 1, surface_cells=cells)
    h = math.pi / cells
    uniform = (math.pi / 2) / h**2  # the half-disc's area over h^2
    n = b.mesh.topology.index_map(2).size_global
    assert n < 0.6 * uniform  # measured 0.53: a third of it is the six-layer ring
    # and the cells grow inwards: the mean cell area inside r < 0.5 is > 10 h^2
    x = b.mesh.geometry.x
    dofmap = b.mesh.geometry.dofmaps[0]
    centres = x[dofmap].mean(axis=1)
    inside = np.linalg.norm(centres[:, :2], axis=1) < 0.5
    assert (math.pi * 0.25 / 2) / inside.sum() > 10 * h**2


@pytest.mark.parametrize("cells", [8, 10])
def test_coarsest_surface_cells_still_mesh(cells):
    b = body("sphere", "axisymmetric", 1, surface_cells=cells, geometry_degree=1)
    assert surface_facets(b).size == cells
    assert volume(b) == pytest.approx(4 * math.pi / 3, rel=0.1)
    det = jacobian_determinants(b.mesh)
    assert np.all(det * np.sign(det[:, :1]) > 0)


def test_surface_resolved_ellipsoid_and_slab():
    a, c = 1.4, 0.7
    e = body("ellipsoid", "axisymmetric", 1, semi_axes=(a, a, c), surface_cells=48)
    assert volume(e) == pytest.approx(4 * math.pi / 3 * a * a * c, rel=1e-6)
    assert measure(e, "surface") == pytest.approx(2 * a * ellipe(1 - (c / a) ** 2), rel=1e-6)
    assert surface_facets(e).size == 48
    width, thick = 1.0, 0.5
    s = body("slab", "axisymmetric", 1, size=(width, 1.0, thick), surface_cells=40)
    assert volume(s) == pytest.approx(math.pi * width**2 * thick, rel=1e-12)
    assert measure(s, "top") == pytest.approx(width, rel=1e-12)
    assert s.boundaries["axis"] == s.boundaries["left"]
    assert surface_facets(s).size == 40
    aspect = outer_layer_aspect(s)
    assert np.allclose(aspect, 1.0, rtol=1e-9)  # the slab's top layer is exactly square


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"surface_cells": 7}, "surface_cells"),
        ({"surface_cells": 101}, "even"),
        ({"surface_cells": 10**6}, "surface_cells"),
        ({"surface_cells": 100.0}, "surface_cells"),
        ({"surface_cells": True}, "surface_cells"),
        ({"surface_cells": 100, "refinement": 2}, "refinement"),
        ({"surface_cells": 100, "grading": 5.0}, "grading"),
    ],
)
def test_surface_cells_refusals(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        build_mesh("sphere", "axisymmetric", **kwargs)


def test_surface_cells_refused_in_3d():
    with pytest.raises(ParameterError, match="surface_cells.*2D"):
        build_mesh("sphere", "3d", surface_cells=100)


_PARALLEL_LAYERED = """
import json, math
import dolfinx_solver
import dolfinx, ufl
from mpi4py import MPI
from swellgrow.fem.meshes import build_mesh
b = build_mesh("sphere", "axisymmetric", surface_cells=64)
x = ufl.SpatialCoordinate(b.mesh)
v = dolfinx.fem.assemble_scalar(dolfinx.fem.form(2 * math.pi * x[0] * ufl.dx(domain=b.mesh)))
local = b.mesh.topology.index_map(2).size_local
out = [b.mesh.comm.allreduce(v), b.mesh.comm.allgather(local)]
if MPI.COMM_WORLD.rank == 0:
    print("RESULT", json.dumps(out))
"""


def test_two_ranks_mesh_the_same_surface_resolved_body(run_mpi):
    out = run_mpi(_PARALLEL_LAYERED, nprocs=2, timeout=120)
    line = next(ln for ln in out.splitlines() if ln.startswith("RESULT"))
    vol, per_rank = json.loads(line.removeprefix("RESULT"))
    b = body("sphere", "axisymmetric", 1, surface_cells=64)
    assert vol == pytest.approx(volume(b), rel=1e-12)
    assert min(per_rank) > 0
    assert sum(per_rank) == b.mesh.topology.index_map(2).size_global


def test_the_meshes_build_the_shapes_the_scenario_accepts():
    from swellgrow.fem import kinematics, meshes
    from swellgrow.physics import bodies
    from swellgrow.scenario import geometry

    # one tuple of each, named by both layers
    for name in ("SHAPES", "MEDIUM_SHAPES", "DIMENSIONS"):
        assert getattr(meshes, name) is getattr(bodies, name) is getattr(geometry, name)
    assert kinematics.DIMENSIONS is bodies.DIMENSIONS
    # a module meshes each shape with a medium
    assert set(meshes.MEDIUM_MODULES) == set(bodies.MEDIUM_SHAPES)
