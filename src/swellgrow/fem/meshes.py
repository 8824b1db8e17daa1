"""Reference (dry) bodies for the finite-element model: sphere, ellipsoid, slab or a file.

All lengths are over the dry radius ``R0`` (the reference configuration of the paper's
section 3). The built-in bodies are block-structured gmsh meshes of quadrilaterals
(axisymmetric, plane strain) or hexahedra (3D), graded geometrically towards the free
surface like the 1D :meth:`swellgrow.numerics.mesh.RadialMesh.graded`, so the thin
late-time rim of the growing body (section 5.4) is resolved. Symmetry is used where the
body has it: the axisymmetric half-disc, the plane-strain quarter disc and the 3D octant.

The mesh is built on rank 0 of ``comm`` and distributed with
:func:`dolfinx.io.gmsh.model_to_mesh`, so every rank must call :func:`build_mesh`.

Mesh sizes
----------
Cells / vertices / nodes of the degree-2 geometry (= Q2 nodes), by ``refinement``:

=====  ===================  ===================  ======================
level  half-disc (axisym)   quarter disc (plane)  octant (3d, hexahedra)
=====  ===================  ===================  ======================
0      56 / 69 / 249        28 / 39 / 133         80 / 141 / 857
1      224 / 249 / 945      112 / 133 / 489       640 / 857 / 5937
2      896 / 945 / 3681     448 / 489 / 1873      5120 / 5937 / 44129
3      3584 / 3681 / 14529  1792 / 1873 / 7329    40960 / 44129 / 340161
=====  ===================  ===================  ======================

By ``surface_cells`` (sphere), cells / vertices / nodes of the degree-2 geometry:

=============  ======================  ======================
surface_cells  half-disc (axisym)      quarter disc (plane)
=============  ======================  ======================
100            1560 / 1631 / 6381      1698 / 1773 / 6941
200            3366 / 3491 / 13713     3666 / 3795 / 14921
400            7260 / 7489 / 29497     7668 / 7903 / 31141
800            15096 / 15531 / 61253   15474 / 15913 / 62773
=============  ======================  ======================

Measured on the equibiaxially compressed disc of tests/fem/test_fem_stability.py
(a slab with ``surface_cells``): the undrained check flips at the elastic
stretch 0.6513 (40 cells), 0.6515 (100, 200, 400), 2.2 % past Biot's 0.6661,
in a mode at the axis a cell or two under the top, not in a surface wave; the
uniform ``grading=1`` slabs flip in their shortest wave at 0.6607 / 0.6636 /
0.6644 (levels 1 / 2 / 3). These meshes are self-similar near the surface, so
this error does not fall with ``surface_cells``.
"""

from __future__ import annotations

import importlib
import math
import os
import uuid
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from functools import partial
from typing import Any

try:
    import dolfinx_solver  # noqa: F401  (the PyPI wheel: must precede dolfinx)
except ImportError:  # pragma: no cover - a conda-forge DOLFINx needs no such module
    pass

# isort: split
import dolfinx
import dolfinx.io.gmsh
import gmsh
import numpy as np
from mpi4py import MPI

from swellgrow.errors import ParameterError
from swellgrow.fem import gmsh_shapes
from swellgrow.physics.bodies import DIMENSIONS, MEDIUM_SHAPES, SHAPES

__all__ = [
    "DEFAULT_GRADING",
    "DIMENSIONS",
    "MAX_REFINEMENT",
    "MAX_SLAB_CELLS",
    "MAX_SURFACE_CELLS",
    "MIN_SURFACE_CELLS",
    "MEDIUM_MODULES",
    "MEDIUM_SHAPES",
    "SHAPES",
    "BodyMesh",
    "build_mesh",
]

#: For each of :data:`MEDIUM_SHAPES` (the shapes with a confining medium), the module
#: whose ``make_model(dimension, refinement, degree, **options) -> str`` fills the
#: current gmsh model (on rank 0) with the body, the medium and their named groups,
#: returning what is wrong ('' if nothing).
MEDIUM_MODULES = {"film": "swellgrow.fem.mesh_film", "inclusion": "swellgrow.fem.mesh_inclusion"}

