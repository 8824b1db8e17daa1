"""The ``[geometry]`` table of a finite-element scenario: which body, which walls.

Only ``model = "fem"`` reads it (:mod:`swellgrow.models.fem`); the other models
refuse it (:data:`swellgrow.scenario.model_rules.OPTIONAL_SCENARIO_KEYS`).  Lengths
are in units of the dry reference length ``R0`` (the sphere's dry radius), as every
length of the dimensionless theory (section 4.5)::

    [geometry]
    shape = "ellipsoid"          # "sphere", "ellipsoid", "slab" or "mesh"
    dimension = "axisymmetric"   # "axisymmetric", "plane_strain" or "3d"
    refinement = 1               # mesh level, integer >= 0
    grading = 10.0               # optional: size ratio of the inner to the surface cells
    # surface_cells = 400        # instead of refinement/grading (2D): near-square cells
    semi_axes = [1.0, 1.0, 1.5]  # ellipsoid: along x, y, z (axisymmetric: a = b, z the axis)
    # wall_rounding = 0.5        # optional: the walls below are one box, its edges and
                                 # corners rounded to this radius (normals orthogonal or opposite)

    [[geometry.walls]]           # a rigid frictionless plane; the body stays on the side
    point = [0.0, -1.2]          # the normal points to
    normal = [0.0, 1.0]

``semi_axes = [a, b, c]`` gives an ellipsoid; axisymmetric bodies use ``a`` (radial,
so ``b = a``) and ``c`` (axial), plane strain (the section of a long elliptic
cylinder) ``a`` and ``b``.  ``size = [W, D, H]`` gives a slab: width ``W`` along x,
depth ``D`` along y (3D only: not used in 2D), thickness ``H`` along the last
coordinate, the top being its loaded surface.  ``path`` names a gmsh ``.msh`` file
with named boundaries (relative to the scenario file's folder), used as it is (no
``refinement`` or ``grading``).  ``surface_cells`` (2D bodies only, an even integer
from 8 to 4000, instead of ``refinement`` and ``grading``) is the number of cells along the
whole surface (the half-disc's arc from pole to pole, the quarter disc's arc, the
slab's top): a boundary layer of near-square cells over a coarse core, for short
surface waves.  The meshes are those of
``swellgrow.fem.meshes.build_mesh`` (its docstring lists the cells per level).
Points and normals have the coordinates of the mesh: ``(r, z)`` axisymmetric (where
a wall is a plane ``z = const`` or, with the normal ``[-1, 0]`` or ``[1, 0]``, the
cylinder ``r = const``),
``(x, y)`` in plane strain, ``(x, y, z)`` in 3D; a wall acts on the meshed part of
a symmetric body, so it is mirrored by the symmetry planes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from swellgrow.errors import ParameterError
from swellgrow.physics.bodies import DIMENSIONS, MEDIUM_SHAPES, SHAPES
from swellgrow.physics.walls import check_wall_rounding
from swellgrow.scenario.units import short_repr

__all__ = [
    "DIMENSIONS",
    "MEDIUM_SHAPES",
    "SHAPES",
    "GeometrySpec",
    "MediumSpec",
    "WallSpec",
    "parse_geometry",
]

#: highest ``geometry.refinement`` (that of ``swellgrow.fem.meshes``): each level halves
#: the cell sizes, level 3 of the 3D octant is already 340k nodes
MAX_REFINEMENT = 6
#: largest ``geometry.grading`` (the spherical model's ``[mesh] grading`` bound)
MAX_GRADING = 1e6
#: bounds of ``geometry.surface_cells`` (those of ``swellgrow.fem.meshes``, not imported:
#: the scenario layer needs no DOLFINx)
MIN_SURFACE_CELLS = 8
MAX_SURFACE_CELLS = 4000


@dataclass(frozen=True)
class WallSpec:
    """``[[geometry.walls]]``: a rigid frictionless plane, ``(x - point) . normal >= 0`` allowed.

    ``normal`` is a unit vector (the reader normalises it), pointing into the side
    the body may occupy.
    """

    point: tuple[float, ...]
    normal: tuple[float, ...]


@dataclass(frozen=True)
class MediumSpec:
    """``[geometry.medium]``: the confining material bonded to the body (eq:confinefreener).

    ``Gc_over_G``: its shear modulus over the body's ``G``; ``n``: its stiffening
    (0: neo-Hookean).  See :class:`swellgrow.fem.forms.Medium`.
    """

    Gc_over_G: float
    n: float = 0.0


@dataclass(frozen=True)
class GeometrySpec:
    """``[geometry]``: the body of a finite-element scenario (lengths over ``R0``).

    ``shape`` and ``dimension`` are one of :data:`SHAPES` and :data:`DIMENSIONS`;
    ``refinement`` the mesh level; ``grading`` the cell size ratio towards the surface
    (``None``: the mesh builder's default); ``surface_cells`` the cells along the
    surface of a surface-resolved 2D mesh (``None``: the level-``refinement`` mesh);
    ``semi_axes`` the ellipsoid's (``None`` otherwise); ``size`` the slab's
    ``(W, D, H)``; ``path`` the absolute path of a ``.msh`` file; ``walls`` the rigid
    planes; ``wall_rounding`` the radius to which the box they make is rounded at its
    edges and corners (0: sharp, each wall on its own).  The diffusion condition of the
    surface (eq:mu_Bc or eq:flux_Bc):
    ``surface_mu_bar`` the chemical potential ``(mu - mu_0^f)/mu*`` held there (default
    0, the bath), or ``surface_flux`` the outward diffusive volume flux per unit dry area
    in units of ``D/R0`` (then ``mu`` is free there; 0 seals the body).
    ``options``: the keywords of a body in a medium (``shape = "film"`` or
    ``"inclusion"``, checked by its mesh builder), ``medium`` the medium (required for
    those shapes, and for a ``.msh`` file with cells named ``"medium"``).
    """

    shape: str
    dimension: str
    refinement: int = 1
    grading: float | None = None
    semi_axes: tuple[float, float, float] | None = None
    size: tuple[float, float, float] | None = None
    path: str | None = None
    walls: tuple[WallSpec, ...] = ()
    wall_rounding: float = 0.0
    surface_cells: int | None = None
    surface_mu_bar: float | None = 0.0
    surface_flux: float | None = None
    options: dict[str, float] | None = None
    medium: MediumSpec | None = None

    @property
    def coordinates(self) -> int:
        """Number of coordinates of a point of the mesh (2, or 3 in 3D)."""
        return 3 if self.dimension == "3d" else 2

    def mesh_arguments(self) -> dict[str, Any]:
        """The keywords of ``swellgrow.fem.meshes.build_mesh`` for this body."""
        kwargs: dict[str, Any] = dict(shape=self.shape, dimension=self.dimension)
        if self.surface_cells is not None:
            kwargs["surface_cells"] = self.surface_cells
        else:
            kwargs["refinement"] = self.refinement
        if self.grading is not None:
            kwargs["grading"] = self.grading
        if self.semi_axes is not None:
            kwargs["semi_axes"] = self.semi_axes
        if self.size is not None:
            kwargs["size"] = self.size
        if self.path is not None:
            kwargs["path"] = self.path
        if self.shape in MEDIUM_SHAPES:
            kwargs["options"] = dict(self.options or {})
        return kwargs


def parse_geometry(sec: Any, base_dir: str | Path | None = None) -> GeometrySpec:
    """Read ``[geometry]`` from ``sec``, a :class:`~swellgrow.scenario.reader.TomlTable`.

    Every problem raises the table's error type (``ScenarioError`` for scenarios),
    one line naming the key.  ``base_dir``: the folder a relative ``path`` is taken
    from (the scenario file's; ``None``: the working directory).
    """
    shape = sec.string("shape", SHAPES)
    dimension = sec.string("dimension", DIMENSIONS)
    if shape == "mesh" and sec.has("refinement"):
        raise sec.error(
            "refinement", 'does not apply to shape = "mesh" (the file is used as it is)'
        )
    refinement = sec.integer("refinement", 1, low=0, high=MAX_REFINEMENT)
    grading = None
    if sec.has("grading"):
        if shape == "mesh":
            raise sec.error("grading", 'does not apply to shape = "mesh" (the file is the mesh)')
        grading = sec.number(
            "grading",
            low=1,
            high=MAX_GRADING,
            allowed=f"1 <= grading <= {MAX_GRADING:g} (inner cell size / surface cell size)",
        )
    surface_cells = _surface_cells(sec, shape, dimension) if sec.has("surface_cells") else None
    semi_axes = _semi_axes(sec, shape, dimension)
    size = _size(sec, shape)
    path = _path(sec, shape, base_dir)
    n_coord = 3 if dimension == "3d" else 2
    walls = _walls(sec, dimension, n_coord) if sec.has("walls") else ()
    wall_rounding = _wall_rounding(sec, walls) if sec.has("wall_rounding") else 0.0
    surface_mu_bar, surface_flux = _surface_condition(sec)
    options = _options(sec, shape)
    medium = _medium(sec, shape)
    sec.finish()
    return GeometrySpec(
        shape=shape,
        dimension=dimension,
        refinement=refinement,
        grading=grading,
        semi_axes=semi_axes,
        size=size,
        path=path,
        walls=walls,
        wall_rounding=wall_rounding,
        surface_cells=surface_cells,
        surface_mu_bar=surface_mu_bar,
        surface_flux=surface_flux,
        options=options,
        medium=medium,
    )


def _options(sec: Any, shape: str) -> dict[str, Any] | None:
    """``[geometry.options]``: numbers, booleans or words for the mesh builder of a medium shape.

    Only their types are checked here; their names and values are the builder's
    (``swellgrow.fem.mesh_film``, ``swellgrow.fem.mesh_inclusion``), checked when the
    mesh is made.
    """
    if not sec.has("options"):
        return {} if shape in MEDIUM_SHAPES else None
    if shape not in MEDIUM_SHAPES:
        raise sec.error(
            "options", f"applies to shape = {' or '.join(MEDIUM_SHAPES)}, not {shape!r}"
        )
    raw = sec.raw("options")
    if not isinstance(raw, dict):
        raise sec.error("options", f"expected a table of numbers, got {short_repr(raw)}")
    table = type(sec)(sec.key("options"), raw, where=sec.where)
    out: dict[str, Any] = {}
    for key, value in raw.items():
        table.raw(key)
        if isinstance(value, bool | str):
            out[key] = value
        else:
            out[key] = table.check_number(key, value)
    table.finish()
    return out


def _medium(sec: Any, shape: str) -> MediumSpec | None:
    """``[geometry.medium]``: required for the medium shapes, allowed for a mesh file."""
    if not sec.has("medium"):
        if shape in MEDIUM_SHAPES:
            raise sec.error("medium", f'missing (shape = "{shape}" grows in a confining medium)')
        return None
    if shape not in MEDIUM_SHAPES + ("mesh",):
        raise sec.error(
            "medium", f"applies to shapes {', '.join(MEDIUM_SHAPES)} and mesh, not {shape!r}"
        )
    raw = sec.raw("medium")
    if not isinstance(raw, dict):
        raise sec.error("medium", f"expected a table (Gc_over_G, n), got {short_repr(raw)}")
    table = type(sec)(sec.key("medium"), raw, where=sec.where)
    gc = table.number("Gc_over_G", low=0, low_open=True, allowed="G_c/G > 0 (finite)")
    n = table.number("n", 0.0, low=0, high=1, allowed="0 <= n <= 1")
    table.finish()
    return MediumSpec(Gc_over_G=gc, n=n)


def _surface_condition(sec: Any) -> tuple[float | None, float | None]:
    """``(surface_mu_bar, surface_flux)``: one of them, the bath (0, None) by default."""
    if sec.has("surface_flux"):
        if sec.has("surface_mu_bar"):
            raise sec.error(
                "surface_flux",
                "give either surface_mu_bar (mu held) or surface_flux (a given flux), not both",
            )
        flux = sec.number("surface_flux", allowed="a finite outward flux in units of D/R0")
        return None, flux
    mu = sec.number(
        "surface_mu_bar", 0.0, high=0.0, allowed="(mu - mu_0^f)/mu* <= 0 (the bath is 0)"
    )
    return mu, None


def _surface_cells(sec: Any, shape: str, dimension: str) -> int:
    """``surface_cells``: the other mesh keys are refused next to it, and so is 3D."""
    for other in ("refinement", "grading"):
        if sec.has(other):
            raise sec.error(
                "surface_cells", f"replaces {other}; give one of surface_cells and {other}"
            )
    if shape == "mesh":
        raise sec.error("surface_cells", 'does not apply to shape = "mesh" (the file is the mesh)')
    if dimension == "3d":
        raise sec.error(
            "surface_cells",
            'is for the 2D bodies (dimension = "axisymmetric" or "plane_strain"); '
            "3D meshes take refinement and grading",
        )
    cells = sec.integer("surface_cells", low=MIN_SURFACE_CELLS, high=MAX_SURFACE_CELLS)
    if cells % 2:
        # the mesh is made half as fine and every cell split in two along the surface
        raise sec.error("surface_cells", f"must be even, got {cells}")
    return cells


def _only_for(sec: Any, key: str, shape: str, wanted: str) -> bool:
    """``key`` is given; refused unless ``shape`` is ``wanted``; required for ``wanted``."""
    if sec.has(key) and shape != wanted:
        raise sec.error(key, f'applies to shape = "{wanted}" only, not "{shape}"')
    if shape == wanted and not sec.has(key):
        raise sec.error(key, f'missing (required for shape = "{wanted}")')
    return sec.has(key)


def _triple(sec: Any, key: str, what: str) -> tuple[float, float, float]:
    raw = sec.raw(key)
    if not isinstance(raw, list) or len(raw) != 3:
        raise sec.error(key, f"expected a list of three numbers {what}, got {short_repr(raw)}")
    values = tuple(
        sec.check_number(key, v, i, low=0, low_open=True, allowed="a length > 0 (units of R0)")
        for i, v in enumerate(raw)
    )
    return values  # type: ignore[return-value]


def _semi_axes(sec: Any, shape: str, dimension: str) -> tuple[float, float, float] | None:
    if not _only_for(sec, "semi_axes", shape, "ellipsoid"):
        return None
    a, b, c = _triple(sec, "semi_axes", "[a, b, c] along x, y, z")
    if dimension == "axisymmetric" and a != b:
        raise sec.error(
            "semi_axes",
            f"an axisymmetric ellipsoid has a = b (z is the axis), got {short_repr([a, b, c])}",
        )
    return (a, b, c)


def _size(sec: Any, shape: str) -> tuple[float, float, float] | None:
    if not _only_for(sec, "size", shape, "slab"):
        return None
    return _triple(sec, "size", "[W, D, H] along x, y, z")


def _path(sec: Any, shape: str, base_dir: str | Path | None) -> str | None:
    if not _only_for(sec, "path", shape, "mesh"):
        return None
    raw = sec.string("path")
    path = Path(raw).expanduser()
    if not path.is_absolute():
        path = Path(base_dir if base_dir is not None else Path.cwd()) / path
    if path.suffix.lower() != ".msh":
        raise sec.error("path", f"{short_repr(raw)} is not a gmsh .msh file")
    if not path.is_file():
        raise sec.error("path", f"{short_repr(raw)}: file not found (looked for {path})")
    return str(path.resolve())


def _vector(table: Any, key: str, n: int, dimension: str) -> tuple[float, ...]:
    raw = table.raw(key)
    names = "[r, z]" if dimension == "axisymmetric" else "[x, y]" if n == 2 else "[x, y, z]"
    if not isinstance(raw, list) or len(raw) != n:
        raise table.error(key, f"expected {n} numbers {names} ({dimension}), got {short_repr(raw)}")
    return tuple(float(table.check_number(key, v, i)) for i, v in enumerate(raw))


def _wall_rounding(sec: Any, walls: tuple[WallSpec, ...]) -> float:
    rho = sec.number("wall_rounding", low=0, allowed="a radius >= 0 in units of R0")
    if not walls:
        raise sec.error("wall_rounding", "rounds the walls' box: give [[geometry.walls]]")
    try:
        check_wall_rounding([w.normal for w in walls], rho)
    except ParameterError as exc:
        raise sec.error("wall_rounding", str(exc).removeprefix("wall rounding: ")) from None
    return float(rho)


def _walls(sec: Any, dimension: str, n: int) -> tuple[WallSpec, ...]:
    raw = sec.raw("walls")
    if not isinstance(raw, list) or not raw:
        raise sec.error(
            "walls", f"expected [[geometry.walls]] tables (point, normal), got {short_repr(raw)}"
        )
    walls = []
    for i, item in enumerate(raw):
        table = type(sec)(sec.key("walls", i), item, where=sec.where)
        point = _vector(table, "point", n, dimension)
        normal = _vector(table, "normal", n, dimension)
        table.finish()
        length = math.hypot(*normal)
        if not length > 0:
            raise table.error("normal", "must not be zero (it says which side the body is on)")
        normal = tuple(v / length for v in normal)
        if dimension == "axisymmetric" and normal[0] != 0.0 and normal[1] != 0.0:
            # a line of the (r, z) half-plane oblique to the axis is a cone about it
            raise table.error(
                "normal",
                f"{short_repr(list(normal))}: a wall of an axisymmetric body is a plane "
                "perpendicular to the axis (normal = [0, 1] or [0, -1]) or a cylinder about "
                "it (normal = [-1, 0]: the body inside r = point[0]; [1, 0]: outside)",
            )
        walls.append(WallSpec(point=point, normal=normal))
    return tuple(walls)
