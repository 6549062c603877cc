"""Flying the benchmark: the laws, the resumable result folder, the reference cache.

The result folder ``DIR``:

- ``benchmark.spec.json``: the case set's version and hash, whether the run is quick and its
  track; a later call with another case set, mode or track in the same folder is refused (a
  folder holds one track: informed results are never mixed into passive ones);
- ``cards/<run>.yaml``: every run's composed harness card (``harness run`` flies it again);
- ``runs/<law>/<run>.json``: one result per law and run, written as the run finishes (so an
  interrupted benchmark resumes without flying a finished run again);
  ``runs/<law>/<run>/``: that run's telemetry and ``metrics.json``.

The shipped laws' results are also kept in a cache keyed by the case set's version and hash,
the harness version, a hash of the harness's, the laws' and the aircraft's source files
(:func:`source_sha256`) and the track, so they are flown once per change, not once per benchmark.
``HARNESS_BENCHMARK_CACHE`` names the cache folder (default
``~/.cache/nf15b-harness/benchmark``).

Host errors (a worker that died, an exception outside the flight) are stored with status
``ERROR``; they are never scored and are flown again on resume.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
import os
import shutil
import subprocess
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from harness import __version__
from harness.batch.benchmark.caseset import CaseSet, RunPlan
from harness.batch.executors import (
    Completed,
    Pool,
    RunSpec,
    compile_for_workers,
    execute_run,
    map_unordered,
)
from harness.core.cards import load_card
from harness.core.laws import ConfigError, build_law, law_spec_from
from harness.core.outdir import check_out_dir, make_out_dir
from harness.core.record import json_clean, write_json
from harness.errors import UserError
from harness.yamlfile import dump_yaml

SPEC_FILE = "benchmark.spec.json"
FORMAT_NAME = "nf15b-harness-benchmark"
#: The shipped laws, always scored as the reference rows: name -> card overrides.
REFERENCE_LAWS: dict[str, dict[str, str]] = {
    "di": {"controller.mode": "di"},
    "di+rbf": {"controller.mode": "di+rbf"},
    "di+sorbfn": {"controller.mode": "di+sorbfn"},
    "indi": {"controller.law": "indi"},
}
_PACKAGES = ("harness", "adaptive", "aircraft")
#: The tracks, with the card settings each flies: passive (the main one, the default: the
#: law is not told about the failure) and informed (a law's ``on_fault`` is told each fault's
#: onset and removal, :class:`adaptive.law.FaultNotice`).
TRACKS: dict[str, tuple[tuple[str, str], ...]] = {
    "passive": (),
    "informed": (("controller.informed", "true"),),
}
DEFAULT_TRACK = "passive"


@dataclass(frozen=True)
class Law:
    """A law the benchmark scores: its row name, folder name and card overrides."""

    name: str
    slug: str
    spec: str
    overrides: tuple[tuple[str, str], ...]
    reference: bool
    parameters: Mapping[str, Any] = field(default_factory=dict)


def resolve_law(spec: str, base_dir: Path) -> Law:
    """The law a ``--law`` value names.

    Parameters
    ----------
    spec : str
        A shipped law (``di``, ``di+rbf``, ``di+sorbfn``, ``indi``) or
        ``path/to/file.py:factory`` / ``module:factory``.
    base_dir : Path
        Folder a relative law file is found in.

    Returns
    -------
    Law

    Raises
    ------
    UserError
        For a name that is neither.
    """
    if spec in REFERENCE_LAWS:
        return Law(spec, spec, spec, tuple(REFERENCE_LAWS[spec].items()), True)
    target, sep, name = spec.rpartition(":")
    if not sep or not target or not name:
        raise UserError(f"--law {spec}: unknown law; give a shipped law "
                        f"({', '.join(REFERENCE_LAWS)}) or path/to/file.py:factory")
    full = law_spec_from(spec, base_dir)
    if target.endswith(".py") and not Path(full.rpartition(":")[0]).is_file():
        raise UserError(f"--law {spec}: no file {full.rpartition(':')[0]}")
    stem = Path(target).stem if target.endswith(".py") else target.replace(".", "_")
    slug = f"{stem}-{name}-{hashlib.sha256(full.encode()).hexdigest()[:6]}"
    return Law(spec, slug, full, (("controller.law", full),), False)


def law_with_parameters(law: Law, card_path: Path) -> Law:
    """The law with its parameters' values, built once to check it can be flown.

    Parameters
    ----------
    law : Law
    card_path : Path
        A composed benchmark card (the law is built for it as a run builds it).

    Returns
    -------
    Law

    Raises
    ------
    UserError
        When the factory cannot be found, raises, or returns something that is not a law.
    """
    card = load_card(card_path)
    settings = {k.removeprefix("controller."): v for k, v in law.overrides}
    card = card.model_copy(update={"controller": card.controller.model_copy(update=settings)})
    try:
        built = build_law(card, card_path.parent)
    except ConfigError as exc:
        raise UserError(f"--law {law.name}: {exc}") from None
    params: dict[str, Any] = {p.name: p.default for p in built.parameters()}
    params.update({k.removeprefix("controller."): v for k, v in law.overrides
                   if k == "controller.mode"})
    return Law(law.name, law.slug, law.spec, law.overrides, law.reference, json_clean(params))


def source_sha256() -> str:
    """SHA-256 over the source and data files of the harness, the laws and the aircraft.

    Returns
    -------
    str
        Hex digest; it changes whenever anything a reference result depends on changes.
    """
    root = Path(__file__).resolve().parents[3]
    digest = hashlib.sha256()
    for package in _PACKAGES:
        for path in sorted((root / package).rglob("*")):
            if path.is_file() and path.suffix in {".py", ".yaml", ".xml"}:
                digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def git_commit() -> str | None:
    """The commit of the harness's checkout (``-dirty`` with local changes), or None."""
    root = Path(__file__).resolve().parents[3]
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], check=True,
                              capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain",
                                "--untracked-files=no"], check=True, capture_output=True,
                               text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return head + ("-dirty" if dirty else "")


