"""Reproduce the paper's figures at two git revisions and compare their CSV files.

"No number changes" means: ``swellgrow reproduce`` writes the same CSV files before and
after a change.  This script checks it.  For each of the two revisions it checks the
revision out into a temporary git worktree (``git worktree add --detach``; ``.`` means
the working tree as it is, uncommitted changes included), runs

    python -m swellgrow reproduce NAME --out DIR/NAME

for each figure with that revision's ``src/`` first on ``PYTHONPATH`` (the same Python,
the one running this script, so the same installed dependencies), and then compares
every CSV file of the two runs, line by line: each line is split into its numbers and
the text between them; the text must be equal, the numbers equal to a relative
tolerance (``|a - b| <= rtol max(|a|, |b|)``; NaN equals NaN, inf equals inf).  The
header comments (``# ...``, where the figures print parameters and results) are
compared the same way.  PNG files are not compared.

Usage (from anywhere inside the repository)::

    python tools/compare_reproduce.py                      # HEAD~1 against HEAD, every figure
    python tools/compare_reproduce.py main . --figures fig5 fig6 tumor
    python tools/compare_reproduce.py main HEAD --skip stability wrinkling inclusion walls

It prints, for each CSV file, the largest absolute and relative difference of its
numbers, and whether its text and its number of lines agree, then the wall time of
each figure at each revision.  The exit status is 0 if every file agrees within
``--rtol`` (default 1e-12), 1 if any differs (or is missing on one side, or a
``reproduce`` fails), 2 for bad arguments.  ``--keep DIR`` keeps the outputs (in
``DIR/a`` and ``DIR/b``); the worktrees are always removed.

The finite-element studies need the ``fem`` extra and take long; the stability map takes
about 10 minutes per revision.  ``--figures`` and ``--skip`` choose.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

#: A number as the figures print them (and the words nan / inf).
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?|[-+]?\b(?:nan|inf)\b")


@dataclass
class FileReport:
    """What the comparison of one CSV file found."""

    name: str
    max_abs: float = 0.0
    max_rel: float = 0.0
    text_lines_differ: int = 0
    lines: tuple[int, int] = (0, 0)
    missing: str = ""
    worst: str = ""

    def ok(self, rtol: float) -> bool:
        return (
            not self.missing
            and self.text_lines_differ == 0
            and self.lines[0] == self.lines[1]
            and self.max_rel <= rtol
        )


@dataclass
class Timing:
    seconds: dict[str, float] = field(default_factory=dict)
    failed: dict[str, str] = field(default_factory=dict)


def split_line(line: str) -> tuple[list[str], list[float]]:
    """The text pieces between the numbers of ``line``, and the numbers."""
    texts, numbers, last = [], [], 0
    for m in NUMBER.finditer(line):
        texts.append(line[last : m.start()])
        numbers.append(float(m.group()))
        last = m.end()
    texts.append(line[last:])
    return texts, numbers


def difference(a: float, b: float) -> tuple[float, float]:
    """Absolute and relative difference of two numbers (0 for equal NaNs or infinities)."""
    if a == b or (math.isnan(a) and math.isnan(b)):
        return 0.0, 0.0
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf, math.inf
    d = abs(a - b)
    return d, d / max(abs(a), abs(b))


def compare_file(name: str, path_a: Path, path_b: Path) -> FileReport:
    """Compare one CSV file of the two runs."""
    rep = FileReport(name)
    if not path_a.exists() or not path_b.exists():
        rep.missing = "a" if not path_a.exists() else "b"
        return rep
    lines_a = path_a.read_text().splitlines()
    lines_b = path_b.read_text().splitlines()
    rep.lines = (len(lines_a), len(lines_b))
    for i, (la, lb) in enumerate(zip(lines_a, lines_b, strict=False)):
        if la == lb:
            continue
        ta, na = split_line(la)
        tb, nb = split_line(lb)
        if ta != tb or len(na) != len(nb):
            rep.text_lines_differ += 1
            continue
        for x, y in zip(na, nb, strict=True):
            d_abs, d_rel = difference(x, y)
            rep.max_abs = max(rep.max_abs, d_abs)
            if d_rel > rep.max_rel:
                rep.max_rel = d_rel
                rep.worst = f"line {i + 1}: {x!r} vs {y!r}"
    return rep


def figure_names(src: Path) -> list[str]:
    """The figures a revision registers (``swellgrow.figures.FIGURES``)."""
    code = "from swellgrow.figures import FIGURES; print(' '.join(FIGURES))"
    out = subprocess.run(
        [sys.executable, "-c", code], env=_env(src), capture_output=True, text=True, check=True
    )
    return out.stdout.split()


def _env(src: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(src), *filter(None, [env.get("PYTHONPATH")])])
    env.setdefault("SWELLGROW_PLOT_WORKER", "0")
    return env


def checkout(repo: Path, rev: str, where: Path) -> Path:
    """The source tree of ``rev``: a detached worktree at ``where`` (``.``: ``repo`` itself)."""
    if rev == ".":
        return repo
    subprocess.run(
        ["git", "-C", str(repo), "worktree", "add", "--detach", "--quiet", str(where), rev],
        check=True,
    )
    return where


def reproduce_all(tree: Path, names: list[str], out: Path) -> Timing:
    """Run ``reproduce`` for each figure of ``names`` with the sources of ``tree``."""
    timing = Timing()
    for name in names:
        start = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "swellgrow", "reproduce", name, "--out", str(out / name)],
            env=_env(tree / "src"),
            cwd=tree,
            capture_output=True,
            text=True,
        )
        timing.seconds[name] = time.perf_counter() - start
        if proc.returncode != 0:
            timing.failed[name] = (proc.stderr.strip().splitlines() or ["?"])[-1]
        print(f"  {name}: {timing.seconds[name]:.1f} s (exit {proc.returncode})", flush=True)
    return timing


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("a", nargs="?", default="HEAD~1", help="first revision (default HEAD~1)")
    parser.add_argument(
        "b", nargs="?", default="HEAD", help="second revision (default HEAD; '.': working tree)"
    )
    parser.add_argument("--figures", nargs="+", help="only these figures (default: every one)")
    parser.add_argument("--skip", nargs="+", default=[], help="figures to leave out")
    parser.add_argument("--rtol", type=float, default=1e-12, help="relative tolerance")
    parser.add_argument("--keep", type=Path, help="keep the outputs in this folder")
    args = parser.parse_args(argv)
    repo = Path(
        subprocess.run(
            ["git", "rev-parse", "--show-toplevel"], capture_output=True, text=True, check=True
        ).stdout.strip()
    )
    tmp = Path(tempfile.mkdtemp(prefix="compare_reproduce_"))
    trees: list[Path] = []
    try:
        timings = {}
        for label, rev in (("a", args.a), ("b", args.b)):
            tree = checkout(repo, rev, tmp / f"tree_{label}")
            if tree != repo:
                trees.append(tree)
            names = args.figures or figure_names(tree / "src")
            names = [n for n in names if n not in args.skip]
            print(f"{label} = {rev}: {' '.join(names)}", flush=True)
            timings[label] = reproduce_all(tree, names, tmp / label)
        reports = [
            compare_file(str(rel), tmp / "a" / rel, tmp / "b" / rel)
            for rel in sorted(
                {p.relative_to(tmp / side) for side in "ab" for p in (tmp / side).rglob("*.csv")}
            )
        ]
        return _report(reports, timings, args.rtol)
    finally:
        for tree in trees:
            subprocess.run(
                ["git", "-C", str(repo), "worktree", "remove", "--force", str(tree)], check=False
            )
        if args.keep is not None:
            args.keep.mkdir(parents=True, exist_ok=True)
            for side in "ab":
                if (tmp / side).exists():
                    shutil.copytree(tmp / side, args.keep / side, dirs_exist_ok=True)
        shutil.rmtree(tmp, ignore_errors=True)


def _report(reports: list[FileReport], timings: dict[str, Timing], rtol: float) -> int:
    bad = 0
    print(f"\n{'file':44s} {'max abs':>10s} {'max rel':>10s}  lines    verdict")
    for rep in reports:
        ok = rep.ok(rtol)
        bad += not ok
        verdict = "same" if rep.max_rel == 0 and ok else ("within rtol" if ok else "DIFFERS")
        if rep.missing:
            verdict = f"MISSING in {rep.missing}"
        elif rep.text_lines_differ:
            verdict += f" ({rep.text_lines_differ} lines differ in text)"
        if rep.worst and not ok:
            verdict += f"; worst {rep.worst}"
        lines = f"{rep.lines[0]}/{rep.lines[1]}"
        print(f"{rep.name:44s} {rep.max_abs:10.3g} {rep.max_rel:10.3g}  {lines:8s} {verdict}")
    for label, timing in timings.items():
        total = sum(timing.seconds.values())
        print(f"{label}: {total:.1f} s in all")
        for name, msg in timing.failed.items():
            bad += 1
            print(f"{label}: reproduce {name} FAILED: {msg}")
    print(f"\n{len(reports)} CSV files, {bad} problem(s) (rtol {rtol:g})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
