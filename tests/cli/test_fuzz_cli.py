"""Property-based fuzzing of the whole command line: ``run``, ``fit`` and ``sweep``.

Each case is a valid input file (a scenario, a fit or a sweep configuration, chosen
to solve in a fraction of a second) with one to three mutations - a value replaced by
NaN, an infinity, a signed zero, a huge or tiny number (also ``1e400`` as TOML text and
``10**30`` integers), a value of the wrong type or with the wrong unit, a deleted
required key, an unknown key - or damaged as text (a UTF-8 BOM, a duplicated key, an
empty file, invalid TOML), run through :func:`swellgrow.cli.main.main` in-process.
``tests/scenario/test_fuzz_scenarios.py`` fuzzes the scenario parser and the solver directly;
this file holds the command line to its contract (``swellgrow.cli.main``):

* the exit status is 2 (bad input) or 3 (solver failure), or 0 with finite results;
* on exit 2 or 3 stderr ends with exactly one ``swellgrow: error: ...`` (2) or
  ``swellgrow: solver failed: ...`` (3) line.  Other lines are allowed only where the
  CLI documents them: ``swellgrow: ...`` notices of the files a ``run --out`` wrote
  (partial results of a failed run), and argparse's own usage text for a malformed
  option (``usage: ...`` then ``swellgrow run: error: ...``);
* no traceback, and no exception other than ``SystemExit`` escapes ``main``;
* a run finishes (a case that hangs, e.g. a checkpoint interval of 1e-300, fails after
  :data:`CASE_TIMEOUT` seconds instead of blocking the suite).

Finite results: with ``--json`` every number in stdout is finite.  The JSON writer
prints infinities as the strings ``"inf"``/``"-inf"``; they are accepted only at a key
whose input was itself infinite - ``K_over_G = "inf"`` (perfect incompressibility),
``tau_g_over_tau_d = "inf"`` (infinitely fast diffusion), ``B_over_A = "inf"`` (a
confining medium), ``eta = -inf`` (an infinitely favourable conversion) - and ``"nan"``
never.  The echo of the input (``scenario``, ``scenarios``) is not checked: it repeats
what was given.  A sweep that exits 0 has no point with status ``error`` (an unexpected
exception) and finite time series at every ``ok`` point.

The output folder contract (``assert_consistent_out``): after any exit, either the
folder has no ``manifest.json`` and no result files, or every file ``manifest.json``
lists exists with its sha256 (``swellgrow.io.atomic``); checked after every ``run --out``
case, and in tests of its own.

Known regressions are ``@example`` cases of the property tests; failures
found by the random search are added the same way.  ``test_fuzz_cli_long`` (slow) runs
thousands of cases and prints how many it tried.
"""

from __future__ import annotations

import contextlib
import copy
import hashlib
import io
import json
import math
import os
import re
import signal
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, Phase, example, given, settings
from hypothesis import strategies as st

from swellgrow.cli.main import main

#: Seconds one case may take before it counts as hanging (the slowest base takes ~1 s).
#: Some extreme but valid inputs run long before an honest exit 3: a sphere growing by
#: diffusion-consumption to t_end = 1e30 takes ~1200 steps (5 s alone, over 20 s on a
#: loaded machine) until Newton stalls near t = 1e11 tau_g.
CASE_TIMEOUT = 60

# ---------------------------------------------------------------------------
# base inputs: valid, and fast (each well under a second)
# ---------------------------------------------------------------------------

MATERIAL = {"chi": 0.55, "G_over_mustar": 4e-5, "K_over_G": "inf", "eta": 0.95}
TUMOR = {"chi": 0.6, "G_over_mustar": 4e-5, "K_over_G": 1e6, "eta": 0.972}
SHELL = {"Gc_over_G": 250.0, "B_over_A": "inf", "n": 0.9, "Jc_over_J0": 1.0}
SHORT = {"t_end": 1.0, "output": [0.0, 0.5, 1.0]}

