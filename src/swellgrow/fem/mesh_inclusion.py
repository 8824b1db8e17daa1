"""The gmsh model of an elliptical inclusion in a large confining matrix.

A quarter of the plane (``x, y >= 0``): the inclusion ``(x/a)^2 + (y/b)^2 <= 1`` (cell
group ``"body"``) bonded to a matrix disc of radius ``R`` (cell group
``"medium"``).  The semi-axes follow from ``aspect = a/b`` and a normalisation: ``a b = 1``
in plane strain (the area of the unit disc), ``a^2 b = 1`` axisymmetric (the volume of the
unit ball; the spheroid turns about the ``y`` axis), so every aspect has the same size as
the circular reference of radius 1, and the matrix radius is ``R = B_over_A``.

In 3D (``dimension = "3d"``) the octant ``x, y, z >= 0`` of the ellipsoid with semi-axes
``(a, b, c)``, ``a/b = aspect``, ``c/a = c_over_a`` (1: the spheroid of the axisymmetric
model, turning about ``y``; otherwise triaxial) and ``a b c = 1``, in a matrix ball of
radius ``R``: see :func:`make_model`.

Block-structured quadrilaterals (transfinite, recombined): the inclusion is a rectangular
core ``[0, a/2] x [0, b/2]`` and two ring patches out to the ellipse; the matrix is two
patches from the ellipse's two arcs to the outer circle's, with radial cells growing
geometrically from the interface: the first is the interface cell's length, and the ratio
is that of a log-polar mesh (cells of aspect about 1 all the way out), so the big matrix
costs ``O(ln(B/A))`` layers.

Facet groups: ``"surface"`` the interface (where the chemical potential is held), ``"outer"``
the matrix's outer circle (traction-free), ``"symmetry_y"`` on ``y = 0`` and
``"symmetry_x"`` (plane strain) or ``"axis"`` (axisymmetric) on ``x = 0``; in 3D
``"symmetry_x/y/z"`` and the outer sphere.
"""

from __future__ import annotations

import math
from typing import Any

from swellgrow.errors import ParameterError
from swellgrow.physics.bodies import DIMENSIONS

__all__ = [
    "DEFAULTS",
    "check_options",
    "cylindrical_reference",
    "inclusion_shape",
    "make_model",
    "semi_axes",
]

#: The options and their defaults (2D); 3D also takes :data:`DEFAULTS_3D`.
DEFAULTS: dict[str, float] = {"aspect": 2.0, "B_over_A": 50.0}

#: The options of the 3D octant: ``c_over_a`` is the third semi-axis over the first.
DEFAULTS_3D: dict[str, float] = {**DEFAULTS, "c_over_a": 1.0}


def check_options(dimension: str, options: dict[str, Any]) -> dict[str, float]:
    """The options with their defaults filled in; :class:`ParameterError` for bad ones.

    ``aspect = a/b`` in [0.1, 10]; ``B_over_A`` (matrix radius over the radius 1 of the
    circle or sphere of the inclusion's size) in [2, 1e4] (at least 50
    keeps the matrix's outer boundary from mattering);
    3D only: ``c_over_a`` in [0.1, 10].
    """
    if dimension not in DIMENSIONS:
        raise ParameterError(
            f"the inclusion is meshed for {', '.join(DIMENSIONS)}, not {dimension!r}"
        )
    defaults = DEFAULTS_3D if dimension == "3d" else DEFAULTS
    unknown = sorted(set(options) - set(defaults))
    if unknown:
        raise ParameterError(
            f"unknown inclusion option(s) {', '.join(unknown)} ({dimension}); known: "
            f"{', '.join(defaults)}"
        )
    out = dict(defaults)
    for name, value in options.items():
        if isinstance(value, bool) or not isinstance(value, int | float) or math.isnan(value):
            raise ParameterError(f"inclusion option {name} must be a number, got {value!r}")
        out[name] = float(value)
    if not 0.1 <= out["aspect"] <= 10.0:
        raise ParameterError(f"aspect must be in [0.1, 10], got {out['aspect']!r}")
    if not 2.0 <= out["B_over_A"] <= 1e4:
        raise ParameterError(f"B_over_A must be in [2, 1e4], got {out['B_over_A']!r}")
    if not 0.1 <= out.get("c_over_a", 1.0) <= 10.0:
        raise ParameterError(f"c_over_a must be in [0.1, 10], got {out['c_over_a']!r}")
    return out