def cache_dir(cases: CaseSet, quick: bool, track: str = DEFAULT_TRACK) -> Path:
    """The reference cache's folder for ``cases``, this harness, mode ``quick`` and ``track``
    (the passive track's folder name has no track in it)."""
    root = Path(os.environ.get("HARNESS_BENCHMARK_CACHE")
                or Path.home() / ".cache" / "nf15b-harness" / "benchmark")
    key = (f"v{cases.version}-{cases.sha256[:16]}-h{__version__}-{source_sha256()[:16]}-"
           f"{'quick' if quick else 'full'}{'' if track == DEFAULT_TRACK else '-' + track}")
    return root / key


def prepare_folder(out_dir: Path, cases: CaseSet, quick: bool,
                   track: str = DEFAULT_TRACK) -> None:
    """Create the result folder or check that it holds this case set, mode and track.

    Parameters
    ----------
    out_dir : Path
    cases : CaseSet
    quick : bool
    track : str
        A key of :data:`TRACKS` (a folder written before tracks were recorded is passive).

    Raises
    ------
    UserError
        A folder of another case set, mode or track, or one that cannot be written.
    """
    spec = {"format": FORMAT_NAME, "case_set_version": cases.version,
            "case_set_sha256": cases.sha256, "quick": quick, "track": track}
    path = out_dir / SPEC_FILE
    if path.exists():
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise UserError(f"{path}: unreadable ({exc}); use another --out") from None
        old.setdefault("track", DEFAULT_TRACK)
        for key, what in (("case_set_sha256", "case set"), ("quick", "mode (--quick)"),
                          ("track", "track (--track)")):
            if old.get(key) != spec[key]:
                raise UserError(f"{out_dir} holds a benchmark of another {what}; resume with "
                                "the same arguments or use another --out")
        return
    check_out_dir(out_dir)
    make_out_dir(out_dir / "runs")
    make_out_dir(out_dir / "cards")
    write_json(path, spec)


def write_cards(out_dir: Path, plans: Iterable[RunPlan]) -> None:
    """Write the composed card of each of ``plans`` into ``out_dir``, once (``cards/*.yaml``)."""
    (out_dir / "cards").mkdir(parents=True, exist_ok=True)
    for plan in plans:
        path = out_dir / "cards" / f"{plan.run_id}.yaml"
        if not path.exists():
            text = dump_yaml(plan.card)
            tmp = path.with_suffix(".tmp")
            tmp.write_text(text, encoding="utf-8")
            tmp.replace(path)


def result_path(out_dir: Path, law: Law, run_id: str) -> Path:
    """Where ``law``'s result of run ``run_id`` is stored in ``out_dir``."""
    return out_dir / "runs" / law.slug / f"{run_id}.json"


