"""The benchmark's case set: a versioned folder of case cards and its manifest, as data.

A case card (``cases/v<N>/<ID>.yaml``) names a failure case: its flight conditions, tasks,
the card sections that make the fault (``fault``, dropped in the no-fault twin) and the ones
that set the surroundings (``environment``, kept in the twin), which magnitudes the seed
jitters, an optional severity sweep, and what the harness cannot express of it yet
(``limitations``). The manifest (``manifest.yaml``) holds the version, the published seed,
the flight conditions, the windows, the tasks and the criteria. :func:`compose_card` turns
one (case, condition, task, seed index, twin, severity) into an ordinary harness card, so a
benchmark run is flown, judged and reproduced exactly as ``harness run`` flies a card.

Every draw comes from the manifest's seed: the run seed and the onset jitter from
``default_rng([seed, condition, task, k])`` (the same for every case, so no-fault twins of
cases with the same surroundings are one flight), the magnitude factor from
``default_rng([seed, condition, task, k, case])``; every law flies the same perturbations.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import zlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from harness.cards.schema import PilotSettings
from harness.errors import UserError
from harness.yamlfile import YamlError, read_yaml

#: The shipped case sets, one folder per version.
CASES_DIR = Path(__file__).with_name("cases")
#: The version flown by default.
DEFAULT_VERSION = 1
#: The published freezes: version -> the hash (:func:`case_set_hash`) of its folder when it
#: was frozen. A frozen version's cases never change, so its results stay comparable; a
#: change to them is a new version's folder (docs/benchmark.md, "The case set").
FROZEN: dict[int, str] = {
    1: "2989e365d11548d497c4819fb9d16edd2c20320d2fb4f950aee9040f0aa81bfc",  # 2026-12-24
}
#: A task's shapes are dropped when they start later than this before the end of the run, s.
LAST_SHAPE_MARGIN_S = 6.0
#: The band of the tracking criteria: max(1 deg/s [S: the paper's bound], 15 % of the task's
#: peak rate command [H: the shipped cards]).
BAND_FLOOR_DPS = 1.0
BAND_FRACTION = 0.15
#: Default command gradients at full stick, deg/s (docs/cards.md).
GRADIENTS_DPS = {"lateral": 100.0, "longitudinal": 20.0, "pedals": 10.0}


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Severity(_Strict):
    """A severity sweep: the values of one card path (or several set alike)."""

    path: str | list[str]
    values: list[float]
    label: str
    unit: str = ""
    milder: Literal["lower", "higher", "smaller_magnitude"] = "smaller_magnitude"


class CaseCard(_Strict):
    """One failure case of the benchmark."""

    id: str
    title: str
    motivation: str
    conditions: list[str] = Field(min_length=1)
    tasks: list[str] = Field(min_length=1)
    fault: dict[str, Any]
    environment: dict[str, Any] = Field(default_factory=dict)
    magnitudes: list[str] = Field(default_factory=list)
    release_s: float | None = None
    criteria: list[str] | None = None
    severity: Severity | None = None
    limitations: list[str] = Field(default_factory=list)


class Condition(_Strict):
    """A flight condition: altitude and Mach number."""

    alt_ft: float
    mach: float
    note: str = ""


class Task(_Strict):
    """A piloted task: its stick shapes (open loop), or its compensatory pilot (a card's
    ``pilot`` section whose ``attitude_deg`` shapes may repeat ``every_s``) and the pilot-gain
    scales it is flown at (the gain probe); neither: not flown in this version."""

    title: str
    stick: dict[str, list[dict[str, Any]]] | None = None
    pilot: dict[str, Any] | None = None
    gain_scales: list[float] | None = Field(default=None, min_length=1)
    flown: str | None = None

    @property
    def is_flown(self) -> bool:
        """Whether the version flies the task (it has stick shapes or a pilot)."""
        return self.stick is not None or self.pilot is not None


class CriterionGroup(_Strict):
    """A criterion K of the design: the harness criteria that evaluate it, its source."""

    title: str
    source: str
    evaluate: list[dict[str, Any]] = Field(default_factory=list)
    switch_to: str | None = None
    full_only: bool = False
    seeds: int | None = Field(default=None, ge=1)
    flown: str | None = None
    note: str | None = None
    from_: str | None = Field(default=None, alias="from")


class Quick(_Strict):
    """What ``--quick`` flies: seeds per case, tasks per case, seeds per severity level."""

    seeds: int = Field(ge=1)
    tasks_per_case: int = Field(ge=1)
    severity_seeds: int = Field(ge=1)


class Manifest(_Strict):
    """The case set's frozen settings (``manifest.yaml``)."""

    version: int
    seed: int = Field(ge=0, le=2**32 - 1)
    seeds: int = Field(ge=1)
    duration_s: float = Field(gt=0)
    onset_s: float = Field(ge=0)
    onset_jitter_s: float = Field(ge=0)
    magnitude_jitter: float = Field(ge=0, lt=1)
    pass_rate: float = Field(gt=0, lt=1)
    quick: Quick
    severity_seeds: int = Field(ge=1)
    conditions: dict[str, Condition]
    windows: dict[str, tuple[float | None, float | None]]
    tasks: dict[str, Task]
    criteria: dict[str, CriterionGroup]
    default_criteria: list[str]