RUN_BASES: dict[str, dict[str, Any]] = {
    "uniform_free": {"model": "uniform", "material": MATERIAL, "time": SHORT},
    "uniform_shell": {
        "model": "uniform",
        "material": MATERIAL,
        "loading": {"shell": SHELL},
        "time": SHORT,
    },
    "uniform_pressure": {
        "model": "uniform",
        "material": MATERIAL,
        "loading": {"pressure_over_Ph": 0.5},
        "time": SHORT,
    },
    "uniform_burst": {
        "model": "uniform",
        "material": MATERIAL,
        "loading": {"shell": {**SHELL, "B_over_A": 1.05, "Jc_over_J0": 1.2, "burst_time": 0.5}},
        "time": SHORT,
    },
    "spherical": {
        "model": "spherical",
        "material": TUMOR,
        "diffusion": {"tau_g_over_tau_d": 1000.0},
        "mesh": {"n_cells": 20},
        "time": SHORT,
    },
    "spherical_shell": {
        "model": "spherical",
        "material": TUMOR,
        "diffusion": {"tau_g_over_tau_d": 1000.0},
        "loading": {"shell": {**SHELL, "B_over_A": 1.25}},
        "mesh": {"n_cells": 20},
        "time": SHORT,
    },
    "physical_uniform": {
        "model": "uniform",
        "material": {
            "G": "1 kPa",
            "chi": 0.59,
            "eta": -10.0,
            "temperature": "300 K",
            "omega_f": "1.66e-28 m^3",
        },
        "growth": {"tau_g": "2.17 h"},
        "loading": {"shell": {"Gc": "100 kPa", "B_over_A": "inf", "n": 0.0}},
        "time": {"t_end": "2 h", "output": ["0 h", "1 h", "2 h"]},
    },
    "physical_spherical": {
        "model": "spherical",
        "material": {
            "G": "1 kPa",
            "K": "1 GPa",
            "chi": 0.6,
            "dmu0": "-10.15 MPa",
            "temperature": "300 K",
            "omega_f": "1.66e-28 m^3",
        },
        "geometry": {"R0": "56.33 um"},
        "diffusion": {"D": "3.6e-7 cm^2/s"},
        "growth": {"tau_g": "1.0317 day"},
        "mesh": {"n_cells": 20},
        "time": {"t_end": "1 day", "output": ["0 day", "0.5 day", "1 day"]},
    },
}

DATA_CSV = """\
# time_unit: hour
# condition: free uniform growth (made up for the CLI fuzz test)
# source: hand-written, close to exp(t / 20 h)
time,volume_ratio
0,1.0
2,1.106
4,1.221
6,1.35
8,1.49
"""

FIT_DATASET = {"name": "free", "file": "data.csv", "relative_error": 0.05}
FIT_BASES: dict[str, dict[str, Any]] = {
    "fit_uniform": {
        "scenario": {"model": "uniform", "material": MATERIAL, "time": SHORT},
        "datasets": [FIT_DATASET],
        "parameters": {"tau_g": {"initial": 15.0, "bounds": [5.0, 100.0], "unit": "hour"}},
        "fit": {"max_nfev": 20, "curve_points": 20},
    },
}

SWEEP_SCENARIO = {
    "model": "uniform",
    "material": MATERIAL,
    "loading": {"shell": SHELL},
    "time": SHORT,
}
SWEEP_BASES: dict[str, dict[str, Any]] = {
    "sweep_grid": {
        "scenario": SWEEP_SCENARIO,
        "sweep": {"method": "grid", "outputs": ["J_over_J0", "pressure"]},
        "parameters": {"Gc_over_G": {"values": [50.0, 250.0]}},
    },
    "sweep_lhs": {
        "scenario": SWEEP_SCENARIO,
        "sweep": {"method": "latin_hypercube", "points": 3, "seed": 1},
        "parameters": {"eta": {"bounds": [0.9, 0.97]}},
    },
    "sweep_sobol": {
        "scenario": {
            "model": "uniform",
            "material": MATERIAL,
            "loading": {"pressure_over_G": 10.0},
            "time": SHORT,
        },
        "sweep": {"method": "sobol_sensitivity", "points": 32, "seed": 2},
        "parameters": {"pressure_over_G": {"bounds": [0.0, 100.0]}, "eta": {"bounds": [0.9, 0.97]}},
        "sensitivity": {"outputs": ["J_over_J0@end"], "resamples": 100},
    },
}

BASES = {**RUN_BASES, **FIT_BASES, **SWEEP_BASES}


def command_of(base: str) -> str:
    return "fit" if base in FIT_BASES else "sweep" if base in SWEEP_BASES else "run"


# ---------------------------------------------------------------------------
# a small TOML writer that can also write what tomllib cannot round-trip
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Raw:
    """TOML text written verbatim, e.g. ``1e400`` (which tomllib reads as inf)."""

    text: str