def load_result(path: Path) -> dict[str, Any] | None:
    """The result stored at ``path``, or None when missing, unreadable or a host error."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return None if data.get("status") == "ERROR" else data


def _link_tree(src: Path, dst: Path) -> None:
    def link(a: str, b: str) -> None:
        try:
            os.link(a, b)
        except OSError:
            shutil.copy2(a, b)

    if src.is_dir() and not dst.exists():
        shutil.copytree(src, dst, copy_function=link)


def reuse_cached(out_dir: Path, cache: Path, law: Law, run_ids: Iterable[str]) -> int:
    """Copy a reference law's cached results (and telemetry) into the folder.

    Parameters
    ----------
    out_dir : Path
        The result folder.
    cache : Path
        The cache folder (:func:`cache_dir`).
    law : Law
    run_ids : iterable of str
        The runs to take when the cache has them.

    Returns
    -------
    int
        Results taken from the cache.
    """
    taken = 0
    for run_id in run_ids:
        target = result_path(out_dir, law, run_id)
        source = result_path(cache, law, run_id)
        if load_result(target) is not None or load_result(source) is None:
            continue
        make_out_dir(target.parent)
        _link_tree(source.with_suffix(""), target.with_suffix(""))
        shutil.copy2(source, target)
        taken += 1
    return taken


def store_cached(out_dir: Path, cache: Path, law: Law, run_ids: Iterable[str]) -> None:
    """Copy ``law``'s fresh results of ``run_ids`` from ``out_dir`` into ``cache`` (failures
    to do so are ignored: the cache only saves time)."""
    for run_id in run_ids:
        source = result_path(out_dir, law, run_id)
        target = result_path(cache, law, run_id)
        if load_result(source) is None or target.exists():
            continue
        try:
            make_out_dir(target.parent)
            _link_tree(source.with_suffix(""), target.with_suffix(""))
            shutil.copy2(source, target)
        except (OSError, UserError):
            return


@dataclass(frozen=True)
class Job:
    """One run of one law, as a worker gets it."""

    law: str
    run_id: str
    spec: RunSpec


def fly_job(job: Job) -> dict[str, Any]:
    """Worker entry point: fly one run, return its metrics and the CPU time it took.

    Parameters
    ----------
    job : Job

    Returns
    -------
    dict
        ``{"metrics": ..., "cpu_time_s": ...}``.
    """
    start = time.process_time()
    metrics = execute_run(job.spec)
    return {"metrics": metrics, "cpu_time_s": time.process_time() - start}


def reproduce_command(card: str, law: Law, track: str = DEFAULT_TRACK) -> str:
    """The command that flies the run of ``card`` with ``law`` on ``track`` again."""
    sets = " ".join(f"--set {k}={v}" for k, v in (*law.overrides, *TRACKS[track]))
    return f"harness run {card} --out OUT {sets}"


def make_record(plan: RunPlan, law: Law, done: Completed, telemetry: bool,
                track: str = DEFAULT_TRACK) -> dict[str, Any]:
    """One stored result: the run's identity, its status and its criteria from metrics.json.

    Parameters
    ----------
    plan : RunPlan
    law : Law
    done : Completed
        What the worker returned (value ``{"metrics", "cpu_time_s"}``, or an error).
    telemetry : bool
        The run's folder was kept.
    track : str
        The track it was flown on (a key of :data:`TRACKS`).

    Returns
    -------
    dict
    """
    card = f"cards/{plan.run_id}.yaml"
    record: dict[str, Any] = {
        "law": law.name, "run_id": plan.run_id, "case": plan.case,
        "condition": plan.condition, "task": plan.task, "seed_index": plan.seed_index,
        "twin": plan.twin, "severity": plan.severity, "gain_scale": plan.gain_scale,
        "run_seed": plan.draw.run_seed,
        "onset_s": plan.draw.onset_s, "magnitude_factor": plan.draw.magnitude_factor,
        "card": card, "telemetry": f"runs/{law.slug}/{plan.run_id}" if telemetry else None,
        "command": reproduce_command(card, law, track), "track": track,
        "not_evaluated": list(plan.skipped_criteria),
        "host_wall_time_s": done.wall_time_s,
    }
    metrics = (done.value or {}).get("metrics") if done.error is None else None
    if metrics is None or str(metrics.get("verdict", "")).upper() not in {
            "PASS", "FAIL", "ABORTED", "UNCHECKED"}:
        reason = (done.error or "no metrics").strip().splitlines()[-1] if (
            done.error or "").strip() else "no metrics"
        record.update(status="ERROR", reason=reason, error=done.error, survived=None,
                      passed=None, criteria=[], cpu_time_s=None, duration_s=None)
        return record
    verdict = str(metrics["verdict"]).upper()
    survived = verdict != "ABORTED"
    record.update(
        status=verdict, reason=metrics.get("abort_reason"), error=None, survived=survived,
        passed=survived and verdict in {"PASS", "UNCHECKED"},
        criteria=[{k: c.get(k) for k in ("name", "kind", "value", "limit", "passed", "gate",
                                           "unit", "window_s")}
                  for c in metrics.get("criteria", [])],
        node_count=metrics.get("node_count"), cpu_time_s=done.value.get("cpu_time_s"),
        duration_s=metrics.get("duration_s"), wall_time_s=metrics.get("wall_time_s"),
    )
    return record


@dataclass
class Progress:
    """Counts and an estimate of the time left, printed as runs finish."""

    total: int
    slots: int
    printer: Callable[[str], None]
    done: int = 0
    seconds: float = 0.0
    start: float = field(default_factory=time.perf_counter)
    last_print: float = 0.0

    def update(self, run_seconds: float) -> None:
        """Count a finished run of ``run_seconds`` and print now and then."""
        self.done += 1
        self.seconds += run_seconds
        now = time.perf_counter()
        if self.done == self.total or now - self.last_print >= 2.0:
            self.last_print = now
            elapsed = now - self.start
            rate = self.done / elapsed if elapsed > 0 else 0.0
            left = (self.total - self.done) / rate if rate > 0 else float("nan")
            self.printer(f"benchmark: {self.done}/{self.total} runs, {elapsed:.0f} s elapsed, "
                         f"about {left:.0f} s left")


def fly(out_dir: Path, laws: Sequence[Law], plans: Sequence[RunPlan], pool: Pool, *,
        telemetry: bool = True, printer: Callable[[str], None] | None = None,
        track: str = DEFAULT_TRACK) -> int:
    """Fly every (law, run) without a stored result; store each result as it finishes.

    Parameters
    ----------
    out_dir : Path
        The prepared result folder (cards written).
    laws : sequence of Law
    plans : sequence of RunPlan
    pool : Pool
        An open pool.
    telemetry : bool
        Keep each run's folder.
    printer : callable, optional
        Where progress lines go.
    track : str
        The folder's track (a key of :data:`TRACKS`): its card settings join each law's.

    Returns
    -------
    int
        Runs flown now.
    """
    jobs: list[tuple[Law, RunPlan]] = [
        (law, plan) for law in laws for plan in plans
        if load_result(result_path(out_dir, law, plan.run_id)) is None
    ]
    specs = [
        Job(law.slug, plan.run_id, RunSpec(
            run_id=f"{law.slug}/{plan.run_id}",
            card_path=str((out_dir / "cards" / f"{plan.run_id}.yaml").resolve()),
            out_dir=str((out_dir / "runs" / law.slug / plan.run_id).resolve())
            if telemetry else None,
            seed=plan.draw.run_seed, overrides=(*law.overrides, *TRACKS[track]),
            plots=False))
        for law, plan in jobs
    ]
    progress = Progress(len(specs), pool.slots, printer or (lambda _line: None))
    if specs:
        compile_for_workers(pool)
    for done in map_unordered(pool, fly_job, specs):
        law, plan = jobs[done.index]
        record = make_record(plan, law, done, telemetry, track)
        path = result_path(out_dir, law, plan.run_id)
        make_out_dir(path.parent)
        write_json(path, record)
        progress.update(done.wall_time_s)
    return len(specs)


def collect(out_dir: Path, laws: Sequence[Law], plans: Sequence[RunPlan]
            ) -> list[dict[str, Any]]:
    """Every result stored in ``out_dir`` of ``laws`` and ``plans`` (host errors included)."""
    records = []
    for law in laws:
        for plan in plans:
            path = result_path(out_dir, law, plan.run_id)
            try:
                records.append(json.loads(path.read_text(encoding="utf-8")))
            except (OSError, ValueError):
                continue
    return records


def now_utc() -> str:
    """The time as ISO 8601 UTC, seconds."""
    return dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
