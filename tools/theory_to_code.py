"""Generate docs/theory-to-code.md: each equation label of the paper -> where it is implemented.

    python tools/theory_to_code.py            # rewrite the page
    python tools/theory_to_code.py --check    # exit 1 if the page is out of date

The paper (``../shared/paper`` beside the checkout) fixes the order of the labels and
their printed equation numbers; without it, the page keeps the order and numbers it
already has and only the rows the docstrings decide are rewritten or checked.

The map is read from the docstrings of swellgrow's public functions and classes,
which cite the labels they implement (``eq:...``).

Equation numbers are not in the LaTeX source; :func:`equation_numbers` counts them as
LaTeX would for the paper's class (``elsarticle``):

- ``equation`` and ``multline`` give one number each; ``align``, ``gather``,
  ``flalign``, ``alignat`` and ``eqnarray`` one per row (rows split by ``\\`` outside
  nested environments such as ``split`` or ``cases``), except rows with ``\nonumber``
  or ``\notag``; ``\tag{x}`` prints ``x`` and does not step the counter; starred
  environments are unnumbered; ``subequations`` number ``(na)``, ``(nb)``, ...;
- the body is numbered continuously, (1), (2), ... (``elsarticle`` does not reset the
  counter per section);
- after ``\appendix``, ``elsarticle`` resets the counter at each numbered section and
  prints it as ``(A.1)``, ``(B.1)``, ...

This reproduces the numbers of a LaTeX run of this source. The journal's typeset
article follows the same rules, but it is set from the accepted version, which may
differ from this source by added or removed equations; a number is therefore as good
as the source is identical to the published text.
"""

from __future__ import annotations

import ast
import re
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "swellgrow"
PAGE = ROOT / "docs" / "theory-to-code.md"
PAPER = ROOT.parent / "shared" / "paper" / "swelling-growth-theory.tex"
LABEL = re.compile(r"eq:[A-Za-z_]+[A-Za-z0-9_]*")

_ONE_NUMBER = {"equation", "multline"}
_PER_ROW = {"align", "gather", "flalign", "alignat", "eqnarray"}
_TOKEN = re.compile(
    r"\\(?P<be>begin|end)\{(?P<env>[^}]*)\}"
    r"|(?P<row>\\\\)"
    r"|\\(?P<nonum>nonumber|notag)(?![A-Za-z])"
    r"|\\tag\*?\{(?P<tag>[^}]*)\}"
    r"|\\label\{(?P<label>[^}]*)\}"
    r"|\\(?P<appendix>appendix)(?![A-Za-z])"
    r"|\\section(?P<star>\*?)(?![A-Za-z])"
)


def _strip_comments(tex: str) -> str:
    # a % not escaped as \% starts a comment; \\% is a line break then a comment
    return re.sub(r"(?<!\\)((?:\\\\)*)%.*", r"\1", tex)


def equation_numbers(tex: str) -> dict[str, str]:
    """``label -> printed number`` (``"12"``, ``"A.3"``) of the equations of a LaTeX source.

    Only labels inside numbered display environments are returned; the rules are
    those of the module docstring.
    """
    text = _strip_comments(tex)
    start, end = text.find(r"\begin{document}"), text.find(r"\end{document}")
    text = text[start if start >= 0 else 0 : end if end >= 0 else len(text)]

    numbers: dict[str, str] = {}
    count = 0  # the equation counter
    appendix, section = False, 0
    sub: list[int] = []  # [parent number, letters used] inside subequations
    stack: list[str] = []  # open environments
    row_labels: list[str] = []
    row_numbered, row_tag, row_text = True, None, ""
    last = 0

    def fmt(n: int) -> str:
        base = f"{chr(ord('A') + section - 1)}.{n}" if appendix and section else str(n)
        return base

    def close_row() -> None:
        nonlocal count, row_labels, row_numbered, row_tag
        number = None
        if row_tag is not None:
            number = row_tag
        elif row_numbered:
            if sub:
                sub[1] += 1
                number = fmt(sub[0]) + chr(ord("a") + sub[1] - 1)
            else:
                count += 1
                number = fmt(count)
        for label in row_labels:
            if number is not None:
                numbers.setdefault(label, number)
        row_labels, row_numbered, row_tag = [], True, None

    def display() -> str | None:
        """The numbered display environment whose rows the tokens belong to."""
        for env in reversed(stack):
            if env in _ONE_NUMBER or env in _PER_ROW:
                return env
        return None

    for m in _TOKEN.finditer(text):
        row_text += text[last : m.start()]
        last = m.end()
        inner = display()
        if m["be"] == "begin":
            env = m["env"]
            if env == "subequations":
                count += 1
                sub = [count, 0]
            if env in _ONE_NUMBER or env in _PER_ROW:
                row_labels, row_numbered, row_tag, row_text = [], True, None, ""
            stack.append(env)
        elif m["be"] == "end":
            env = m["env"]
            if stack and stack[-1] == env:
                stack.pop()
            if env in _ONE_NUMBER or env in _PER_ROW:
                # a trailing \\ before \end opens no row of its own
                if env in _ONE_NUMBER or row_labels or row_text.strip() or row_tag:
                    close_row()
            elif env == "subequations":
                sub = []
        elif m["row"]:
            if inner in _PER_ROW and stack[-1] == inner:
                close_row()
                row_text = ""
        elif m["nonum"]:
            if inner:
                row_numbered = False
        elif m["tag"] is not None:
            if inner:
                row_tag = m["tag"]
        elif m["label"] is not None:
            if inner:
                row_labels.append(m["label"])
                row_text += "x"  # a label makes its row a row
            elif sub and m["label"] not in numbers:  # the subequations' own label
                numbers[m["label"]] = fmt(sub[0])
        elif m["appendix"]:
            appendix, section, count = True, 0, 0
        elif m["star"] is not None and not m["star"]:
            if appendix:
                section += 1
                count = 0
    return numbers