def _key(k: str) -> str:
    bare = k and all(c.isalnum() or c in "-_" for c in k) and k.isascii()
    return k if bare else json.dumps(k)


def _value(v: Any) -> str:
    if isinstance(v, Raw):
        return v.text
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)  # nan, inf, -inf, -0.0 and 1e-300 are all TOML
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def to_toml(d: dict[str, Any], prefix: tuple[str, ...] = ()) -> str:
    """A TOML document for ``d``: scalars first, then one ``[table]`` per sub-mapping."""
    lines = [f"{_key(k)} = {_value(v)}" for k, v in d.items() if not isinstance(v, dict)]
    for k, v in d.items():
        if isinstance(v, dict):
            name = (*prefix, k)
            lines.append("")
            lines.append("[" + ".".join(_key(p) for p in name) + "]")
            lines.append(to_toml(v, name))
    return "\n".join(lines)


# ---------------------------------------------------------------------------
# mutations
# ---------------------------------------------------------------------------

NUMBERS = [
    math.nan,
    math.inf,
    -math.inf,
    0.0,
    -0.0,
    0,
    1e308,
    -1e308,
    Raw("1e400"),
    Raw("-1e400"),
    10**30,
    -(10**30),
    1e-300,
    -1e-300,
    -1.0,
    2,
]
WRONG_TYPES = ["yes", "", "inf", "nan", "-inf", True, False, [1, 2], [], {"a": 1}, {}]
WRONG_UNITS = [
    "3 parsec",
    "2 h",
    "1 kPa",
    "1 m",
    "kPa",
    "1e400 Pa",
    "nan Pa",
    "inf h",
    "-5 s",
    "300 delta_degC",
    "26.85 degC",
    "0 K",
]
NASTY = st.sampled_from(NUMBERS + WRONG_TYPES + WRONG_UNITS)
SCALES = [1e-300, 1e-12, 1e-3, 0.5, 0.999, 1.001, 2.0, 1e3, 1e12, 1e300, -1.0]
UNKNOWN_KEYS = ["bogus", "Chi", "eta ", "t_End", "x.y", "\u00e9t\u00e9"]


def _paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Every key and list index below ``node``, as tuples of keys/indices."""
    out: list[tuple] = []
    items = node.items() if isinstance(node, dict) else enumerate(node)
    for k, v in items:
        out.append((*prefix, k))
        if isinstance(v, dict | list):
            out += _paths(v, (*prefix, k))
    return out


def _parent(root: Any, path: tuple) -> Any:
    node = root
    for k in path[:-1]:
        node = node[k]
    return node


_QUANTITY = re.compile(r"^\s*([-+]?[0-9.]+(?:[eE][-+]?[0-9]+)?)\s+(\S.*)$")


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


@dataclass(frozen=True)
class Case:
    """One command line: ``command FILE args``, with the file's text and what was done."""

    base: str
    text: str | bytes
    args: tuple[str, ...] = ()
    out: bool = False
    what: tuple[str, ...] = field(default=(), compare=False)

    @property
    def command(self) -> str:
        return command_of(self.base)


def case(base: str, *edits: tuple, args: tuple[str, ...] = (), out: bool = False) -> Case:
    """A case from ``edits`` of a base: ``("set", path, value)``, ``("del", path)``."""
    data = copy.deepcopy(BASES[base])
    for edit in edits:
        if edit[0] == "set":
            node = data
            for k in edit[1][:-1]:
                node = node.setdefault(k, {}) if isinstance(node, dict) else node[k]
            node[edit[1][-1]] = edit[2]
        else:
            del _parent(data, edit[1])[edit[1][-1]]
    return Case(base, to_toml(data), args, out, tuple(map(repr, edits)))


