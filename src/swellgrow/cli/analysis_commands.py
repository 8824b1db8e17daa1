"""The ``swellgrow fit`` and ``swellgrow sweep`` commands.

``add_fit_parser(sub)`` and ``add_sweep_parser(sub)`` register the subcommands on the
subparsers object of :func:`swellgrow.cli.main.build_parser`; each command returns
an exit status and raises :class:`swellgrow.errors.SwellgrowError` for bad input,
which ``main`` prints as one line.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from swellgrow import __version__
from swellgrow.errors import SwellgrowError
from swellgrow.io.atomic import ResultSet

__all__ = [
    "add_fit_parser",
    "add_sweep_parser",
    "cmd_fit",
    "cmd_sweep",
]


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _stderr(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------
# fit
# ---------------------------------------------------------------------------


def add_fit_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "fit",
        help="fit model parameters to measured growth curves (bounded least squares)",
        description=(
            "Fit free parameters of a base scenario to one or several datasets (CSV with "
            "time, volume_ratio or volume, optional error, and a '# key: value' header) "
            "by bounded nonlinear least squares. Reports estimates with confidence "
            "intervals, correlations, the reduced chi-square and an identifiability "
            "diagnosis; --out writes fit.json, parameters.csv, residuals.csv, curves.csv "
            "and PNG plots of the fitted curves and residuals. The configuration format "
            "is documented in swellgrow.analysis.config; see examples/fit_*.toml."
        ),
        epilog=(
            "examples:\n"
            "  swellgrow fit examples/fit_uniform_shell.toml\n"
            "  swellgrow fit examples/fit_tumor_cases.toml --out fit_out/ --workers 2\n"
            "  swellgrow fit examples/fit_uniform_shell.toml --bayes --out fit_out/\n"
            "  swellgrow fit examples/fit_uniform_shell.toml --out fit_out/ --no-plots\n"
            "exit status: 0 success, 2 bad configuration or data, 3 solver failure"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("config", help="fit configuration (TOML)")
    p.add_argument("--out", help="folder for the result files and plots (created if missing)")
    p.add_argument(
        "--no-plots",
        action="store_true",
        help="with --out: the data files only, no PNG plots (no matplotlib needed)",
    )
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument(
        "--bayes",
        action="store_true",
        help="then sample the posterior with emcee ([bayes] settings; extra 'bayes')",
    )
    p.add_argument(
        "--workers",
        type=_positive_int,
        help="processes for the solves of each Jacobian (default: [fit] workers, 1)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=cmd_fit)
    return p


def cmd_fit(args: argparse.Namespace) -> int:
    from swellgrow.analysis.config import load_fit_config
    from swellgrow.analysis.fit import (
        fit,
        format_report,
        plot_fit,
        sample_posterior,
        write_fit_outputs,
    )
    from swellgrow.io.jsonout import dumps

    config = load_fit_config(args.config)
    log = None if args.quiet else _stderr
    if log:
        names = ", ".join(p.name for p in config.free)
        log(f"fitting {names} of the {config.model} model to {len(config.datasets)} dataset(s) ...")
    result = fit(config, log=log, workers=args.workers)
    if args.bayes:
        if log:
            log("sampling the posterior with emcee ...")
        sample_posterior(config, result, log=log)
    if args.out:
        files = ResultSet(Path(args.out), meta={"swellgrow_version": __version__})
        files.begin()
        paths = write_fit_outputs(result, Path(args.out), plots=False)
        if not args.no_plots:
            try:
                paths += plot_fit(result, Path(args.out))
            except SwellgrowError as exc:  # matplotlib missing: the data files are written
                _stderr(f"swellgrow: warning: {exc}")
        for path in paths:
            files.add(path)
        files.commit()  # last: the folder's files are one fit's
        for path in paths:
            if log:
                log(f"wrote {path}")
    if args.json:
        d = result.to_dict()
        if d.get("posterior"):
            d["posterior"] = {k: v for k, v in d["posterior"].items() if k != "samples"}
        print(dumps(d))
    else:
        print(format_report(result))
    return 0


# ---------------------------------------------------------------------------
# sweep
# ---------------------------------------------------------------------------


def add_sweep_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "sweep",
        help="run a grid or sample of scenarios (processes or Dask); Sobol sensitivity",
        description=(
            "Run a parameter sweep over a base scenario: a grid, a Latin hypercube or a "
            "Sobol sample, or the Saltelli design of a Sobol sensitivity analysis "
            "(method = 'sobol_sensitivity'). Every point is one scenario; the results are "
            "gathered into one xarray Dataset (dimensions point and time) written as "
            "NetCDF to OUT/sweep.nc. Failed points are recorded (status, message), not "
            "fatal. The configuration format is documented in swellgrow.analysis.config; "
            "see examples/sweep_*.toml. Needs the 'analysis' extra."
        ),
        epilog=(
            "examples:\n"
            "  swellgrow sweep examples/sweep_uniform_grid.toml --out sweep_out/\n"
            "  swellgrow sweep examples/sweep_tumor_lhs.toml --workers 2\n"
            "  swellgrow sweep CONFIG.toml --scheduler tcp://10.0.0.5:8786   (existing Dask)\n"
            "  swellgrow sweep CONFIG.toml --scheduler local   (a Dask LocalCluster here)\n"
            "exit status: 0 when at least one point succeeded, 2 bad configuration or all "
            "points failed"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("config", help="sweep configuration (TOML)")
    p.add_argument("--out", default="out", help="output folder (created; default ./out)")
    p.add_argument(
        "--no-plots",
        action="store_true",
        help="no PNG plot (the Sobol indices' bar chart): sweep.nc and the CSV only",
    )
    p.add_argument(
        "--workers",
        type=_positive_int,
        help="local processes (1: serial; default: [sweep] workers, 2); with --scheduler "
        "local the number of Dask workers",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on an existing dask.distributed scheduler at ADDRESS, or 'local' to start "
        "a LocalCluster on this machine",
    )
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=cmd_sweep)
    return p


class _Progress:
    """The sweep's progress: a line about every 5 % of the points, with the wall time
    so far and an ETA (the points' mean cost so far times the points left); the last
    line says ``done in`` the total time."""

    def __init__(self) -> None:
        self.t0 = time.perf_counter()
        self.last = -1

    def __call__(self, done: int, total: int) -> None:
        from swellgrow.cli.progress import format_duration

        step = max(1, total // 20)
        if done == total or done // step != self.last:
            self.last = done // step
            elapsed = time.perf_counter() - self.t0
            rate = done / max(elapsed, 1e-9)
            if done >= total:
                when = f"done in {format_duration(elapsed)}"
            else:
                left = (total - done) / rate if done else float("inf")
                when = f"{format_duration(elapsed)}, ETA {format_duration(left)}"
            _stderr(f"  {done}/{total} points ({rate:.2f} points/s, {when})")


def cmd_sweep(args: argparse.Namespace) -> int:
    from swellgrow.analysis.config import load_sweep_config
    from swellgrow.analysis.sweep import run_sweep, summary, write_dataset

    config = load_sweep_config(args.config)
    out = Path(args.out)
    if not args.quiet:
        _stderr(f"sweep of the {config.model} model, method {config.method} ...")
    ds = run_sweep(
        config,
        workers=args.workers,
        scheduler=args.scheduler,
        progress=None if args.quiet else _Progress(),
    )
    files = ResultSet(out, meta={"swellgrow_version": __version__})
    files.begin()
    path = write_dataset(ds, out / "sweep.nc")
    files.add(path)
    print(summary(ds))
    print(f"  wrote {path}")
    if config.method == "sobol_sensitivity":
        from swellgrow.analysis.sensitivity import format_indices, plot_indices, write_indices_csv

        print(format_indices(ds))
        files.add(write_indices_csv(ds, out / "sobol_indices.csv"))
        print(f"  wrote {files.files[-1]}")
        if not args.no_plots:
            try:
                files.add(plot_indices(ds, out / "sobol_indices.png"))
                print(f"  wrote {files.files[-1]}")
            except SwellgrowError as exc:
                _stderr(f"swellgrow: warning: {exc}")
    files.commit()  # last: the folder's files are one sweep's
    if int(ds.attrs["n_ok"]) == 0:
        first = str(ds["message"].values[0])
        raise SwellgrowError(
            f"all {ds.sizes['point']} points failed (first: {first[:200]}); see {path}"
        )
    return 0
