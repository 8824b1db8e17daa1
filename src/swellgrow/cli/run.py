"""The ``swellgrow run`` command: one scenario, from the file (or a checkpoint) to the output.

Its parser is in :mod:`swellgrow.cli.main`; this module does the run: it checks the
``--out`` folder before anything is solved, saves checkpoints, holds Ctrl-C and
SIGTERM while result files are replaced, starts the plot worker, writes the results
(or, when the solver fails, the partial results) and prints the summary or the JSON
object (on a solver failure too: :func:`failure_dict`).  Under ``mpirun`` every rank
solves and rank 0 alone writes and prints (:mod:`swellgrow.cli.mpi`).
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import signal
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swellgrow.cli.mpi import World, agreed
from swellgrow.cli.status import EXIT_INTERRUPTED, EXIT_SOLVER, one_line, warn
from swellgrow.errors import ConvergenceError, SwellgrowError

__all__ = [
    "FieldOutput",
    "checkpoint_interval",
    "cmd_run",
    "deferred_signals",
    "failure_dict",
    "out_folder",
    "print_summary",
    "skip_final_collection",
]


def skip_final_collection() -> None:
    """Let this process end without the garbage collector visiting every object first.

    At exit the interpreter collects the objects a run leaves (the figures, the
    arrays, the modules of scipy, h5py and matplotlib): 0.15-0.3 s of ``run --out``
    for tumor case A, more than the solve (benchmarks/outputs.py).  An exit handler
    that calls :func:`gc.freeze` moves them out of the collector's reach; the memory
    goes back with the process.  Every result file is closed (and synced) before the
    command returns, and the other exit handlers still run.  Registered once per
    process, so calling the command line in a long-lived process (tests, a notebook)
    only makes that process's own exit quicker.
    """
    global _FREEZE_AT_EXIT
    if not _FREEZE_AT_EXIT:
        import atexit
        import gc

        atexit.register(gc.freeze)
        _FREEZE_AT_EXIT = True


_FREEZE_AT_EXIT = False


def cmd_run(args: argparse.Namespace) -> int:
    """Run the scenario of ``args`` (see ``swellgrow run --help``); returns the exit status.

    Parameters
    ----------
    args
        The parsed ``run`` command line; ``args.world`` (a :class:`World`), when set,
        says which MPI rank this process is.

    Returns
    -------
    int
        0, :data:`EXIT_SOLVER` when the solver fails (the partial results are
        still written) or :data:`EXIT_INTERRUPTED`.
    """
    from swellgrow.errors import ParameterError, RunInterrupted

    skip_final_collection()
    if args.resume:
        if args.scenario or args.checkpoint_every is not None:
            raise ParameterError("--resume DIR takes no scenario file and no --checkpoint-every")
    elif not args.scenario:
        raise ParameterError("run: give a scenario file (or --resume DIR)")
    try:
        return _run(args)
    except RunInterrupted as exc:
        warn(str(exc))
        return EXIT_INTERRUPTED


@contextlib.contextmanager
def deferred_signals() -> Iterator[None]:
    """Hold Ctrl-C and SIGTERM while result files are replaced; act on them afterwards.

    Writing a result set takes well under a second for the CSV and JSON files; a
    signal in the middle would leave a folder whose manifest is missing.  Outside
    the main thread (where signal handlers cannot be set) this is a no-op.

    Raises
    ------
    KeyboardInterrupt
        On leaving, if a signal came while the block ran.
    """
    caught: list[int] = []

    def hold(signum, frame):
        caught.append(signum)

    try:
        old = {s: signal.signal(s, hold) for s in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    except BaseException:
        # a real failure inside (a full disk, say) is the news, not a signal held meanwhile
        for s, handler in old.items():
            signal.signal(s, handler)
        raise
    for s, handler in old.items():
        signal.signal(s, handler)
    if caught:
        raise KeyboardInterrupt


def out_folder(args: argparse.Namespace, resume_dir: str | None) -> Path | None:
    """The ``--out`` folder, checked before anything runs (see ``run --help``).

    Parameters
    ----------
    args
        The parsed ``run`` command line (``out`` and ``overwrite``).
    resume_dir
        The ``--resume`` folder, or ``None``: a resumed run writes into it unless
        ``--out`` names another.

    Returns
    -------
    pathlib.Path or None
        The folder (emptied of swellgrow's own files with ``--overwrite``), or
        ``None`` when the run writes no files.
    """
    from swellgrow.errors import ParameterError
    from swellgrow.io.results import clear_owned

    out = args.out if args.out is not None else resume_dir
    if out is None:
        if args.overwrite:
            raise ParameterError("--overwrite: needs --out DIR (the folder to replace)")
        return None
    if not str(out).strip():
        raise ParameterError("--out: empty folder name; give a folder, e.g. --out results")
    folder = Path(out)
    if folder.exists() and not folder.is_dir():
        raise ParameterError(f"--out {out}: exists and is not a folder")
    if resume_dir is not None and folder.resolve() == Path(resume_dir).resolve():
        return folder  # a resumed run continues its own folder
    entries = sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []
    if entries and not args.overwrite:
        shown = ", ".join(entries[:4]) + (", ..." if len(entries) > 4 else "")
        raise ParameterError(
            f"--out {out}: the folder is not empty ({shown}); give --overwrite to replace "
            "swellgrow's result files there, or choose a new folder"
        )
    if entries:
        clear_owned(folder)
    return folder


def checkpoint_interval(args: argparse.Namespace, scenario: Any) -> float | None:
    """``--checkpoint-every`` in units of tau_g, checked (``None`` without the option).

    Parameters
    ----------
    args
        The parsed ``run`` command line (``checkpoint_every`` and ``out``).
    scenario
        The scenario to run (:class:`swellgrow.scenario.Scenario`).

    Returns
    -------
    float or None
        The interval over tau_g.
    """
    from swellgrow.errors import ParameterError

    every = args.checkpoint_every
    if every is None:
        return None
    if not args.out:
        raise ParameterError("--checkpoint-every needs --out DIR for the checkpoint file")
    if not (math.isfinite(every) and every > 0):
        raise ParameterError(f"--checkpoint-every: {every!r}; must be a positive finite time")
    from swellgrow.models.registry import get_model

    if not get_model(scenario.model).supports_checkpoint:
        raise ParameterError(
            f"--checkpoint-every: not available for the {scenario.model} model (it is fast)"
        )
    scale = 1.0
    if scenario.units is not None:
        scale = scenario.units.seconds_per_unit() / scenario.units.tau_g_seconds
    every_bar = every * scale
    from swellgrow.models.base import MAX_CHECKPOINTS

    t_end = scenario.time.t_end / scale  # in the user's unit, as --checkpoint-every is
    unit = scenario.units.time_unit if scenario.units is not None else "tau_g"
    if every < t_end / MAX_CHECKPOINTS:
        raise ParameterError(
            f"--checkpoint-every {every:g}: would write about {t_end / every:.3g} checkpoints "
            f"before t_end = {t_end:g} {unit}; at most {MAX_CHECKPOINTS} are allowed (each "
            "rewrites the result files, so more would spend the run writing): the smallest "
            f"interval here is {t_end / MAX_CHECKPOINTS:.6g} {unit}"
        )
    if every_bar >= scenario.time.t_end:
        warn(
            f"--checkpoint-every {every:g} is not shorter than time.t_end: the run ends "
            "before the first checkpoint, so none is written"
        )
    return every_bar


class FieldOutput:
    """``on_output`` of a model with fields: ParaView files and, at ``t_end``, a PNG.

    Collective, like the solve: every rank calls it.  ``paths``: the files to list in
    the manifest (the VTX ``.bp`` folders are named by ``fields.json``).

    Parameters
    ----------
    folder
        The ``--out`` folder.
    t_end
        The end of the run (tau_g): the output that draws ``shape.png``.
    plots
        Whether to draw ``shape.png`` (not with ``--no-plots``).
    segment
        0, or for a resumed run the part of the run it writes (its own field files:
        :class:`swellgrow.io.fem_fields.FieldWriter`).
    """

    def __init__(self, folder: Path, t_end: float, *, plots: bool, segment: int = 0) -> None:
        from swellgrow.io.fem_fields import FieldWriter

        self.folder, self.t_end, self.plots = folder, t_end, plots
        self.writer = FieldWriter(folder, segment=segment)
        self.paths: list[Path] = []

    def __call__(self, output: Any) -> None:
        """Write the fields of one output time (and the shape, at ``t_end``)."""
        self.writer(output)
        if self.plots and output.t >= self.t_end * (1 - 1e-12):
            from swellgrow.io.fem_fields import deformed_shape_png

            png = deformed_shape_png(output, self.folder / "shape.png")
            if png is not None:
                self.paths.append(Path(png))

    def close(self) -> None:
        """Close the field files; the index (``fields.json``) goes first in ``paths``."""
        from swellgrow.io.fem_fields import INDEX

        self.writer.close()
        index = self.folder / INDEX
        if index.exists():
            self.paths.insert(0, index)


def _run(args: argparse.Namespace) -> int:
    plotter = _start_plotter(args)
    try:
        return _run_with(args, plotter)
    finally:
        if plotter is not None:
            plotter.close()  # unused (no plots after all, or the run stopped): ends it


def _world(args: argparse.Namespace) -> World:
    return getattr(args, "world", None) or World(0, 1)


def _start_plotter(args: argparse.Namespace) -> Any:
    """A :class:`swellgrow.io.plots.PlotWorker` if this command will draw the run plots.

    Started first, before the imports of the solver, so that its own imports (matplotlib)
    are done on another core by the time the plots are drawn.  Not under an MPI
    launcher of several processes (every rank would start one) and not when the
    environment variable ``SWELLGROW_PLOT_WORKER=0`` asks for the plots in-process.
    """
    if args.no_plots or (args.out is None and args.resume is None):
        return None
    how = os.environ.get("SWELLGROW_PLOT_WORKER", "auto")
    if how == "0" or (how == "auto" and not _idle_core()):
        return None
    if _world(args).size > 1:
        return None
    from swellgrow.io.plots import PLOTS, PlotWorker

    return PlotWorker(tuple((name,) for name in PLOTS) if how == "2" else (PLOTS,))


def _idle_core() -> bool:
    """Whether a core is free for a plot worker: more CPUs than running processes.

    On a machine whose cores are all busy a second process only shares them (the
    plots took 0.3-1 s longer that way, measured with a run on the other core); this
    command's own process is one of the running ones Linux counts in
    ``/proc/loadavg`` (elsewhere: whether there are two CPUs at all).
    """
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cpus = os.cpu_count() or 1
    if cpus < 2:
        return False
    try:
        with open("/proc/loadavg", encoding="ascii") as fh:
            fields = fh.read().split()
        running = int(fields[3].split("/")[0])  # this process included
        recent = float(fields[0])
    except (OSError, ValueError, IndexError):
        return True
    return running < cpus and recent < cpus


@dataclass
class _Run:
    """What a run needs besides its scenario's solve: where it writes and what it tells."""

    scenario: Any
    #: keyword arguments of :func:`swellgrow.solve.solve` (resume, on_output, checkpoints)
    options: dict[str, Any]
    #: the ``--out`` folder on rank 0; ``None`` without ``--out`` and on the other ranks
    out_dir: Path | None
    plotter: Any
    fields: FieldOutput | None = None
    #: physics the scenario did not state, told with the results
    notes: list[str] = field(default_factory=list)


def _prepare(args: argparse.Namespace, plotter: Any) -> _Run:
    """Read the scenario (or the checkpoint), check ``--out`` and wire the outputs."""
    from swellgrow.io.checkpoint import read_checkpoint
    from swellgrow.models.registry import get_model
    from swellgrow.scenario import load_scenario, parse_scenario

    options: dict[str, Any] = {}
    if args.resume:
        state, source, every_bar = read_checkpoint(Path(args.resume))
        scenario = parse_scenario(source)
        options.update(resume=state)
    else:
        scenario = load_scenario(args.scenario)
        every_bar = checkpoint_interval(args, scenario)
    world = _world(args)
    # under mpirun every rank solves (a model's solve may be collective), rank 0 writes
    out_dir = agreed(world, lambda: out_folder(args, args.resume))
    if world.comm is not None and world.size > 1:
        out_dir = world.comm.bcast(out_dir, root=0)  # field files are written by all ranks
    field_output = get_model(scenario.model).field_output
    if plotter is not None and (out_dir is None or field_output):
        # a field-output (FEM) run takes minutes: its plots are drawn in-process
        plotter.close()
        plotter = None
    run = _Run(scenario, options, out_dir, plotter)
    if out_dir is not None and field_output:
        # field files are written by every rank together (collective), the rest by rank 0
        # a resumed run writes its fields into files of its own: the earlier ones stay
        segment = int(options["resume"].get("field_segment", 0)) + 1 if args.resume else 0
        run.fields = FieldOutput(
            out_dir, scenario.time.t_end, plots=not args.no_plots, segment=segment
        )
        options.update(on_output=run.fields)
    if world.rank != 0:
        run.out_dir = None
    if world.rank == 0 and not args.resume:
        from swellgrow.scenario.defaults import default_notes

        # physics the scenario did not state; told with the results (a failure stays
        # one line on stderr)
        run.notes = default_notes(scenario)
    if every_bar is not None:
        options.update(checkpoint_every=every_bar, on_checkpoint=_checkpointer(run, every_bar))
    return run


def _checkpointer(run: _Run, every_bar: float) -> Any:
    """The ``on_checkpoint`` callback: the checkpoint and the results so far, on rank 0."""
    from swellgrow.io.checkpoint import write_checkpoint
    from swellgrow.io.results import write_results

    def on_checkpoint(snapshot: dict) -> None:
        if run.out_dir is None:  # a rank other than 0: the same steps, no files
            return
        state = snapshot["state"]
        if run.fields is not None:  # which field files a resume must not overwrite
            state = dict(state, field_segment=run.fields.writer.segment)
        with deferred_signals():
            write_checkpoint(run.out_dir, state, run.scenario.source, every_bar)
            write_results(run.out_dir, snapshot["partial"], run.scenario, extras=False)

    return on_checkpoint


def _progress_line(args: argparse.Namespace, scenario: Any) -> Any:
    """The progress line on a terminal, in the scenario's time unit (or ``None``)."""
    from swellgrow.cli.progress import ProgressLine
    from swellgrow.models.registry import get_model

    if args.json or args.no_progress or not get_model(scenario.model).reports_progress:
        return None
    unit, scale = "tau_g", 1.0
    if scenario.units is not None:
        unit = scenario.units.time_unit
        scale = scenario.units.tau_g_seconds / scenario.units.seconds_per_unit()
    return ProgressLine(scenario.time.t_end, unit, scale)


def _run_with(args: argparse.Namespace, plotter: Any) -> int:
    from swellgrow.errors import RunInterrupted
    from swellgrow.io.jsonout import dumps
    from swellgrow.io.present import result_dict
    from swellgrow.io.results import write_failure
    from swellgrow.solve import solve

    run = _prepare(args, plotter)
    progress = _progress_line(args, run.scenario)
    try:
        result = solve(run.scenario, progress=progress, **run.options)
    except (ConvergenceError, RunInterrupted) as exc:
        return _stopped(args, run, progress, exc)
    except SwellgrowError as exc:  # bad input found by the model: keep the record
        if progress is not None:
            progress.close("stopped")
        # a resume that is refused leaves its folder as it was: the partial results there
        # are all the user has of that run
        if run.out_dir is not None and not args.resume:
            with deferred_signals():
                write_failure(run.out_dir, run.scenario, one_line(exc))
        raise
    if progress is not None:
        progress.close()
    if run.fields is not None:
        run.fields.close()
    if run.out_dir is not None:
        _write(args, run, run.out_dir, result)
    for line in run.notes:
        warn(f"note: {line}")
    d = result_dict(result, run.scenario)
    if args.json:
        print(dumps(d))
    else:
        print_summary(d)
    return 0


def _stopped(args: argparse.Namespace, run: _Run, progress: Any, exc: SwellgrowError) -> int:
    """A run the solver failed or a signal stopped: keep what it computed, tell why.

    The partial result (or, with none, the scenario and the message) goes to ``--out``;
    a solver failure prints its line on stderr (and, with ``--json``, the result so far
    on stdout: :func:`failure_dict`) and returns :data:`EXIT_SOLVER`.  An
    interruption is raised again as :class:`swellgrow.errors.RunInterrupted`, naming the
    folder.
    """
    from swellgrow.errors import RunInterrupted
    from swellgrow.io.results import write_failure, write_results

    if progress is not None:
        progress.close("interrupted" if isinstance(exc, RunInterrupted) else "failed")
    if run.fields is not None:
        run.fields.close()  # the output times reached so far stay readable
    where = ""
    partial = getattr(exc, "partial", None)
    # a resume's folder keeps what it has unless there is a partial result to write
    if run.out_dir is not None and (partial is not None or not args.resume):
        with deferred_signals():
            if partial is not None:
                write_results(run.out_dir, partial, run.scenario)
            else:
                write_failure(run.out_dir, run.scenario, one_line(exc))
        where = f" (partial results, marked incomplete, written to {run.out_dir})"
    if isinstance(exc, RunInterrupted):
        raise RunInterrupted(f"{exc}{where}", time=exc.time, partial=partial) from None
    if args.json:
        from swellgrow.io.jsonout import dumps

        print(dumps(failure_dict(run.scenario, exc)))
    print(f"swellgrow: solver failed: {one_line(exc)}{where}", file=sys.stderr)
    return EXIT_SOLVER


def failure_dict(scenario: Any, exc: ConvergenceError) -> dict[str, Any]:
    """The ``run --json`` object of a run the solver failed (exit status 3).

    The object a complete run prints, with ``"complete": false``, the solver's
    message and every output row computed before the failure.  A failure before the
    first output has no result to show: the object then names the model, the time
    unit, ``complete`` and the message, with no rows (``"t": []``).

    Parameters
    ----------
    scenario
        The scenario that was run (:class:`swellgrow.scenario.Scenario`).
    exc
        The solver's failure; its ``partial`` is the result so far, or ``None``.

    Returns
    -------
    dict
        JSON-ready (:func:`swellgrow.io.jsonout.dumps`).
    """
    from swellgrow.io.present import result_dict

    message = one_line(exc)
    if exc.partial is None:
        units = scenario.units
        return {
            "model": scenario.model,
            "t": [],
            "complete": False,
            "message": message,
            "t_unit": "tau_g" if units is None else units.time_unit,
        }
    d = result_dict(exc.partial, scenario)
    d["complete"] = False
    d["message"] = d.get("message") or message
    return d


def _write(args: argparse.Namespace, run: _Run, out_dir: Path, result: Any) -> None:
    """Write the complete result to ``out_dir`` (rank 0) and name each file on stderr."""
    from swellgrow.errors import RunInterrupted
    from swellgrow.io.results import write_results

    try:
        paths = write_results(
            out_dir,
            result,
            run.scenario,
            warn=warn,
            plots=not args.no_plots,
            guard=deferred_signals,
            plotter=run.plotter,
        )
    except KeyboardInterrupt:
        raise RunInterrupted(
            f"interrupted while writing the plots and NetCDF file; the files listed in "
            f"{out_dir / 'manifest.json'} are complete"
        ) from None
    if run.fields is not None and run.fields.paths:
        from swellgrow.io.atomic import update_manifest

        update_manifest(out_dir, run.fields.paths)
        paths = [*paths, *run.fields.paths]
    for path in paths:
        warn(f"wrote {path}")


def print_summary(d: dict[str, Any]) -> None:
    """Print a run's result as the table of ``swellgrow run`` (without ``--json``).

    Parameters
    ----------
    d
        The result as :func:`swellgrow.io.present.result_dict` gives it.
    """
    par = d["parameters"]
    print(
        f"{d['model']} model: chi = {par['chi']:g}, G/mu* = {par['G_over_mustar']:g}, "
        f"K/G = {par['K_over_G']:g}, eta = {par['eta']:.6g}, "
        f"P_h/G = {_number(par.get('P_homeostatic'))}"
        + (f", tau_g/tau_d = {par['tau_g_over_tau_d']:g}" if "tau_g_over_tau_d" in par else "")
        + f", J0 = {_number(par.get('J0'))}"
    )
    if d.get("message"):  # a complete run may still carry a note (e.g. a rigid shell)
        print(f"  note: {one_line(d['message'])}")
    tlabel = "t/tau_g" if d["t_unit"] == "tau_g" else f"t [{d['t_unit']}]"
    print(f"  {tlabel:>10} {'J/J0':>14} {'Js':>12} {'Jg':>14} {'P_b/G':>12} {'Gamma':>12}")
    for i, t in enumerate(d["t"]):
        print(
            f"  {t:>10.5g} {d['J_over_J0'][i]:>14.8g} {d['Js_mean'][i]:>12.7g} "
            f"{d['Jg_mean'][i]:>14.8g} {d['pressure'][i]:>12.6g} {d['growth_rate_mean'][i]:>12.6g}"
        )
    ev = {k: v for k, v in d.get("events", {}).items() if v is not None}
    if ev:
        print("  events (tau_g): " + ", ".join(f"{k} = {v:.6g}" for k, v in ev.items()))
    hj = d.get("homeostatic", {}).get("J_over_J0")
    if hj is not None:
        print(f"  homeostatic limit against the shell: J/J0 = {hj:.10g}")
    st = d["stats"]
    print("  solver: " + ", ".join(f"{k} = {v}" for k, v in st.items()))


def _number(value: float | None) -> str:
    """A derived number for the summary line; ``n/a`` where the model has none."""
    return "n/a" if value is None else f"{value:.6g}"