@st.composite
def mutated_case(draw, bases: list[str]) -> Case:
    base = draw(st.sampled_from(bases))
    data = copy.deepcopy(BASES[base])
    what: list[str] = []
    for _ in range(draw(st.sampled_from([1, 1, 1, 2, 3]))):
        path = draw(st.sampled_from(_paths(data)))
        try:
            parent = _parent(data, path)
        except (KeyError, IndexError, TypeError):
            continue  # an earlier mutation removed or replaced part of the path
        if not isinstance(parent, dict | list) or (
            isinstance(parent, list) and path[-1] >= len(parent)
        ):
            continue
        action = draw(st.sampled_from(["replace", "replace", "scale", "scale", "delete", "add"]))
        old = parent[path[-1]]
        if action == "scale" and _is_number(old):
            # an extreme but well-typed value: gets past the parser to the solvers
            factor = draw(st.sampled_from(SCALES))
            parent[path[-1]] = value = old * factor if isinstance(old, float) else old * int(factor)
            what.append(f"{path} = {value!r}")
        elif action == "scale" and isinstance(old, str) and _QUANTITY.match(old):
            number, unit = _QUANTITY.match(old).groups()
            parent[path[-1]] = value = f"{float(number) * draw(st.sampled_from(SCALES)):g} {unit}"
            what.append(f"{path} = {value!r}")
        elif action in ("replace", "scale"):
            parent[path[-1]] = value = draw(NASTY)
            what.append(f"{path} = {value!r}")
        elif action == "delete" and isinstance(parent, dict):
            del parent[path[-1]]
            what.append(f"del {path}")
        elif action == "add" and isinstance(parent, dict):
            key = draw(st.sampled_from(UNKNOWN_KEYS))
            parent[key] = value = draw(NASTY)
            what.append(f"{path[:-1]} + {key!r} = {value!r}")
    text: str | bytes = to_toml(data)
    damage = draw(st.sampled_from([None] * 12 + ["bom", "dup", "cut", "junk"]))
    if damage == "bom":
        text = "\ufeff" + text
    elif damage == "dup":
        lines = text.splitlines()
        keyed = [i for i, line in enumerate(lines) if " = " in line]
        i = draw(st.sampled_from(keyed))
        lines.insert(i + 1, lines[i])
        text = "\n".join(lines)
    elif damage == "cut":
        text = text[: draw(st.integers(0, len(text)))]
    elif damage == "junk":
        i = draw(st.integers(0, len(text)))
        text = text[:i] + draw(st.sampled_from(["[", "=", '"', "\x00", "]]", "\n= 1\n"])) + text[i:]
    if damage:
        what.append(damage)
    args: tuple[str, ...] = ()
    out = draw(st.booleans()) if command_of(base) == "run" else command_of(base) == "sweep"
    if command_of(base) == "run" and base.startswith(("spherical", "physical_spherical")) and out:
        if draw(st.booleans()):
            args = ("--checkpoint-every", draw(st.sampled_from(CHECKPOINT_EVERY)))
    return Case(base, text, args, out, tuple(what))


CHECKPOINT_EVERY = ["0.5", "0.3", "1e308", "inf", "nan", "0", "-1", "1e-300", "-0.0"]

# ---------------------------------------------------------------------------
# running a case and its checks
# ---------------------------------------------------------------------------

#: Keys at which "inf"/"-inf" may appear in the output, when the input had that value.
INFINITE_INPUTS = {
    "K_over_G": "inf",
    "tau_g_over_tau_d": "inf",
    "B_over_A": "inf",
    "eta": "-inf",
}
#: Subtrees of the JSON output that echo the input.
ECHO = {"scenario", "scenarios"}
#: Keys whose string values are names from the input, never numbers written as strings.
LABELS = {"name"}
#: Time series of a sweep point with status "ok".
SWEEP_SERIES = ("J_over_J0", "Js_mean", "Jg_mean", "pressure", "growth_rate_mean")
RESULT_FILES = ("timeseries.csv", "profiles.csv", "summary.json", "results.nc")


@dataclass
class Outcome:
    code: int
    stdout: str
    stderr: str
    out: Path | None


class CaseTimeout(Exception):
    pass