def semi_axes(dimension: str, aspect: float, c_over_a: float = 1.0) -> tuple[float, ...]:
    """``(a, b)`` with ``a/b = aspect`` and ``a b = 1`` (plane strain) or ``a^2 b = 1``.

    3D: ``(a, b, c)`` with ``a/b = aspect``, ``c/a = c_over_a`` and ``a b c = 1``.
    """
    if dimension == "3d":
        b = (aspect * aspect * c_over_a) ** (-1.0 / 3.0)
        return aspect * b, b, c_over_a * aspect * b
    if dimension == "axisymmetric":
        b = aspect ** (-2.0 / 3.0)
        return aspect * b, b
    return math.sqrt(aspect), 1.0 / math.sqrt(aspect)


def _progression(first: float, length: float, n: int) -> float:
    """Ratio ``q`` of ``n`` geometric cells whose first is ``first`` and sum ``length``."""
    if first * n >= length:
        return 1.0
    lo, hi = 1.0 + 1e-12, 2.0
    while first * (hi**n - 1.0) / (hi - 1.0) < length:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if first * (mid**n - 1.0) / (mid - 1.0) < length:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def make_model(dimension: str, refinement: int, degree: int, **options: Any) -> str:
    """Fill the current gmsh model with the inclusion and its matrix, meshed (module docstring).

    ``refinement`` ``r``: ``n = 2^(r+1)`` cells along each core edge and each of the two
    interface arcs' patches (``4 n`` along the quarter interface), ``n`` across the
    inclusion's ring. ``degree``: the geometry order (2 follows the curved interface).

    Returns
    -------
    str
        ``""``, or a one-line problem.
    """
    import gmsh

    opts = check_options(dimension, options)
    if degree not in (1, 2):
        raise ParameterError(f"degree must be 1 or 2, got {degree!r}")
    if dimension == "3d":
        return _make_octant(refinement, degree, opts)
    a, b = semi_axes(dimension, opts["aspect"])
    radius = opts["B_over_A"]  # the inclusion's equivalent radius is 1
    n = 2 ** (refinement + 1)
    c = 1.0 / math.sqrt(2.0)

    # interface cell length: a quarter ellipse (Ramanujan) over its 2 n cells
    h = 3.0 * (a + b) - math.sqrt((3.0 * a + b) * (a + 3.0 * b))
    first = math.pi / 4.0 * h / (2 * n)
    dtheta = math.pi / 2.0 / (2 * n)
    m_out = max(2, math.ceil(math.log(radius) / dtheta))
    q_out = _progression(first, radius - max(a, b), m_out)

    geo = gmsh.model.geo
    pts = {
        "O": (0.0, 0.0),
        "Cx": (0.5 * a, 0.0),
        "Cd": (0.5 * a, 0.5 * b),
        "Cy": (0.0, 0.5 * b),
        "Sx": (a, 0.0),
        "Sd": (a * c, b * c),
        "Sy": (0.0, b),
        "Ox": (radius, 0.0),
        "Od": (radius * c, radius * c),
        "Oy": (0.0, radius),
    }
    p = {k: geo.addPoint(x, y, 0.0) for k, (x, y) in pts.items()}
    major = "Sx" if a >= b else "Sy"

    def line(u: str, v: str, cells: int, ratio: float = 1.0) -> int:
        tag = geo.addLine(p[u], p[v])
        geo.mesh.setTransfiniteCurve(tag, cells + 1, "Progression", ratio)
        return tag

    def arc(u: str, v: str, cells: int, ellipse: bool) -> int:
        if ellipse and a != b:
            tag = geo.addEllipseArc(p[u], p["O"], p[major], p[v])
        else:
            tag = geo.addCircleArc(p[u], p["O"], p[v])
        geo.mesh.setTransfiniteCurve(tag, cells + 1)
        return tag

    e = {
        "O-Cx": line("O", "Cx", n),
        "Cx-Cd": line("Cx", "Cd", n),
        "Cy-Cd": line("Cy", "Cd", n),
        "O-Cy": line("O", "Cy", n),
        "Cx-Sx": line("Cx", "Sx", n),
        "Cd-Sd": line("Cd", "Sd", n),
        "Cy-Sy": line("Cy", "Sy", n),
        "Sx-Sd": arc("Sx", "Sd", n, True),
        "Sd-Sy": arc("Sd", "Sy", n, True),
        "Sx-Ox": line("Sx", "Ox", m_out, q_out),
        "Sd-Od": line("Sd", "Od", m_out, q_out),
        "Sy-Oy": line("Sy", "Oy", m_out, q_out),
        "Ox-Od": arc("Ox", "Od", n, False),
        "Od-Oy": arc("Od", "Oy", n, False),
    }

    def face(*loop: str) -> int:
        # edges "A-B" as created or "~A-B" reversed, in order round the face
        wire = geo.addCurveLoop([-e[k[1:]] if k[0] == "~" else e[k] for k in loop])
        tag = geo.addPlaneSurface([wire])
        geo.mesh.setTransfiniteSurface(tag)
        geo.mesh.setRecombine(2, tag)
        return tag

    body = [
        face("O-Cx", "Cx-Cd", "~Cy-Cd", "~O-Cy"),
        face("Cx-Sx", "Sx-Sd", "~Cd-Sd", "~Cx-Cd"),
        face("Cd-Sd", "Sd-Sy", "~Cy-Sy", "Cy-Cd"),
    ]
    medium = [
        face("Sx-Ox", "Ox-Od", "~Sd-Od", "~Sx-Sd"),
        face("Sd-Od", "Od-Oy", "~Sy-Oy", "~Sd-Sy"),
    ]
    geo.synchronize()
    model = gmsh.model
    model.addPhysicalGroup(2, body, name="body")
    model.addPhysicalGroup(2, medium, name="medium")
    model.addPhysicalGroup(1, [e["Sx-Sd"], e["Sd-Sy"]], name="surface")
    model.addPhysicalGroup(1, [e["Ox-Od"], e["Od-Oy"]], name="outer")
    model.addPhysicalGroup(1, [e["O-Cx"], e["Cx-Sx"], e["Sx-Ox"]], name="symmetry_y")
    x0 = "axis" if dimension == "axisymmetric" else "symmetry_x"
    model.addPhysicalGroup(1, [e["O-Cy"], e["Cy-Sy"], e["Sy-Oy"]], name=x0)
    model.mesh.generate(2)
    if degree > 1:
        gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 0)
        model.mesh.setOrder(degree)
    # every cell a quadrilateral (gmsh types 3, 10: 4- and 9-node)
    types = set(model.mesh.getElementTypes(dim=2))
    if not types <= {3, 10}:
        return f"the mesh has non-quadrilateral cells (gmsh types {sorted(types)})"
    return ""