#: Default first/last radial cell-size ratio. Lower than the 1D default (30) because the
#: FEM ring has far fewer radial layers, and a stronger progression would make the
#: innermost ring cells much larger than the core cells they meet.
DEFAULT_GRADING = 10.0

#: Largest accepted ``refinement`` (level 6 of the 3D octant has 21 million hexahedra).
MAX_REFINEMENT = 6

#: Most cells a slab may have (its cell count grows with width/thickness).
MAX_SLAB_CELLS = 4_000_000

#: Fewest and most ``surface_cells`` (the surface-resolved 2D bodies): 8 cells are the
#: coarsest that keep a core; 4000 along the half-disc arc is a wave of l = 2000 at two
#: cells per half-wave, about 35k quadrilaterals.
MIN_SURFACE_CELLS = 8
MAX_SURFACE_CELLS = 4000

_DEFAULT_SIZE = (1.0, 0.2, 1.0)

_TDIM = {"axisymmetric": 2, "plane_strain": 2, "3d": 3}


@dataclass(frozen=True)
class BodyMesh:
    """A meshed dry reference body and its named boundaries.

    Attributes
    ----------
    mesh
        The dry reference body, lengths over the dry radius ``R0``. Axisymmetric:
        ``x[0] = r >= 0``, ``x[1] = z``.
    facet_tags
        Facet markers; the values are those of ``boundaries``.
    boundaries
        Boundary name -> facet tag value: ``"surface"`` (always), ``"axis"``,
        ``"symmetry_x"``, ``"symmetry_y"``, ``"symmetry_z"``; slab ``"top"`` (the same
        value as ``"surface"``), ``"bottom"``, ``"left"``, ``"right"``, 3D ``"front"``,
        ``"back"``.
    dimension
        ``"axisymmetric"``, ``"plane_strain"`` or ``"3d"``.
    shape
        ``"sphere"``, ``"ellipsoid"``, ``"slab"`` or ``"mesh"``.
    symmetry_fraction
        The meshed part's share of the whole body's volume (axisymmetric half-disc 1.0:
        the weight ``2 pi r`` covers the revolution; plane-strain quarter disc 0.25; 3D
        octant 0.125; slab 1.0).
    description
        Human-readable summary, e.g. ``"half-disc, 224 quadrilaterals, ..."``.
    cell_tags
        Cell markers (``None`` when the file or shape has none).
    regions
        Cell group name -> tag value of ``cell_tags``: ``"body"`` and ``"medium"`` for a
        body in a confining medium (:class:`swellgrow.fem.forms.Medium`); empty or any
        other names otherwise (the whole mesh is then the body).
    """

    mesh: dolfinx.mesh.Mesh
    facet_tags: dolfinx.mesh.MeshTags
    boundaries: dict[str, int]
    dimension: str
    shape: str
    symmetry_fraction: float
    description: str
    cell_tags: Any = None
    regions: dict[str, int] = field(default_factory=dict)