@contextlib.contextmanager
def time_limit(seconds: int):
    def on_alarm(signum, frame):
        raise CaseTimeout(f"no exit within {seconds} s")

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def run_case(c: Case, folder: Path) -> Outcome:
    """Run ``c`` in ``folder``; any exception but ``SystemExit`` fails the test."""
    name = {"run": "scenario.toml", "fit": "fit.toml", "sweep": "sweep.toml"}[c.command]
    path = folder / name
    if isinstance(c.text, bytes):
        path.write_bytes(c.text)
    else:
        path.write_bytes(c.text.encode("utf-8", "surrogatepass"))
    (folder / "data.csv").write_text(DATA_CSV)
    out = folder / "out" if c.out else None
    argv = [c.command, str(path)]
    if c.command == "run":
        argv += ["--json", "--no-progress"]
    elif c.command == "fit":
        argv += ["--json", "--quiet"]
    else:
        argv += ["--quiet", "--workers", "1"]
    if out is not None:
        argv += ["--out", str(out)]
    argv += list(c.args)
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        try:
            with time_limit(CASE_TIMEOUT):
                code = main(argv)
        except SystemExit as exc:  # argparse: a malformed option
            code = exc.code if isinstance(exc.code, int) else 2
        except CaseTimeout as exc:
            raise AssertionError(f"{c.base} {c.what} {c.args}: {exc}") from None
    return Outcome(code, stdout.getvalue(), stderr.getvalue(), out)


def _infinite_inputs(node: Any, found: set[tuple[str, str]]) -> set[tuple[str, str]]:
    items = node.items() if isinstance(node, dict) else enumerate(node)
    for k, v in items:
        if isinstance(v, dict | list):
            _infinite_inputs(v, found)
        elif isinstance(v, float) and math.isinf(v):
            found.add((str(k), "inf" if v > 0 else "-inf"))
        elif isinstance(v, str) and v.strip() in ("inf", "-inf", "+inf"):
            found.add((str(k), v.strip().lstrip("+")))
    return found


def _non_finite(node: Any, allowed: set[tuple[str, str]], where: str = "") -> list[str]:
    bad: list[str] = []
    items = node.items() if isinstance(node, dict) else enumerate(node)
    for k, v in items:
        here = f"{where}.{k}" if where else str(k)
        if k in ECHO:
            continue
        if isinstance(v, dict | list):
            bad += _non_finite(v, allowed, here)
        elif isinstance(v, float) and not math.isfinite(v):
            bad.append(f"{here} = {v}")
        elif isinstance(v, str) and v in ("inf", "-inf", "nan", "Infinity", "-Infinity", "NaN"):
            key = str(k) if isinstance(k, str) else where.rsplit(".", 1)[-1]
            if key in LABELS:
                continue  # a name the input gave (a dataset called "-inf"), not a number
            if key in ("K_over_G", "tau_g_over_tau_d") and v == "inf":
                continue  # also the defaults: perfect incompressibility, fast diffusion
            if key == "mass_balance" and v == "nan":
                continue  # documented: no diffusion equation to balance (fast or transient)
            if (key, v) not in allowed or INFINITE_INPUTS.get(key) != v:
                bad.append(f"{here} = {v!r}")
    return bad


def check_case(c: Case) -> Outcome:
    """Run ``c`` and assert the CLI contract (module docstring); returns the outcome."""
    with tempfile.TemporaryDirectory() as tmp:
        o = run_case(c, Path(tmp))
        label = f"{c.base} {c.what} {c.args}: exit {o.code}, stderr {o.stderr!r}"
        assert "Traceback" not in o.stderr, label
        assert o.code in (0, 2, 3), label
        if o.code == 0:
            check_success(c, o, label)
        else:
            check_failure_message(c, o, label)
        if c.out and c.command == "run":
            assert_consistent_out(o.out)
        return o


def check_failure_message(c: Case, o: Outcome, label: str) -> None:
    lines = o.stderr.strip().splitlines()
    assert lines, label
    if lines[0].startswith("usage: "):  # argparse: usage, then one error line
        assert o.code == 2 and ": error: " in lines[-1], label
        return
    prefix = "swellgrow: error: " if o.code == 2 else "swellgrow: solver failed: "
    assert lines[-1].startswith(prefix), label
    notices = lines[:-1]
    if c.out:  # files written before the error: 'swellgrow: wrote/partial/skipped ...'
        assert all(n.startswith("swellgrow: ") and ": error" not in n for n in notices), label
    else:
        assert not notices, label


def check_success(c: Case, o: Outcome, label: str) -> None:
    try:
        source = _tomllib_loads(c.text)
    except Exception:  # noqa: BLE001 - exit 0 on a file tomllib refuses is itself wrong
        raise AssertionError(f"{label}: exit 0 on invalid TOML") from None
    allowed = _infinite_inputs(source, set())
    if c.command in ("run", "fit"):
        d = json.loads(o.stdout)
        bad = _non_finite(d, allowed)
        assert not bad, f"{label}: non-finite {bad[:5]}"
        if c.command == "run":
            assert d["complete"] is True, label
    else:
        check_sweep(o.out / "sweep.nc", label)
        if (o.out / "sobol_indices.csv").exists():
            check_sobol(o.out / "sobol_indices.csv", o.stdout + o.stderr, label)


