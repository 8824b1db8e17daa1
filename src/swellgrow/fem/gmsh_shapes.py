"""Block-structured (transfinite) gmsh models of the reference bodies.

Each body is a few logically rectangular blocks (quadrilateral patches in 2D, hexahedral
blocks in 3D) meshed by transfinite interpolation and recombined, so every cell is a
quadrilateral or a hexahedron. Curved sphere boundaries are great-circle arcs about the
origin. Radial (or through-thickness) block edges carry a geometric "Progression" so the
cells shrink towards the free surface, as :meth:`swellgrow.numerics.mesh.RadialMesh.graded`
does in 1D: the surface develops a thin rim (section 5.4 of the paper) that must be resolved.

Only :mod:`gmsh` is used here; the caller owns ``gmsh.initialize``/``finalize`` and the
conversion to DOLFINx (:mod:`swellgrow.fem.meshes`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import gmsh

__all__ = [
    "CORE_SIZE",
    "CORE_SLOPE",
    "LAYER_RATIO",
    "MAX_LAYER_DEPTH",
    "MAX_LAYER_PAIRS",
    "BlockModel",
    "LayerPlan",
    "Point",
    "box_model",
    "core_half_width",
    "disc_model",
    "layer_plan",
    "layered_disc",
    "layered_rectangle",
    "octant_model",
    "quarter_disc",
    "ring_ratio",
]

Point = tuple[float, ...]


@dataclass
class BlockModel:
    """A small block-structured geometry, described by named corner points.

    Edges are keyed by the unordered pair of their end points; faces by the set of their
    four corners. ``edge`` stores each edge once, in the orientation it was first given,
    which is the orientation its ``Progression`` refers to.
    """

    dim: int
    points: dict[str, Point] = field(default_factory=dict)
    edges: dict[frozenset[str], tuple[str, str, str, int, float]] = field(default_factory=dict)
    faces: dict[frozenset[str], tuple[tuple[str, ...], str]] = field(default_factory=dict)
    blocks: list[tuple[frozenset[str], ...]] = field(default_factory=list)
    groups: dict[str, list[frozenset[str]]] = field(default_factory=dict)

    def point(self, name: str, xyz: Sequence[float]) -> None:
        self.points[name] = tuple(float(v) for v in xyz) + (0.0,) * (3 - len(xyz))

    def edge(self, a: str, b: str, n_cells: int, kind: str = "line", ratio: float = 1.0) -> None:
        """An edge a -> b of ``n_cells`` cells whose sizes grow by ``ratio`` from a to b."""
        self.edges[frozenset((a, b))] = (a, b, kind, n_cells, ratio)

    def face(self, corners: Sequence[str], kind: str = "plane") -> frozenset[str]:
        key = frozenset(corners)
        self.faces[key] = (tuple(corners), kind)
        return key

    def group(self, name: str, *entities: frozenset[str]) -> None:
        self.groups.setdefault(name, []).extend(entities)

    def build(self, geometry_degree: int) -> None:
        """Create the model in the current gmsh model and mesh it."""
        geo = gmsh.model.geo
        ptag = {name: geo.addPoint(*xyz) for name, xyz in self.points.items()}
        # Arcs are about the origin, which every curved body has as its corner "O".
        centre = ptag.get("O", -1)
        etag: dict[frozenset[str], int] = {}
        for key, (a, b, kind, _, _) in self.edges.items():
            if kind == "arc":
                etag[key] = geo.addCircleArc(ptag[a], centre, ptag[b])
            else:
                etag[key] = geo.addLine(ptag[a], ptag[b])
        ftag: dict[frozenset[str], int] = {}
        for key, (corners, kind) in self.faces.items():
            loop = []
            for i, a in enumerate(corners):
                b = corners[(i + 1) % len(corners)]
                ekey = frozenset((a, b))
                first = self.edges[ekey][0]
                loop.append(etag[ekey] if first == a else -etag[ekey])
            wire = geo.addCurveLoop(loop)
            if kind == "sphere":
                ftag[key] = geo.addSurfaceFilling([wire], sphereCenterTag=centre)
            else:
                ftag[key] = geo.addPlaneSurface([wire])
        vtags = []
        for faces in self.blocks:
            shell = geo.addSurfaceLoop([ftag[f] for f in faces])
            vtags.append(geo.addVolume([shell]))
        for key, (_, _, _, n_cells, ratio) in self.edges.items():
            geo.mesh.setTransfiniteCurve(etag[key], n_cells + 1, "Progression", ratio)
        for key, (corners, _) in self.faces.items():
            geo.mesh.setTransfiniteSurface(ftag[key], cornerTags=[ptag[c] for c in corners])
            geo.mesh.setRecombine(2, ftag[key])
        for v in vtags:
            geo.mesh.setTransfiniteVolume(v)
            geo.mesh.setRecombine(3, v)
        geo.synchronize()
        for name, keys in self.groups.items():
            if self.dim == 2:
                tags = [etag[k] for k in keys]
            else:
                tags = [ftag[k] for k in keys]
            gmsh.model.addPhysicalGroup(self.dim - 1, tags, name=name)
        body = list(ftag.values()) if self.dim == 2 else vtags
        gmsh.model.addPhysicalGroup(self.dim, body, name="body")
        gmsh.model.mesh.generate(self.dim)
        if geometry_degree > 1:
            gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 0)
            gmsh.model.mesh.setOrder(geometry_degree)


def ring_ratio(n_radial: int, grading: float) -> float:
    """Size ratio of successive radial cells so that first/last size = ``grading``."""
    return grading ** (-1.0 / (n_radial - 1)) if n_radial > 1 else 1.0


def core_half_width(n_core: int, n_radial: int, grading: float) -> float:
    """Half-width ``s`` of the central block so its cells match the first ring layer.

    The ring spans ``1 - s`` along a block mid-line in ``n_radial`` geometric cells; its
    first (innermost) cell ``(1 - s)(1 - q)/(1 - q^n)`` is set equal to the core cell
    ``s/n_core``, so the size is continuous across the block interface. Clipped to
    [0.3, 0.5] so the core corners (at radius s*sqrt(dim)) stay well inside the sphere.
    """
    q = ring_ratio(n_radial, grading)
    first = (1.0 - q) / (1.0 - q**n_radial) if q != 1.0 else 1.0 / n_radial
    s = first / (1.0 / n_core + first)
    return min(max(s, 0.3), 0.5)


def quarter_disc(n: int, m: int, grading: float, model: BlockModel, mirror: bool = False) -> None:
    """Quarter disc x, y >= 0 (or y <= 0 with ``mirror``): a square core and two ring patches.

    Point names carry the quadrant so two quarter discs can share their common edges.
    """
    s = core_half_width(n, m, grading)
    q = ring_ratio(m, grading)
    c = 1.0 / math.sqrt(2.0)
    sy = -1.0 if mirror else 1.0
    t = "m" if mirror else "p"
    pts = {
        "O": (0.0, 0.0),
        "Cx": (s, 0.0),
        "Cd" + t: (s, sy * s),
        "Cy" + t: (0.0, sy * s),
        "Sx": (1.0, 0.0),
        "Sd" + t: (c, sy * c),
        "Sy" + t: (0.0, sy * 1.0),
    }
    for name, xy in pts.items():
        model.point(name, xy)
    cd, cy, sd, sy_ = "Cd" + t, "Cy" + t, "Sd" + t, "Sy" + t
    for a, b in (("O", "Cx"), ("Cx", cd), (cd, cy), (cy, "O")):
        model.edge(a, b, n)
    for a, b in (("Cx", "Sx"), (cd, sd), (cy, sy_)):
        model.edge(a, b, m, ratio=q)
    model.edge("Sx", sd, n, "arc")
    model.edge(sd, sy_, n, "arc")
    model.face(["O", "Cx", cd, cy])
    model.face(["Cx", "Sx", sd, cd])
    model.face([cd, sd, sy_, cy])


def disc_model(part: str, n: int, m: int, grading: float) -> BlockModel:
    """Half disc r >= 0 (``part='half'``) or quarter disc x, y >= 0 (``part='quarter'``)."""
    model = BlockModel(dim=2)
    quarter_disc(n, m, grading, model)
    t = ["p"]
    if part == "half":
        quarter_disc(n, m, grading, model, mirror=True)
        t.append("m")
    arcs = []
    axis = []
    for k in t:
        arcs += [frozenset(("Sx", "Sd" + k)), frozenset(("Sd" + k, "Sy" + k))]
        axis += [frozenset(("O", "Cy" + k)), frozenset(("Cy" + k, "Sy" + k))]
    model.group("surface", *arcs)
    if part == "half":
        model.group("axis", *axis)
    else:
        model.group("symmetry_x", *axis)
        model.group("symmetry_y", frozenset(("O", "Cx")), frozenset(("Cx", "Sx")))
    return model


def octant_model(n: int, m: int, grading: float) -> BlockModel:
    """Octant x, y, z >= 0 of the unit ball: a cube core and three shell blocks."""
    model = BlockModel(dim=3)
    s = core_half_width(n, m, grading)
    q = ring_ratio(m, grading)
    model.point("O", (0.0, 0.0, 0.0))
    # Cube corners C<axes> and their radial projections S<axes> on the unit sphere, where
    # <axes> lists the coordinates that are non-zero (e.g. "xy" = (s, s, 0)).
    labels = ["x", "y", "z", "xy", "xz", "yz", "xyz"]
    for lab in labels:
        v = [1.0 if ax in lab else 0.0 for ax in "xyz"]
        norm = math.sqrt(sum(v))
        model.point("C" + lab, [s * a for a in v])
        model.point("S" + lab, [a / norm for a in v])
        model.edge("C" + lab, "S" + lab, m, ratio=q)
    cube_edges = [
        ("O", "Cx"), ("O", "Cy"), ("O", "Cz"),
        ("Cx", "Cxy"), ("Cx", "Cxz"), ("Cy", "Cxy"), ("Cy", "Cyz"), ("Cz", "Cxz"), ("Cz", "Cyz"),
        ("Cxy", "Cxyz"), ("Cxz", "Cxyz"), ("Cyz", "Cxyz"),
    ]  # fmt: skip
    for a, b in cube_edges:
        model.edge(a, b, n)
        if a != "O":
            model.edge("S" + a[1:], "S" + b[1:], n, "arc")
    cube = {
        "x0": model.face(["O", "Cy", "Cyz", "Cz"]),
        "y0": model.face(["O", "Cz", "Cxz", "Cx"]),
        "z0": model.face(["O", "Cx", "Cxy", "Cy"]),
    }
    sym: dict[str, list[frozenset[str]]] = {"x": [cube["x0"]], "y": [cube["y0"]], "z": [cube["z0"]]}
    cube_faces = [cube["x0"], cube["y0"], cube["z0"]]
    surface = []
    for ax in "xyz":
        # The shell block over the cube face normal to ``ax``: its face corners are the
        # labels containing ``ax`` (e.g. x: x, xy, xyz, xz).
        others = [o for o in "xyz" if o != ax]
        a, b = others
        ring = [ax, "".join(sorted(ax + a)), "xyz", "".join(sorted(ax + b))]
        inner = model.face(["C" + r for r in ring])
        outer = model.face(["S" + r for r in ring], "sphere")
        cube_faces.append(inner)
        surface.append(outer)
        sides = []
        for i in range(4):
            r0, r1 = ring[i], ring[(i + 1) % 4]
            side = model.face(["C" + r0, "S" + r0, "S" + r1, "C" + r1])
            sides.append(side)
            # A side lying in a coordinate plane (both corners miss that coordinate) is a
            # symmetry face; the others are internal interfaces between shell blocks.
            for plane in others:
                if plane not in r0 and plane not in r1:
                    sym[plane].append(side)
        model.blocks.append((inner, outer, *sides))
    model.blocks.insert(0, tuple(cube_faces))
    model.group("surface", *surface)
    for ax in "xyz":
        model.group("symmetry_" + ax, *sym[ax])
    return model


def box_model(extent: Sequence[float], cells: Sequence[int], grading: float) -> BlockModel:
    """Rectangle [0, W] x [0, H] or box [0, W] x [0, D] x [0, H], graded towards the top.

    The last coordinate is the thickness; its cells shrink geometrically towards the top
    (first/last size = ``grading``).
    """
    dim = len(extent)
    model = BlockModel(dim=dim)
    corners = [tuple(int(b) for b in f"{i:0{dim}b}"[::-1]) for i in range(2**dim)]
    name = {c: "P" + "".join(map(str, c)) for c in corners}
    for c in corners:
        model.point(name[c], [e * b for e, b in zip(extent, c, strict=True)])
    q = ring_ratio(cells[-1], grading)
    for c in corners:
        for d in range(dim):
            if c[d] == 0:
                c2 = tuple(1 if k == d else v for k, v in enumerate(c))
                ratio = q if d == dim - 1 else 1.0
                model.edge(name[c], name[c2], cells[d], ratio=ratio)
    if dim == 2:
        faces = [model.face([name[(0, 0)], name[(1, 0)], name[(1, 1)], name[(0, 1)]])]
        model.group("bottom", frozenset((name[(0, 0)], name[(1, 0)])))
        model.group("top", frozenset((name[(0, 1)], name[(1, 1)])))
        model.group("left", frozenset((name[(0, 0)], name[(0, 1)])))
        model.group("right", frozenset((name[(1, 0)], name[(1, 1)])))
        return model
    labels = {
        (0, 0): "left",
        (0, 1): "right",
        (1, 0): "front",
        (1, 1): "back",
        (2, 0): "bottom",
        (2, 1): "top",
    }
    faces = []
    for (d, side), label in labels.items():
        quad = [c for c in corners if c[d] == side]
        # Order the four corners around the face (not diagonally).
        a, b = [k for k in range(3) if k != d]
        order = [(0, 0), (1, 0), (1, 1), (0, 1)]
        ring = [next(c for c in quad if (c[a], c[b]) == o) for o in order]
        key = model.face([name[c] for c in ring])
        faces.append(key)
        model.group(label, key)
    model.blocks.append(tuple(faces))
    return model


# ------------------------------------------------------------ surface-resolved bodies
#: Thickness growth from one pair of boundary-layer cells to the next, outermost first.
LAYER_RATIO = 1.3
#: Most pairs of boundary-layer cells through the layer.
MAX_LAYER_PAIRS = 3
#: Deepest boundary layer, a fraction of the body's radius (or thickness).
MAX_LAYER_DEPTH = 0.3
#: Growth of the core's cell size with the distance from the layer (size per length).
CORE_SLOPE = 0.3
#: Cap on the core's cell size (over ``R0``).
CORE_SIZE = 0.15


@dataclass(frozen=True)
class LayerPlan:
    """A boundary layer of ``pairs`` pairs of equally thick cells, the outermost pair
    ``first`` thick each, each next pair ``ratio`` times thicker; ``h`` the cell length
    along the surface. (Pairs because the body is meshed at half the resolution and
    every cell then split in four, see :func:`_mesh_layered`.)"""

    h: float
    first: float
    ratio: float
    pairs: int

    @property
    def layers(self) -> int:
        """Cells through the layer."""
        return 2 * self.pairs

    @property
    def depth(self) -> float:
        r, k = self.ratio, self.pairs
        return 2.0 * self.first * (k if r == 1.0 else (r**k - 1.0) / (r - 1.0))


def layer_plan(arc_length: float, cells: int, extent: float = 1.0) -> LayerPlan:
    """Near-square surface cells: ``cells`` along ``arc_length``, as thick as they are long.

    Up to :data:`MAX_LAYER_PAIRS` pairs of cells grow inwards by :data:`LAYER_RATIO`
    while the layer stays within ``MAX_LAYER_DEPTH * extent`` (a coarse surface keeps
    one pair, thinned to that depth if need be, so the core is never squeezed out).
    """
    h = arc_length / cells
    limit = MAX_LAYER_DEPTH * extent
    first = min(h, limit / 2.0)
    pairs = 1
    while pairs < MAX_LAYER_PAIRS:
        if LayerPlan(h, first, LAYER_RATIO, pairs + 1).depth > limit:
            break
        pairs += 1
    return LayerPlan(h, first, LAYER_RATIO, pairs)


def _core_size_field(curves: Sequence[int], size_min: float, samples: int) -> None:
    """Background size: ``size_min`` on ``curves``, growing linearly to the core size.

    ``samples`` points per curve measure the distance; they must be closer than
    ``size_min`` or the size ripples between them (and blossom fails on the ripples).
    """
    field_ = gmsh.model.mesh.field
    dist = field_.add("Distance")
    field_.setNumbers(dist, "CurvesList", list(curves))
    field_.setNumber(dist, "Sampling", samples)
    size_max = max(CORE_SIZE, size_min)
    thr = field_.add("Threshold")
    field_.setNumber(thr, "InField", dist)
    field_.setNumber(thr, "SizeMin", size_min)
    field_.setNumber(thr, "SizeMax", size_max)
    field_.setNumber(thr, "DistMin", 0.0)
    field_.setNumber(thr, "DistMax", max((size_max - size_min) / CORE_SLOPE, 1e-12))
    field_.setAsBackgroundMesh(thr)
    for key in ("Mesh.MeshSizeFromPoints", "Mesh.MeshSizeFromCurvature"):
        gmsh.option.setNumber(key, 0)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)


def _mesh_layered(
    ring: Sequence[int], core: Sequence[int], geometry_degree: int, groups: dict[str, list[int]]
) -> str:
    """Transfinite quadrilateral ``ring`` faces, triangulated ``core`` faces; then every
    cell is split into quadrilaterals (a quadrilateral into 4, a triangle into 3 by its
    edge midpoints and centroid), halving each edge.

    The split, not a recombination of the core's triangles, makes it quadrilaterals only:
    blossom recombination pairs two triangles along the layer's arc into one cell with a
    180 degree corner there (zero Jacobian once the arc is curved), and needs an even
    number of boundary edges. Returns what is wrong ('' if nothing).
    """
    for f in ring:
        gmsh.model.geo.mesh.setTransfiniteSurface(f)
        gmsh.model.geo.mesh.setRecombine(2, f)
    gmsh.model.geo.synchronize()
    for name, tags in groups.items():
        gmsh.model.addPhysicalGroup(1, tags, name=name)
    gmsh.model.addPhysicalGroup(2, [*ring, *core], name="body")
    gmsh.option.setNumber("Mesh.Algorithm", 6)  # frontal-Delaunay triangles
    gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1)  # all quadrilaterals
    gmsh.model.mesh.generate(2)
    types = gmsh.model.mesh.getElementTypes(dim=2)
    if any(gmsh.model.mesh.getElementProperties(t)[3] != 4 for t in types):
        return "the body could not be meshed in quadrilaterals only"
    if geometry_degree > 1:
        gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 0)
        gmsh.model.mesh.setOrder(geometry_degree)
    return ""


def layered_disc(part: str, cells: int, geometry_degree: int) -> str:
    """Half disc (``part='half'``) or quarter disc of ``cells`` (even) near-square cells.

    Built in the current gmsh model and meshed: an annulus of :func:`layer_plan`
    layers (quarter-annulus transfinite patches, ``cells`` along the arc, geometric
    through the layer) around a disc core of frontal-Delaunay triangles, its cells
    growing from the layer's inner arc towards the centre; every cell is then split
    into quadrilaterals (:func:`_mesh_layered`). Returns what is wrong ('' if nothing).
    """
    geo = gmsh.model.geo
    quarters = 2 if part == "half" else 1
    plan = layer_plan(quarters * math.pi / 2, 2 * (cells // 2))
    rho = 1.0 - plan.depth
    # meshed at half the cells along and through the layer, then split (_mesh_layered);
    # along-arc cells of each quarter annulus (the south one takes the odd one out)
    half = cells // 2
    split = [half // 2, half - half // 2] if quarters == 2 else [half]
    o = geo.addPoint(0, 0, 0)
    # angles of the patch corners from the south (or the x axis) to the north pole
    angles = [-math.pi / 2, 0.0, math.pi / 2] if quarters == 2 else [0.0, math.pi / 2]
    outer = [geo.addPoint(math.cos(a), math.sin(a), 0) for a in angles]
    inner = [geo.addPoint(rho * math.cos(a), rho * math.sin(a), 0) for a in angles]
    radial = [geo.addLine(p, q) for p, q in zip(outer, inner, strict=True)]
    arcs, inner_arcs, ring = [], [], []
    for i, n_along in enumerate(split):
        arcs.append(geo.addCircleArc(outer[i], o, outer[i + 1]))
        inner_arcs.append(geo.addCircleArc(inner[i], o, inner[i + 1]))
        loop = geo.addCurveLoop([arcs[i], radial[i + 1], -inner_arcs[i], -radial[i]])
        ring.append(geo.addPlaneSurface([loop]))
        for c in (arcs[i], inner_arcs[i]):
            geo.mesh.setTransfiniteCurve(c, n_along + 1)
    for c in radial:
        # sizes grow by ``ratio`` from the surface inwards
        geo.mesh.setTransfiniteCurve(c, plan.pairs + 1, "Progression", plan.ratio)
    if quarters == 2:
        south, north = geo.addLine(inner[0], o), geo.addLine(o, inner[-1])
        core_loop = [*inner_arcs, -north, -south]
        groups = {"surface": arcs, "axis": [radial[0], south, north, radial[-1]]}
    else:
        east, north = geo.addLine(o, inner[0]), geo.addLine(o, inner[-1])
        core_loop = [east, *inner_arcs, -north]
        groups = {
            "surface": arcs,
            "symmetry_y": [east, radial[0]],
            "symmetry_x": [north, radial[-1]],
        }
    core = geo.addPlaneSurface([geo.addCurveLoop(core_loop)])
    geo.synchronize()
    # the size before the split: twice the final one
    _core_size_field(inner_arcs, 2.0 * plan.h * rho, 4 * max(split) + 50)
    return _mesh_layered(ring, [core], geometry_degree, groups)


def layered_rectangle(width: float, thick: float, cells: int, geometry_degree: int) -> str:
    """Rectangle ``[0, W] x [0, H]`` with ``cells`` (even) near-square cells along its top.

    As :func:`layered_disc`: a transfinite layer under the top, a core below whose cells
    grow away from the layer. Returns what is wrong ('' if nothing).
    """
    geo = gmsh.model.geo
    plan = layer_plan(width, cells, thick)
    base = thick - plan.depth
    p00, p10 = geo.addPoint(0, 0, 0), geo.addPoint(width, 0, 0)
    p0i, p1i = geo.addPoint(0, base, 0), geo.addPoint(width, base, 0)
    p01, p11 = geo.addPoint(0, thick, 0), geo.addPoint(width, thick, 0)
    bottom, right_core = geo.addLine(p00, p10), geo.addLine(p10, p1i)
    interface, left_core = geo.addLine(p1i, p0i), geo.addLine(p0i, p00)
    right_layer, top = geo.addLine(p1i, p11), geo.addLine(p11, p01)
    left_layer = geo.addLine(p01, p0i)
    for c in (top, interface):
        geo.mesh.setTransfiniteCurve(c, cells // 2 + 1)
    # cells grow by ``ratio`` from the top downwards
    geo.mesh.setTransfiniteCurve(right_layer, plan.pairs + 1, "Progression", 1.0 / plan.ratio)
    geo.mesh.setTransfiniteCurve(left_layer, plan.pairs + 1, "Progression", plan.ratio)
    ring = geo.addPlaneSurface([geo.addCurveLoop([-interface, right_layer, top, left_layer])])
    core = geo.addPlaneSurface([geo.addCurveLoop([bottom, right_core, interface, left_core])])
    geo.synchronize()
    _core_size_field([interface], 2.0 * plan.h, 2 * cells + 50)
    groups = {
        "top": [top],
        "bottom": [bottom],
        "left": [left_core, left_layer],
        "right": [right_core, right_layer],
    }
    return _mesh_layered([ring], [core], geometry_degree, groups)
