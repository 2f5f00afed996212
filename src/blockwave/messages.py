"""One-line messages: every refusal and every failure reaches the user as one line of at
most :data:`LINE_WIDTH` characters.

:func:`one_line` folds a text's whitespace (newlines included) to single spaces and, if it
is still longer than its width, keeps its head and tail around ``" … "``: the start names
the key or the exception, the end usually the bound or the place, so both survive; a
10 000-entry list shown as a value keeps its first and last entries. :func:`failure_line`
is the reason a run that an exception ended gives in ``summary.json``: the exception's type
and message, and where the run was (simulated time and the step being taken).
"""

from __future__ import annotations

LINE_WIDTH = 200  # characters of a whole message line
VALUE_WIDTH = 60  # characters of one value shown inside a message
PATH_WIDTH = 90  # characters of a path shown inside a message
ELLIPSIS = " … "


def one_line(text: str, width: int = LINE_WIDTH) -> str:
    """``text`` on one line of at most ``width`` characters, elided in the middle."""
    folded = " ".join(str(text).split())
    if len(folded) <= width:
        return folded
    room = max(width - len(ELLIPSIS), 2)
    head = (room + 1) // 2
    return folded[:head] + ELLIPSIS + folded[len(folded) - (room - head) :]


def failure_line(error: BaseException, t: float | None = None, step: int | None = None) -> str:
    """Why an exception ended a run: its type, its message, and when (``t``, ``step``; none
    for a failure outside the time loop)."""
    where = "" if t is None else f" at t = {t:.6g} s, step {step}"
    message = one_line(str(error), LINE_WIDTH - len(where) - len(type(error).__name__) - 2)
    return f"{type(error).__name__}: {message}{where}" if message else f"{type(error).__name__}{where}"