def _tomllib_loads(text: str | bytes) -> dict:
    import tomllib

    if isinstance(text, bytes):
        text = text.decode("utf-8")
    return tomllib.loads(text.removeprefix("\ufeff"))


def check_sweep(path: Path, label: str) -> None:
    import numpy as np
    import xarray as xr

    with xr.open_dataset(path) as ds:
        status = [str(s) for s in ds["status"].values]
        assert "error" not in status, f"{label}: {list(ds['message'].values)}"
        ok = np.array([s == "ok" for s in status])
        for name in SWEEP_SERIES:
            if name in ds and ok.any():
                values = ds[name].values[ok]
                assert np.all(np.isfinite(values)), f"{label}: {name} = {values}"


def check_sobol(path: Path, printed: str, label: str) -> None:
    """Sobol indices lie in [0, 1]: one far outside, NaN, or a huge interval, must be flagged."""
    import csv

    with path.open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    suspect = []
    for row in rows:
        for key in ("S1", "ST"):
            value, conf = float(row[key]), float(row[key + "_conf"])
            if not math.isfinite(value) or not -0.1 <= value <= 1.1 or not conf <= 0.5:
                suspect.append(f"{row['output']} {row['parameter']} {key} = {value} +- {conf}")
    # flagged: a warning line, or (NaN indices of a constant output) a note saying why
    flagged = "warning" in printed.lower() or "undefined" in printed.lower()
    if suspect:
        assert flagged, f"{label}: unflagged Sobol indices {suspect}"


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def assert_consistent_out(folder: Path) -> None:
    """Nothing half-written in a ``--out`` folder, whatever the exit.

    Either no ``manifest.json`` and none of the result files (``timeseries.csv``,
    ``profiles.csv``, ``summary.json``, ``results.nc``, ``*.png``), or every file
    that ``manifest.json`` lists exists with the sha256 it gives.  The manifest is
    read as ``{"files": {name: {"sha256": ...}}}`` (``swellgrow.io.atomic``), or
    ``{"files": {name: sha256}}`` or ``{"files": [{"name"/"path": ..., "sha256": ...}]}``.
    """
    folder = Path(folder)
    manifest = folder / "manifest.json"
    if not manifest.exists():
        results = [p.name for p in folder.glob("*") if p.name in RESULT_FILES]
        results += [p.name for p in folder.glob("*.png")]
        assert not results, f"{folder}: result files {sorted(results)} but no manifest.json"
        return
    listed = json.loads(manifest.read_text())["files"]
    if isinstance(listed, dict):  # {name: sha256} or {name: {"sha256": ..., ...}}
        entries = [(k, v["sha256"] if isinstance(v, dict) else v) for k, v in listed.items()]
    else:
        entries = [(e.get("name") or e.get("path"), e["sha256"]) for e in listed]
    assert entries, f"{manifest}: lists no files"
    for name, digest in entries:
        path = folder / name
        assert path.is_file(), f"{manifest}: lists {name}, which is missing"
        assert sha256(path) == digest, f"{manifest}: {name} does not have its sha256"


# ---------------------------------------------------------------------------
# the known regressions (and failures found by the search)
# ---------------------------------------------------------------------------

