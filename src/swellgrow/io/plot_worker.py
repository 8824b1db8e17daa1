"""Processes that draw the run plots while ``run --out`` does the rest.

:class:`PlotWorker` starts them, gives them a run summary and takes back the PNG bytes;
:func:`serve` is the body of one of them.  Both ends of the pipe between them (a pickled
summary in, a pickled reply out) are here.  What a process draws is up to
:mod:`swellgrow.io.plots`: its ``_serve`` is the process's entry and hands :func:`serve`
the drawing.  This module imports nothing from that one, which takes :class:`PlotWorker`
and :data:`PLOTS` from here and gives them to its users as before
(``from swellgrow.io.plots import PlotWorker``).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["PLOTS", "PlotWorker", "serve"]

#: The run plots, in the order they are drawn (``profiles.png`` for a model with profiles).
#: Defined here, where a worker puts its replies in this order; :mod:`swellgrow.io.plots`,
#: which draws them, takes it from here.
PLOTS = ("timeseries.png", "profiles.png")


class PlotWorker:
    """Processes that draw the run plots while ``run --out`` does the rest.

    The two PNGs of a tumor run took as long as everything else of ``run --out``
    (importing matplotlib 0.4-0.6 s, laying out and rasterising 24 panels about 1 s,
    all in Python), while the machine's other core was idle.  The command starts
    the worker before its own imports: it imports matplotlib and parses the math
    text of the labels while the command imports scipy and solves, then draws the
    figures from the summary (:meth:`submit`) while the command writes the CSV,
    JSON and NetCDF files.  It sends the PNG bytes back and the command writes them
    into its result set, so the files and the manifest are those drawn in-process.

    A worker that cannot start, fails or is interrupted gives ``None``
    (:meth:`pngs`) and the caller draws in-process (which reports a missing
    matplotlib as before).  Closing the command's input ends an idle worker, so a
    command that stops early leaves no process behind.

    Parameters
    ----------
    groups
        The plots (of :data:`PLOTS`) each process draws: one process per group.
    """

    def __init__(self, groups: tuple[tuple[str, ...], ...] = (PLOTS,)) -> None:
        self._procs = [p for p in (_Drawer(names) for names in groups) if p.alive]
        self._submitted = False

    def submit(self, summary: dict[str, Any]) -> None:
        """Give the processes the ``summary`` to draw (once; later calls do nothing)."""
        import pickle

        if self._submitted or not self._procs:
            return
        self._submitted = True
        data = pickle.dumps(summary, protocol=pickle.HIGHEST_PROTOCOL)
        for proc in self._procs:
            proc.send(data)

    def pngs(self) -> list[tuple[str, bytes]] | None:
        """``(name, PNG bytes)`` in :data:`PLOTS` order, or ``None`` if a process failed."""
        if not self._submitted or not self._procs:
            self.close()
            return None
        replies = [proc.reply() for proc in self._procs]
        self.close()
        if any(r is None for r in replies):
            return None
        drawn = dict(item for reply in replies for item in reply)
        return [(name, drawn[name]) for name in PLOTS if name in drawn]

    def close(self) -> None:
        """End the processes (those still running) and release their pipes."""
        procs, self._procs = self._procs, []
        for proc in procs:
            proc.close()


#: How long a :class:`PlotWorker` may draw before it counts as failed (seconds).
_REPLY_SECONDS = 600.0


class _Drawer:
    """One process of a :class:`PlotWorker`: draws the plots ``names`` (``python -c``)."""

    def __init__(self, names: tuple[str, ...]) -> None:
        import subprocess
        import sys

        self._sender: Any = None
        # the drawing is io.plots', whose _serve hands it to serve() below (in that process)
        code = "from swellgrow.io.plots import _serve; _serve()"
        try:
            self._proc: Any = subprocess.Popen(
                [sys.executable, "-c", code, *names],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                env=_child_env(),
            )
        except OSError:
            self._proc = None

    @property
    def alive(self) -> bool:
        return self._proc is not None

    def send(self, data: bytes) -> None:
        """Send ``data`` from a thread: the process reads it only once its imports are
        done, and the command goes on writing its files meanwhile."""
        import threading

        self._sender = threading.Thread(target=self._write, args=(data,), daemon=True)
        self._sender.start()

    def _write(self, data: bytes) -> None:
        try:
            self._proc.stdin.write(data)
            self._proc.stdin.close()
        except (OSError, ValueError, AttributeError):  # it ended: reply() says so
            pass

    def reply(self) -> list[tuple[str, bytes]] | None:
        import pickle
        import subprocess

        if self._proc is None or self._sender is None:
            return None
        try:
            self._sender.join()  # it has closed the worker's input
            self._proc.stdin = None
            out, _ = self._proc.communicate(timeout=_REPLY_SECONDS)
            reply = pickle.loads(out) if self._proc.returncode == 0 and out else None
        except (OSError, subprocess.TimeoutExpired, pickle.UnpicklingError, EOFError, ValueError):
            reply = None  # (a worker that hangs is killed by close())
        if not isinstance(reply, dict) or "pngs" not in reply:
            return None
        return list(reply["pngs"])

    def close(self) -> None:
        proc, self._proc = self._proc, None
        if proc is None:
            return
        for pipe in (proc.stdin, proc.stdout):
            try:
                if pipe is not None:
                    pipe.close()
            except OSError:
                pass
        if proc.poll() is None:
            proc.kill()
        proc.wait()


def _child_env() -> dict[str, str]:
    """The environment of a :class:`PlotWorker`: this one, with swellgrow importable.

    The folder holding this process's ``swellgrow`` package goes first on
    ``PYTHONPATH``, so the worker imports the same code however this process found it.
    """
    import os

    import swellgrow

    env = dict(os.environ)
    root = str(Path(swellgrow.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
    return env


def serve(prepare: Callable[[], Any], draw: Callable[[Any, Any], list[tuple[str, bytes]]]) -> None:
    """The body of a :class:`PlotWorker` process (``python -c``, from the plots' ``_serve``).

    Calls ``prepare()`` before the data come (it imports matplotlib, warms its caches and
    lays out the figures), reads one pickled summary from stdin, and writes one pickled
    reply to stdout: ``{"pngs": draw(summary, prepared)}``, a list of ``(name, bytes)``,
    or ``{"error": text}``.  An empty input (the command stopped) ends it quietly; a
    ``prepare`` that fails ends it at once (a missing matplotlib shows when drawn
    in-process).
    """
    import os
    import pickle
    import signal
    import sys

    # Ctrl-C reaches the whole process group: the command decides what happens, and
    # the worker ends with its input
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        prepared = prepare()
    except Exception:  # noqa: BLE001 - a missing matplotlib shows when drawn in-process
        os._exit(1)
    data = sys.stdin.buffer.read()
    if not data:
        os._exit(0)
    try:
        reply: dict[str, Any] = {"pngs": list(draw(pickle.loads(data), prepared))}
    except Exception as exc:  # noqa: BLE001 - reported by drawing in-process
        reply = {"error": f"{type(exc).__name__}: {exc}"}
    sys.stdout.buffer.write(pickle.dumps(reply, protocol=pickle.HIGHEST_PROTOCOL))
    sys.stdout.buffer.flush()
    # the worker's objects go with the process: no teardown, no final collection
    os._exit(0 if "pngs" in reply else 1)
