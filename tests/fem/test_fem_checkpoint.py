"""Checkpoint and resume of finite-element runs: bit for bit, after kill -9, refusals.

A resumed run must equal the uninterrupted one exactly (serial): every series, the
events, the statistics (but the wall time, which is a measurement) and the
parameters.  Checked through the API from checkpoints before and after a shell's
contact and its burst, and end to end through the command line after a real
``kill -9`` (the result files byte for byte but the wall time in the statistics).
A damaged, truncated or mismatched checkpoint is refused with exit status 2 and one
line saying why.
"""

from __future__ import annotations

import copy
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from swellgrow.cli import main as cli
from swellgrow.errors import ParameterError
from swellgrow.fem.resume import LATER_OPTIONS
from swellgrow.io import checkpoint as ck
from swellgrow.io.atomic import check_manifest
from swellgrow.io.jsonout import dumps
from swellgrow.models.fem import solve_fem_scenario
from swellgrow.scenario import parse_scenario

MATERIAL = {"chi": 0.55, "G_over_mustar": 4e-5, "K_over_G": 1e6, "eta": 0.9}
GEOMETRY = {"shape": "sphere", "dimension": "axisymmetric", "refinement": 0}
FREE = {
    "model": "fem",
    "material": MATERIAL,
    "diffusion": {"tau_g_over_tau_d": 100.0},
    "geometry": GEOMETRY,
    "time": {"t_end": 0.5, "output": [0.0, 0.25, 0.5]},
}
#: contact at t = 0.153, the burst at 0.4 (a checkpoint there restarts the BDF at order 1)
SHELL = dict(
    FREE,
    loading={
        "shell": {
            "Gc_over_G": 250.0,
            "B_over_A": 1.12,
            "n": 0.9,
            "Jc_over_J0": 1.1,
            "burst_time": 0.4,
        }
    },
    time={"t_end": 0.6, "output": [0.0, 0.25, 0.5, 0.6]},
)
EVERY = 0.1


def without_wall_time(stats: dict) -> dict:
    return {k: v for k, v in stats.items() if k != "wall_time"}


def assert_same(a, b) -> None:
    """Every series bit for bit; events, statistics (no wall time), parameters equal."""
    for key in ("t", *a.SERIES):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key, strict=True)
    assert dumps(a.events) == dumps(b.events)
    assert dumps(without_wall_time(a.stats)) == dumps(without_wall_time(b.stats))
    assert dumps(a.parameters) == dumps(b.parameters)
    assert (a.complete, a.message) == (b.complete, b.message)


def assert_resumes_to(full, src: dict, snap: dict) -> None:
    """The run of ``src`` resumed from checkpoint ``snap`` is ``full`` (:func:`assert_same`)."""
    resumed = solve_fem_scenario(
        parse_scenario(src),
        checkpoint_every=EVERY,
        on_checkpoint=lambda s: None,
        resume=snap["state"],
    )
    assert_same(resumed, full)


def run_with_snapshots(src: dict):
    snaps: list[dict] = []
    full = solve_fem_scenario(
        parse_scenario(src),
        checkpoint_every=EVERY,
        on_checkpoint=lambda s: snaps.append(copy.deepcopy(s)),
    )
    return full, snaps


@pytest.mark.parametrize(("src", "picks"), [(FREE, None), (SHELL, (1, 3))], ids=["free", "shell"])
def test_resume_equals_the_uninterrupted_run_bit_for_bit(src, picks):
    full, snaps = run_with_snapshots(src)
    assert full.stats["checkpoints"] == len(snaps) >= 3
    if src is FREE:
        # the checkpoints do not change the steps: the run without them is the same run
        plain = solve_fem_scenario(parse_scenario(src))
        for key in ("t", *full.SERIES):
            np.testing.assert_array_equal(getattr(plain, key), getattr(full, key), strict=True)
        counted = without_wall_time(full.stats)
        assert counted.pop("checkpoints") == len(snaps)
        assert without_wall_time(plain.stats) == counted
    for snap in snaps:
        assert snap["partial"].complete is False
        assert snap["partial"].message.startswith("checkpoint at t = ")
    chosen = snaps if picks is None else [snaps[i] for i in picks]
    if src is SHELL:
        # in contact (the shell's pressure carried over), then just after the burst
        assert [s["state"]["loading"]["burst"] for s in chosen] == [False, True]
        assert chosen[0]["state"]["pressure"] > 0
        assert len(chosen[1]["state"]["hist_t"]) == 1  # restarted at the burst
    for snap in chosen:
        assert_resumes_to(full, src, snap)
    if src is FREE:  # a checkpoint written before the options added later still resumes
        old = copy.deepcopy(chosen[-1]["state"])
        for key in LATER_OPTIONS:
            del old["numerics"][key]
        assert_same(solve_fem_scenario(parse_scenario(src), resume=old), full)