KNOWN = [
    case("uniform_shell", ("set", ("loading", "shell", "Gc_over_G"), 1e20)),
    case("uniform_shell", ("set", ("loading", "shell", "Gc_over_G"), 1e300)),
    case(
        "uniform_pressure",
        ("del", ("loading", "pressure_over_Ph")),
        ("set", ("loading", "pressure_over_G"), 1e300),
    ),
    case("physical_uniform", ("set", ("loading", "shell"), "yes")),
    case("physical_uniform", ("set", ("loading", "shell"), [1, 2])),
    case("spherical", args=("--checkpoint-every", "inf"), out=True),
    case("spherical", args=("--checkpoint-every", "1e-300"), out=True),
    case("uniform_free", ("set", ("time",), {"t_end": 1000.0, "output": [0.0, 500.0, 1000.0]})),
    case("sweep_sobol", ("set", ("sweep", "points"), 2), out=True),
    case("physical_uniform", ("set", ("material", "temperature"), "26.85 degC")),
    case("physical_uniform", ("set", ("material", "temperature"), "300 delta_degC")),
]
#: Failures the random search found (on d5607ba and the tree after it), beyond the issue's list.
FOUND = [
    # OverflowError in physics/limits.py largest_root_logit
    case("uniform_free", ("set", ("material", "eta"), -1e308)),
    # a non-table [loading] shell in physical units: TypeError in scenario/units.py
    case("physical_uniform", ("set", ("loading", "shell"), 10**30)),
    # growth until the volume overflows: a clean exit 3 at t = 708 (fast diffusion). With
    # diffusion-consumption growth is polynomial and the same t_end takes ~1200 steps (5 s)
    # before Newton stalls near t = 1e11: honest, but too slow for this bounded search
    case("spherical", ("set", ("time", "t_end"), 1e300), ("del", ("diffusion",))),
    # infinitely fast diffusion (the default): mass_balance = NaN is documented, accepted
    case("spherical", ("del", ("diffusion",))),
    # RuntimeWarnings of numpy/scipy printed on stderr next to the one-line message
    case("uniform_pressure", ("set", ("time", "t_end"), 1e308)),
    # a derived parameter reported as inf (parameters.shell_rigid_above_Gc_over_G)
    case("uniform_burst", ("set", ("material", "G_over_mustar"), 4e-305)),
    # a Sobol index above 1.1, not flagged
    case("sweep_sobol", ("set", ("scenario", "material", "G_over_mustar"), 4e-305), out=True),
    # NaN indices of an output whose variance overflows (J/J0 at t_end = 1000), not flagged
    case("sweep_sobol", ("set", ("scenario", "time", "t_end"), 1000.0), out=True),
    # the same when the points fail (no value at t_end = 1e300)
    case("sweep_sobol", ("set", ("scenario", "time", "t_end"), 1e300), out=True),
]
BOM = Case("uniform_free", "\ufeff" + to_toml(RUN_BASES["uniform_free"]), what=("BOM",))
EMPTY_OUT = Case(
    "uniform_free", to_toml(RUN_BASES["uniform_free"]), ("--out", ""), what=("--out ''",)
)


def test_the_bases_run_and_exit_0():
    for base in BASES:
        o = check_case(case(base, out=command_of(base) == "sweep"))
        assert o.code == 0, (base, o.stderr)


def test_known_values_that_must_be_accepted_or_refused():
    # a Celsius temperature is a temperature; a temperature difference is not
    accepted = check_case(KNOWN[9])
    assert accepted.code == 0, accepted.stderr
    refused = check_case(KNOWN[10])
    assert refused.code == 2 and "temperature" in refused.stderr, refused.stderr
    # the BOM some editors write is not part of the file's content
    bom = check_case(BOM)
    assert bom.code == 0, bom.stderr
    # free growth over 1000 tau_g overflows J/J0: a refusal, not inf reported as complete
    assert check_case(KNOWN[7]).code in (2, 3)


