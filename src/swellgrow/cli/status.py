"""What every command tells its caller: the exit statuses and the lines on stderr.

Exit status: :data:`EXIT_USAGE` (2) for bad input, :data:`EXIT_SOLVER` (3) when a
numerical solver fails, :data:`EXIT_INTERRUPTED` (130) when interrupted; 0 on success.
A message is one line on stderr, prefixed ``swellgrow:``, never a traceback.
"""

from __future__ import annotations

import sys

__all__ = [
    "EXIT_INTERRUPTED",
    "EXIT_SOLVER",
    "EXIT_USAGE",
    "one_line",
    "warn",
]

EXIT_USAGE = 2
EXIT_SOLVER = 3
EXIT_INTERRUPTED = 130


def warn(text: str) -> None:
    """Print ``swellgrow: text`` on stderr (a notice, a note or a warning).

    Parameters
    ----------
    text
        The message, without the ``swellgrow:`` prefix.
    """
    print(f"swellgrow: {text}", file=sys.stderr)


def one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line (its line breaks become spaces).

    Parameters
    ----------
    exc
        Any exception; its ``str`` is the message.

    Returns
    -------
    str
        The message, fit for a single ``swellgrow: ...`` line on stderr.
    """
    return " ".join(str(exc).splitlines())
