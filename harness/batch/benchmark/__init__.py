"""``harness benchmark``: any rate-command law scored on the frozen fighter failure cases.

::

    harness benchmark --law LAW [--law LAW ...] --out DIR [--quick] [--no-reference]
                      [--track passive|informed]
                      [--workers N | --scheduler ADDRESS] [--no-telemetry] [--no-progress]
    harness benchmark --list [--quick]
    harness benchmark --compare A B

LAW is a shipped law (``di``, ``di+rbf``, ``di+sorbfn``, ``indi``) or
``path/to/file.py:factory`` / ``module:factory`` (the interface of :mod:`adaptive.law`). The
four shipped laws are always scored beside the given ones as the reference rows, their
results reused from a cache when nothing changed (``--no-reference`` leaves them out). The
case set (``cases/v1/``: one card per case and ``manifest.yaml``) is data; the runs are
ordinary harness cards (``DIR/cards/``) flown on the campaign's executors, resumable (see
:mod:`harness.batch.benchmark.runner`). Outputs: ``DIR/results.json``, ``DIR/junit.xml``,
``DIR/leaderboard.html``.

Tracks: ``passive`` (the default and the main track) flies the law without telling it about
the failure. ``informed`` (optional) sets ``controller.informed`` in every run, so a law
that defines ``on_fault`` is told each fault's onset and removal
(:class:`adaptive.law.FaultNotice`); the shipped laws define none and fly as on the passive
track. A folder holds one track, and ``results.json``, ``junit.xml`` and the page name it;
``--compare`` refuses folders of different tracks, so informed scores never mix with passive
ones.

Exit codes: 0 the benchmark is complete (whatever the laws scored); 1 some runs ended in a
host error (run the same command again to fly them); 2 bad input; 130 interrupted (finished
runs are kept: run the same command again to resume).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from harness import __version__
from harness.batch.benchmark.aggregate import aggregate
from harness.batch.benchmark.caseset import (
    CaseSet,
    case_criteria,
    flown_tasks,
    load_case_set,
    plan_runs,
    task_band_dps,
)
from harness.batch.benchmark.outputs import (
    JUNIT_FILE,
    LEADERBOARD_FILE,
    RESULTS_FILE,
    compare,
    junit_xml,
    read_results,
)
from harness.batch.benchmark.runner import (
    DEFAULT_TRACK,
    FORMAT_NAME,
    REFERENCE_LAWS,
    TRACKS,
    Law,
    cache_dir,
    collect,
    fly,
    git_commit,
    law_with_parameters,
    now_utc,
    prepare_folder,
    resolve_law,
    reuse_cached,
    source_sha256,
    store_cached,
    write_cards,
)
from harness.batch.executors import Pool, add_executor_arguments, check_executor_arguments
from harness.core.outdir import FolderLock, atomic_write
from harness.core.record import write_json
from harness.errors import EXIT_FAILED, EXIT_HOST_ERROR, EXIT_INTERRUPTED, EXIT_OK, UserError
from harness.report.leaderboard import render_leaderboard


def configure(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``harness benchmark`` on the subcommand's ``parser``."""
    parser.add_argument("--law", action="append", default=[], metavar="LAW",
                        help="a law to score: di, di+rbf, di+sorbfn, indi, or "
                             "path/to/file.py:factory (repeatable)")
    parser.add_argument("--out", type=Path, metavar="DIR", help="result folder")
    parser.add_argument("--quick", action="store_true",
                        help="every case once: its first task, one seed")
    parser.add_argument("--track", choices=tuple(TRACKS), default=DEFAULT_TRACK,
                        help="passive (default): the law is not told about the failure; "
                             "informed: a law's on_fault is told each fault's onset")
    parser.add_argument("--no-reference", action="store_true",
                        help="do not score the four shipped laws beside the given ones")
    parser.add_argument("--list", action="store_true",
                        help="print the cases, tasks and criteria, and exit")
    parser.add_argument("--compare", nargs=2, type=Path, metavar=("A", "B"),
                        help="compare two result folders of one case-set version")
    add_executor_arguments(parser)
    parser.add_argument("--no-telemetry", action="store_true",
                        help="keep only each run's result (no telemetry folders)")
    parser.add_argument("--no-progress", action="store_true", help="no progress lines")


