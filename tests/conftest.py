"""Checks over the whole test session: no test leaves anything in the checkout (checked by
the process that sees the whole session, with or without pytest-xdist's workers)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: What tools write into a checkout (virtual environment, caches, build metadata).
_TOOLING = {".git", ".venv", "__pycache__", ".pytest_cache", ".ruff_cache", ".benchmarks",
            "build", "dist"}


def _checkout_entries() -> set[str]:
    """Every file and folder of the checkout, tooling left out."""
    entries: set[str] = set()
    for folder, dirs, files in os.walk(ROOT):
        dirs[:] = [d for d in dirs if d not in _TOOLING and not d.endswith(".egg-info")]
        base = Path(folder).relative_to(ROOT)
        entries.update(str(base / name) for name in [*dirs, *files])
    return entries


#: Where the checkout's entries are kept between the session's start and its end.
_BEFORE = pytest.StashKey[set[str]]()


def _runs_the_session(config: pytest.Config) -> bool:
    """Whether this process sees the whole session: a plain run, or the controller of a
    pytest-xdist run (its workers each run a part, at the same time as each other)."""
    return not hasattr(config, "workerinput")


def pytest_sessionstart(session: pytest.Session) -> None:
    if _runs_the_session(session.config):
        session.config.stash[_BEFORE] = _checkout_entries()


@pytest.hookimpl(trylast=True)
def pytest_sessionfinish(session: pytest.Session) -> None:
    before = session.config.stash.get(_BEFORE, None)
    if before is None:
        return
    left = sorted(_checkout_entries() - before)
    if left:
        reporter = session.config.pluginmanager.get_plugin("terminalreporter")
        message = f"tests left these in the checkout: {left[:20]}"
        if reporter is not None:
            reporter.write("\n")
            reporter.write_sep("=", message, red=True)
        else:
            print(message, file=sys.stderr)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
