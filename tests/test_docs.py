"""The theory-to-code page is current and every label it cites exists in the paper."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT.parent / "shared" / "paper" / "swelling-growth-theory.tex"


def test_theory_to_code_page_is_up_to_date():
    """Checked in full with the paper beside the checkout; without it, every row the
    docstrings decide (which functions cite a label) is still checked."""
    res = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "theory_to_code.py"), "--check"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 0, f"run: python tools/theory_to_code.py ({res.stderr.strip()})"


def test_page_check_without_the_paper_sees_a_stale_row():
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        import theory_to_code as ttc
    finally:
        sys.path.pop(0)
    page = (ROOT / "docs" / "theory-to-code.md").read_text()
    assert ttc.stale_rows(page) == []
    stale = page.replace("`swellgrow.physics.spherical.radial_mobility`, ", "", 1)
    assert stale != page and ttc.stale_rows(stale) == ["eq:reacdiff_dimlss"]
    retitled = page.replace("# Theory to code", "# Theory and code", 1)
    assert ttc.stale_rows(retitled) == ["(the text above the table)"]


def test_cited_labels_exist_in_the_paper():
    if not PAPER.exists():
        pytest.skip("the paper is not next to this checkout")
    paper_labels = set(re.findall(r"\\label\{(eq:[^}]+)\}", PAPER.read_text()))
    page = (ROOT / "docs" / "theory-to-code.md").read_text()
    cited = set(re.findall(r"`(eq:[A-Za-z0-9_]+)`", page))
    assert cited, "no labels found"
    missing = sorted(cited - paper_labels)
    assert not missing, f"labels cited in code but absent from the paper: {missing}"


def test_api_docs_build_offline(tmp_path):
    pytest.importorskip("sphinx")
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "sphinx",
            "-b",
            "html",
            "-q",
            "-E",
            str(ROOT / "docs"),
            str(tmp_path / "html"),
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    api = (tmp_path / "html" / "api.html").read_text()
    for name in ("fast_diffusion_limits", "solve_spherical", "cauchy_stress", "BDFOptions"):
        assert name in api, name
    # autodoc could import every module (an import failure is a warning, not an error)
    assert "autodoc: failed to import" not in res.stderr, res.stderr
