"""Boundary value problems of the theory; each takes a scenario and returns a result.

:mod:`swellgrow.models.registry` holds them by name (``get_model``), each following
:class:`swellgrow.models.base.Model`; :mod:`swellgrow.models.loading` the loadings
they share.
"""

from swellgrow.models.uniform import UniformResult, solve_uniform

__all__ = ["UniformResult", "solve_uniform"]