def build_mesh(
    shape: str,
    dimension: str,
    refinement: int = 1,
    *,
    semi_axes: Sequence[float] = (1.0, 1.0, 1.0),
    size: Sequence[float] = _DEFAULT_SIZE,
    grading: float | None = None,
    path: str | os.PathLike[str] | None = None,
    geometry_degree: int = 2,
    surface_cells: int | None = None,
    options: dict[str, Any] | None = None,
    comm: MPI.Comm = MPI.COMM_WORLD,
) -> BodyMesh:
    """Mesh a dry reference body (collective on ``comm``).

    Parameters
    ----------
    shape
        ``"sphere"`` (unit dry radius), ``"ellipsoid"`` (the sphere mesh mapped by
        ``x -> diag(semi_axes) x``), ``"slab"`` or ``"mesh"`` (a gmsh file ``path``).
    dimension
        ``"axisymmetric"``: the half-disc ``r >= 0``, ``r^2 + z^2 <= 1`` in ``(r, z)``,
        boundaries ``surface`` (the arc) and ``axis``; ``"plane_strain"``: the quarter
        disc ``x, y >= 0`` (section of a long cylinder), ``surface``, ``symmetry_x``,
        ``symmetry_y``; ``"3d"``: the octant ``x, y, z >= 0`` of the ball, ``surface``,
        ``symmetry_x/y/z``.
    refinement
        Mesh level, an integer ``0 <= refinement <= 6``; each level halves the cell sizes.
        At level ``L`` the sphere's central block has ``n = 2^(L+1)`` cells per edge and
        the graded ring ``3n`` radial layers. Measured cells / vertices / nodes of the
        degree-2 geometry (= Q2 nodes) per level: the module's "Mesh sizes".

        Slab (axisymmetric: a disc of radius ``W`` whose ``left`` side, also named
        ``axis``, is ``r = 0``): ``3n`` layers through the thickness ``H``,
        ``ceil(2n W/H)`` cells along ``W`` (3D also ``ceil(2n D/H)`` along ``D``). A
        ``"mesh"`` file is used as it is, so only the default level 1 is accepted there.
    semi_axes
        Ellipsoid semi-axes ``(a, b, c)`` over ``R0``. Axisymmetric uses ``a`` (radial)
        and ``c`` (axial), plane strain ``a`` and ``b``. Must stay ``(1, 1, 1)`` for a
        sphere.
    size
        Slab ``(W, D, H)``: width along ``x``, depth along ``y`` (3D only) and thickness
        ``H`` (along ``x[1]`` in 2D, ``x[2]`` in 3D); the top is the free ``surface``.
    grading
        First/last cell-size ratio of the geometric layers towards the surface (the 1D
        :meth:`~swellgrow.numerics.mesh.RadialMesh.graded` meaning), ``>= 1``; ``None``
        gives :data:`DEFAULT_GRADING` (10). Sphere/ellipsoid: the ring between the
        central block and the surface; slab: the thickness.
    path
        The gmsh ``.msh`` file for ``shape="mesh"``: a single cell type of the
        dimension's topological dimension (2 or 3; 2D nodes must have ``z = 0``,
        axisymmetric ones ``r >= 0``), a physical group of cells, and named physical
        groups of facets that become ``boundaries``, one of them ``"surface"``.
        ``symmetry_fraction`` is halved for each ``symmetry_x``/``symmetry_y`` (plane
        strain, 3D) or ``symmetry_z`` (3D, axisymmetric equator) group.
    surface_cells
        Instead of ``refinement`` and ``grading`` (2D only: ``"axisymmetric"`` and
        ``"plane_strain"``): the number of cells along the whole surface, an even
        integer in [:data:`MIN_SURFACE_CELLS`, :data:`MAX_SURFACE_CELLS`] (half-disc:
        the arc from the south to the north pole; quarter disc: the quarter arc; slab:
        the top). The surface then carries a boundary layer of near-square
        quadrilaterals (the outermost as thick as it is long, up to three pairs of
        cells, each pair 1.3 times thicker inwards, at most 0.3 of the radius or
        thickness deep; see :func:`swellgrow.fem.gmsh_shapes.layer_plan`) and the core
        is unstructured quadrilaterals whose size grows from the layer's by 0.3 per
        unit distance up to 0.15. The body is meshed at half the resolution (a
        transfinite layer, frontal-Delaunay triangles in the core) and every cell split
        into quadrilaterals, hence "even" and "pairs". This resolves short
        surface waves (a wave of degree ``l`` needs ``surface_cells >= 2 l``) without
        the long thin cells of the graded ring, whose stiffness is too low for such
        waves (:mod:`swellgrow.fem.stability`). Sizes and the measured check on the
        compressed disc: the module's "Mesh sizes".

    geometry_degree
        1 (straight-sided cells) or 2 (curved, isoparametric with Q2 fields: the polygonal
        approximation's volume error on the sphere drops from ``O(h^2)`` to ``O(h^4)``).
        Ignored for the slab (straight) and a file (its own order).
    options
        The keywords of a body in a medium (``"film"``, ``"inclusion"``: see
        :data:`MEDIUM_SHAPES` and the modules :data:`MEDIUM_MODULES` names); refused
        for other shapes.
    comm
        The communicator the mesh is distributed over.

    Returns
    -------
    BodyMesh

    Raises
    ------
    ParameterError
        If an argument is invalid, or a mesh file is missing, unreadable or lacks what is
        needed (the message names what was found).
    """
    shape, dimension, axes, extent, grading = _checked(
        shape,
        dimension,
        refinement,
        semi_axes,
        size,
        grading,
        geometry_degree,
        surface_cells,
        path,
        options,
        comm,
    )
    if shape in MEDIUM_SHAPES:
        return _medium_shape(shape, dimension, refinement, geometry_degree, options or {}, comm)
    if shape == "mesh":
        if refinement != 1:
            raise ParameterError(
                f"a mesh file is used as it is; refinement must stay 1, got {refinement}"
                " (refine the .msh file itself)"
            )
        return _read_msh(os.fspath(path), dimension, comm)
    if surface_cells is not None:
        plan = _layered_plan(shape, dimension, int(surface_cells), extent, geometry_degree)
    elif shape == "slab":
        plan = _slab_plan(dimension, refinement, extent, grading)
    else:
        plan = _ball_plan(dimension, refinement, grading, geometry_degree)
    tdim = _TDIM[dimension]
    data = _model_on_root(comm, tdim, plan.make, f"meshing the {shape} ({dimension})")
    return _body_mesh(data, shape, dimension, axes, plan)