def list_lines(cases: CaseSet, quick: bool = False) -> list[str]:
    """What ``--list`` prints: the case set, its tasks, criteria and cases.

    Parameters
    ----------
    cases : CaseSet
    quick : bool
        Say what the quick subset flies.

    Returns
    -------
    list of str
    """
    m = cases.manifest
    plans = list(plan_runs(cases, quick=quick))
    frozen = "frozen" if cases.frozen else "not frozen"
    lines = [f"case set v{m.version} ({frozen}) {cases.sha256} seed {m.seed}: "
             f"{len(cases.cases)} cases, "
             f"{len(plans)} runs per law ({'quick' if quick else 'full'}), {m.duration_s:g} s "
             f"each, onset {m.onset_s:g} +- {m.onset_jitter_s:g} s"]
    lines.append("conditions:")
    lines += [f"  {k}: {c.alt_ft:g} ft, Mach {c.mach:g}" for k, c in m.conditions.items()]
    lines.append("tasks:")
    for k, t in m.tasks.items():
        band = f", band {task_band_dps(t):g} deg/s" if t.is_flown else ""
        flown = f" [{t.flown}]" if t.flown else ""
        lines.append(f"  {k}: {t.title}{band}{flown}")
    lines.append("criteria:")
    for k, g in m.criteria.items():
        note = f" [{g.flown}]" if g.flown else ""
        if g.full_only:
            note += " [full run only]"
        if g.seeds:
            note += f" [first {g.seeds} seed(s) only]"
        if g.switch_to:
            note += f" [today's kinds; to switch to {g.switch_to}]"
        lines.append(f"  {k}: {g.title}{note}")
    lines.append("cases:")
    for c in cases.cases:
        tasks = flown_tasks(cases, c, quick)
        lines.append(f"  {c.id} {c.title} | {', '.join(c.conditions)} | tasks "
                     f"{', '.join(tasks)} | {', '.join(case_criteria(cases, c))} | "
                     f"{c.motivation}")
        lines += [f"      limitation: {x}" for x in c.limitations]
    return lines


def _not_evaluated(cases: CaseSet) -> dict[str, str]:
    m = cases.manifest
    out = {k: f"{t.title}: {t.flown}" for k, t in m.tasks.items()
           if t.flown and not t.is_flown and k != "T0"}
    out.update({k: f"{g.title}: {g.flown}" for k, g in m.criteria.items() if g.flown})
    out.update({f"{k} (kinds)": f"flown with today's kinds; to switch to {g.switch_to}"
                for k, g in m.criteria.items() if g.switch_to})
    return out


def run_benchmark(law_specs: Sequence[str], out_dir: Path, *, quick: bool = False,
                  reference: bool = True, workers: int | None = None,
                  scheduler: str | None = None, telemetry: bool = True,
                  progress: bool = True, cases: CaseSet | None = None,
                  base_dir: Path | None = None, track: str = DEFAULT_TRACK
                  ) -> tuple[dict[str, Any], int]:
    """Fly (or resume) a benchmark and write its results, junit and page.

    Parameters
    ----------
    law_specs : sequence of str
        The ``--law`` values.
    out_dir : Path
        Result folder.
    quick : bool
        The quick subset.
    reference : bool
        Score the four shipped laws too.
    workers, scheduler
        Where the runs execute (:class:`harness.batch.executors.Pool`).
    telemetry : bool
        Keep each run's folder.
    progress : bool
        Print progress lines with the time left on stderr.
    cases : CaseSet, optional
        Another case set than the shipped version 1 (tests).
    base_dir : Path, optional
        Folder relative law files are found in (default: the current folder).
    track : str
        ``passive`` (the law is not told about the failure) or ``informed``.

    Returns
    -------
    tuple of (dict, int)
        The results and the exit code.

    Raises
    ------
    UserError
        An unknown law or track, a factory that fails or returns no law, a folder of another
        case set, mode or track, an executor that cannot start.
    """
    if track not in TRACKS:
        raise UserError(f"--track {track}: give one of {', '.join(TRACKS)}")
    cases = cases or load_case_set()
    base_dir = base_dir or Path.cwd()
    names = list(dict.fromkeys(law_specs))
    if reference:
        names = list(REFERENCE_LAWS) + [n for n in names if n not in REFERENCE_LAWS]
    if not names:
        raise UserError("give at least one --law (or leave out --no-reference)")
    laws = [resolve_law(n, base_dir) for n in names]
    plans = list(plan_runs(cases, quick=quick))
    with tempfile.TemporaryDirectory() as tmp:  # every law is built before anything is written
        write_cards(Path(tmp), plans[:1])
        laws = [law_with_parameters(law, Path(tmp) / "cards" / f"{plans[0].run_id}.yaml")
                for law in laws]
    with FolderLock(out_dir, "harness benchmark"):  # one writer per folder
        prepare_folder(out_dir, cases, quick, track)
        write_cards(out_dir, plans)
        cache = cache_dir(cases, quick, track)
        run_ids = [p.run_id for p in plans]
        for law in laws:
            if law.reference:
                reuse_cached(out_dir, cache, law, run_ids)
        printer = (lambda line: print(line, file=sys.stderr, flush=True)) if progress else None
        start = time.perf_counter()
        interrupted = False
        try:
            pool = Pool(workers=workers, scheduler=scheduler).open()
        except (ConnectionError, ValueError) as exc:
            raise UserError(str(exc)) from None
        executor = pool.description
        try:
            with pool:
                flown = fly(out_dir, laws, plans, pool, telemetry=telemetry, printer=printer,
                            track=track)
        except KeyboardInterrupt:
            interrupted, flown = True, -1
        for law in laws:
            if law.reference:
                store_cached(out_dir, cache, law, run_ids)
        records = collect(out_dir, laws, plans)
        results = _results(cases, laws, records, quick, executor, flown,
                           time.perf_counter() - start, track)
        write_json(out_dir / RESULTS_FILE, results)
        atomic_write(out_dir / JUNIT_FILE, junit_xml(results))
        atomic_write(out_dir / LEADERBOARD_FILE, render_leaderboard(results))
        if interrupted:
            return results, EXIT_INTERRUPTED
        if any(r["status"] == "ERROR" for r in records):  # not flown: the machine's fault
            return results, EXIT_HOST_ERROR
        missing = len(laws) * len(plans) - len(records)
        return results, EXIT_FAILED if missing else EXIT_OK