def _blend(xyz: Any, axes: tuple[float, ...], radius: float) -> Any:
    """The nodes of the sphere-in-ball mesh moved to the ellipsoid-in-ball (rows of ``xyz``).

    Inside the unit ball ``x = D X`` (``D = diag(a, b, c)``); in the matrix
    ``x = X + w(rho) (D - I) X`` with ``w = (1/rho - 1/R)/(1 - 1/R)``: the interface
    ``rho = 1`` goes exactly to the ellipsoid, the outer sphere ``rho = R`` stays, and the
    map's Jacobian ``det M (1 + w'/rho X.M^-1 (D - I) X)``, ``M = I + w (D - I)``, stays
    positive for every ``D > 0`` (``w ~ 1/rho`` keeps ``rho w`` nearly constant, so the
    radial stretch along an axis is about 1).
    """
    import numpy as np

    d = np.asarray(axes, dtype=float)
    rho = np.linalg.norm(xyz, axis=1)
    w = np.ones_like(rho)
    out = rho > 1.0
    w[out] = (1.0 / rho[out] - 1.0 / radius) / (1.0 - 1.0 / radius)
    return xyz + w[:, None] * (d - 1.0) * xyz


def _make_octant(refinement: int, degree: int, opts: dict[str, float]) -> str:
    """The 3D octant (:func:`make_model`): the unit-ball octant of
    :func:`swellgrow.fem.gmsh_shapes.octant_model` (uniform: ``n`` cells along each core
    edge, ``n`` across the shell) continued by three matrix blocks to the sphere ``rho = R``
    (radial cells growing geometrically, log-polar as in 2D), meshed, then its nodes moved
    by :func:`_blend` onto the ellipsoid-in-ball."""
    import gmsh
    import numpy as np

    from swellgrow.fem import gmsh_shapes

    radius = opts["B_over_A"]
    axes = semi_axes("3d", opts["aspect"], opts["c_over_a"])
    n = 2 ** (refinement + 1)
    model = gmsh_shapes.octant_model(n, n, 1.0)
    # the interface cell length on the unit sphere: each block arc spans about pi/4
    dtheta = math.pi / 4.0 / n
    m_out = max(2, math.ceil(math.log(radius) / dtheta))
    q_out = _progression(dtheta, radius - 1.0, m_out)
    labels = ["x", "y", "z", "xy", "xz", "yz", "xyz"]
    for lab in labels:
        v = [1.0 if ax in lab else 0.0 for ax in "xyz"]
        norm = math.sqrt(sum(v))
        model.point("R" + lab, [radius * c / norm for c in v])
        model.edge("S" + lab, "R" + lab, m_out, ratio=q_out)
    for u, v in (("x", "xy"), ("x", "xz"), ("y", "xy"), ("y", "yz"), ("z", "xz"), ("z", "yz")):
        model.edge("R" + u, "R" + v, n, "arc")
    for u in ("xy", "xz", "yz"):
        model.edge("R" + u, "Rxyz", n, "arc")
    outer, sym = [], {ax: [] for ax in "xyz"}
    for ax in "xyz":
        a_, b_ = (o for o in "xyz" if o != ax)
        ring = [ax, "".join(sorted(ax + a_)), "xyz", "".join(sorted(ax + b_))]
        inner = frozenset("S" + r for r in ring)
        top = model.face(["R" + r for r in ring], "sphere")
        outer.append(top)
        sides = []
        for i in range(4):
            r0, r1 = ring[i], ring[(i + 1) % 4]
            sides.append(model.face(["S" + r0, "R" + r0, "R" + r1, "S" + r1]))
            for plane in (a_, b_):
                if plane not in r0 and plane not in r1:
                    sym[plane].append(sides[-1])
        model.blocks.append((inner, top, *sides))
    model.group("outer", *outer)
    for ax in "xyz":
        model.group("symmetry_" + ax, *sym[ax])
    model.build(degree)

    mesh = gmsh.model.mesh
    # the builder put every volume in "body": split it by where the blocks lie
    for dim, tag in gmsh.model.getPhysicalGroups(3):
        gmsh.model.removePhysicalGroups([(dim, tag)])
    vols = [t for _, t in gmsh.model.getEntities(3)]
    inside = [t for t in vols if max(gmsh.model.getBoundingBox(3, t)[3:]) < 1.0 + 1e-6]
    gmsh.model.addPhysicalGroup(3, inside, name="body")
    gmsh.model.addPhysicalGroup(3, [t for t in vols if t not in inside], name="medium")
    types = set(mesh.getElementTypes(dim=3))
    if not types <= {5, 12}:  # 8- and 27-node hexahedra
        return f"the mesh has non-hexahedral cells (gmsh types {sorted(types)})"
    tags, coords, _ = mesh.getNodes()
    moved = _blend(np.asarray(coords).reshape(-1, 3), axes, radius)
    for tag, xyz in zip(tags, moved, strict=True):
        mesh.setNode(int(tag), xyz.tolist(), [])
    for etype in types:
        cells, _ = mesh.getElementsByType(etype)
        worst = float(np.min(mesh.getElementQualities(cells, "minDetJac")))
        if not worst > 0.0:
            return f"moving the nodes to the ellipsoid folded a cell (min det J = {worst:g})"
    return ""


