"""swellgrow: the large-deformation theory of coupled swelling and growth.

Reference: A. Chockalingam and T. Cohen, "A large deformation theory for coupled
swelling and growth with applications to growing tumors and bacterial biofilms".
Equation labels of that paper (``eq:...``) are used throughout the code.

Layers (imports only go downwards):

``swellgrow.physics``
    constitutive laws, dimensionless groups and closed-form limits;
``swellgrow.parameters``
    parameter sets of the paper, as data with provenance;
``swellgrow.numerics``
    meshes, the finite-volume discretisation, variable-order BDF, exact (complex-step) Jacobians;
``swellgrow.models``
    boundary value problems (uniform growth, ...) that take a model and parameters;
``swellgrow.scenario``, ``swellgrow.io``, ``swellgrow.figures``, ``swellgrow.cli``
    input files, outputs, plots and the command line; no physics lives there.
"""

from swellgrow.errors import (
    ConvergenceError,
    GrowthInfeasibleError,
    NoEquilibriumError,
    ParameterError,
    RunInterrupted,
    SwellgrowError,
)

__version__ = "0.1.0"

__all__ = [
    "ConvergenceError",
    "GrowthInfeasibleError",
    "NoEquilibriumError",
    "ParameterError",
    "RunInterrupted",
    "SwellgrowError",
    "__version__",
]
