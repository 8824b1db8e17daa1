"""Which process of an MPI job this is, and checks that rank 0 alone makes.

Under ``mpirun -np N swellgrow ...`` every process runs the command (a model's solve
may be collective); only rank 0 prints and writes result files.  :func:`mpi_world`
finds the rank without initialising MPI in a serial run; :func:`agreed` runs a check
of the output folder on rank 0 and raises its error on every rank.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any, NamedTuple

from swellgrow.cli.status import one_line
from swellgrow.errors import SwellgrowError

__all__ = ["World", "agreed", "mpi_world"]


class World(NamedTuple):
    """The MPI job this process is part of: its ``rank``, the ``size`` and a communicator.

    ``comm`` is mpi4py's ``COMM_WORLD`` when it is available and agrees with the
    launcher (else ``None``: the rank then comes from the environment and the
    processes cannot wait for each other).
    """

    rank: int
    size: int
    comm: Any = None


#: (rank, size) variables of the MPI launchers: MPICH/Hydra (PMI), PMIx, Open MPI.
_RANK_VARIABLES = (
    ("PMI_RANK", "PMI_SIZE"),
    ("PMIX_RANK", None),
    ("OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE"),
)


def _env_int(name: str | None) -> int | None:
    try:
        return int(os.environ[name]) if name else None
    except (KeyError, ValueError):
        return None


def _mpi_module() -> Any:
    """``mpi4py.MPI`` if it is importable, else ``None`` (imported only under a launcher)."""
    import importlib.util

    if importlib.util.find_spec("mpi4py") is None:
        return None
    try:
        from mpi4py import MPI
    except Exception:  # a broken MPI install: fall back to the launcher's variables
        return None
    return MPI


def mpi_world() -> World:
    """Which process of an ``mpirun -np N swellgrow ...`` job this is (rank 0 of 1 alone).

    The launcher's variables (``PMI_RANK``/``PMI_SIZE``, ``PMIX_RANK``,
    ``OMPI_COMM_WORLD_RANK``/``_SIZE``) are read first: they cost nothing, and
    outside a launcher nothing else is tried, so a serial run never initialises MPI.
    mpi4py's ``COMM_WORLD`` is used when mpi4py is imported already, or, under a
    launcher of more than one process, when it is installed (its import, about 0.1 s,
    is then small against a parallel run); a communicator whose size disagrees with
    the launcher's (an mpi4py built for another MPI starts as a singleton) is
    ignored.

    Returns
    -------
    World
        This process's rank, the job's size and, when usable, the communicator.
    """
    rank = size = None
    for rank_name, size_name in _RANK_VARIABLES:
        rank = _env_int(rank_name)
        if rank is not None:
            size = _env_int(size_name)
            break
    mpi = sys.modules.get("mpi4py.MPI")
    if mpi is None and rank is not None and (size is None or size > 1):
        mpi = _mpi_module()
    comm = getattr(mpi, "COMM_WORLD", None) if mpi is not None else None
    if comm is not None:
        if rank is None:
            return World(comm.Get_rank(), comm.Get_size(), comm)
        if comm.Get_rank() == rank and (size is None or comm.Get_size() == size):
            return World(rank, comm.Get_size(), comm)
    if rank is None:
        return World(0, 1)
    return World(rank, size if size is not None else rank + 1)


def agreed[T](world: World, check: Callable[[], T]) -> T | None:
    """``check()`` run on rank 0 only; a user error it raises is raised on every rank.

    Checks of the ``--out`` folder must not run on every rank: rank 0 may already be
    clearing or writing it.  Other ranks return ``None``; without a communicator
    they cannot hear of rank 0's error and go on (they write nothing, and the
    launcher reports rank 0's exit status).

    Parameters
    ----------
    world
        This process's place in the job (:func:`mpi_world`).
    check
        The check, called without arguments; it raises
        :class:`swellgrow.errors.SwellgrowError` for bad input.

    Returns
    -------
    object or None
        What ``check()`` returned on rank 0; ``None`` on the other ranks.
    """
    if world.size == 1:
        return check()
    value, error = None, None
    if world.rank == 0:
        try:
            value = check()
        except SwellgrowError as exc:
            error = exc
    if world.comm is not None:
        message = world.comm.bcast(None if error is None else one_line(error), root=0)
        if message is not None and world.rank != 0:
            from swellgrow.errors import ParameterError

            raise ParameterError(message)
    if error is not None:
        raise error
    return value