#: the free sphere (swollen radius 1.70) meets a plane at z = 1.74 before t = 0.25; the
#: augmented Lagrangian's multipliers then carry over the checkpoints
WALL = dict(
    FREE,
    geometry=dict(GEOMETRY, walls=[{"point": [0.0, 1.74], "normal": [0.0, -1.0]}]),
    solver={"wall_contact": "augmented", "wall_penalty": 1e3},
)


def test_resume_with_augmented_contact_keeps_the_multipliers_bit_for_bit(monkeypatch):
    """The multipliers and the penalty in use are checkpointed: a run resumed in contact
    equals the uninterrupted one bit for bit (with zero multipliers it would take other
    Uzawa updates; with the given penalty, other solves); a checkpoint without them is
    refused, and so is one with them for a run with the plain penalty (by the settings'
    check, which names ``wall_contact``).  A stricter contraction makes the penalty grow
    here (the plane's updates contract by about 0.5)."""
    import swellgrow.fem.augmented as augmented

    monkeypatch.setattr(augmented, "CONTRACTION", 0.3)
    full, snaps = run_with_snapshots(WALL)
    assert full.complete, full.message
    assert full.stats["uzawa_updates"] > 0
    assert full.stats["wall_penalty_increases"] >= 1
    touching = [s for s in snaps if np.max(s["state"]["contact_multipliers"]) > 0.0]
    assert touching, "no checkpoint in contact"
    assert touching[-1]["state"]["wall_penalty"] > WALL["solver"]["wall_penalty"]
    for snap in (touching[0], snaps[-1]):
        assert_resumes_to(full, WALL, snap)
    old = copy.deepcopy(touching[0]["state"])
    for key in ("contact_multipliers", "contact_sizes", "wall_penalty"):
        del old[key]
    with pytest.raises(ParameterError, match="no contact multipliers"):
        solve_fem_scenario(parse_scenario(WALL), resume=old)
    # and the reverse: multipliers for a run that has none (the plain penalty)
    penalty = copy.deepcopy(WALL)
    penalty["solver"]["wall_contact"] = "penalty"
    with pytest.raises(ParameterError, match="wall_contact 'augmented' -> 'penalty'"):
        solve_fem_scenario(parse_scenario(penalty), resume=touching[0]["state"])
    # the file's members: read back as written, damaged ones refused
    from swellgrow.io.fem_checkpoint import fem_members, validate_fem

    members = fem_members(touching[0]["state"], WALL, EVERY)
    state, _, _ = validate_fem(members)
    np.testing.assert_array_equal(
        state["contact_multipliers"], touching[0]["state"]["contact_multipliers"]
    )
    assert state["wall_penalty"] == touching[0]["state"]["wall_penalty"]
    damaged = {
        "negative": dict(members, contact_multipliers=-members["contact_multipliers"] - 1.0),
        "shape": dict(members, contact_multipliers=members["contact_multipliers"][:, 1:]),
        "penalty": dict(members, wall_penalty=np.asarray(0.0)),
        "partial": {k: v for k, v in members.items() if k != "wall_penalty"},
    }
    for name, bad in damaged.items():
        with pytest.raises(ParameterError, match="contact|wall_penalty"):
            validate_fem(bad)
            pytest.fail(name)


def test_resume_after_a_passed_instability_keeps_its_note_and_events(monkeypatch):
    """``after_instability = "continue"``: the onset, the note and the end of the checks
    carry over a checkpoint (a stand-in check that flips once ``Jg_mean`` passes 1.3)."""
    import dataclasses

    import swellgrow.fem.stability as stability

    real = stability.StabilityChecker.check

    def flips(checker, **kwargs):
        rep = real(checker, **kwargs)
        if checker.solver.averages()["Jg_mean"] <= 1.3:
            return rep
        return dataclasses.replace(rep, stable=False, n_negative=1, mode_l=rep.mode_l or 7)

    monkeypatch.setattr(stability.StabilityChecker, "check", flips)
    src = dict(FREE, solver={"after_instability": "continue"})
    full, snaps = run_with_snapshots(src)
    assert "went on along the symmetric branch" in full.message
    assert full.events["instability_time"] is not None
    after = [s for s in snaps if "unstable_note" in s["state"]["notes"]]
    before = [s for s in snaps if "unstable_note" not in s["state"]["notes"]]
    assert after and before
    for snap in (before[-1], after[0]):
        assert_resumes_to(full, src, snap)