@dataclass(frozen=True)
class CaseSet:
    """A loaded case set: manifest, cases in file order, and the hash of its files."""

    folder: Path
    manifest: Manifest
    cases: tuple[CaseCard, ...]
    sha256: str

    @property
    def version(self) -> int:
        """The case set's version."""
        return self.manifest.version

    @property
    def frozen(self) -> bool:
        """Whether these are the contents of a published freeze (:data:`FROZEN`)."""
        return FROZEN.get(self.version) == self.sha256

    def case(self, case_id: str) -> CaseCard:
        """The case named ``case_id``."""
        return next(c for c in self.cases if c.id == case_id)


def _read(path: Path, model: type[BaseModel]) -> Any:
    try:
        return model.model_validate(read_yaml(path))
    except YamlError as exc:
        raise UserError(f"{path}: {exc}") from None
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise UserError(f"{path}: {where}: {first['msg']}") from None


def case_set_hash(folder: Path) -> str:
    """SHA-256 over the case set's YAML files, names and contents, in name order.

    Parameters
    ----------
    folder : Path
        The version's folder.

    Returns
    -------
    str
        Hex digest.
    """
    digest = hashlib.sha256()
    for path in sorted(folder.glob("*.yaml")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def load_case_set(version: int = DEFAULT_VERSION, folder: Path | None = None) -> CaseSet:
    """Read and check a case set.

    Parameters
    ----------
    version : int
        A shipped version (``cases/v<version>``).
    folder : Path, optional
        Another folder instead of the shipped one (tests).

    Returns
    -------
    CaseSet

    Raises
    ------
    UserError
        A file that does not parse or validate (a task's pilot as the card schema reads it),
        a case naming an unknown condition, task or criterion, or a shipped version whose
        files differ from its published freeze.
    """
    shipped = folder is None
    folder = folder or CASES_DIR / f"v{version}"
    manifest = _read(folder / "manifest.yaml", Manifest)
    for name, task in manifest.tasks.items():
        if task.pilot is not None:
            try:
                task_pilot_settings(task)
            except ValidationError as exc:
                first = exc.errors()[0]
                where = ".".join(str(p) for p in first["loc"])
                raise UserError(f"{folder / 'manifest.yaml'}: tasks.{name}.pilot.{where}: "
                                f"{first['msg']}") from None
    cases = tuple(_read(p, CaseCard) for p in sorted(folder.glob("*.yaml"))
                  if p.name != "manifest.yaml")
    for case in cases:
        unknown = ([c for c in case.conditions if c not in manifest.conditions]
                   + [t for t in case.tasks if t not in manifest.tasks]
                   + [k for k in (case.criteria or []) if k not in manifest.criteria])
        if unknown:
            raise UserError(f"{folder / (case.id + '.yaml')}: unknown names {unknown}")
    cases_set = CaseSet(folder, manifest, cases, case_set_hash(folder))
    if shipped and version in FROZEN and not cases_set.frozen:
        raise UserError(f"{folder}: the files of case set v{version} differ from its published "
                        f"freeze (hash {cases_set.sha256[:12]}, frozen {FROZEN[version][:12]}); "
                        f"a change to a frozen version's cases is a new version "
                        f"(cases/v{max(FROZEN) + 1})")
    return cases_set


def flown_tasks(cases: CaseSet, case: CaseCard, quick: bool) -> list[str]:
    """The tasks a case is flown with: those the manifest can fly, the first ones in quick.

    Parameters
    ----------
    cases : CaseSet
    case : CaseCard
    quick : bool

    Returns
    -------
    list of str
    """
    tasks = [t for t in case.tasks if cases.manifest.tasks[t].is_flown]
    return tasks[: cases.manifest.quick.tasks_per_case] if quick else tasks


def case_criteria(cases: CaseSet, case: CaseCard) -> list[str]:
    """The criterion groups (K ids) ``case`` is scored on in ``cases``."""
    return list(case.criteria or cases.manifest.default_criteria)


@dataclass(frozen=True)
class Draw:
    """What the published seed gives one run: its seed, onset and magnitude factor."""

    run_seed: int
    onset_s: float
    magnitude_factor: float


def _stable(text: str) -> int:
    return zlib.crc32(text.encode())


def draw(manifest: Manifest, condition: str, task: str, k: int, case_id: str) -> Draw:
    """The run seed, onset and magnitude factor of seed index ``k``.

    Parameters
    ----------
    manifest : Manifest
    condition, task : str
    k : int
        Seed index.
    case_id : str
        The case (only the magnitude factor depends on it).

    Returns
    -------
    Draw
    """
    base = [manifest.seed, _stable(condition), _stable(task), k]
    rng = np.random.default_rng(base)
    run_seed = int(rng.integers(0, 2**32 - 1))
    onset = manifest.onset_s + float(rng.uniform(-1.0, 1.0)) * manifest.onset_jitter_s
    factor = 1.0 + float(np.random.default_rng([*base, _stable(case_id)]).uniform(-1.0, 1.0)
                         ) * manifest.magnitude_jitter
    return Draw(run_seed, round(onset, 3), factor)


def task_band_dps(task: Task) -> float:
    """The tracking band of a task: max(1 deg/s, 15 % of its peak rate command), deg/s.

    A pilot task's rate commands are the pilot's, known only in flight; its peak is taken as
    the stick a step of the whole attitude command would give at the task's (unscaled)
    pilot gain: gain x twice the sum of the shapes' amplitudes x the axis' gradient.

    Parameters
    ----------
    task : Task

    Returns
    -------
    float
    """
    peak = max((abs(float(s["amplitude"])) * GRADIENTS_DPS[channel]
                for channel, shapes in (task.stick or {}).items() for s in shapes), default=0.0)
    if task.pilot is not None:
        pilot = task_pilot_settings(task)
        swing_deg = 2.0 * sum(abs(float(s.amplitude)) for s in pilot.attitude_deg)
        peak = max(peak, pilot.gain_per_deg * swing_deg * GRADIENTS_DPS[pilot.channel])
    return max(BAND_FLOOR_DPS, BAND_FRACTION * peak)


def task_pilot_settings(task: Task) -> PilotSettings:
    """A pilot task's pilot as the card schema reads it (shapes without ``every_s``).

    Parameters
    ----------
    task : Task
        A task with a ``pilot``.

    Returns
    -------
    PilotSettings

    Raises
    ------
    pydantic.ValidationError
        A pilot the card schema refuses.
    """
    pilot = dict(task.pilot or {})
    pilot["attitude_deg"] = [{k: v for k, v in shape.items() if k != "every_s"}
                             for shape in pilot.get("attitude_deg", [])]
    return PilotSettings.model_validate(pilot)


def _repeat_shapes(shapes: list[dict[str, Any]], start_s: float, duration_s: float
                   ) -> list[dict[str, Any]]:
    """Shapes made times of the run from ``start_s``, each repeated ``every_s`` while it
    starts at least :data:`LAST_SHAPE_MARGIN_S` before the end."""
    out = []
    for shape in shapes:
        shape = dict(shape)
        every = shape.pop("every_s", None)
        t = start_s + float(shape["start_s"])
        while t <= duration_s - LAST_SHAPE_MARGIN_S:
            out.append({**shape, "start_s": round(t, 3)})
            if every is None:
                break
            t += float(every)
    return out


def _task_stick(task: Task, start_s: float, duration_s: float) -> dict[str, list[dict]]:
    return {channel: _repeat_shapes(shapes, start_s, duration_s)
            for channel, shapes in (task.stick or {}).items()}


def _task_pilot(task: Task, start_s: float, duration_s: float, gain_scale: float | None
                ) -> dict[str, Any] | None:
    """The card's ``pilot`` section of a task: its attitude shapes from ``start_s``, its gain
    times ``gain_scale`` (None: the task's own gain)."""
    if task.pilot is None:
        return None
    pilot = copy.deepcopy(task.pilot)
    pilot["attitude_deg"] = _repeat_shapes(pilot.get("attitude_deg", []), start_s, duration_s)
    if gain_scale is not None:
        pilot["gain_per_deg"] = round(float(pilot["gain_per_deg"]) * gain_scale, 9)
    return pilot


def _get(tree: Any, path: str) -> Any:
    for part in path.split("."):
        tree = tree[int(part)] if isinstance(tree, list) else tree[part]
    return tree


def _set(tree: Any, path: str, value: Any) -> None:
    *head, last = path.split(".")
    for part in head:
        tree = tree[int(part)] if isinstance(tree, list) else tree.setdefault(part, {})
    if isinstance(tree, list):
        tree[int(last)] = value
    else:
        tree[last] = value


def _shift_times(section: list[dict[str, Any]], onset_s: float, duration_s: float
                 ) -> list[dict[str, Any]]:
    """Times from the onset made times of the run; an item that would start after the run
    is left out, an end after it is dropped (the item lasts to the end)."""
    out = []
    for item in section:
        item = dict(item)
        for key in ("start_s", "end_s"):
            if item.get(key) is not None:
                item[key] = round(onset_s + float(item[key]), 3)
        if item["start_s"] >= duration_s:
            continue
        if item.get("end_s") is not None and item["end_s"] >= duration_s:
            del item["end_s"]
        out.append(item)
    return out


def _merge(into: dict[str, Any], extra: Mapping[str, Any]) -> None:
    for key, value in extra.items():
        if isinstance(value, Mapping) and isinstance(into.get(key), dict):
            _merge(into[key], value)
        elif isinstance(value, list) and isinstance(into.get(key), list):
            into[key] = into[key] + list(value)
        else:
            into[key] = copy.deepcopy(value)


def _clip_magnitude(path: str, value: float) -> float:
    return min(1.0, max(0.0, value)) if path.endswith("effectiveness") else value


def _window(manifest: Manifest, name: str, onset_s: float, release_s: float | None,
            duration_s: float) -> dict[str, Any] | None:
    """A named window as card numbers (None: it lies outside the run)."""
    if name == "after_release":
        if release_s is None:
            return None
        start, end = onset_s + release_s + 5.0, duration_s
    else:
        lo, hi = manifest.windows[name]
        start = 0.0 if lo is None else onset_s + lo
        end = duration_s if hi is None else min(duration_s, onset_s + hi)
    if start >= end:
        return None
    return {"start_s": round(start, 3), "end_s": round(end, 3)}


@dataclass(frozen=True)
class RunPlan:
    """One benchmark run, before a law is chosen: its identity and its card."""

    run_id: str
    case: str
    condition: str
    task: str
    seed_index: int
    twin: bool
    severity: float | None
    draw: Draw
    card: dict[str, Any]
    skipped_criteria: tuple[str, ...]
    gain_scale: float | None = None


def compose_card(cases: CaseSet, case: CaseCard, condition: str, task: str, k: int, *,
                 twin: bool = False, severity: float | None = None, quick: bool = False,
                 gain_scale: float | None = None) -> RunPlan:
    """The harness card of one benchmark run.

    Parameters
    ----------
    cases : CaseSet
    case : CaseCard
    condition, task : str
        A flight condition and task of the case.
    k : int
        Seed index.
    twin : bool
        The no-fault twin: the case's ``fault`` sections are left out.
    severity : float, optional
        A severity level of the case's sweep (replaces the magnitude at its path, unjittered).
    quick : bool
        Leave out criteria groups marked ``full_only``.
    gain_scale : float, optional
        The pilot-gain scale of a gain-probe task (one of its ``gain_scales``).

    Returns
    -------
    RunPlan
    """
    m = cases.manifest
    d = draw(m, condition, task, k, case.id)
    fc = m.conditions[condition]
    t = m.tasks[task]
    band = task_band_dps(t)
    fault = copy.deepcopy(case.fault)
    if not twin:
        for path in case.magnitudes:
            _set(fault, path, _clip_magnitude(path, float(_get(fault, path)) * d.magnitude_factor))
        if severity is not None and case.severity is not None:
            paths = case.severity.path
            for path in [paths] if isinstance(paths, str) else paths:
                _set(fault, path, float(severity))
    card: dict[str, Any] = {
        "initial": {"alt_ft": fc.alt_ft, "mach": fc.mach, "heading_deg": 0},
        "duration_s": m.duration_s,
        "seed": d.run_seed,
        "stick": _task_stick(t, d.onset_s + m.windows["W_tr"][1], m.duration_s),
    }
    pilot = _task_pilot(t, d.onset_s + m.windows["W_tr"][1], m.duration_s, gain_scale)
    if pilot is not None:
        card["pilot"] = pilot
    _merge(card, copy.deepcopy(case.environment))
    if not twin:
        for key in ("faults", "gyro_faults", "plant_faults", "disturbances"):
            if key in fault:
                fault[key] = _shift_times(fault[key], d.onset_s, m.duration_s)
        _merge(card, fault)
    criteria: list[dict[str, Any]] = []
    skipped: list[str] = []
    for group_id in case_criteria(cases, case):
        group = m.criteria[group_id]
        if (quick and group.full_only) or (group.seeds is not None and k >= group.seeds):
            skipped.append(group_id)
            continue
        for template in group.evaluate:
            crit = dict(template)
            window = _window(m, crit.pop("window"), d.onset_s, case.release_s, m.duration_s)
            if window is None:
                skipped.append(crit["name"])
                continue
            if "transient" in crit["kind"]:
                # the transient kinds are windowed at an event; the seeded onset, in seconds
                window = {"at": window["start_s"],
                          "length_s": round(window["end_s"] - window["start_s"], 3)}
            for key, value in crit.items():
                if value == "band":
                    crit[key] = round(band, 6)
            criteria.append({**crit, "window": window})
    card["criteria"] = criteria
    parts = [case.id, condition, task, f"s{k:02d}"]
    if severity is not None:
        parts.append(f"sev{_severity_label(severity)}")
    if twin:
        env = hashlib.sha256(json.dumps(case.environment, sort_keys=True).encode()).hexdigest()
        parts = ["twin", condition, task, f"s{k:02d}", env[:8]]
    if gain_scale is not None:
        parts.append(_gain_label(gain_scale))
    run_id = ".".join(parts)
    card["name"] = run_id.replace(".", "_").replace("+", "p").replace("-", "m")
    gain = "" if gain_scale is None else f", pilot gain x{gain_scale:g}"
    card["purpose"] = (f"benchmark v{m.version} {'no-fault twin of ' if twin else ''}"
                       f"{case.id}: {case.title}; {condition}, {task}, seed index {k}{gain}")
    return RunPlan(run_id, case.id, condition, task, k, twin, severity, d, card,
                   tuple(skipped), gain_scale)


def _severity_label(value: float) -> str:
    return f"{value:g}".replace("-", "m").replace(".", "p")


def _gain_label(scale: float) -> str:
    return "g" + f"{scale:g}".replace(".", "p")


def plan_runs(cases: CaseSet, *, quick: bool) -> Iterator[RunPlan]:
    """Every run of the benchmark (per law), twins once per distinct card.

    Parameters
    ----------
    cases : CaseSet
    quick : bool
        The quick subset: every case once (its first task, ``quick.seeds`` seeds).

    Yields
    ------
    RunPlan
        Case runs (a gain-probe task's at each of its gain scales), then severity levels,
        each case run followed by its twin when the twin is new.
    """
    m = cases.manifest
    seeds = m.quick.seeds if quick else m.seeds
    sev_seeds = m.quick.severity_seeds if quick else m.severity_seeds
    twins: set[str] = set()
    for case in cases.cases:
        for condition in case.conditions:
            for task in flown_tasks(cases, case, quick):
                for k in range(seeds):
                    for scale in m.tasks[task].gain_scales or [None]:
                        yield compose_card(cases, case, condition, task, k, quick=quick,
                                           gain_scale=scale)
                        twin = compose_card(cases, case, condition, task, k, twin=True,
                                            quick=quick, gain_scale=scale)
                        if twin.run_id not in twins:
                            twins.add(twin.run_id)
                            yield twin
        if case.severity is not None:
            condition, task = case.conditions[0], flown_tasks(cases, case, quick)[0]
            for level in case.severity.values:
                for k in range(sev_seeds):
                    yield compose_card(cases, case, condition, task, k, severity=level,
                                       quick=quick)


def twin_id(plan: RunPlan, cases: CaseSet) -> str:
    """The run id of the no-fault twin of ``plan`` (a case run of ``cases``)."""
    env = hashlib.sha256(json.dumps(cases.case(plan.case).environment,
                                    sort_keys=True).encode()).hexdigest()
    parts = ["twin", plan.condition, plan.task, f"s{plan.seed_index:02d}", env[:8]]
    if plan.gain_scale is not None:
        parts.append(_gain_label(plan.gain_scale))
    return ".".join(parts)


def is_finite_number(value: Any) -> bool:
    """True when ``value`` is an int or float that is finite."""
    return isinstance(value, (int, float)) and math.isfinite(value)
