"""Entry point of the ``swellgrow`` command.

Exit status: 0 on success, 2 for bad input (a one-line message naming what is
wrong, never a traceback), 3 when a numerical solver fails.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence

from swellgrow import __version__
from swellgrow.errors import ConvergenceError, SwellgrowError

EXIT_USAGE = 2
EXIT_SOLVER = 3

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
            'Non-finite values are printed as the strings "inf"/"-inf" in JSON.'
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
        "--pb", type=_float, help="applied pressure P_b / G (adds phi_eq, Js_eq, growth_rate)"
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
    from swellgrow.io.jsonout import dumps
    from swellgrow.physics.limits import fast_diffusion_limits

    res = fast_diffusion_limits(
        args.chi, args.g, eta=args.eta, dmu0_bar=args.dmu0, pb=args.pb, k=args.k_over_g
    ).as_dict()
    if args.pb is None:
        for key in ("pressure", "phi_eq", "Js_eq", "growth_rate"):
            res.pop(key)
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
    return 0


def _add_reproduce(sub: argparse._SubParsersAction) -> None:
    from swellgrow.figures import FIGURES

    names = "\n".join(f"  {name:<8} {fig.description}" for name, fig in FIGURES.items())
    p = sub.add_parser(
        "reproduce",
        help="regenerate a figure of the paper (PNG plus the CSV of every curve)",
        description=(
            "Regenerate a figure of the paper: a PNG and one CSV per panel. Parameters named "
            "in the caption or text are used as given; other curve parameters are "
            "representative choices, recorded in each CSV header."
        ),
        epilog=f"figures:\n{names}\n\nexample:\n  swellgrow reproduce fig5 --out figures/",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("figure", choices=list(FIGURES), metavar="FIGURE", help="which figure")
    p.add_argument("--out", default="out", help="output folder (created if missing; default ./out)")
    p.add_argument(
        "--data",
        help="CSV of your own measurements to overlay (figures that accept data, e.g. fig11)",
    )
    p.set_defaults(func=_cmd_reproduce)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from pathlib import Path

    from swellgrow.figures import reproduce

    kwargs = {} if args.data is None else {"data": Path(args.data)}
    for path in reproduce(args.figure, Path(args.out), **kwargs):
        print(path)
    return 0


def _add_run(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "run",
        help="run one scenario file (TOML)",
        description=(
            "Run the simulation a scenario file describes and print a summary. The scenario "
            "names the model ('uniform': infinitely fast diffusion; 'spherical': a sphere "
            "with diffusion-consumption, [diffusion] tau_g_over_tau_d and optional [mesh]), "
            "the material "
            "(chi, G_over_mustar, K_over_G, eta or dmu0_bar), the loading (free, a constant "
            "pressure_over_G or pressure_over_Ph, or a confining [loading.shell]) and the "
            "output times in units of tau_g. See examples/ for annotated scenario files."
        ),
        epilog=(
            "examples:\n"
            "  swellgrow run examples/fig6a_medium_Gc250.toml\n"
            "  swellgrow run scenario.toml --json > result.json\n"
            "  swellgrow run scenario.toml --out results/   (timeseries.csv, summary.json)\n"
            "exit status: 0 success, 2 bad scenario or arguments, 3 solver failure\n"
            "(partial results are still written to --out)."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("--out", help="folder for the result files (created if missing)")
    p.add_argument(
        "--json",
        action="store_true",
        help="print the full result as one JSON object (spherical: with the profiles)",
    )
    p.set_defaults(func=_cmd_run)


def _cmd_run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from swellgrow.io.jsonout import dumps
    from swellgrow.io.results import write_results
    from swellgrow.scenario import load_scenario
    from swellgrow.solve import solve

    scenario = load_scenario(args.scenario)
    try:
        result = solve(scenario)
    except ConvergenceError as exc:
        if args.out and exc.partial is not None:
            write_results(Path(args.out), exc.partial, scenario.source)
        raise
    if args.out:
        for path in write_results(Path(args.out), result, scenario.source):
            print(f"wrote {path}", file=sys.stderr)
    if args.json:
        print(dumps(result.to_dict()))
        return 0
    d = result.to_dict()
    par = d["parameters"]
    print(
        f"{d['model']} model: chi = {par['chi']:g}, G/mu* = {par['G_over_mustar']:g}, "
        f"K/G = {par['K_over_G']:g}, eta = {par['eta']:.6g}, P_h/G = {par['P_homeostatic']:.6g}"
        + (f", tau_g/tau_d = {par['tau_g_over_tau_d']:g}" if "tau_g_over_tau_d" in par else "")
        + f", J0 = {par['J0']:.6g}"
    )
    print(f"  {'t/tau_g':>10} {'J/J0':>14} {'Js':>12} {'Jg':>14} {'P_b/G':>12} {'Gamma':>12}")
    for i, t in enumerate(d["t"]):
        print(
            f"  {t:>10.5g} {d['J_over_J0'][i]:>14.8g} {d['Js_mean'][i]:>12.7g} "
            f"{d['Jg_mean'][i]:>14.8g} {d['pressure'][i]:>12.6g} {d['growth_rate_mean'][i]:>12.6g}"
        )
    ev = {k: v for k, v in d.get("events", {}).items() if v is not None}
    if ev:
        print("  events: " + ", ".join(f"{k} = {v:.6g}" for k, v in ev.items()))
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
    _add_reproduce(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ConvergenceError as exc:
        print(f"swellgrow: solver failed: {exc}", file=sys.stderr)
        return EXIT_SOLVER
    except SwellgrowError as exc:
        print(f"swellgrow: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("swellgrow: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`: not an error of ours
        sys.stderr.close()
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
