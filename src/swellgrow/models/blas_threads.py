"""One BLAS thread for a block of many small dense problems.

The stability margins of the spherical model (:mod:`swellgrow.numerics.spherical_stability`)
and of the cylindrical inclusion are many small dense eigenproblems: a threaded BLAS only
adds synchronisation there, and on a machine with few cores shared with other processes
it was measured tens of times slower than one thread.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

__all__ = ["one_blas_thread"]


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run the block with every loaded BLAS on one thread, then restore their settings.

    ``threadpoolctl.threadpool_limits`` finds the BLAS libraries loaded in the process
    (OpenBLAS, including the ``scipy_openblas`` builds of the numpy and scipy wheels, MKL,
    BLIS, FlexiBLAS) and sets their thread counts; on leaving the block, normally or by
    an exception, each gets its previous count back.  A library first loaded inside the
    block is not limited.

    Yields
    ------
    None
        Inside the block every BLAS known to ``threadpoolctl`` runs on one thread.
    """
    # imported here: most runs never check stability, and their start-up stays as it was
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        yield