@dataclass(frozen=True)
class _Plan:
    """How a built-in body is meshed: ``make()`` fills the gmsh model (rank 0)."""

    make: Callable[[], str]
    what: str
    fraction: float
    degree: int


def _checked(
    shape: str,
    dimension: str,
    refinement: object,
    semi_axes: Sequence[float],
    size: Sequence[float],
    grading: float | None,
    geometry_degree: int,
    surface_cells: int | None,
    path: object,
    options: dict[str, Any] | None,
    comm: object,
) -> tuple[str, str, tuple[float, float, float], tuple[float, float, float], float]:
    """:func:`build_mesh`'s arguments checked: ``(shape, dimension, axes, size, grading)``."""
    shape, dimension = (
        _check_choice("shape", shape, SHAPES),
        _check_choice("dimension", dimension, DIMENSIONS),
    )
    if isinstance(refinement, bool) or not isinstance(refinement, int | np.integer):
        raise ParameterError(f"refinement must be an integer, got {refinement!r}")
    if not 0 <= refinement <= MAX_REFINEMENT:
        raise ParameterError(f"refinement must be in [0, {MAX_REFINEMENT}], got {refinement}")
    axes = _positive_triple("semi_axes", semi_axes)
    extent = _positive_triple("size", size)
    if surface_cells is not None:
        _check_surface_cells(surface_cells, shape, dimension, int(refinement), grading)
    if grading is None:
        grading = DEFAULT_GRADING
    if isinstance(grading, bool) or not isinstance(grading, int | float | np.floating):
        raise ParameterError(f"grading must be a number >= 1, got {grading!r}")
    if not (math.isfinite(grading) and grading >= 1.0):
        raise ParameterError(f"grading must be a finite number >= 1, got {grading!r}")
    if geometry_degree not in (1, 2) or isinstance(geometry_degree, bool):
        raise ParameterError(f"geometry_degree must be 1 or 2, got {geometry_degree!r}")
    if not isinstance(comm, MPI.Comm):
        raise ParameterError(f"comm must be an mpi4py communicator, got {comm!r}")
    if shape == "sphere" and axes != (1.0, 1.0, 1.0):
        raise ParameterError(
            f"a sphere has unit semi_axes, got {axes}; use shape='ellipsoid' to stretch it"
        )
    if shape in ("slab", "mesh") and axes != (1.0, 1.0, 1.0):
        raise ParameterError(f"semi_axes apply to shape='ellipsoid' only, not {shape!r}")
    if shape != "slab" and extent != _DEFAULT_SIZE:
        raise ParameterError(f"size applies to shape='slab' only, not {shape!r}")
    if (path is None) != (shape != "mesh"):
        raise ParameterError(
            "path is required for shape='mesh' and only allowed there, "
            f"got shape={shape!r}, path={path!r}"
        )
    if options is not None and shape not in MEDIUM_SHAPES:
        raise ParameterError(f"options apply to shapes {sorted(MEDIUM_SHAPES)}, not {shape!r}")
    if shape in MEDIUM_SHAPES and (
        surface_cells is not None or axes != (1.0, 1.0, 1.0) or extent != _DEFAULT_SIZE
    ):
        raise ParameterError(
            f"shape={shape!r} takes refinement and options only (not surface_cells, "
            "semi_axes or size)"
        )
    return shape, dimension, axes, extent, float(grading)


