"""Boundary value problems of the theory; each takes a scenario and returns a result."""

from swellgrow.models.uniform import UniformResult, solve_uniform

__all__ = ["UniformResult", "solve_uniform"]
