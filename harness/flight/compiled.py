"""The compiled law compiled before a flight that cannot wait for it.

The paper law's frame and INDI's filters are compiled by numba on their first call (about
20 s of CPU the first time, then loaded from a cache per user and version:
:mod:`adaptive.kernels`). Two kinds of process must not pay that inside a flight:

- a local pool's workers (``harness regress``, campaigns): their parent calls
  :func:`compile_law` before any run reaches them, so they only load the cache;
- ``harness serve``: a live vehicle whose first frame compiled would send no heartbeat for
  the compile's duration, and a ground station would see the link as lost. It calls
  :func:`compile_law` with ``in_memory=True`` before its link opens.

``harness run`` of a shipped law calls it too, before the flight, so that the flight's
progress and its own wall time (``wall_time_s``) are the flight's, not the compile's.
The flights here use the core layer only (no run folder, no verdict), so that the flight
layer's modules can import this one.
"""

from __future__ import annotations

import time
from typing import TextIO

#: What :func:`compile_law` flies: each of the paper law's modes and INDI, each compiling
#: what it calls (the fixed network places its nodes from Python, INDI has its own filters).
COMPILE_FLIGHTS: tuple[tuple[str, str], ...] = (
    ("controller.mode", "di"), ("controller.mode", "di+rbf"), ("controller.mode", "di+sorbfn"),
    ("controller.law", "indi"),
)

#: The file :func:`compile_law` leaves in the cache folder once it filled it.
MARKER = "compiled-by-harness"


def compile_needed(*, in_memory: bool = False) -> bool:
    """Whether :func:`compile_law` with the same ``in_memory`` would compile (so a caller can
    say so first).

    Parameters
    ----------
    in_memory : bool
        As for :func:`compile_law`.

    Returns
    -------
    bool
        True when the cache folder can be written and lacks :data:`MARKER`, or (with
        ``in_memory``) cannot be written.
    """
    # start-up time: numba only where a law is compiled or loaded
    from adaptive import kernels  # noqa: PLC0415

    if not kernels.cache_writable():
        return in_memory
    return not (kernels.cache_folder() / MARKER).exists()


def compile_law(*, in_memory: bool = False) -> float:
    """Compile the shipped laws in this process, once per cache: when the compiled law's
    cache (see :mod:`adaptive.kernels`) was not filled by this function yet, fly the first
    0.1 s of the shipped ``nominal`` card with each of :data:`COMPILE_FLIGHTS` here, then
    mark the cache, so that every later process loads what this one compiled.

    Parameters
    ----------
    in_memory : bool
        Compile also when the cache folder cannot be written: then only this process has
        the compiled law (what ``harness serve`` needs before its link opens). Without it,
        such a call does nothing: every process compiles in memory anyway (a pool's
        workers included).

    Returns
    -------
    float
        Seconds it took (0 when nothing was compiled).
    """
    if not compile_needed(in_memory=in_memory):
        return 0.0
    # start-up time: the laws, the cards and the loop load where runs are flown
    from adaptive import kernels  # noqa: PLC0415
    from harness.cards.loader import shipped_card  # noqa: PLC0415
    from harness.core.cards import apply_overrides, load_card  # noqa: PLC0415
    from harness.core.loop import ClosedLoop  # noqa: PLC0415

    start = time.perf_counter()
    nominal = load_card(shipped_card("nominal"))
    for path, value in COMPILE_FLIGHTS:
        card = apply_overrides(nominal, {"duration_s": 0.1, path: value})
        ClosedLoop.from_card(card, seed=0).run()
    kernels.compile_frame()  # and the frame's second half alone, which these do not call
    if kernels.cache_writable():
        try:
            (kernels.cache_folder() / MARKER).write_text(
                "the shipped laws were compiled into this folder\n")
        except OSError:
            pass  # the next process compiles (or loads) again: slower, nothing lost
    return time.perf_counter() - start


def compile_law_saying(before: str, stream: TextIO | None, *, in_memory: bool = False) -> float:
    """:func:`compile_law`, with one line on ``stream`` first when it compiles (the one
    wording of every command that compiles before its work).

    Parameters
    ----------
    before : str
        What the compile comes before (``"the runs"``, ``"the flight"``, ...).
    stream : file-like or None
        Where the line goes; None says nothing.
    in_memory : bool
        As for :func:`compile_law`.

    Returns
    -------
    float
        Seconds it took (0 when nothing was compiled).
    """
    if not compile_needed(in_memory=in_memory):
        return 0.0
    if stream is not None:
        print(f"compiling the shipped control laws before {before} (once per version of the "
              "law; about 20 s of CPU)", file=stream, flush=True)
    return compile_law(in_memory=in_memory)