def test_resume_across_branch_switches_keeps_the_baseline_and_the_switches(monkeypatch):
    """``after_instability = "branch"``: the switcher's state (baseline, last switch,
    count) in the notes and the switches in the events carry over a checkpoint, before,
    between and after the switches (a stand-in check that counts one negative
    eigenvalue once ``Jg_mean`` passes 1.3, with the real lowest mode: each switch
    rewinds to the last state below 1.3, until a flip cannot be switched any more)."""
    import dataclasses

    import swellgrow.fem.stability as stability
    from swellgrow.fem.branch import MAX_SWITCHES

    real = stability.StabilityChecker.check

    def flips(checker, **kwargs):
        rep = real(checker, **kwargs)
        if checker.solver.averages()["Jg_mean"] <= 1.3:
            return rep
        return dataclasses.replace(rep, stable=False, n_negative=1)

    monkeypatch.setattr(stability.StabilityChecker, "check", flips)
    src = dict(FREE, solver={"after_instability": "branch"})
    full, snaps = run_with_snapshots(src)
    assert full.complete, full.message
    assert "switched to the bifurcated branch" in full.message
    assert "not switched" in full.message  # the last flip, once the bracket closed
    assert full.events["branch_time"] is not None
    notes = [s["state"]["notes"]["branch"] for s in snaps]
    counts = [n["switches"] for n in notes]
    assert counts[0] == 0 and 0 < counts[-1] <= MAX_SWITCHES
    assert notes[-1]["baseline"] == 1  # the flip passed: its count is the new baseline
    records = snaps[-1]["state"]["events"]["branch_switches"]
    assert [r["switched"] for r in records] == [True] * counts[-1] + [False]
    assert all(r["amplitude"] == pytest.approx(1e-4, rel=1e-12) for r in records[:-1])
    # resumed before the first switch, between switches and after the last
    picks = {0, len(snaps) - 1}
    picks |= {i for i, c in enumerate(counts) if 0 < c < counts[-1]}
    for i in sorted(picks)[:4]:
        resumed = solve_fem_scenario(
            parse_scenario(src),
            checkpoint_every=EVERY,
            on_checkpoint=lambda s: None,
            resume=copy.deepcopy(snaps[i]["state"]),
        )
        assert_same(resumed, full)


# ------------------------------------------------------------------ command line
SCENARIO = """\
model = "fem"
[material]
chi = 0.55
G_over_mustar = 4e-5
K_over_G = 1e6
eta = 0.9
[diffusion]
tau_g_over_tau_d = 100.0
[geometry]
shape = "sphere"
dimension = "axisymmetric"
refinement = 0
[time]
t_end = 1.0
output = [0.0, 0.25, 0.5, 0.75, 1.0]
"""
TIMEOUT = 300


def swellgrow(*args: str) -> list[str]:
    return [sys.executable, "-m", "swellgrow.cli.main", *args]


