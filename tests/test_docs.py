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
    res = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "theory_to_code.py"), "--check"], check=False
    )
    assert res.returncode == 0, "run: python tools/theory_to_code.py"


def test_cited_labels_exist_in_the_paper():
    if not PAPER.exists():
        pytest.skip("the paper is not next to this checkout")
    paper_labels = set(re.findall(r"\\label\{(eq:[^}]+)\}", PAPER.read_text()))
    page = (ROOT / "docs" / "theory-to-code.md").read_text()
    cited = set(re.findall(r"`(eq:[A-Za-z0-9_]+)`", page))
    assert cited, "no labels found"
    missing = sorted(cited - paper_labels)
    assert not missing, f"labels cited in code but absent from the paper: {missing}"
