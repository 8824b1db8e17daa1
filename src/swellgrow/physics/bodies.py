"""The reference bodies a finite-element problem may be posed on, and its kinematics, by name.

One tuple each for the two layers that name them: the scenario checks ``[geometry] shape``
against it (:mod:`swellgrow.scenario.geometry`) and the meshes build them
(:mod:`swellgrow.fem.meshes`).  It lives here because both may import physics, while
the finite elements may not import the scenario layer and the scenario layer must not
import the finite elements (they need DOLFINx).
"""

from __future__ import annotations

__all__ = ["DIMENSIONS", "MEDIUM_SHAPES", "SHAPES"]

#: the bodies ``geometry.shape`` may name: the built-in sphere, ellipsoid and slab, a
#: gmsh file (``mesh``), and the bodies in a confining medium (``film``, ``inclusion``)
SHAPES: tuple[str, ...] = ("sphere", "ellipsoid", "slab", "mesh", "film", "inclusion")
#: the shapes of a body in a confining medium (they take ``[geometry.options]``, and a
#: module of the finite elements meshes each)
MEDIUM_SHAPES: tuple[str, ...] = ("film", "inclusion")
#: the kinematic settings ``geometry.dimension`` may name (the finite elements' 3x3
#: kinematics and meshes take the same names)
DIMENSIONS: tuple[str, ...] = ("axisymmetric", "plane_strain", "3d")
