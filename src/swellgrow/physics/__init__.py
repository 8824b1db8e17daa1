"""Physics: kinematics, the constitutive law, dimensionless groups and closed-form limits.

Nothing here depends on swellgrow's discretisations, solvers, I/O or plotting.
"""

from swellgrow.physics.groups import BOLTZMANN, DimensionlessGroups, dimensionless_groups, mu_star
from swellgrow.physics.kinematics import Kinematics, decompose
from swellgrow.physics.law import SOLIDS, Law
from swellgrow.physics.material import Material

__all__ = [
    "BOLTZMANN",
    "DimensionlessGroups",
    "Kinematics",
    "Law",
    "Material",
    "SOLIDS",
    "decompose",
    "dimensionless_groups",
    "mu_star",
]
