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