def collect() -> dict[str, set[str]]:
    found: dict[str, set[str]] = defaultdict(set)
    for path in sorted(SRC.rglob("*.py")):
        mod = ".".join(path.relative_to(SRC.parent).with_suffix("").parts)
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.ClassDef) and not node.name.startswith("_"):
                doc = ast.get_docstring(node) or ""
                for label in LABEL.findall(doc):
                    found[label].add(f"`{mod}.{node.name}`")
        doc = ast.get_docstring(tree) or ""
        for label in LABEL.findall(doc):
            found[label].add(f"`{mod}` (module)")
    return found


def paper_equations() -> list[tuple[str, str]]:
    """``(label, printed number or "")`` of the paper's equation labels, in order of
    appearance (empty if the paper is absent)."""
    if not PAPER.exists():
        return []
    tex = PAPER.read_text()
    numbers = equation_numbers(tex)
    seen: dict[str, str] = {}
    for label in re.findall(r"\\label\{(eq:[^}]+)\}", _strip_comments(tex)):
        seen.setdefault(label, numbers.get(label, ""))
    return list(seen.items())


def paper_labels() -> list[str]:
    """Equation labels of the paper, in order of appearance (empty if it is absent)."""
    return [label for label, _ in paper_equations()]


def _page_rows(text: str) -> dict[str, tuple[str, str]]:
    """``label -> (printed number, implemented in)`` of the page's table."""
    rows = {}
    for line in text.splitlines():
        m = re.fullmatch(r"\| `(eq:[^`]+)` \| \(?([^|)]*)\)? \| (.*) \|", line)
        if m:
            rows[m.group(1)] = (m.group(2), m.group(3).removesuffix(" (not in the paper)"))
    return rows


_HEAD = """\
# Theory to code

Each equation label of the paper (Chockalingam & Cohen), in the paper's order, with
its printed equation number and the swellgrow functions that implement or use it.
Labels marked with a dash are steps of the derivation (balance laws, the dissipation
inequality, ...) that no function implements on its own. Generated by
`python tools/theory_to_code.py` from the docstrings; a test checks that it is up to
date.

The numbers are counted from the paper's LaTeX source as LaTeX numbers them:
the body continuously, (1), (2), ...; every row of an `align` that is not
`\\nonumber`; the appendices per appendix, (A.1), (B.1), ... (the rule of the
`elsarticle` class). They match the typeset article as far as its source does.

| label | eq. | implemented in |
| --- | --- | --- |
"""


def render(equations: list[tuple[str, str]] | None = None) -> str:
    """The page for ``(label, number)`` pairs in order; by default the paper's, or,
    without it, the order and numbers of the page as it is."""
    found = collect()
    if equations is None:
        equations = paper_equations()
    if not equations and PAGE.exists():
        equations = [(k, num) for k, (num, _) in _page_rows(PAGE.read_text()).items()]
    if not equations:
        equations = [(k, "") for k in sorted(found)]
    lines = [_HEAD.rstrip("\n")]
    known = set()
    for label, number in equations:
        known.add(label)
        where = ", ".join(sorted(found.get(label, ()))) or "-"
        lines.append(f"| `{label}` | {f'({number})' if number else ''} | {where} |")
    for label in sorted(set(found) - known):  # cited in code only: shown so the test flags it
        lines.append(f"| `{label}` |  | {', '.join(sorted(found[label]))} (not in the paper) |")
    return "\n".join(lines) + "\n"


def stale_rows(text: str) -> list[str]:
    """Labels whose row differs from the docstrings, judged without the paper.

    The paper fixes the page's order, its numbers and its uncited labels; the code
    alone still fixes, for every label it cites, which functions the row must list.
    """
    rows, found = _page_rows(text), collect()
    stale = []
    if not text.startswith(_HEAD):
        stale.append("(the text above the table)")
    for label in sorted(set(rows) | set(found)):
        where = ", ".join(sorted(found.get(label, ()))) or "-"
        if rows.get(label, ("", None))[1] != where:
            stale.append(label)
    return stale


def main(argv: list[str]) -> int:
    if "--check" in argv:
        if not PAGE.exists():
            return 1
        if not PAPER.exists():  # check what the code decides; the paper decides the rest
            stale = stale_rows(PAGE.read_text())
            if stale:
                print(f"out of date for: {', '.join(stale)}", file=sys.stderr)
            return 1 if stale else 0
        return 0 if PAGE.read_text() == render() else 1
    if not PAPER.exists():
        print(
            f"the paper is absent ({PAPER}): kept the page's order and equation numbers, "
            "rewrote the rows from the docstrings",
            file=sys.stderr,
        )
    PAGE.write_text(render())
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