def inclusion_shape(body: Any, u: Any) -> dict[str, float]:
    """The deformed inclusion's size and aspect ratio from its second moments of area.

    For an ellipse of semi-axes ``(a, b)`` centred on the symmetry planes,
    ``int x^2 dA / int y^2 dA = (a/b)^2`` (and for a spheroid turning about ``y``,
    ``int r^2 dV / (2 int y^2 dV)`` with ``dV = r dA``; for an ellipsoid
    ``int x_i^2 dV = V a_i^2 / 5``): the aspect ratio of a deformed inclusion is defined
    by the same ratio of its current moments, an average over the whole shape rather than
    two points of the interface.  The integrals are over the reference cells of the group
    ``"body"`` with the current area ``J_2 dA`` (``J_2 = det`` of the in-plane deformation
    gradient; times ``(r + u_r)/r`` about an axis; in 3D the current volume ``J dV``).

    Parameters
    ----------
    body
        The :class:`swellgrow.fem.meshes.BodyMesh` of :func:`make_model`.
    u
        The displacement (a DOLFINx function on ``body.mesh``).

    Returns
    -------
    dict
        ``aspect`` (current ``a/b``), ``area`` (current area of the quarter, the volume of
        the half spheroid over ``2 pi``, or of the octant in 3D), ``x_extent`` and
        ``y_extent`` (3D also ``z_extent`` and ``c_over_a``): the current semi-axes of the
        ellipse (ellipsoid) with these moments.
    """
    import ufl
    from dolfinx import fem
    from mpi4py import MPI

    mesh = body.mesh
    dx = ufl.Measure("dx", domain=mesh, subdomain_data=body.cell_tags)(body.regions["body"])
    gdim = mesh.geometry.dim
    x = ufl.SpatialCoordinate(mesh) + u
    jac = ufl.det(ufl.Identity(gdim) + ufl.grad(u))
    axi = body.dimension == "axisymmetric"
    weight = jac * x[0] if axi else jac  # the current r dA about the axis

    def integral(expr) -> float:
        local = fem.assemble_scalar(fem.form(expr * weight * dx))
        return float(mesh.comm.allreduce(local, op=MPI.SUM))

    area, ixx, iyy = integral(1.0), integral(x[0] ** 2), integral(x[1] ** 2)
    if gdim == 3:
        izz = integral(x[2] ** 2)
        ext = [math.sqrt(5.0 * i / area) for i in (ixx, iyy, izz)]
        return {
            "aspect": ext[0] / ext[1],
            "area": area,
            "x_extent": ext[0],
            "y_extent": ext[1],
            "z_extent": ext[2],
            "c_over_a": ext[2] / ext[0],
        }
    ratio = ixx / (2.0 * iyy) if axi else ixx / iyy
    aspect = math.sqrt(ratio)
    # ellipse: area pi a b / 4, int y^2 = pi a b^3 / 16; spheroid (per 2 pi, half):
    # V = a^2 b / 3, int y^2 r dA = a^2 b^3 / 15
    b = math.sqrt(15.0 * iyy / area / 3.0) if axi else math.sqrt(4.0 * iyy / area)
    return {"aspect": aspect, "area": area, "x_extent": aspect * b, "y_extent": b}


def cylindrical_reference(law: Any, Gc_over_G: float, t: Any, B_over_A: float = math.inf) -> Any:
    """``J/J0`` of the circular inclusion of this geometry in plane strain, at times ``t``.

    The 1D calculation :func:`swellgrow.numerics.cylindrical_inclusion.cylindrical_inclusion`
    (fast diffusion, the matrix of eq:confinefreener, closed-form cavity pressure), which
    the FEM's circular inclusion must reproduce; here for the figures, which stay above
    the numerics layer.
    """
    from swellgrow.numerics.cylindrical_inclusion import cylindrical_inclusion

    return cylindrical_inclusion(law, Gc_over_G, t, B_over_A=B_over_A).J_over_J0
