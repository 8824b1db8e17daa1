"""Entry point of the ``swellgrow`` command.

Exit status: 0 on success, 2 for bad input (a one-line message naming what is
wrong, never a traceback), 3 when a numerical solver fails, 130 when interrupted.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import signal
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NamedTuple

from swellgrow import __version__
from swellgrow.cli.analysis_commands import add_fit_parser, add_sweep_parser
from swellgrow.errors import ConvergenceError, SwellgrowError

__all__ = [
    "EXIT_SOLVER",
    "World",
    "main",
    "mpi_world",
]

EXIT_USAGE = 2
EXIT_SOLVER = 3
EXIT_INTERRUPTED = 130

_LIMIT_ROWS = [
    ("dmu0_crit", "critical conversion energy Delta mu_0^c / mu* (eq:exact_uniform)"),
    ("dmu0", "conversion energy Delta mu_0 / mu*"),
    ("eta", "conversion energy ratio Delta mu_0 / Delta mu_0^c"),
    ("phi_free", "free solid fraction phi_f (eq:free_phi)"),
    ("Js_free", "free swelling ratio 1/phi_f"),
    ("phi_crit", "critical solid fraction phi_c (eq:exact_uniform)"),
    ("Js_crit", "critical swelling ratio 1/phi_c"),
    ("Js_max", "swelling ratio of maximum f_g^mix (section 5.1)"),
    ("P_homeostatic", "homeostatic pressure P_h / G (eq:Th_sol)"),
    ("f_star", "growth-law normalisation f_g^inf(phi_f) / mu*"),
    ("phi_eq", "equilibrium solid fraction at P_b (eq:eqb_sol_incomp)"),
    ("Js_eq", "equilibrium swelling ratio at P_b"),
    ("growth_rate", "dimensionless growth rate Gamma_bar at P_b (eq:gammabar_dimlss)"),
]


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def _add_limits(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "limits",
        help="closed-form fast-diffusion limits (critical swelling, homeostatic pressure, ...)",
        description=(
            "Evaluate the fast-diffusion limits of sections 5.1-5.2 of the paper for a "
            "uniform body in a bath: free and critical swelling, the homeostatic pressure "
            "P_h at which growth stops, and (with --pb) the equilibrium swelling and "
            "growth rate under an applied pressure. All quantities are dimensionless: "
            "pressures in units of the shear modulus G, energies in units of mu* = k_B T/omega_f."
        ),
        epilog=(
            "examples:\n"
            "  swellgrow limits --chi 0.6 --eta 0.972 --g 4e-5\n"
            "  swellgrow limits --chi 0.55 --dmu0 -0.3 --g 4e-5 --pb 10 --json\n"
            'Non-finite values are printed as the strings "inf"/"-inf" in JSON.\n'
            "P_h <= 0 means growth is arrested even when free (free_growth_arrested in JSON,\n"
            "a note in the table). The material rules are those of scenario files."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--chi", type=_float, required=True, help="Flory-Huggins parameter chi")
    energy = p.add_mutually_exclusive_group(required=True)
    energy.add_argument(
        "--eta",
        type=_float,
        help="conversion energy ratio eta = dmu0/dmu0_crit (< 1; -inf allowed)",
    )
    energy.add_argument("--dmu0", type=_float, help="conversion energy Delta mu_0 / mu*")
    p.add_argument("--g", type=_float, required=True, metavar="G_OVER_MUSTAR", help="G / mu*")
    p.add_argument(
        "--pb",
        type=_float,
        help="applied pressure P_b / G (adds phi_eq, Js_eq, growth_rate); a negative value "
        "in exponent form needs '=': --pb=-1e3",
    )
    p.add_argument(
        "--k-over-g",
        type=_float,
        default=math.inf,
        help="bulk to shear modulus ratio K/G of the body (default inf: perfectly incompressible)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    p.set_defaults(func=_cmd_limits)


def _cmd_limits(args: argparse.Namespace) -> int:
    from swellgrow.errors import ParameterError
    from swellgrow.io.jsonout import dumps
    from swellgrow.physics.limits import fast_diffusion_limits
    from swellgrow.scenario import validate_material

    # the material rules of scenario files, named by this command's flags
    flags = {"chi": "--chi", "G_over_mustar": "--g", "K_over_G": "--k-over-g"}
    flags.update(eta="--eta", dmu0_bar="--dmu0")
    validate_material(
        args.chi, args.g, args.k_over_g, eta=args.eta, dmu0_bar=args.dmu0, names=flags
    )
    if args.pb is not None and not math.isfinite(args.pb):
        raise ParameterError(f"--pb: {args.pb!r} is not allowed; allowed: a finite P_b/G")
    res = fast_diffusion_limits(
        args.chi, args.g, eta=args.eta, dmu0_bar=args.dmu0, pb=args.pb, k=args.k_over_g
    ).as_dict()
    if args.pb is None:
        for key in ("pressure", "phi_eq", "Js_eq", "growth_rate"):
            res.pop(key)
    # P_h <= 0 is physics, not a failure (section 5.2, fig 5c): phi_f >= phi_c, so the
    # free body (P_b = 0 >= P_h) does not grow; it would only under a tension P_b < P_h
    res["free_growth_arrested"] = not res["P_homeostatic"] > 0
    if args.json:
        print(dumps(res))
        return 0
    print(
        f"fast-diffusion limits for chi = {args.chi:g}, G/mu* = {args.g:g}, "
        f"K/G = {args.k_over_g:g}" + (f", P_b/G = {args.pb:g}" if args.pb is not None else "")
    )
    for key, text in _LIMIT_ROWS:
        if key in res:
            print(f"  {key:<14} {res[key]:>16.10g}   {text}")
    if res["free_growth_arrested"]:
        print(
            "  note: P_h <= 0: growth is arrested even when free (Js_free <= Js_crit, so "
            "f_g <= 0 at P_b = 0); only a tension P_b < P_h would let it grow"
        )
    return 0


def _warn(text: str) -> None:
    print(f"swellgrow: {text}", file=sys.stderr)


def _add_plot(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "plot",
        help="redraw the standard plots of a result folder written by 'run --out'",
        description=(
            "Redraw timeseries.png (and profiles.png) from DIR/summary.json (and the "
            "profiles from DIR/profiles.csv)."
        ),
    )
    p.add_argument("folder", help="a folder written by 'swellgrow run --out'")
    p.set_defaults(func=_cmd_plot)


def _cmd_plot(args: argparse.Namespace) -> int:
    from swellgrow.io.atomic import update_manifest
    from swellgrow.io.plots import plot_summary
    from swellgrow.io.results import read_summary

    folder = Path(args.folder)
    # summary.json no longer holds the profiles: read_summary adds them from profiles.csv
    paths = plot_summary(read_summary(folder), folder)
    update_manifest(folder, paths)
    for path in paths:
        print(path)
    return 0


class _FigureNames:
    """The choices of ``reproduce FIGURE``, looked up only when a figure name is checked.

    Importing :mod:`swellgrow.figures` pulls in the models and scipy (most of a
    second); every other command would pay for it just to build the parser.
    """

    def _names(self) -> list[str]:
        from swellgrow.figures import FIGURES

        return [*FIGURES, "all"]

    def __contains__(self, name: object) -> bool:
        return name in self._names()

    def __iter__(self) -> Iterator[str]:
        return iter(self._names())


def _reproduce_epilog() -> str:
    from swellgrow.figures import FIGURES

    names = "\n".join(f"  {name:<8} {fig.description}" for name, fig in FIGURES.items())
    return (
        f"figures:\n{names}\n  {'all':<8} every figure above, one after the other, into "
        "the same folder\n\nexamples:\n  swellgrow reproduce fig5 --out figures/\n"
        "  swellgrow reproduce all --out figures/   # every figure (the stability map: ~10 min)"
    )


class _LazyEpilogHelp(argparse.Action):
    """``-h/--help`` that fills in the parser's epilog (the figure list) when asked."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, **kw):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        parser.epilog = _reproduce_epilog()
        parser.print_help()
        parser.exit()


