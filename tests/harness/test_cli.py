"""Conventions of the ``harness`` command: version, help, exit codes, lazy subcommands."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

import harness
from harness.cli import COMMANDS, main
from harness.errors import EXIT_MEANINGS

PACKAGE = Path(harness.__file__).parent


def test_version(capsys) -> None:
    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"harness {harness.__version__}\n"


def test_the_installed_version_is_the_package_version() -> None:
    from importlib.metadata import version

    assert version("nf15b-harness") == harness.__version__


@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_help_lists_its_exit_codes(capsys, command: str) -> None:
    assert main([command, "--help"]) == 0
    text = capsys.readouterr().out
    assert f"usage: harness {command}" in text
    listed = text[text.index("exit codes:"):]
    for code in COMMANDS[command].exit_codes:
        assert f"{code:<4} {EXIT_MEANINGS[code]}" in listed


_MODULES_AFTER = """
import contextlib, io, sys
from harness.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    code = main(sys.argv[1:])
print(code, *sorted(sys.modules))
"""


def _modules_after(*argv: str) -> tuple[int, set[str]]:
    """Exit code of ``harness ARGV`` in a fresh interpreter and every module it imported."""
    proc = subprocess.run([sys.executable, "-c", _MODULES_AFTER, *argv], capture_output=True,
                          text=True, timeout=60)
    code, *modules = proc.stdout.split()
    return int(code), set(modules)


def test_help_imports_no_subcommand_module() -> None:
    code, modules = _modules_after("--help")
    heavy = {spec.module for spec in COMMANDS.values()} | {"jsbsim", "numpy", "pydantic"}
    assert code == 0 and not modules & heavy, sorted(modules & heavy)


def test_a_subcommand_imports_only_its_own_module() -> None:
    # `schema` builds the whole card schema, as every command that reads a card does: that
    # loads neither JSBSim nor the compiled law (numba), so a card refused before flying
    # costs its process no more than the schema
    code, modules = _modules_after("schema")
    others = {spec.module for name, spec in COMMANDS.items() if name != "schema"}
    heavy = others | {"jsbsim", "numba"}
    assert code == 0 and "harness.cards.check_schema" in modules
    assert not modules & heavy, sorted(modules & heavy)


def test_no_library_module_imports_the_command_line() -> None:
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.name in ("cli.py", "__main__.py"):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                names = [node.module or ""] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            assert "harness.cli" not in names, f"{path} imports harness.cli"


@pytest.mark.parametrize(("argv", "fragment"), [
    (["rnu"], "harness: error: unknown command 'rnu' (did you mean 'run'?)"),
    (["chek", "nominal"], "(did you mean 'check'?)"),
    (["check", "roll_swep"], "roll_swep: no such card file, and no shipped card of that name "
                             "(did you mean 'roll_sweep'?)"),
    (["regress", "--suite", "smok", "--out", "x"], "(did you mean 'smoke'?)"),
])
def test_a_mistyped_name_gets_a_suggestion(capsys, argv: list[str], fragment: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and fragment in err, err


def test_no_command_prints_the_help_and_exits_2(capsys) -> None:
    assert main([]) == 2
    out = capsys.readouterr().out
    assert all(name in out for name in COMMANDS)


@pytest.mark.parametrize("argv", [["benchmark", "--list"], ["schema"]])
def test_a_closed_output_pipe_ends_the_command_quietly_with_141(argv: list[str]) -> None:
    # the reader goes away before the command writes (as `harness ... | head` does when head
    # has read its lines): no "error: Broken pipe" line and not the bad-input code 2
    read_end, write_end = os.pipe()
    proc = subprocess.Popen([sys.executable, "-m", "harness", *argv], stdout=write_end,
                            stderr=subprocess.PIPE, text=True)
    os.close(write_end)
    os.close(read_end)
    _, err = proc.communicate(timeout=120)
    assert (proc.returncode, err) == (141, "")


_CONSOLE = """
import atexit, sys
from pathlib import Path
atexit.register(Path(sys.argv.pop(1)).write_text, "exit handlers ran")
from harness.cli import console
console()
"""


@pytest.mark.parametrize("command", ["run", "check"])
def test_the_console_command_runs_the_exit_handlers_and_keeps_the_exit_code(
        tmp_path: Path, command: str) -> None:
    # `run` ends without the interpreter's teardown (quick_exit), `check` through sys.exit:
    # either way the exit handlers run, the output is all there and the code is main's
    assert COMMANDS["run"].quick_exit and not COMMANDS["check"].quick_exit
    marker, out = tmp_path / "atexit.txt", tmp_path / "run"
    argv = {"run": ["run", "nominal", "--out", str(out), "--no-plots", "--set", "duration_s=1"],
            "check": ["check", "nominal", "no-such-card"]}[command]
    proc = subprocess.run([sys.executable, "-c", _CONSOLE, str(marker), *argv],
                          capture_output=True, text=True, timeout=120)
    assert marker.read_text() == "exit handlers ran"
    if command == "run":
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.rstrip().endswith(f"results in {out}")
        assert (out / "metrics.json").is_file()
    else:
        assert proc.returncode == 2
        assert "no-such-card" in proc.stderr