def _layered_plan(
    shape: str,
    dimension: str,
    cells: int,
    extent: tuple[float, float, float],
    geometry_degree: int,
) -> _Plan:
    """A 2D body with ``cells`` along its surface: a boundary layer and an unstructured core."""
    if shape == "slab":
        width, _, thick = extent
        layered = partial(gmsh_shapes.layered_rectangle, width, thick, cells)
        what = f"slab {width:g} x {thick:g}"
        fraction, degree = 1.0, 1
        plan = gmsh_shapes.layer_plan(width, cells, thick)
    else:
        part = "half" if dimension == "axisymmetric" else "quarter"
        layered = partial(gmsh_shapes.layered_disc, part, cells)
        what = "half-disc" if part == "half" else "quarter disc"
        fraction, degree = (1.0 if part == "half" else 0.25), geometry_degree
        plan = gmsh_shapes.layer_plan(math.pi / (1 if part == "half" else 2), cells, 1.0)
    what += (
        f", {cells} surface cells, {plan.layers} boundary layers from "
        f"{plan.first:.3g} thick growing {plan.ratio:g}x per pair inwards, unstructured core"
    )
    return _Plan(partial(layered, degree), what, fraction, degree)


def _slab_plan(
    dimension: str, refinement: int, extent: tuple[float, float, float], grading: float
) -> _Plan:
    """A block-structured slab, its layers graded towards the top."""
    level = 2 ** (refinement + 1)
    width, depth, thick = extent
    layers = 3 * level
    along = [max(1, math.ceil(2 * level * width / thick))]
    box = [width]
    if _TDIM[dimension] == 3:
        along.append(max(1, math.ceil(2 * level * depth / thick)))
        box.append(depth)
    if math.prod(along) * layers > MAX_SLAB_CELLS:
        raise ParameterError(
            f"size {extent} at refinement {refinement} would need {along} x {layers} cells"
            f" (more than {MAX_SLAB_CELLS:g}); a thin slab needs a lower refinement"
        )
    model = gmsh_shapes.box_model([*box, thick], [*along, layers], grading)
    cells = "x".join(str(c) for c in along)
    what = f"slab {' x '.join(f'{v:g}' for v in [*box, thick])}, {cells} cells along"
    what += f", {layers} layers graded {grading:g}:1 to the top"
    return _Plan(_builder(model, 1), what, 1.0, 1)


def _ball_plan(dimension: str, refinement: int, grading: float, geometry_degree: int) -> _Plan:
    """The sphere's symmetric part: a central block and a ring graded to the surface."""
    n = 2 ** (refinement + 1)
    m = 3 * n
    if dimension == "axisymmetric":
        model = gmsh_shapes.disc_model("half", n, m, grading)
        what, fraction = "half-disc", 1.0
    elif dimension == "plane_strain":
        model = gmsh_shapes.disc_model("quarter", n, m, grading)
        what, fraction = "quarter disc", 0.25
    else:
        model = gmsh_shapes.octant_model(n, m, grading)
        what, fraction = "ball octant", 0.125
    what += f", core {n} cells/edge, {m} radial layers graded {grading:g}:1"
    return _Plan(_builder(model, geometry_degree), what, fraction, geometry_degree)


