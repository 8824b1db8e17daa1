"""Radial meshes of the dry reference sphere ``0 <= R <= 1``.

Late in growth with diffusion-consumption, only a thin outer rim of the body still
grows (section 5.4), so the default mesh is graded towards ``R = 1``: cell sizes
form a geometric progression whose largest (central) to smallest (surface) ratio
is ``grading``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swellgrow.errors import ParameterError

__all__ = ["RadialMesh"]


@dataclass(frozen=True)
class RadialMesh:
    """Nodes ``R_0 = 0 < ... < R_N = 1`` and the cell quantities derived from them.

    ``volume[e] = (R_{e+1}^3 - R_e^3)/3`` is the exact reference volume of cell ``e``
    per unit solid angle; ``centre[e]`` its midpoint.
    """

    nodes: np.ndarray

    @property
    def n_cells(self) -> int:
        return self.nodes.size - 1

    @property
    def h(self) -> np.ndarray:
        return np.diff(self.nodes)

    @property
    def centre(self) -> np.ndarray:
        return 0.5 * (self.nodes[1:] + self.nodes[:-1])

    @property
    def volume(self) -> np.ndarray:
        return np.diff(self.nodes**3) / 3.0

    @classmethod
    def uniform(cls, n_cells: int) -> RadialMesh:
        """``n_cells`` equal cells."""
        _check_n(n_cells)
        return cls(np.linspace(0.0, 1.0, n_cells + 1))

    @classmethod
    def graded(cls, n_cells: int, grading: float = 30.0) -> RadialMesh:
        """Geometric cells shrinking towards the surface; ``grading`` = first/last size."""
        _check_n(n_cells)
        if not grading >= 1.0:
            raise ParameterError(f"mesh grading must be >= 1, got {grading!r}")
        if grading == 1.0:
            return cls.uniform(n_cells)
        ratio = grading ** (-1.0 / (n_cells - 1))
        sizes = ratio ** np.arange(n_cells)
        nodes = np.concatenate([[0.0], np.cumsum(sizes)])
        nodes /= nodes[-1]
        nodes[-1] = 1.0
        return cls(nodes)


def _check_n(n: int) -> None:
    if not isinstance(n, int) or n < 2:
        raise ParameterError(f"the mesh needs an integer number of cells >= 2, got {n!r}")