def start(scenario: Path, out: Path) -> subprocess.Popen:
    argv = swellgrow("run", str(scenario), "--out", str(out), "--checkpoint-every", "0.1")
    return subprocess.Popen(
        [*argv, "--no-progress", "--no-plots"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env=os.environ.copy(),
    )


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> tuple[Path, Path]:
    """The scenario file and the folder of an uninterrupted run with checkpoints."""
    folder = tmp_path_factory.mktemp("fem_kill")
    scenario = folder / "sphere.toml"
    scenario.write_text(SCENARIO)
    ref = folder / "reference"
    proc = start(scenario, ref)
    _, err = proc.communicate(timeout=TIMEOUT)
    assert proc.returncode == 0, err.decode()
    return scenario, ref


def table(path: Path) -> list[str]:
    """The lines of a CSV file, the wall time taken out of its statistics comment."""
    lines = path.read_text().splitlines()
    out = []
    for line in lines:
        if line.startswith("# solver statistics: "):
            stats = json.loads(line.removeprefix("# solver statistics: "))
            line = "# solver statistics: " + json.dumps(without_wall_time(stats))
        out.append(line)
    return out


def assert_same_folder(done: Path, ref: Path) -> None:
    assert table(done / "timeseries.csv") == table(ref / "timeseries.csv")
    a = json.loads((done / "summary.json").read_text())
    b = json.loads((ref / "summary.json").read_text())
    a["stats"], b["stats"] = without_wall_time(a["stats"]), without_wall_time(b["stats"])
    assert a == b
    assert check_manifest(done) == []


def test_kill_9_mid_run_then_resume_equals_the_uninterrupted_run(reference, tmp_path):
    scenario, ref = reference
    out = tmp_path / "killed"
    proc = start(scenario, out)
    checkpoint = out / ck.NAME
    deadline = time.monotonic() + TIMEOUT
    summary = out / "summary.json"
    while (
        not (checkpoint.exists() and summary.exists())
        and proc.poll() is None
        and time.monotonic() < deadline
    ):
        time.sleep(0.005)
    # kill -9 as soon as a checkpoint and the partial summary are there: mid-run whatever
    # the machine's load (a fixed wait raced the run's end on a loaded machine; random
    # moments are the slow test's)
    assert proc.poll() is None, "the run finished before the kill: make it longer"
    t_first = float(np.load(checkpoint)["t"])
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=TIMEOUT)
    proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL
    assert not json.loads((out / "summary.json").read_text())["complete"]
    t_kill = float(np.load(checkpoint)["t"])
    assert t_first <= t_kill < 1.0
    resumed = subprocess.run(
        swellgrow("run", "--resume", str(out), "--no-progress", "--no-plots"),
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert resumed.returncode == 0, resumed.stderr
    assert "Traceback" not in resumed.stderr
    assert_same_folder(out, ref)
    index = json.loads((out / "fields.json").read_text())
    assert index["times"] == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert [s["segment"] for s in index["segments"]] == [0, 1]
    for segment in index["segments"]:
        for name in segment["files"]:
            assert (out / name).is_dir(), name
    # a resume of the resumed part (from its last checkpoint) is the third segment
    assert int(np.load(checkpoint)["field_segment"]) == 1
    again = subprocess.run(
        swellgrow("run", "--resume", str(out), "--no-progress", "--no-plots"),
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert again.returncode == 0, again.stderr
    assert_same_folder(out, ref)
    index = json.loads((out / "fields.json").read_text())
    assert [s["segment"] for s in index["segments"]] == [0, 1, 2]
    assert [t for s in index["segments"] for t in s["times"]] == index["times"]
    assert index["times"] == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert index["segments"][2]["times"] == [1.0]


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(5))
def test_kill_9_at_random_moments_then_resume(reference, tmp_path, seed):
    import random

    scenario, ref = reference
    out = tmp_path / f"killed_{seed}"
    started = time.monotonic()
    proc = start(scenario, out)
    proc.communicate(timeout=TIMEOUT)
    seconds = time.monotonic() - started
    shutil_rm(out)
    proc = start(scenario, out)
    try:
        proc.wait(timeout=random.Random(seed).uniform(0.5, seconds))
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=TIMEOUT)
    proc.stderr.close()
    if proc.returncode == 0:
        assert_same_folder(out, ref)
        return
    resumed = subprocess.run(
        swellgrow("run", "--resume", str(out), "--no-progress", "--no-plots"),
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    if not (out / ck.NAME).exists():  # killed before the first checkpoint
        assert resumed.returncode == 2 and "no checkpoint" in resumed.stderr, resumed.stderr
        return
    assert resumed.returncode == 0, resumed.stderr
    assert_same_folder(out, ref)


def shutil_rm(folder: Path) -> None:
    import shutil

    shutil.rmtree(folder)


# ------------------------------------------------------------------ refusals
def members(folder: Path) -> dict[str, np.ndarray]:
    with np.load(folder / ck.NAME) as z:
        return {name: z[name] for name in z.files if name != "checksum"}


def rewrite(folder: Path, data: dict[str, np.ndarray]) -> None:
    """Write ``data`` as the checkpoint with a correct checksum (a well-formed edit)."""
    np.savez(folder / ck.NAME, checksum=np.asarray(ck.checksum(data)), **data)


def edited_json(data: dict, name: str, **changes) -> dict:
    text = json.loads(str(data[name]))
    text.update(changes)
    return dict(data, **{name: np.asarray(json.dumps(text))})


def _truncate(folder: Path) -> None:
    path = folder / ck.NAME
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def _flip(folder: Path) -> None:
    path = folder / ck.NAME
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x10
    path.write_bytes(bytes(data))


def _edit_unchecked(folder: Path) -> None:
    data = members(folder)
    data["h"] = np.asarray(float(data["h"]) * 2)
    stored = np.load(folder / ck.NAME)["checksum"]
    np.savez(folder / ck.NAME, checksum=stored, **data)


def _ranks(folder: Path) -> None:
    data = members(folder)
    n = int(data["rank_sizes"][0])
    data["rank_sizes"] = np.asarray([n - 7, 7], dtype=np.int64)
    data["mesh_digests"] = np.asarray([str(data["mesh_digests"][0])] * 2)
    rewrite(folder, data)


def _numerics(folder: Path) -> None:
    rewrite(folder, edited_json(members(folder), "numerics", rtol=1e-4))


def _controller(folder: Path) -> None:
    """A checkpoint of the stepper before the shared controller: no step_controller."""
    data = members(folder)
    text = json.loads(str(data["numerics"]))
    del text["step_controller"]
    rewrite(folder, dict(data, numerics=np.asarray(json.dumps(text))))


def _mesh(folder: Path) -> None:
    data = members(folder)
    scenario = json.loads(str(data["scenario"]))
    scenario["geometry"]["refinement"] = 1
    rewrite(folder, dict(data, scenario=np.asarray(json.dumps(scenario))))


def _history(folder: Path) -> None:
    data = members(folder)
    data["hist_x"] = data["hist_x"][:, :-1]
    rewrite(folder, data)


def _outputs(folder: Path) -> None:
    data = members(folder)
    rows = data["out_rows"].copy()
    data["out_t"] = data["out_t"][:-1]
    data["out_rows"] = rows[:-1]
    data["i_out"] = np.asarray(int(data["i_out"]) - 1, dtype=np.int64)
    rewrite(folder, data)


DAMAGE = {
    "truncated": (_truncate, "not a readable"),
    "bit flip": (_flip, "not a readable|checksum"),
    "edited without its checksum": (_edit_unchecked, "checksum mismatch"),
    "other number of ranks": (_ranks, "written by 2 MPI rank"),
    "other numerics": (_numerics, "other settings \\(rtol"),
    "another step controller": (_controller, "other settings \\(step_controller None"),
    "other mesh": (_mesh, "other settings \\(dofs"),
    "history of another size": (_history, "hist_x has shape"),
    "outputs missing": (_outputs, "holds outputs at"),
}


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_a_damaged_or_mismatched_checkpoint_is_refused_with_exit_2(
    damage, reference, tmp_path, capsys
):
    import re
    import shutil

    _, ref = reference
    folder = tmp_path / "res"
    shutil.copytree(ref, folder)
    before = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
    how, message = DAMAGE[damage]
    how(folder)
    before[ck.NAME] = (folder / ck.NAME).read_bytes()
    capsys.readouterr()
    code = cli.main(["run", "--resume", str(folder), "--no-progress", "--no-plots"])
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and re.search(message, lines[0]), err
    assert lines[0].startswith("swellgrow: error: ") and "Traceback" not in err
    # a refused resume leaves the folder as it was
    assert {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()} == before


# ------------------------------------------------------------------ two MPI ranks
def test_two_ranks_resume_on_two_ranks_and_refuse_one(tmp_path, run_mpi, capsys):
    import shutil

    scenario = tmp_path / "sphere.toml"
    scenario.write_text(SCENARIO.replace("t_end = 1.0", "t_end = 0.5").replace(", 0.75, 1.0", ""))
    ref, again, serial = tmp_path / "np2", tmp_path / "np2_resumed", tmp_path / "np1_resumed"

    def main(*argv: str) -> str:
        return f"import sys; from swellgrow.cli.main import main; sys.exit(main({list(argv)!r}))"

    run_mpi(
        main("run", str(scenario), "--out", str(ref), "--checkpoint-every", "0.1", "--no-plots")
    )
    saved = np.load(ref / ck.NAME)
    assert saved["rank_sizes"].size == 2 and saved["hist_x"].shape[1] == saved["rank_sizes"].sum()
    shutil.copytree(ref, again)
    shutil.copytree(ref, serial)
    run_mpi(main("run", "--resume", str(again), "--no-plots"))
    a = json.loads((again / "summary.json").read_text())
    b = json.loads((ref / "summary.json").read_text())
    assert a["t"] == b["t"] and a["complete"] and a["stats"]["ranks"] == 2
    for key in ("J_over_J0", "Js_mean", "Jg_mean", "growth_rate_mean"):
        # equal to round-off (measured: equal bit for bit, the same partition and MUMPS)
        np.testing.assert_allclose(a[key], b[key], rtol=1e-12, atol=0, err_msg=key)
    assert without_wall_time(a["stats"]) == without_wall_time(b["stats"])
    capsys.readouterr()
    code = cli.main(["run", "--resume", str(serial), "--no-progress", "--no-plots"])
    err = capsys.readouterr().err
    assert code == 2 and "written by 2 MPI rank(s), this run has 1" in err, err
