"""The reference bodies a finite-element problem may be posed on, by name.

One tuple for the two layers that name them: the scenario checks ``[geometry] shape``
against it (:mod:`swellgrow.scenario.geometry`) and the meshes build them
(:mod:`swellgrow.fem.meshes`).  It lives here because both may import physics, while
the finite elements may not import the scenario layer and the scenario layer must not
import the finite elements (they need DOLFINx).
"""

from __future__ import annotations

__all__ = ["SHAPES"]

#: the bodies ``geometry.shape`` may name: the built-in sphere, ellipsoid and slab, a
#: gmsh file (``mesh``), and the bodies in a confining medium (``film``, ``inclusion``)
SHAPES: tuple[str, ...] = ("sphere", "ellipsoid", "slab", "mesh", "film", "inclusion")