def _add_reproduce(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "reproduce",
        help="regenerate a figure of the paper (PNG plus the CSV of every curve)",
        description=(
            "Regenerate a figure of the paper: a PNG and one CSV per panel. Parameters named "
            "in the caption or text are used as given; other curve parameters are "
            "representative choices, recorded in each CSV header."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
        add_help=False,
    )
    p.add_argument("-h", "--help", action=_LazyEpilogHelp, help="show this help message and exit")
    p.add_argument("figure", choices=_FigureNames(), metavar="FIGURE", help="which figure, or all")
    p.add_argument("--out", default="out", help="output folder (created if missing; default ./out)")
    p.add_argument(
        "--data",
        help="CSV of your own measurements to overlay (figures that accept data, e.g. fig11)",
    )
    p.set_defaults(func=_cmd_reproduce)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from pathlib import Path

    from swellgrow.figures import FIGURES, reproduce

    if args.figure != "all":
        kwargs = {} if args.data is None else {"data": Path(args.data)}
        for path in reproduce(args.figure, Path(args.out), **kwargs):
            print(path)
        return 0
    # every figure; one that fails does not stop the others, and is named at the end
    failed: list[str] = []
    solver_failed = False
    for i, (name, fig) in enumerate(FIGURES.items(), start=1):
        print(f"swellgrow: {name} ({i}/{len(FIGURES)})", file=sys.stderr, flush=True)
        kwargs = {"data": Path(args.data)} if args.data and fig.accepts_data else {}
        try:
            for path in reproduce(name, Path(args.out), **kwargs):
                print(path, flush=True)
        except SwellgrowError as exc:
            failed.append(name)
            solver_failed |= isinstance(exc, ConvergenceError)
            print(f"swellgrow: {name} failed: {_one_line(exc)}", file=sys.stderr)
    if failed:
        print(f"swellgrow: not reproduced: {', '.join(failed)}", file=sys.stderr)
        return EXIT_SOLVER if solver_failed else EXIT_USAGE
    return 0


def _add_run(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "run",
        help="run one scenario file (TOML)",
        description=(
            "Run the simulation a scenario file describes and print a summary. The scenario "
            "names the model ('uniform': infinitely fast diffusion; 'spherical': a sphere "
            "with diffusion-consumption, [diffusion] tau_g_over_tau_d and optional [mesh]), "
            "the material (chi, G_over_mustar, K_over_G, eta or dmu0_bar - or physical "
            "quantities with units: G = '1 kPa', ...), the loading (free, a constant "
            "pressure_over_G or pressure_over_Ph, a pressure_history, or a confining "
            "[loading.shell]) and the output times (units of tau_g, or with units). "
            "See examples/ for annotated scenario files."
        ),
        epilog=(
            "examples:\n"
            "  swellgrow run examples/fig6a_medium_Gc250.toml\n"
            "  swellgrow run scenario.toml --json > result.json\n"
            "  swellgrow run scenario.toml --out results/   (CSV, JSON, NetCDF, PNG)\n"
            "  swellgrow run scenario.toml --out results/ --no-plots   (no PNG: faster)\n"
            "  mpirun -np 4 swellgrow run scenario.toml --out results/   (rank 0 writes)\n"
            "  swellgrow run examples/tumor_case_A.toml --out res/ --checkpoint-every 5\n"
            "  swellgrow run --resume res/\n"
            "  swellgrow run examples/fem_sphere_axisymmetric.toml --out fem/   (finite\n"
            "             elements: ParaView fields and shape.png too; docs/fem.md)\n"
            "scenario keys (dimensionless form; see swellgrow.scenario.units for physical):\n"
            "  model = 'uniform' | 'spherical' | 'fem'\n"
            "  [material] chi, G_over_mustar, K_over_G (or 'inf'), eta | dmu0_bar,\n"
            "             alpha (Omega_f/Omega_m, default 1), mobility ('one' | 'js_minus_1'\n"
            "             | 'js_minus_1_over_js'), solid ('neo_hookean' | 'mooney_rivlin';\n"
            "             spherical) with solid_n (0 <= n < 1, the weight of I2)\n"
            "  [diffusion] tau_g_over_tau_d (or 'inf'), transient (bool), initial_mu_bar\n"
            "  [loading] pressure_over_G | pressure_over_Ph | pressure_history = [[t, P/G]..]\n"
            "  [loading.shell] Gc_over_G, B_over_A (or 'inf'), n, Jc_over_J0, burst_time\n"
            "  [time] t_end, output = [...]   (units of tau_g)\n"
            "  [mesh] n_cells, grading        (spherical)\n"
            "  [geometry] shape ('sphere' | 'ellipsoid' | 'slab' | 'mesh' | 'film' |\n"
            "             'inclusion'), dimension ('axisymmetric' | 'plane_strain' | '3d'),\n"
            "             refinement, grading, surface_cells, semi_axes, size, path,\n"
            "             surface_mu_bar | surface_flux, [[geometry.walls]] point, normal,\n"
            "             wall_rounding (the walls' box with rounded edges, radius in R0),\n"
            "             [geometry.options] (film, inclusion), [geometry.medium] Gc_over_G, n\n"
            "             (a bonded confining medium: film, inclusion, mesh)   (fem)\n"
            "  [solver] rtol, atol, fixed_step, order (1-3; spherical), dt_max,\n"
            "           check_stability (bool), after_instability ('stop' | 'continue'),\n"
            "           wall_penalty, wall_smoothing (fem)\n"
            "result files: written atomically; manifest.json, written last, lists every file\n"
            "  of the set with its SHA-256 (a folder without it holds an unfinished write).\n"
            "exit status: 0 success, 2 bad scenario or arguments, 3 solver failure,\n"
            "130 interrupted by Ctrl-C or SIGTERM (partial results, marked incomplete, are\n"
            "still written to --out; a failure before the first output writes the scenario\n"
            "and the message to summary.json)."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scenario", nargs="?", help="scenario TOML file (omit with --resume)")
    p.add_argument(
        "--out",
        help="folder for the result files (created if missing; must be empty unless --overwrite)",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="let --out name a folder that is not empty: swellgrow's own files there (results, "
        "plots, manifest, checkpoint) are removed first; other files are left alone",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print the full result as one JSON object (spherical: with the profiles)",
    )
    p.add_argument(
        "--checkpoint-every",
        type=_float,
        metavar="T",
        help="spherical model: save a checkpoint and the results so far to --out every T "
        "(the scenario's time unit)",
    )
    p.add_argument("--resume", metavar="DIR", help="continue the run checkpointed in DIR")
    p.add_argument(
        "--no-plots",
        action="store_true",
        help="with --out: no PNG plots (they take most of the writing time; "
        "'swellgrow plot DIR' draws them later)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar on a terminal")
    p.set_defaults(func=_cmd_run)


@contextlib.contextmanager
def _deferred_signals() -> Iterator[None]:
    """Hold Ctrl-C and SIGTERM while result files are replaced; act on them afterwards.

    Writing a result set takes well under a second for the CSV and JSON files; a
    signal in the middle would leave a folder whose manifest is missing.  Outside
    the main thread (where signal handlers cannot be set) this is a no-op.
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


def _out_folder(args: argparse.Namespace, resume_dir: str | None) -> Path | None:
    """The ``--out`` folder, checked before anything runs (see ``run --help``)."""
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


def _checkpoint_interval(args: argparse.Namespace, scenario) -> float | None:
    """``--checkpoint-every`` in units of tau_g, checked (``None`` without the option)."""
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
        _warn(
            f"--checkpoint-every {every:g} is not shorter than time.t_end: the run ends "
            "before the first checkpoint, so none is written"
        )
    return every_bar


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


def _agreed(world: World, check: Any) -> Any:
    """``check()`` run on rank 0 only; a user error it raises is raised on every rank.

    Checks of the ``--out`` folder must not run on every rank: rank 0 may already be
    clearing or writing it.  Other ranks return ``None``; without a communicator
    they cannot hear of rank 0's error and go on (they write nothing, and the
    launcher reports rank 0's exit status).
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
        message = world.comm.bcast(None if error is None else _one_line(error), root=0)
        if message is not None and world.rank != 0:
            from swellgrow.errors import ParameterError

            raise ParameterError(message)
    if error is not None:
        raise error
    return value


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


def _cmd_run(args: argparse.Namespace) -> int:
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
        _warn(str(exc))
        return EXIT_INTERRUPTED


def _on_term(signum, frame):  # SIGTERM: stop like Ctrl-C, keeping partial results
    raise KeyboardInterrupt


class _FieldOutput:
    """``on_output`` of a model with fields: ParaView files and, at ``t_end``, a PNG.

    Collective, like the solve: every rank calls it.  ``paths``: the files to list in
    the manifest (the VTX ``.bp`` folders are named by ``fields.json``).
    """

    def __init__(self, folder: Path, t_end: float, *, plots: bool) -> None:
        from swellgrow.io.fem_fields import FieldWriter

        self.folder, self.t_end, self.plots = folder, t_end, plots
        self.writer = FieldWriter(folder)
        self.paths: list[Path] = []

    def __call__(self, output) -> None:
        self.writer(output)
        if self.plots and output.t >= self.t_end * (1 - 1e-12):
            from swellgrow.io.fem_fields import deformed_shape_png

            png = deformed_shape_png(output, self.folder / "shape.png")
            if png is not None:
                self.paths.append(Path(png))

    def close(self) -> None:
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
    world: World = getattr(args, "world", None) or World(0, 1)
    if world.size > 1:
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


def _run_with(args: argparse.Namespace, plotter: Any) -> int:
    from swellgrow.cli.progress import ProgressLine
    from swellgrow.errors import RunInterrupted
    from swellgrow.io.checkpoint import read_checkpoint, write_checkpoint
    from swellgrow.io.jsonout import dumps
    from swellgrow.io.present import result_dict
    from swellgrow.io.results import write_failure, write_results
    from swellgrow.models.registry import get_model
    from swellgrow.scenario import load_scenario, parse_scenario
    from swellgrow.solve import solve

    options: dict = {}
    if args.resume:
        state, source, every_bar = read_checkpoint(Path(args.resume))
        scenario = parse_scenario(source)
        options.update(resume=state)
    else:
        scenario = load_scenario(args.scenario)
        every_bar = _checkpoint_interval(args, scenario)
    world: World = getattr(args, "world", None) or World(0, 1)
    # under mpirun every rank solves (a model's solve may be collective), rank 0 writes
    out_dir = _agreed(world, lambda: _out_folder(args, args.resume))
    if world.comm is not None and world.size > 1:
        out_dir = world.comm.bcast(out_dir, root=0)  # field files are written by all ranks
    fields = None
    if plotter is not None and (
        out_dir is None or getattr(get_model(scenario.model), "field_output", False)
    ):
        # a field-output (FEM) run takes minutes: its plots are drawn in-process
        plotter.close()
        plotter = None
    if out_dir is not None and getattr(get_model(scenario.model), "field_output", False):
        # field files are written by every rank together (collective), the rest by rank 0
        fields = _FieldOutput(out_dir, scenario.time.t_end, plots=not args.no_plots)
        options.update(on_output=fields)
    if world.rank != 0:
        out_dir = None
    notes: list[str] = []
    if world.rank == 0 and not args.resume:
        from swellgrow.scenario.defaults import default_notes

        # physics the scenario did not state; told with the results (a failure stays
        # one line on stderr)
        notes = default_notes(scenario)
    if every_bar is not None:

        def on_checkpoint(snapshot: dict) -> None:
            if out_dir is None:  # a rank other than 0: the same steps, no files
                return
            with _deferred_signals():
                write_checkpoint(out_dir, snapshot["state"], scenario.source, every_bar)
                write_results(out_dir, snapshot["partial"], scenario, extras=False)

        options.update(checkpoint_every=every_bar, on_checkpoint=on_checkpoint)
    unit, scale = "tau_g", 1.0
    if scenario.units is not None:
        unit = scenario.units.time_unit
        scale = scenario.units.tau_g_seconds / scenario.units.seconds_per_unit()
    progress = None
    if not args.json and not args.no_progress and get_model(scenario.model).reports_progress:
        progress = ProgressLine(scenario.time.t_end, unit, scale)
    try:
        result = solve(scenario, progress=progress, **options)
    except (ConvergenceError, RunInterrupted) as exc:
        if progress is not None:
            progress.close("interrupted" if isinstance(exc, RunInterrupted) else "failed")
        if fields is not None:
            fields.close()  # the output times reached so far stay readable
        where = ""
        # a resume's folder keeps what it has unless there is a partial result to write
        if out_dir is not None and (exc.partial is not None or not args.resume):
            with _deferred_signals():
                if exc.partial is not None:
                    write_results(out_dir, exc.partial, scenario)
                else:
                    write_failure(out_dir, scenario, _one_line(exc))
            where = f" (partial results, marked incomplete, written to {out_dir})"
        if isinstance(exc, RunInterrupted):
            raise RunInterrupted(f"{exc}{where}", time=exc.time, partial=exc.partial) from None
        print(f"swellgrow: solver failed: {_one_line(exc)}{where}", file=sys.stderr)
        return EXIT_SOLVER
    except SwellgrowError as exc:  # bad input found by the model: keep the record
        if progress is not None:
            progress.close("stopped")
        # a resume that is refused leaves its folder as it was: the partial results there
        # are all the user has of that run
        if out_dir is not None and not args.resume:
            with _deferred_signals():
                write_failure(out_dir, scenario, _one_line(exc))
        raise
    if progress is not None:
        progress.close()
    if fields is not None:
        fields.close()
    if out_dir is not None:
        try:
            paths = write_results(
                out_dir,
                result,
                scenario,
                warn=_warn,
                plots=not args.no_plots,
                guard=_deferred_signals,
                plotter=plotter,
            )
        except KeyboardInterrupt:
            raise RunInterrupted(
                f"interrupted while writing the plots and NetCDF file; the files listed in "
                f"{out_dir / 'manifest.json'} are complete"
            ) from None
        if fields is not None and fields.paths:
            from swellgrow.io.atomic import update_manifest

            update_manifest(out_dir, fields.paths)
            paths = [*paths, *fields.paths]
        for path in paths:
            _warn(f"wrote {path}")
    for line in notes:
        _warn(f"note: {line}")
    d = result_dict(result, scenario)
    if args.json:
        print(dumps(d))
        return 0
    par = d["parameters"]
    print(
        f"{d['model']} model: chi = {par['chi']:g}, G/mu* = {par['G_over_mustar']:g}, "
        f"K/G = {par['K_over_G']:g}, eta = {par['eta']:.6g}, "
        f"P_h/G = {_number(par.get('P_homeostatic'))}"
        + (f", tau_g/tau_d = {par['tau_g_over_tau_d']:g}" if "tau_g_over_tau_d" in par else "")
        + f", J0 = {_number(par.get('J0'))}"
    )
    if d.get("message"):  # a complete run may still carry a note (e.g. a rigid shell)
        print(f"  note: {_one_line(d['message'])}")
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
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="swellgrow",
        description=(
            "Coupled swelling and growth of soft biological matter (Chockalingam & Cohen): "
            "closed-form limits, simulations and the paper's figures."
        ),
        epilog="Run 'swellgrow COMMAND --help' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"swellgrow {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    _add_limits(sub)
    _add_run(sub)
    _add_plot(sub)
    _add_reproduce(sub)
    add_fit_parser(sub)
    add_sweep_parser(sub)
    return parser


def _number(value: float | None) -> str:
    """A derived number for the summary line; ``n/a`` where the model has none."""
    return "n/a" if value is None else f"{value:.6g}"


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).splitlines())


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    Under ``mpirun -np N`` every process runs the command (a model's solve may be
    collective); only rank 0 prints, and ``run`` writes result files on rank 0 only
    (see :func:`mpi_world`).
    """
    world = mpi_world()
    if world.rank == 0:
        return _main(argv, world)
    # the other ranks are silent; a traceback (a crash, not a user error) still shows
    with (
        open(os.devnull, "w", encoding="utf-8") as null,
        contextlib.redirect_stdout(null),
        contextlib.redirect_stderr(null),
    ):
        return _main(argv, world)


def _main(argv: Sequence[str] | None, world: World) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.world = world
    try:  # SIGTERM (a batch system's kill) stops any command like Ctrl-C, keeping results
        previous = signal.signal(signal.SIGTERM, _on_term)
    except ValueError:  # not the main thread: leave signals alone
        previous = None
    try:
        return args.func(args)
    except ConvergenceError as exc:
        print(f"swellgrow: solver failed: {_one_line(exc)}", file=sys.stderr)
        return EXIT_SOLVER
    except SwellgrowError as exc:
        print(f"swellgrow: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("swellgrow: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # output piped into e.g. `head`: not an error of ours
        sys.stderr.close()
        return 0
    except OSError as exc:  # e.g. an --out folder that cannot be created or written
        where = f" ({exc.filename})" if exc.filename else ""
        print(f"swellgrow: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return EXIT_USAGE
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