#: ``SWELLGROW_FUZZ_SKIP_EXAMPLES=1`` skips the explicit examples: hypothesis runs no random
#: case while an explicit one fails, so this shows what the search finds besides the known
#: regressions.
PHASES = [
    p for p in Phase if p != Phase.explicit or not os.environ.get("SWELLGROW_FUZZ_SKIP_EXAMPLES")
]
FUZZ = settings(
    max_examples=60,
    deadline=None,
    phases=PHASES,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
UNIFORM_RUNS = [b for b in RUN_BASES if "spherical" not in b]
SPHERICAL_RUNS = [b for b in RUN_BASES if "spherical" in b]


def _with_examples(cases):
    def wrap(test):
        for c in reversed(cases):
            test = example(c)(test)
        return test

    return wrap


@FUZZ
@given(mutated_case(UNIFORM_RUNS))
@_with_examples([k for k in KNOWN + FOUND if k.command == "run" and "spherical" not in k.base])
@example(BOM)
@example(EMPTY_OUT)
@example(Case("uniform_free", ""))
@example(Case("uniform_free", b"\xff\xfe not utf-8"))
def test_fuzz_run_uniform(c):
    check_case(c)


@settings(FUZZ, max_examples=12)
@given(mutated_case(SPHERICAL_RUNS))
@_with_examples([k for k in KNOWN + FOUND if k.command == "run" and "spherical" in k.base])
def test_fuzz_run_spherical(c):
    check_case(c)


@settings(FUZZ, max_examples=10)
@given(mutated_case(list(FIT_BASES)))
# a dataset named "-inf": its name is echoed as a string, which is not a non-finite result
# (the long fuzz of the fifth session flagged it)
@example(case("fit_uniform", ("set", ("datasets",), [dict(FIT_DATASET, name="-inf")])))
# errors whose 1/sigma^2 underflows: exit 0 with an undetermined tau_g ('inf' errors)
# until 2026-12-25, now refused (exit 2); 1e8 keeps the contract (tests/analysis/test_fit.py
# checks that such a fit also leaves its initial values)
@example(case("fit_uniform", ("set", ("datasets",), [dict(FIT_DATASET, relative_error=5e298)])))
@example(case("fit_uniform", ("set", ("datasets",), [dict(FIT_DATASET, relative_error=1e8)])))
def test_fuzz_fit(c):
    check_case(c)


@settings(FUZZ, max_examples=10)
@given(mutated_case(list(SWEEP_BASES)))
@_with_examples([k for k in KNOWN + FOUND if k.command == "sweep"])
def test_fuzz_sweep(c):
    check_case(c)


# ---------------------------------------------------------------------------
# the output folder contract (manifest.json)
# ---------------------------------------------------------------------------

OUT_CASES = {
    "uniform ok": case("uniform_shell", out=True),
    "spherical ok, checkpointed": case("spherical", args=("--checkpoint-every", "0.4"), out=True),
    "bad input": case("uniform_free", ("set", ("material", "chi"), "yes"), out=True),
    "solver failure": case(
        "spherical", ("set", ("solver",), {"rtol": 1e-12, "atol": 1e-12}), out=True
    ),
}


@pytest.mark.parametrize("name", OUT_CASES)
def test_out_folder_is_never_half_written(name):
    with tempfile.TemporaryDirectory() as tmp:
        o = run_case(OUT_CASES[name], Path(tmp))
        assert o.code in (0, 2, 3), o.stderr
        assert_consistent_out(o.out)


@settings(FUZZ, max_examples=15)
@given(mutated_case(list(RUN_BASES)).filter(lambda c: c.out))
def test_fuzz_out_folder_is_never_half_written(c):
    with tempfile.TemporaryDirectory() as tmp:
        o = run_case(c, Path(tmp))
        assert_consistent_out(o.out)


def test_assert_consistent_out_itself(tmp_path):
    assert_consistent_out(tmp_path)  # empty: fine
    (tmp_path / "timeseries.csv").write_text("t\n0\n")
    with pytest.raises(AssertionError, match="no manifest"):
        assert_consistent_out(tmp_path)
    files = {"timeseries.csv": sha256(tmp_path / "timeseries.csv")}
    (tmp_path / "manifest.json").write_text(json.dumps({"files": files}))
    assert_consistent_out(tmp_path)
    (tmp_path / "timeseries.csv").write_text("t\n0\n1\n")
    with pytest.raises(AssertionError, match="sha256"):
        assert_consistent_out(tmp_path)


# ---------------------------------------------------------------------------
# the long search
# ---------------------------------------------------------------------------

TRIED: dict[str, Any] = {"cases": 0, "exit": {}, "failures": []}


@settings(FUZZ, max_examples=3000)
@given(mutated_case(list(BASES)))
def _long_search(c):
    # failures are collected, not raised: a case that fails by its time limit would fail
    # differently when hypothesis replays it to shrink (FlakyStrategyDefinition), and the
    # whole list is worth more than one shrunk example
    TRIED["cases"] += 1
    try:
        o = check_case(c)
    except Exception as exc:  # an escaping exception is a traceback for the user: a failure
        TRIED["failures"].append(f"{c.base} {c.what} {c.args}: {exc!r}"[:400])
        return
    TRIED["exit"][o.code] = TRIED["exit"].get(o.code, 0) + 1


@pytest.mark.slow
def test_fuzz_cli_long(capsys):
    try:
        _long_search()
    finally:
        with capsys.disabled():
            print(
                f"\nfuzz: {TRIED['cases']} cases tried, exit status counts {TRIED['exit']}, "
                f"{len(TRIED['failures'])} failed"
            )
    assert not TRIED["failures"], "\n".join(TRIED["failures"])
