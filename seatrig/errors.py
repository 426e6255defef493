"""Exceptions that the command line turns into one-line messages.

`SeatrigError` is a problem with what the user asked for (a parameter, a file, an option):
the CLI prints its message on one line and exits with status 2. `SimulationDiverged` is a
simulation whose state left the physically meaningful range: it is reported as such (exit
status 3), never as a number. `one_line` turns a library's exception into text that fits
in such a message; `shown` writes a value into one (a number as a plain float, not numpy's
repr; a date as the file writes it).
"""

import math

#: Longest exception text quoted inside a one-line message (characters).
ONE_LINE_LIMIT = 120


def one_line(exc: BaseException) -> str:
    """`exc`'s message on one line (whitespace collapsed, at most ONE_LINE_LIMIT characters),
    or its type's name when it has no message."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= ONE_LINE_LIMIT else text[:ONE_LINE_LIMIT - 3] + "..."


def shown(value) -> str:
    """`value` as a message shows it: a number as Python writes a float (also a numpy scalar,
    whose repr is np.float64(...); an integer too large for a float by its digit count), a
    string quoted, anything else as its text (a TOML date as 1979-05-27, not a Python repr)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, int) or (hasattr(value, "dtype") and getattr(value, "ndim", 1) == 0
                                  and getattr(value.dtype, "kind", "") in "iu"):
        digits = len(str(abs(int(value))))
        return str(int(value)) if digits <= 20 else f"an integer of {digits} digits"
    try:
        return repr(float(value))
    except (TypeError, ValueError):
        text = value.isoformat() if hasattr(value, "isoformat") else str(value)
        return " ".join(text.split())[:60]


def finite(value) -> bool:
    """Whether `value` is a finite number (an integer too large for a float is not, nor is
    anything that is not a number)."""
    try:
        return math.isfinite(value)
    except (OverflowError, TypeError):
        return False


class SeatrigError(ValueError):
    """A user error: bad parameter, bad file, bad option. The message is one line."""


class SimulationDiverged(RuntimeError):
    """The simulated state became non-finite or the deflection left its allowed range."""

    def __init__(self, message: str, time_s: float | None = None):
        super().__init__(message)
        self.time_s = time_s