def _builder(model: Any, degree: int) -> Callable[[], str]:
    """``make()`` of a block-structured gmsh model: build it at geometry ``degree``."""

    def make() -> str:
        model.build(degree)
        return ""

    return make


def _body_mesh(
    data: dolfinx.io.gmsh.MeshData,
    shape: str,
    dimension: str,
    axes: tuple[float, float, float],
    plan: _Plan,
) -> BodyMesh:
    """The :class:`BodyMesh` of a built-in body meshed by ``plan`` (an ellipsoid mapped)."""
    tdim = _TDIM[dimension]
    msh, what = data.mesh, plan.what
    if shape == "ellipsoid":
        # An affine map of the nodes: topology, and so the facet tags, are unchanged.
        scale = {"axisymmetric": (axes[0], axes[2]), "plane_strain": axes[:2], "3d": axes}
        msh.geometry.x[:, :tdim] *= np.asarray(scale[dimension])
        what = "ellipsoid " + " x ".join(f"{v:g}" for v in scale[dimension]) + ", " + what
    boundaries = {
        name: int(group.tag)
        for name, group in data.physical_groups.items()
        if group.dim == tdim - 1
    }
    if shape == "slab":
        boundaries["surface"] = boundaries["top"]
        if dimension == "axisymmetric":  # the slab is a disc; its left side is the axis
            boundaries["axis"] = boundaries["left"]
    n_cells = msh.topology.index_map(tdim).size_global
    kind = "quadrilaterals" if tdim == 2 else "hexahedra"
    what += f"; {n_cells} {kind}, geometry degree {plan.degree}"
    return BodyMesh(msh, data.facet_tags, boundaries, dimension, shape, plan.fraction, what)


def _groups(data: dolfinx.io.gmsh.MeshData, dim: int) -> dict[str, int]:
    return {name: int(g.tag) for name, g in data.physical_groups.items() if g.dim == dim}


def _fraction(dimension: str, boundaries: dict[str, int]) -> float:
    """The meshed share of the whole body: half for each symmetry plane it is cut by."""
    counted = {"axisymmetric": ("symmetry_z",), "plane_strain": ("symmetry_x", "symmetry_y")}
    planes = counted.get(dimension, ("symmetry_x", "symmetry_y", "symmetry_z"))
    return 0.5 ** sum(b in boundaries for b in planes)


def _medium_shape(
    shape: str,
    dimension: str,
    refinement: int,
    degree: int,
    options: dict[str, Any],
    comm: MPI.Comm,
) -> BodyMesh:
    """A body in a confining medium, meshed by its module of :data:`MEDIUM_MODULES`."""
    if not isinstance(options, dict):
        raise ParameterError(f"options must be a table of keywords, got {options!r}")
    module = importlib.import_module(MEDIUM_MODULES[shape])
    tdim = _TDIM[dimension]
    # the builder checks its own keywords (a ParameterError) before gmsh starts
    checked = getattr(module, "check_options", None)
    if checked is not None:
        options = checked(dimension, dict(options))

    def make() -> str:
        return module.make_model(dimension, refinement, degree, **options)

    data = _model_on_root(comm, tdim, make, f"meshing the {shape} ({dimension})")
    boundaries = _groups(data, tdim - 1)
    regions = _groups(data, tdim)
    missing = [name for name in ("body", "medium") if name not in regions]
    if missing or "surface" not in boundaries:
        raise ParameterError(
            f"{MEDIUM_MODULES[shape]}.make_model made no group {missing or 'surface'}"
        )
    n_cells = data.mesh.topology.index_map(tdim).size_global
    opts = ", ".join(
        f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in options.items()
    )
    what = f"{shape} ({opts or 'defaults'}), level {refinement}; {n_cells} cells"
    return BodyMesh(
        data.mesh,
        data.facet_tags,
        boundaries,
        dimension,
        shape,
        _fraction(dimension, boundaries),
        what,
        data.cell_tags,
        regions,
    )


