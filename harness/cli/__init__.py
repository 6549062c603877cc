"""The ``harness`` command.

Each subcommand lives in its own module, which provides ``configure(parser)`` to declare its
arguments and ``main(args) -> int`` to run. Only the module of the subcommand given is
imported (``harness --help`` and ``harness --version`` import none), so a command pays for
what it uses. Exit codes are those of :mod:`harness.errors`; each subcommand's ``--help``
lists the ones it returns. Every error a user can cause is one line on stderr,
``harness COMMAND: error: MESSAGE``, and exit code 2. An error of the machine (a full or
read-only disk, no memory: :func:`harness.errors.is_host_error`) is one line too,
``harness COMMAND: host error: MESSAGE``, and exit code 5.

The console command (``harness``, ``python -m harness``) enters through :func:`console`;
:func:`main` runs a command and returns its exit code, for callers in the same process.
"""

from __future__ import annotations

import argparse
import atexit
import difflib
import gc
import importlib
import os
import sys
import threading
from collections.abc import Callable
from dataclasses import dataclass

from harness import __version__
from harness.errors import (
    EXIT_BAD_INPUT,
    EXIT_FAILED,
    EXIT_HOST_ERROR,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_PIPE_CLOSED,
    EXIT_REGRESSION,
    EXIT_UNCHECKED,
    UserError,
    exit_code_help,
    host_error_text,
    is_host_error,
    one_line,
)


@dataclass(frozen=True)
class Command:
    """A subcommand: its module, one-line help and the exit codes it returns."""

    module: str
    help: str
    exit_codes: tuple[int, ...]
    #: The process may end without the interpreter's teardown once the command returns
    #: (:func:`console`): it leaves no thread, child process or open file behind.
    quick_exit: bool = False


_RUN_CODES = (EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_UNCHECKED, EXIT_HOST_ERROR,
              EXIT_INTERRUPTED)
#: Commands that only write a file or two: success, bad input, a host error (full disk).
_WRITE_CODES = (EXIT_OK, EXIT_BAD_INPUT, EXIT_HOST_ERROR)

