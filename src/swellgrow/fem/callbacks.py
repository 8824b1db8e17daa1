"""PETSc callbacks that do not keep their owner alive.

petsc4py keeps a Python callback given to a PETSc object (``SNES.setConvergenceTest``,
``SNES.setJacobian``, ``KSP.setPostSolve``) inside the C object, where Python's cyclic
collector cannot see it. A bound method of the object that owns the SNES therefore makes
a cycle that is never collected: the owner, its forms, meshes and PETSc objects, and the
MPI communicators that DOLFINx and MUMPS duplicate for them, live until the process ends.
A process that builds many solvers (a sweep, a study, the test suite) then runs out of
MPI communicators. :func:`weak_method` hands PETSc a callback that holds its owner
weakly, so the owner goes when its last Python reference does.  (A callback of an object
that does not own the PETSc object, such as the fieldsplit set-up of
:mod:`swellgrow.fem.linear`, makes no cycle and needs none.)
"""

from __future__ import annotations

import types
import weakref
from collections.abc import Callable
from typing import Any


def weak_method(method: Callable[..., Any]) -> Callable[..., Any]:
    """A callback that calls the bound ``method`` without keeping its object alive.

    Parameters
    ----------
    method
        A bound method, e.g. ``solver._converged``.

    Returns
    -------
    callable
        Calls ``method`` with the same arguments while its object exists; raises
        ``RuntimeError`` if PETSc calls it after the object was collected.

    Raises
    ------
    TypeError
        If ``method`` is not a bound method.
    """
    if not isinstance(method, types.MethodType):
        raise TypeError(f"weak_method needs a bound method, not {method!r}")
    ref = weakref.WeakMethod(method)
    name = getattr(method, "__qualname__", repr(method))

    def call(*args: Any, **kwargs: Any) -> Any:
        bound = ref()
        if bound is None:
            raise RuntimeError(f"PETSc called {name} after its object was collected")
        return bound(*args, **kwargs)

    return call
