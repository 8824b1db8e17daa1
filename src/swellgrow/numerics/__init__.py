"""Numerical building blocks (time integration, ...) that know nothing of the physics."""