def _check_surface_cells(
    cells: object, shape: str, dimension: str, refinement: int, grading: object
) -> None:
    if isinstance(cells, bool) or not isinstance(cells, int | np.integer):
        raise ParameterError(f"surface_cells must be an integer, got {cells!r}")
    if not (MIN_SURFACE_CELLS <= cells <= MAX_SURFACE_CELLS and cells % 2 == 0):
        raise ParameterError(
            f"surface_cells must be an even integer in [{MIN_SURFACE_CELLS}, "
            f"{MAX_SURFACE_CELLS}] (every cell of a half as fine mesh is split), got {cells}"
        )
    if dimension == "3d":
        raise ParameterError(
            "surface_cells is implemented for the 2D bodies (axisymmetric, plane_strain) "
            "only; the 3D octant takes refinement and grading"
        )
    if shape == "mesh":
        raise ParameterError("surface_cells does not apply to shape='mesh' (the file is the mesh)")
    if refinement != 1 or grading is not None:
        raise ParameterError(
            "surface_cells replaces refinement and grading; leave them at their defaults"
            f" (got refinement={refinement}, grading={grading!r})"
        )


def _check_choice(name: str, value: object, choices: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ParameterError(f"{name} must be one of {', '.join(choices)}; got {value!r}")
    return value


def _positive_triple(name: str, value: object) -> tuple[float, float, float]:
    try:
        triple = tuple(float(v) for v in value)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be three positive numbers, got {value!r}") from None
    if len(triple) != 3 or not all(math.isfinite(v) and v > 0 for v in triple):
        raise ParameterError(f"{name} must be three positive finite numbers, got {value!r}")
    return triple  # type: ignore[return-value]


@contextmanager
def _gmsh_model() -> Iterator[None]:
    """A fresh, silent gmsh model; leaves a caller's gmsh session as it was."""
    own = not gmsh.isInitialized()
    if own:
        # Not interruptible: gmsh must not take over the process's SIGINT handler.
        gmsh.initialize(readConfigFiles=False, interruptible=False)
    previous = gmsh.model.getCurrent()
    options = (
        "General.Terminal",
        "Mesh.SecondOrderIncomplete",
        "Mesh.Algorithm",
        "Mesh.RecombinationAlgorithm",
        "Mesh.MeshSizeFromPoints",
        "Mesh.MeshSizeFromCurvature",
        "Mesh.MeshSizeExtendFromBoundary",
        "Mesh.SubdivisionAlgorithm",
    )
    saved = {key: gmsh.option.getNumber(key) for key in options}
    gmsh.option.setNumber("General.Terminal", 0)
    name = f"swellgrow-{uuid.uuid4().hex}"
    gmsh.model.add(name)
    try:
        yield
    finally:
        if own:
            gmsh.finalize()
        else:
            gmsh.model.setCurrent(name)
            gmsh.model.remove()
            for key, value in saved.items():
                gmsh.option.setNumber(key, value)
            if previous in gmsh.model.list():
                gmsh.model.setCurrent(previous)


def _model_on_root(
    comm: MPI.Comm, tdim: int, make: Callable[[], str], what: str
) -> dolfinx.io.gmsh.MeshData:
    """Fill a gmsh model with ``make()`` on rank 0 and distribute it over ``comm``.

    ``make`` returns what is wrong ('' if nothing). A problem or a gmsh error on rank 0
    is broadcast first, so every rank raises the same ``ParameterError`` instead of the
    other ranks waiting for a mesh that never comes.
    """
    with ExitStack() as stack:
        problem = ""
        if comm.rank == 0:
            stack.enter_context(_gmsh_model())
            try:
                problem = make()
            except Exception as err:  # gmsh raises a bare Exception with its last error
                problem = f"gmsh failed ({err})"
        problem = comm.bcast(problem, root=0)
        if problem:
            raise ParameterError(f"{what}: {problem}")
        try:
            return dolfinx.io.gmsh.model_to_mesh(
                gmsh.model if comm.rank == 0 else None, comm, 0, gdim=tdim
            )
        except RuntimeError as err:  # raised on every rank (dolfinx broadcasts its checks)
            raise ParameterError(f"{what}: {err}") from None


def _read_msh(path: str, dimension: str, comm: MPI.Comm) -> BodyMesh:
    """Read and check a gmsh file on rank 0; distribute it (see :func:`build_mesh`)."""
    tdim = _TDIM[dimension]
    info: dict[str, object] = {}
    data = _model_on_root(
        comm, tdim, lambda: _load_and_check(path, dimension, info), f"mesh file {path!r}"
    )
    info = comm.bcast(info, root=0)
    boundaries = _groups(data, tdim - 1)
    regions = _groups(data, tdim)
    n_cells = data.mesh.topology.index_map(tdim).size_global
    what = (
        f"mesh file {os.path.basename(path)}: {n_cells} {info['cell']} cells, "
        f"boundaries {', '.join(sorted(boundaries))}"
    )
    if "medium" in regions:
        what += f", cell groups {', '.join(sorted(regions))}"
    fraction = _fraction(dimension, boundaries)
    return BodyMesh(
        data.mesh,
        data.facet_tags,
        boundaries,
        dimension,
        "mesh",
        fraction,
        what,
        data.cell_tags,
        regions,
    )


def _load_and_check(path: str, dimension: str, info: dict[str, object]) -> str:
    """Merge ``path`` into the current gmsh model; return what is wrong with it, or ''."""
    tdim = _TDIM[dimension]
    if not os.path.isfile(path):
        return "no such file"
    try:
        gmsh.merge(path)
    except Exception as err:  # gmsh raises a bare Exception with its last error
        return f"gmsh cannot read it ({err})"
    dim = gmsh.model.getDimension()
    if dim != tdim:
        return f"it is {dim}-dimensional, {dimension} needs {tdim}-dimensional cells"
    groups = gmsh.model.getPhysicalGroups()
    named = {gmsh.model.getPhysicalName(d, t): (d, t) for d, t in groups}
    found = (
        ", ".join(f"{n or '(unnamed)'} (dim {d})" for n, (d, _) in sorted(named.items())) or "none"
    )
    if not any(d == tdim for d, _ in groups):
        return f"no physical group of {tdim}D cells; physical groups found: {found}"
    types = gmsh.model.mesh.getElementTypes(dim=tdim)
    if len(types) != 1:
        names = [gmsh.model.mesh.getElementProperties(t)[0] for t in types]
        return f"it needs one cell type, found {names or 'none'}"
    info["cell"] = gmsh.model.mesh.getElementProperties(types[0])[0]
    if named.get("surface", (None,))[0] != tdim - 1:
        return f"no physical group 'surface' of dimension {tdim - 1}; found: {found}"
    if any(d == tdim - 1 and not gmsh.model.getPhysicalName(d, t) for d, t in groups):
        return f"every boundary physical group needs a name; found: {found}"
    _, coords, _ = gmsh.model.mesh.getNodes()
    xyz = coords.reshape(-1, 3)
    scale = float(np.abs(xyz).max()) if xyz.size else 1.0
    if tdim == 2 and np.abs(xyz[:, 2]).max(initial=0.0) > 1e-12 * scale:
        return "a 2D mesh must lie in the plane z = 0"
    if dimension == "axisymmetric" and xyz[:, 0].min(initial=0.0) < -1e-12 * scale:
        return f"axisymmetric meshes need r = x >= 0, found x = {xyz[:, 0].min():g}"
    # dolfinx expects node tags 1..N without gaps.
    gmsh.model.mesh.renumberNodes()
    gmsh.model.mesh.renumberElements()
    return ""