def _results(cases: CaseSet, laws: Sequence[Law], records: list[dict[str, Any]], quick: bool,
             executor: str, flown: int, wall_s: float, track: str) -> dict[str, Any]:
    m = cases.manifest
    return {
        "format": FORMAT_NAME, "format_version": 1,
        "case_set": {"version": m.version, "sha256": cases.sha256, "seed": m.seed,
                     "pass_rate": m.pass_rate, "seeds": m.quick.seeds if quick else m.seeds,
                     "frozen": cases.frozen},
        "harness": {"version": __version__, "commit": git_commit(),
                    "source_sha256": source_sha256()},
        "quick": quick, "track": track, "created_utc": now_utc(), "executor": executor,
        "flown_now": flown, "wall_time_s": wall_s,
        "laws": [{"name": law.name, "slug": law.slug, "spec": law.spec,
                  "reference": law.reference, "parameters": dict(law.parameters)}
                 for law in laws],
        "cases": [{"id": c.id, "title": c.title, "motivation": c.motivation,
                   "conditions": c.conditions, "tasks": c.tasks,
                   "limitations": c.limitations} for c in cases.cases],
        "not_evaluated": _not_evaluated(cases),
        "aggregates": aggregate(cases, records, [law.name for law in laws]),
        "runs": records,
    }


def main(args: argparse.Namespace) -> int:
    """Run ``harness benchmark`` with the parsed ``args``."""
    check_executor_arguments(args)
    if args.list:
        print("\n".join(list_lines(load_case_set(), args.quick)))
        return EXIT_OK
    if args.compare:
        a, b = args.compare
        print("\n".join(compare(read_results(a), read_results(b), str(a), str(b))))
        return EXIT_OK
    if args.out is None:
        raise UserError("give --out DIR (or --list, or --compare A B)")
    results, code = run_benchmark(
        args.law, args.out, quick=args.quick, reference=not args.no_reference,
        workers=args.workers, scheduler=args.scheduler, telemetry=not args.no_telemetry,
        progress=not args.no_progress, track=args.track)
    if args.track != DEFAULT_TRACK:
        print(f"track {args.track}: the laws were told about the failure (not passive scores)")
    for law in results["laws"]:
        s = results["aggregates"]["per_law"][law["name"]]
        print(f"{law['name']}: cases PASS {s['cases_pass']}, FAIL {s['cases_fail']}, "
              f"INCONCLUSIVE {s['cases_inconclusive']}, survived {s['cases_survived']}/"
              f"{s['cases']}; {s['runs']} runs")
    errors = results["aggregates"]["host_errors"]
    if errors:
        print(f"host errors: {len(errors)} runs not scored (run the same command again)")
    print(f"leaderboard {args.out / LEADERBOARD_FILE}")
    return code
