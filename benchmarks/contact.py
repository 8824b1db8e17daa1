"""The contact table of docs/fem.md: exact contact (VI, augmented Lagrangian) against the
penalty.

Runs :func:`swellgrow.figures.contact_study.run_contact` for each asked case and prints
one markdown row per run (case, method, penetration, reached load, Newton iterations),
and the penalty's Richardson limit of ``J/J0`` where two penalties were run::

    python benchmarks/contact.py --case plates            # level 0, to day 2
    python benchmarks/contact.py --case box --days 3.5 --dt 0.1
    python benchmarks/contact.py --case plates --level 1 --penalty 3000 6000
    python benchmarks/contact.py --case cavity --days 3 --dt 0.1 --smoothing 1e-3 \
        --penalty 6000 --augmented 6000 60000 --continue

The spherical cavity is a curved wall: VI does not apply there, and its rows are the
penalty's and the augmented Lagrangian's (``--augmented``: its starting penalties).

Serial only; each run is one FEM process after the other.
"""

from __future__ import annotations

import argparse
import math

from swellgrow.figures.contact_study import richardson, run_contact, summary
from swellgrow.models.base import strict_dumps


def _richardson(runs, vi: bool) -> dict | None:
    """The penalty's k -> infinity limit of J/J0 from its last two runs (and VI's value)."""
    pen = [r for r in runs if r.method == "penalty"]
    if len(pen) < 2 or not all(r.complete for r in pen[-2:]):
        return None
    k1, k2 = pen[-2], pen[-1]
    day = float(min(k1.days[-1], k2.days[-1]))
    limit = richardson(k1.at(day, "J_over_J0"), k2.at(day, "J_over_J0"), k2.penalty / k1.penalty)
    out = dict(day=day, J_over_J0=float(limit), vi_J_over_J0=None, vi_rel_difference=None)
    if vi and runs[0].complete:
        at = float(runs[0].at(day, "J_over_J0"))
        out.update(vi_J_over_J0=at, vi_rel_difference=abs(at - limit) / limit)
    return out


def _print_table(rows: list[dict]) -> None:
    print(
        "| case | method | k (grown to) | day reached | J/J0 (over the bound) | "
        "penetration (R0) | max P/P_h | steps | Newton its / solves | failures | wall s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        k = "-" if r["penalty"] is None else f"{r['penalty']:.4g}"
        if r["penalty_in_use"] not in (None, r["penalty"]):
            k += f" ({r['penalty_in_use']:.4g})"
        bound = "" if math.isnan(r["J_over_bound"]) else f" ({r['J_over_bound']:.7g})"
        print(
            f"| {r['case']} (level {r['level']}) | {r['method']} | {k} | {r['day']:.4g} | "
            f"{r['J_over_J0']:.7g}{bound} | {r['penetration']:.3g} | {r['P_over_Ph']:.3g} | "
            f"{r['steps']} | {r['newton']} / {r['solves']} | {r['failures']} | "
            f"{r['wall_time']:.0f} |"
        )


def main(argv: list[str] | None = None) -> int:
    """Run the cases and print the table (``--json``: the rows and the limit as JSON only)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=("plates", "box", "cavity"), default="plates")
    ap.add_argument("--level", type=int, default=0)
    ap.add_argument("--days", type=float, default=2.0)
    ap.add_argument("--dt", type=float, default=0.25)
    ap.add_argument("--penalty", type=float, nargs="*", default=[1500.0, 3000.0])
    ap.add_argument("--smoothing", type=float, default=0.0)
    ap.add_argument(
        "--augmented",
        type=float,
        nargs="*",
        default=[],
        help="starting penalties of augmented-Lagrangian runs (none by default)",
    )
    ap.add_argument("--no-vi", action="store_true", help="no VI run (the cavity has none)")
    ap.add_argument(
        "--continue",
        dest="go_on",
        action="store_true",
        help="after_instability = 'continue' (the cavity's runs; default: stop)",
    )
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    kw = dict(level=args.level, t_end_days=args.days, dt_days=args.dt)
    if args.go_on:
        kw["after_instability"] = "continue"
    vi = not args.no_vi and args.case != "cavity"
    runs = [run_contact(args.case, "vi", **kw)] if vi else []
    for method, ks in (("penalty", args.penalty), ("augmented", args.augmented)):
        for k in ks:
            runs.append(run_contact(args.case, method, penalty=k, smoothing=args.smoothing, **kw))
    rows = summary(runs)
    limit = _richardson(runs, vi)
    if args.json:  # machine-readable only: NaN (a case without a bound) as "nan"
        print(strict_dumps({"rows": rows, "richardson": limit}))
        return 0
    _print_table(rows)
    if limit is not None:
        print(f"\nRichardson limit of J/J0 at day {limit['day']:g}: {limit['J_over_J0']:.7g}")
        if limit["vi_rel_difference"] is not None:
            print(
                f"VI {limit['vi_J_over_J0']:.7g}, relative difference "
                f"{limit['vi_rel_difference']:.2e}"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
