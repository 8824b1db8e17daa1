"""Set-up of the finite-element tests (the ``fem`` extra: DOLFINx, PETSc, SLEPc, gmsh, mpich).

Every test in ``tests/fem/`` gets the ``fem`` marker; a test that uses :func:`run_mpi`
also gets ``mpi``. Without the stack every test module here is skipped locally, with
the reason shown, but fails on CI (``CI`` set, as ``.ci/run`` does): CI must run the
finite elements, never skip them. The rest of the suite runs either way.

``dolfinx_solver`` (the PyPI wheel) is imported here, before any test module imports
``dolfinx``: the wheel must load its MPI and PETSc before DOLFINx's own bindings do. A
conda-forge DOLFINx, which has no ``dolfinx_solver``, is used as it is.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent

try:
    import dolfinx_solver  # noqa: F401  (must precede every import of dolfinx)
except ImportError:
    # a conda-forge DOLFINx has no dolfinx_solver (nor needs it)
    pass
try:
    import dolfinx  # noqa: F401
    import gmsh  # noqa: F401
except ImportError as exc:
    MISSING: str | None = (
        f"the fem extra is not installed ({exc}); pip install -e '.[fem]' "
        "(or '.[test]') with Python >= 3.12"
    )
else:
    MISSING = None


class _StackMissing(pytest.File):
    """A test module that cannot be imported without the stack: skipped, or failed on CI."""

    def collect(self):
        if os.environ.get("CI"):
            yield _FailOnCI.from_parent(self, name="fem_stack_installed")
        else:
            pytest.skip(MISSING)


class _FailOnCI(pytest.Item):
    def runtest(self) -> None:
        pytest.fail(f"CI must run the finite-element tests: {MISSING}", pytrace=False)

    def reportinfo(self):
        return self.path, None, self.name


def pytest_pycollect_makemodule(module_path: Path, parent: pytest.Collector):
    # importing the module would be a collection error, which stops the whole run
    if MISSING is not None:
        return _StackMissing.from_parent(parent, path=module_path)
    return None


#: mpirun of the venv the tests run in (mpich comes with the wheel)
MPIRUN = Path(sys.executable).with_name("mpirun")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        if HERE in Path(item.path).resolve().parents:
            item.add_marker(pytest.mark.fem)
            if "run_mpi" in getattr(item, "fixturenames", ()):
                item.add_marker(pytest.mark.mpi)


def mpi_env() -> dict[str, str]:
    """Environment for ``mpirun`` children on one machine.

    Hydra's fork launcher starts the ranks locally without looking for ssh or
    resolving host names (a sandbox or a container may have neither); one OpenMP/BLAS
    thread per rank so that ``-np 2`` does not oversubscribe a 2-core CI machine.
    """
    env = dict(os.environ)
    env.setdefault("HYDRA_LAUNCHER", "fork")
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(var, "1")
    return env


def run_mpi_script(
    script: str | Path,
    nprocs: int = 2,
    timeout: float = 180.0,
    args: tuple[str, ...] = (),
) -> str:
    """Run a Python file or code string under ``mpirun -np nprocs``; return its stdout.

    Parameters
    ----------
    script
        A path to a ``.py`` file, or Python source code (run with ``-c``). The code
        must import ``dolfinx_solver`` before ``dolfinx`` itself.
    nprocs
        Number of MPI ranks.
    timeout
        Seconds before every rank is killed and the test fails.
    args
        Extra command-line arguments for the script.

    Returns
    -------
    str
        The standard output of all ranks (interleaved as mpirun forwards it).
    """
    if not MPIRUN.exists():
        pytest.fail(f"{MPIRUN} not found: the fem extra brings mpich with mpirun in the venv")
    target = [str(script)] if isinstance(script, Path) else ["-c", script]
    cmd = [str(MPIRUN), "-np", str(nprocs), sys.executable, *target, *args]
    # own process group: on a timeout every rank is killed, not only mpirun
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=mpi_env(),
        start_new_session=True,
    )
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        pytest.fail(f"mpirun -np {nprocs} timed out after {timeout} s\n{out}\n{err}")
    if proc.returncode != 0:
        pytest.fail(
            f"mpirun -np {nprocs} exited with status {proc.returncode}\n"
            f"--- stdout ---\n{out}\n--- stderr ---\n{err}",
            pytrace=False,
        )
    return out


@pytest.fixture
def run_mpi() -> Callable[..., str]:
    """:func:`run_mpi_script`: ``run_mpi(script, nprocs=2, timeout=180.0, args=())``."""
    return run_mpi_script
