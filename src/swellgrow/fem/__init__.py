"""Finite elements of the swelling-growth theory on DOLFINx (general 2D/axisymmetric/3D bodies).

An optional part (the ``fem`` extra): nothing here is imported by ``import swellgrow``.
Every module that imports DOLFINx first imports ``dolfinx_solver`` (the PyPI wheel's
PETSc must be loaded before DOLFINx's).
"""
