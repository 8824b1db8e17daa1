"""Long runs: checkpoints, resume, interruption and partial results."""

from __future__ import annotations

import json
import textwrap

import numpy as np
import pytest

from swellgrow.cli import main as cli
from swellgrow.io import checkpoint as ck
from swellgrow.models.spherical import RTOL

SCENARIO = textwrap.dedent("""
    model = "spherical"
    [material]
    chi = 0.6
    G_over_mustar = 4e-5
    K_over_G = 1e6
    eta = 0.972
    [diffusion]
    tau_g_over_tau_d = 1000
    [mesh]
    n_cells = 30
    [loading.shell]
    Gc_over_G = 250
    B_over_A = 1.12
    n = 0.9
    Jc_over_J0 = 1.135
    burst_time = 5.0
    [time]
    t_end = 8.0
    output = [0, 2, 4, 6, 8]
""")


UNIFORM = textwrap.dedent("""
    model = "uniform"
    [material]
    chi = 0.55
    G_over_mustar = 4e-5
    K_over_G = "inf"
    eta = 0.95
    [time]
    t_end = 1.0
    output = [0, 1]
""")


@pytest.fixture
def scenario_file(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO)
    return path


def summary(folder):
    return json.loads((folder / "summary.json").read_text())


def test_resume_after_a_kill_gives_the_uninterrupted_result(
    tmp_path, scenario_file, monkeypatch, capsys
):
    full = tmp_path / "full"
    assert (
        cli.main(
            [
                "run",
                str(scenario_file),
                "--out",
                str(full),
                "--checkpoint-every",
                "1.5",
                "--no-progress",
            ]
        )
        == 0
    )
    # the same run, killed right after its third checkpoint (t = 4.5, before the burst at
    # 5); the CLI turns SIGTERM into KeyboardInterrupt, as Ctrl-C is
    calls = {"n": 0}
    real = ck.write_checkpoint

    def write_then_die(*args, **kwargs):
        path = real(*args, **kwargs)
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return path

    monkeypatch.setattr(ck, "write_checkpoint", write_then_die)
    killed = tmp_path / "killed"
    code = cli.main(
        [
            "run",
            str(scenario_file),
            "--out",
            str(killed),
            "--checkpoint-every",
            "1.5",
            "--no-progress",
        ]
    )
    assert code == 130
    part = summary(killed)
    assert part["complete"] is False
    assert part["t"] == [0, 2, 4]
    monkeypatch.setattr(ck, "write_checkpoint", real)
    assert cli.main(["run", "--resume", str(killed), "--no-progress"]) == 0
    done, ref = summary(killed), summary(full)
    assert done["complete"] is True
    assert done["t"] == ref["t"]
    np.testing.assert_allclose(done["J_over_J0"], ref["J_over_J0"], rtol=1e-12)
    np.testing.assert_allclose(done["Js_mean"], ref["Js_mean"], rtol=1e-12)
    assert done["stats"]["steps"] == ref["stats"]["steps"]
    capsys.readouterr()


def test_checkpointing_does_not_change_the_answer_beyond_tolerance(tmp_path, scenario_file):
    plain, chk = tmp_path / "plain", tmp_path / "chk"
    assert cli.main(["run", str(scenario_file), "--out", str(plain), "--no-progress"]) == 0
    assert (
        cli.main(
            [
                "run",
                str(scenario_file),
                "--out",
                str(chk),
                "--checkpoint-every",
                "2.5",
                "--no-progress",
            ]
        )
        == 0
    )
    # checkpoint times are extra step stops, so the runs differ by the global error of the
    # default tolerance (measured 3.4e-6 at rtol = 1e-6), not by round-off
    np.testing.assert_allclose(
        summary(chk)["J_over_J0"], summary(plain)["J_over_J0"], rtol=20 * RTOL
    )


def test_resume_errors(tmp_path, scenario_file, capsys):
    assert cli.main(["run", "--resume", str(tmp_path / "nothing")]) == 2
    assert "no checkpoint" in capsys.readouterr().err
    assert cli.main(["run", str(scenario_file), "--checkpoint-every", "1"]) == 2
    assert "--out" in capsys.readouterr().err
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "checkpoint.npz").write_text("not a checkpoint")
    assert cli.main(["run", "--resume", str(tmp_path / "bad")]) == 2
    assert "not a readable" in capsys.readouterr().err


def test_uniform_model_refuses_checkpoints(tmp_path, capsys):
    path = tmp_path / "u.toml"
    path.write_text(UNIFORM)
    assert (
        cli.main(["run", str(path), "--out", str(tmp_path / "o"), "--checkpoint-every", "0.5"]) == 2
    )
    assert "uniform" in capsys.readouterr().err


def test_progress_line_only_on_a_terminal():
    import io

    from swellgrow.cli.progress import ProgressLine

    class Tty(io.StringIO):
        def isatty(self):
            return True

    quiet, tty = io.StringIO(), Tty()
    for stream in (quiet, tty):
        p = ProgressLine(10.0, "day", stream=stream, interval=0.0)
        for t in (1.0, 5.0, 10.0):
            p(t)
        p.close()
    assert quiet.getvalue() == ""
    assert "10 / 10 day" in tty.getvalue() and "3 steps" in tty.getvalue()
    # redrawn in place: a carriage return before each line, one newline at the end
    out = tty.getvalue()
    assert out.count("\r") == 3 and out.endswith("\n") and "\\" not in out


def test_missing_netcdf_backend_is_a_warning_not_a_crash(tmp_path, monkeypatch, capsys):
    import builtins

    real_import = builtins.__import__

    def no_h5py(name, *args, **kwargs):
        if name == "h5py":
            raise ImportError("No module named 'h5py'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_h5py)
    path = tmp_path / "u.toml"
    path.write_text(UNIFORM)
    assert cli.main(["run", str(path), "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert "skipped" in err and "swellgrow[io]" in err
    assert (tmp_path / "o" / "summary.json").exists()
    assert not (tmp_path / "o" / "results.nc").exists()


def test_a_checkpoint_of_other_numerics_is_refused(tmp_path, scenario_file, capsys):
    # e.g. written by a version with other default tolerances: resuming it would be
    # neither the uninterrupted run nor say so
    out = tmp_path / "run"
    args = ["run", str(scenario_file), "--out", str(out), "--checkpoint-every", "3"]
    assert cli.main([*args, "--no-progress"]) == 0
    state, source, every = ck.read_checkpoint(out)
    assert state["numerics"]["n_cells"] == 30 and state["numerics"]["order"] == 3
    state["numerics"]["atol"] = 1e-9
    ck.write_checkpoint(out, state, source, every)
    assert cli.main(["run", "--resume", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "other numerics" in err and "atol 1e-09 -> 1e-05" in err
    # and one of another mesh (from before the settings were recorded)
    del state["numerics"]
    state["hist_x"] = np.asarray(state["hist_x"])[:, :-5]
    ck.write_checkpoint(out, state, source, every)
    assert cli.main(["run", "--resume", str(out), "--no-progress"]) == 2
    assert "another mesh" in capsys.readouterr().err
