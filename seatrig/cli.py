"""The `seatrig` command line: a thin layer over the Python API.

User errors (`SeatrigError`) print one line on stderr and exit with status 2; a diverged
simulation exits with status 3; Ctrl-C exits with status 130. Warnings of the libraries
underneath (Python warnings of numpy, scipy..., MuJoCo's own) are kept from the user and
shown, as log lines on stderr, only with `seatrig --verbose`; `seatrig --quiet` silences the
long commands' progress (`seatrig.progress`). Sub-commands live in their
own modules and register themselves through `COMMANDS`.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import sys
import warnings

from . import __version__
from .errors import SeatrigError, SimulationDiverged

#: (module, ...) of the sub-commands; each module has `register(subparsers)` that adds its
#: parser with `set_defaults(func=...)`; func(args) returns the exit status.
COMMANDS = ("seatrig.commands.simulate", "seatrig.commands.optimize", "seatrig.commands.lab",
            "seatrig.commands.report", "seatrig.commands.render",
            "seatrig.commands.robustness", "seatrig.commands.assess", "seatrig.commands.identify",
            "seatrig.commands.compare", "seatrig.commands.explore", "seatrig.commands.excitation",
            "seatrig.commands.seat_test")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2, like every other user error
        self.exit(2, f"seatrig: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="seatrig", description=(
        "Design passive seat suspensions by simulation (horizontal fore-aft, or vertical with --model "
        "vertical): a MuJoCo rig of the seat and a seated body, ISO 2631-1 criteria (TFE, suspension travel), "
        "a CMA-ES Pareto study and the laboratory seat test."))
    parser.add_argument("--version", action="version", version=f"seatrig {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true",
                        help="also show the warnings of the libraries seatrig uses (numpy, scipy, MuJoCo...) "
                             "on stderr; without it only seatrig's own messages are shown")
    from .commands.common import QUIET_HELP
    parser.add_argument("-q", "--quiet", action="store_true", help=QUIET_HELP + "; also after the command name")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(name).register(sub)
    return parser


#: Loggers that carry library messages: seatrig's own (MuJoCo's warnings, seatrig.simulation)
#: and Python's warnings once `logging.captureWarnings` routes them there.
LIBRARY_LOGGERS = ("seatrig", "py.warnings")


class _OneLineFormatter(logging.Formatter):
    """'seatrig: LOGGER: first line of the message' (a Python warning's record also quotes its source line)."""

    def format(self, record: logging.LogRecord) -> str:
        lines = record.getMessage().strip().splitlines() or [""]
        return f"seatrig: {record.name}: {lines[0]}"


@contextlib.contextmanager
def library_messages(verbose: bool):
    """Meanwhile, Python's warnings and seatrig's log go to stderr if `verbose`, else nowhere.

    Everything is put back afterwards (main runs in-process in tests and scripts).
    """
    handler = logging.StreamHandler(sys.stderr) if verbose else logging.NullHandler()
    handler.setFormatter(_OneLineFormatter())
    loggers = [logging.getLogger(name) for name in LIBRARY_LOGGERS]
    saved = [(logger, logger.propagate) for logger in loggers]
    with warnings.catch_warnings():  # restores warnings.showwarning, which captureWarnings replaces
        logging.captureWarnings(True)
        for logger in loggers:
            logger.addHandler(handler)
            logger.propagate = False  # not to the root logger, nor to logging's last-resort stderr
        try:
            yield
        finally:
            logging.captureWarnings(False)
            for logger, propagate in saved:
                logger.removeHandler(handler)
                logger.propagate = propagate


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    with library_messages(args.verbose):
        status = _run(args)
    if argv is None:
        # The process's own command has finished: a Ctrl-C now has nothing left to stop, and
        # one arriving while the interpreter shuts down (its SIGINT handler back at the
        # default) would end the process by the signal (status -2) instead of `status`.
        # (A caller passing argv, a test or a script, keeps its own handler.)
        from .optimisation.interrupts import ignore_further_interrupts
        ignore_further_interrupts()
    return status


def _run(args) -> int:
    """The sub-command's exit status, with seatrig's errors turned into one line each."""
    try:
        return int(args.func(args) or 0)
    except SeatrigError as exc:
        print(f"seatrig: error: {exc}", file=sys.stderr)
        return 2
    except SimulationDiverged as exc:
        print(f"seatrig: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("seatrig: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and the like
        return 0


if __name__ == "__main__":
    sys.exit(main())