#: subcommand -> its module, help and exit codes
COMMANDS: dict[str, Command] = {
    "model": Command("harness.analysis.modelcheck",
                     "compare the JSBSim model with its derivative table",
                     (EXIT_OK, EXIT_BAD_INPUT)),
    "linearize": Command("harness.analysis.linear",
                         "export the trimmed plant's A, B, C, D for python-control",
                         _WRITE_CODES),
    "bench": Command("harness.batch.bench", "measure bare-JSBSim and closed-loop throughput",
                     _WRITE_CODES),
    "run": Command("harness.flight.run", "run a test card faster than real time", _RUN_CODES,
                   quick_exit=True),
    "check": Command("harness.core.check", "validate test cards without running them",
                     (EXIT_OK, EXIT_BAD_INPUT)),
    "schema": Command("harness.cards.check_schema", "print the JSON Schema of test cards",
                      (EXIT_OK, EXIT_BAD_INPUT)),
    "serve": Command("harness.mavlink.serve", "fly a live aircraft on MAVLink",
                     _WRITE_CODES),
    "fly": Command("harness.mavlink.fly",
                   "fly a card against a live `harness serve` over MAVLink", _RUN_CODES),
    "regress": Command("harness.batch.regress", "run a regression suite and write its report",
                       (EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_REGRESSION,
                        EXIT_HOST_ERROR, EXIT_INTERRUPTED)),
    "campaign": Command("harness.batch.campaign", "run a Monte Carlo campaign of dispersed cards",
                        (EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_HOST_ERROR,
                         EXIT_INTERRUPTED)),
    "benchmark": Command("harness.batch.benchmark",
                         "score control laws on the frozen fighter failure cases",
                         (EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_HOST_ERROR,
                          EXIT_INTERRUPTED)),
    "adaptation": Command("harness.batch.adaptation",
                          "margins and handling qualities of each controller, nominal and "
                          "failed", (EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_HOST_ERROR,
                                     EXIT_INTERRUPTED)),
}


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line, ``PROG: error: MESSAGE``, exit 2.

    argparse prints the usage before its error; the usage is for ``--help`` here, so an
    error stays the one line every other error of the command is.
    """

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {one_line(message)} "
                                  f"(see {self.prog} --help)\n")


def _selected(argv: list[str]) -> str | None:
    """The subcommand word of ``argv`` (the first word that is not an option), if any."""
    return next((a for a in argv if not a.startswith("-")), None)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The argument parser; only ``command``'s module is imported and configured.

    Parameters
    ----------
    command : str, optional
        The subcommand whose arguments to declare; the others are listed by name only.

    Returns
    -------
    argparse.ArgumentParser
        The parser of the ``harness`` command.
    """
    parser = _Parser(
        prog="harness",
        description="JSBSim NF-15B flight-test harness for adaptive flight control.",
        epilog="Run 'harness COMMAND --help' for a command's options and exit codes.",
    )
    parser.add_argument("--version", action="version", version=f"harness {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, spec in COMMANDS.items():
        cmd = sub.add_parser(
            name, help=spec.help, description=spec.help,
            epilog=exit_code_help(spec.exit_codes),
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )  # fmt: skip
        if name == command:
            module = importlib.import_module(spec.module)
            module.configure(cmd)
            cmd.set_defaults(_main=module.main)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``harness`` console command.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (``sys.argv[1:]`` when omitted).

    Returns
    -------
    int
        The exit code (see :mod:`harness.errors`).
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    word = _selected(argv)
    if word is not None and word not in COMMANDS:
        hint = difflib.get_close_matches(word, list(COMMANDS), n=1)
        extra = f" (did you mean '{hint[0]}'?)" if hint else f" (commands: {', '.join(COMMANDS)})"
        print(f"harness: error: unknown command '{one_line(word, 60)}'{extra}", file=sys.stderr)
        return EXIT_BAD_INPUT
    parser = _import_quietly(build_parser, word)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or argparse's one-line error
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT
    if not hasattr(args, "_main"):
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        return int(args._main(args))
    except UserError as exc:
        print(f"harness {args.command}: error: {one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # stdout's reader went away (`| head`): not the user's input
        # what is still buffered would fail again when Python flushes stdout at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_PIPE_CLOSED
    except Exception as exc:
        if not is_host_error(exc):
            if isinstance(exc, OSError):
                return _os_error(args.command, exc)
            raise
        print(f"harness {args.command}: host error: {host_error_text(exc)} (nothing of it "
              "is a result; run the same command again when the machine is fixed)",
              file=sys.stderr)
        return EXIT_HOST_ERROR
    except KeyboardInterrupt:
        print(f"harness {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def console() -> None:
    """Entry point of the ``harness`` console command: :func:`main` on ``sys.argv``, and its
    exit code as the process's.

    A command that says it may (:attr:`Command.quick_exit`: ``harness run``) ends the
    process without the interpreter's teardown: the exit handlers run (:mod:`atexit`), the
    output streams are flushed, and the process leaves (``os._exit``) without clearing its
    modules and collecting their objects, which took about 0.09 s of wall after ``harness
    run paper_stab_lock`` had returned (0.03 s so, median of five, timed from outside on a
    shared 2-core machine); the operating system frees the memory either way. Only with no
    other thread running; anything else exits as usual (``sys.exit``).
    """
    argv = sys.argv[1:]
    code = main(argv)
    spec = COMMANDS.get(_selected(argv) or "")
    if spec is not None and spec.quick_exit and threading.active_count() == 1:
        _leave(code)
    sys.exit(code)


def _leave(code: int) -> None:
    """End the process now with ``code``, after its exit handlers and with its output
    flushed; a closed output pipe is :data:`EXIT_PIPE_CLOSED`, as in :func:`main`."""
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BrokenPipeError:
            code = EXIT_PIPE_CLOSED if code == EXIT_OK else code
        except (OSError, ValueError):  # a closed or failing stream: nothing more to say
            pass
    os._exit(code)


def _import_quietly(build: Callable[[str | None], argparse.ArgumentParser],
                    word: str | None) -> argparse.ArgumentParser:
    """``build(word)``, which imports the command's module: when this process has not
    imported it yet, with Python's cyclic garbage collector off, and what the import made
    then left out of later collections (``gc.freeze``).

    Importing the command's modules makes hundreds of thousands of objects and almost no
    garbage: the collections they set off, full ones among them, were 0.14 to 0.23 s of the
    parent's CPU in ``harness run paper_stab_lock`` (``gc.callbacks``), and every full
    collection after them would walk those objects again (and, in a forked process, copy
    the memory it touches). The collector is on again for the command itself. A process
    that runs commands one after another (the tests) freezes once: after the first import,
    nothing is left out of its collections.
    """
    module = COMMANDS[word].module if word in COMMANDS else None
    if module is None or module in sys.modules:
        return build(word)
    gc.disable()
    try:
        return build(word)
    finally:
        gc.freeze()
        gc.enable()


def _os_error(command: str, exc: OSError) -> int:
    """One line for a file or folder the command could not use; exit code 2."""
    where = f"{exc.filename}: " if exc.filename else ""
    print(f"harness {command}: error: {one_line(where + (exc.strerror or str(exc)))}",
          file=sys.stderr)
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    console()
