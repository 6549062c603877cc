"""Regression suites: which cards to fly, how, what to expect, and which claims to check.

A suite is a folder of cards (each flown once, expected to pass) or a suite file::

    name: paper
    description: Section VI of the paper on our model.
    defaults:                 # optional; apply to every entry that does not say otherwise
      seed: 0
      expect: PASS
    tolerances:               # optional; baseline tolerances (see harness.batch.baseline)
      "max_error_dps.*": {abs: 0.05, rel: 0.05}
    runs:
      - card: paper_stab_lock            # a shipped card's name, or a path relative to this file
        id: stab_lock                    # optional (default: the card file's stem)
        controllers: [di, di+rbf, di+sorbfn]   # optional: one run per controller, ids ID/NAME
                                         # (a paper-law mode, or a law: indi, module:factory)
        expect: {di: FAIL}               # PASS | FAIL | ABORTED | UNCHECKED | ANY, or per mode
        why: {di: DI alone departs}      # optional: one line, the reason for the expectation
                                         # (or one per mode); shown to the reader, not judged
        overrides: {"faults.0.angle_deg": -10}  # optional card overrides (dotted paths)
        controller_overrides:            # optional, per mode, applied after overrides
          di+rbf: {"criteria.3.limit": 36}
        seed: 0
        group: stab_lock                 # optional: runs of one group are overlaid in figures
                                         # (default: the entry; entries of one card that set
                                         # only controller.mode differently share a group)
      - card: paper_stab_lock            # a robustness entry: variants, each over many seeds
        id: stab_lock
        controllers: [di+rbf, di+sorbfn]
        seeds: 20                        # a count (seeds `seed`, `seed`+1, ...) or a list
        variants:                        # optional: name -> card overrides ({} = as it is)
          noise_0.02: {sensors.gyro_noise_dps.p: 0.02, sensors.gyro_noise_dps.q: 0.02,
                       sensors.gyro_noise_dps.r: 0.02}
          noise_0.02_200hz: {sensors.gyro_noise_dps.p: 0.02, sensors.gyro_noise_dps.q: 0.02,
                             sensors.gyro_noise_dps.r: 0.02, controller_rate_hz: 200,
                             sim_rate_hz: 400}
        expect_pass_rate:                # optional: minimum pass rate per seeded group
          di+rbf: 0.95                   # a number: on the paper's measure
          di+sorbfn: {paper: 0.9, flight_test: 0.5}
          di+sorbfn/noise_0.02_200hz: {paper: 0.85}  # the most specific key stating a
                                                     # measure wins
    findings: |                # optional free text, shown above the claims in the report
      What this suite shows and how to read it (blank lines separate paragraphs).
    related:                   # optional: suites whose results belong with this one's; the
      - suite: robustness      # report links to DIR/../robustness/report.html when it is
        text: The same groups at 200 Hz.   # there, else gives the command that writes it
    claims:
      - text: The SORBFN recovers from the stabilator failure with fewer than 15 nodes.
        source: paper, Sec. VI.A
        checks:
          - "stab_lock/di+sorbfn: nodes_max < 15"
          - "stab_lock/di+sorbfn: err_roll_dps < stab_lock/di+rbf: err_roll_dps"
        note: free text shown under the numbers (analysis, why a claim does not hold)
        expect: holds                  # optional: holds (default) or "does not hold" for a
                                       # documented non-reproduction (a note is required)

An entry flies one run per controller (``ID/CONTROLLER``) and, with ``variants``, one per
controller and variant (``ID/CONTROLLER/VARIANT``, the variant's overrides applied after the
entry's and before the controller's; the card is flown as it is only if a variant says
``{}``). With ``seeds`` each of those is a *seeded group* (id ``ID/CONTROLLER/VARIANT``)
flying one run per seed (``ID/CONTROLLER/VARIANT/s07``): the group is judged by its pass rate
(see :mod:`harness.batch.robustness`), against ``expect_pass_rate``, not run by run, so a seeded
entry takes no ``expect``. Keys of ``expect_pass_rate`` are ``*`` (every group of the entry),
a controller, ``CONTROLLER/VARIANT`` or ``*/VARIANT``; a value is a minimum rate within 0..1
on the paper's measure, or ``{paper: X, flight_test: Y, verdict: Z}`` (each optional; verdict:
the card's own PASS); per measure the most specific key stating it applies. A group without
an expectation is reported, not gated.
The seeds change every random process of a run (gyro noise, band-limited disturbances): a
variant with none of them flies the same run for every seed, so fly it as a single run.

A check is ``LEFT OP RIGHT`` with OP one of ``< <= > >= == !=``; each side is a number, a
word (compared with ``==``/``!=`` only, e.g. ``stab_lock/di: verdict == FAIL``), or a run's
metric ``RUN: METRIC``, optionally scaled: ``0.5 * RUN: METRIC``. Metrics are the run's
flattened ``metrics.json`` names (``max_error_dps.<criterion>.<axis>``,
``node_count.<axis>.max``, ``criteria.<name>.value``, ``time_saturated_s``, ...) and these
summaries (:func:`harness.report.run_row_values`): ``err_<axis>_dps`` (largest error of the
axis over the criteria windows, flight-test measure: true rates against the desired
response), ``paper_err_<axis>_dps`` (the same, the paper's measure: sensed rates against the
law's hedged reference), ``err_max_dps`` and ``paper_err_max_dps`` (over all axes),
``nodes_<axis>_max``, ``nodes_<axis>_final``, ``nodes_max``, ``rate_limited_max_s`` (the
surface longest at its rate limit), and ``verdict``. A claim HOLDS when every check holds,
DOES NOT HOLD when one fails, and CANNOT BE EVALUATED when a number is missing (a run that
errored, a metric it lacks). Two numbers within 0.05 or 5 % of each other decide a check only
*marginally*; a claim that fails only on marginal checks (or, expected not to hold, has one)
is MARGINAL. A claim ends as expected when its status is its ``expect``, or MARGINAL.
"""

from __future__ import annotations

import difflib
import operator
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from adaptive.config import MODES
from harness.batch.baseline import Tolerance
from harness.cards.loader import shipped_card
from harness.cards.schema import law_label
from harness.core.laws import SHIPPED_LAWS
from harness.errors import VERDICTS, CardError, SuiteError
from harness.options import MAX_SEED
from harness.verdict.metrics import run_metric
from harness.yamlfile import YamlError, read_yaml

#: The card fields that select the controller: the paper law's mode, or another law.
CONTROLLER_MODE_PATH = "controller.mode"
CONTROLLER_LAW_PATH = "controller.law"
CONTROLLER_MODES: tuple[str, ...] = MODES
EXPECTATIONS: tuple[str, ...] = (*VERDICTS, "ANY")
#: What a claim can be expected to do.
CLAIM_EXPECTATIONS: tuple[str, ...] = ("holds", "does not hold")
#: What a seeded group's pass rates are taken on (see :mod:`harness.batch.robustness`): the paper's
#: measure, the flight-test measure, and the card's own verdict.
PASS_RATE_MEASURES: tuple[str, ...] = ("paper", "flight_test", "verdict")


def controller_overrides(controller: str) -> dict[str, str]:
    """The card overrides that fly a suite entry's controller.

    Parameters
    ----------
    controller : str
        A mode of the paper law (``di``, ``di+rbf``, ``di+sorbfn``) or a law
        (``indi``, ``module:factory``, ``file.py:factory``).

    Returns
    -------
    dict of str to str
        ``{"controller.mode": mode}`` or ``{"controller.law": law}``.
    """
    if controller in MODES:
        return {CONTROLLER_MODE_PATH: controller}
    return {CONTROLLER_LAW_PATH: controller}



# --- the file format ---------------------------------------------------------------------
class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _upper(value: Any) -> Any:
    if isinstance(value, str):
        value = value.upper()
        if value not in EXPECTATIONS:
            raise ValueError(f"expect: {value!r} is not one of {', '.join(EXPECTATIONS)}")
    return value


class _ToleranceSpec(_Strict):
    abs: float = Field(0.0, ge=0.0, allow_inf_nan=False)
    rel: float = Field(0.0, ge=0.0, allow_inf_nan=False)


class _Defaults(_Strict):
    seed: int = Field(0, ge=0, le=MAX_SEED)
    expect: str = "PASS"
    overrides: dict[str, Any] = Field(default_factory=dict)

    @field_validator("expect", mode="before")
    @classmethod
    def _expect(cls, value: Any) -> Any:
        return _upper(value)


class _Entry(_Strict):
    card: str
    id: str | None = None
    controllers: list[str] | None = None
    overrides: dict[str, Any] = Field(default_factory=dict)
    controller_overrides: dict[str, dict[str, Any]] = Field(default_factory=dict)
    seed: int | None = Field(None, ge=0, le=MAX_SEED)
    seeds: int | list[int] | None = None
    variants: dict[str, dict[str, Any]] | None = None
    expect: str | dict[str, str] | None = None
    why: str | dict[str, str] | None = None
    expect_pass_rate: dict[str, dict[str, float]] | None = None
    group: str | None = None

    @field_validator("expect", mode="before")
    @classmethod
    def _expect(cls, value: Any) -> Any:
        if isinstance(value, dict):
            return {str(k): _upper(v) for k, v in value.items()}
        return _upper(value)

    @field_validator("seeds", mode="before")
    @classmethod
    def _seeds(cls, value: Any) -> Any:
        if value is None:
            return value
        if isinstance(value, bool) or not isinstance(value, int | list):
            raise ValueError(f"{value!r}: give a count of seeds (>= 2) or a list of seeds")
        if isinstance(value, int):
            if value < 2:
                raise ValueError(f"{value}: a seeded entry flies at least 2 seeds (one run: "
                                 "give 'seed')")
            return value
        if any(isinstance(s, bool) or not isinstance(s, int) or not 0 <= s <= MAX_SEED
               for s in value):
            raise ValueError(f"{value!r}: seeds are whole numbers from 0 to {MAX_SEED}")
        if len(set(value)) != len(value) or len(value) < 2:
            raise ValueError(f"{value!r}: give at least 2 distinct seeds")
        return value

    @field_validator("variants", mode="before")
    @classmethod
    def _variants(cls, value: Any) -> Any:
        if value is None:
            return value
        if not isinstance(value, Mapping) or not value:
            raise ValueError("a mapping of variant names to card overrides, e.g. "
                             "{noisy: {sensors.gyro_noise_dps.p: 0.02}}")
        for name, overrides in value.items():
            if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.+\-]+", name):
                raise ValueError(f"variant {name!r}: use letters, digits and _ . + - only")
            if overrides is None:
                continue
            if not isinstance(overrides, Mapping):
                raise ValueError(f"variant {name!r}: a mapping of card overrides "
                                 "(dotted paths), or {} for the card as it is")
            if {CONTROLLER_MODE_PATH, CONTROLLER_LAW_PATH} & set(overrides):
                raise ValueError(f"variant {name!r}: the controller is chosen by "
                                 "'controllers', not by a variant")
        return {name: dict(overrides or {}) for name, overrides in value.items()}

    @field_validator("expect_pass_rate", mode="before")
    @classmethod
    def _expect_pass_rate(cls, value: Any) -> Any:
        if value is None:
            return value
        if not isinstance(value, Mapping) or not value:
            raise ValueError("a mapping of CONTROLLER, CONTROLLER/VARIANT or '*' to a minimum "
                             "pass rate (paper's measure) or {paper: X, flight_test: Y, "
                             "verdict: Z}")
        return {str(key): _rate_spec(key, spec) for key, spec in value.items()}

    @field_validator("controllers")
    @classmethod
    def _controllers(cls, value: list[str] | None) -> list[str] | None:
        for name in value or ():
            if name not in MODES and name not in SHIPPED_LAWS and ":" not in name:
                raise ValueError(f"{name!r} is neither a mode ({', '.join(MODES)}) nor a law "
                                 f"(shipped: {', '.join(SHIPPED_LAWS)}; or module:factory)")
        return value

    @field_validator("id", "group")
    @classmethod
    def _plain(cls, value: str | None) -> str | None:
        if value is not None and not re.fullmatch(r"[A-Za-z0-9_.+\-/]+", value):
            raise ValueError(f"{value!r}: use letters, digits and _ . + - / only")
        return value


def _rate(key: Any, measure: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not 0 <= value <= 1:
        raise ValueError(f"{key}: {measure}: {value!r} is not a pass rate within 0..1")
    return float(value)


def _rate_spec(key: Any, spec: Any) -> dict[str, float]:
    """A minimum pass rate per measure: a number (the paper's measure) or a mapping."""
    if not isinstance(spec, Mapping):
        return {"paper": _rate(key, "paper", spec)}
    unknown = set(spec) - set(PASS_RATE_MEASURES)
    if unknown or not spec:
        raise ValueError(f"{key}: {sorted(map(str, unknown)) or '{}'}: the measures are "
                         f"{', '.join(PASS_RATE_MEASURES)}")
    return {str(m): _rate(key, str(m), v) for m, v in spec.items()}


class _Claim(_Strict):
    text: str
    checks: list[str] = Field(min_length=1)
    source: str = ""
    note: str = ""
    expect: Literal["holds", "does not hold"] = "holds"

    @field_validator("note")
    @classmethod
    def _note(cls, value: str) -> str:
        return value.strip()


class _Related(_Strict):
    suite: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    text: str = ""


class _SuiteFile(_Strict):
    name: str
    description: str = ""
    findings: str = ""
    related: list[_Related] = Field(default_factory=list)
    defaults: _Defaults = Field(default_factory=_Defaults)
    tolerances: dict[str, _ToleranceSpec] = Field(default_factory=dict)
    runs: list[_Entry] = Field(min_length=1)
    claims: list[_Claim] = Field(default_factory=list)


# --- the resolved suite ------------------------------------------------------------------
@dataclass(frozen=True)
class SuiteRun:
    """One run of a suite, resolved: an absolute card path and its overrides."""

    run_id: str
    card_path: Path
    overrides: tuple[tuple[str, Any], ...]
    seed: int
    expect: str
    group: str
    controller: str | None
    variant: str | None = None
    #: Id of the seeded group the run belongs to (:class:`SeededGroup`), None for a single run.
    seeded_group: str | None = None


@dataclass(frozen=True)
class SeededGroup:
    """The runs of one entry, controller and variant over many seeds, judged by pass rate.

    Attributes
    ----------
    group_id : str
        ``ENTRY/CONTROLLER/VARIANT`` (parts the entry does not have left out).
    scenario : str
        The entry's id (the report has one table per scenario).
    card_path : Path
        The card flown.
    controller : str or None
        The controller (None: the card's own).
    variant : str or None
        The variant's name.
    overrides : tuple of (str, value)
        The card overrides every run of the group flies with.
    seeds : tuple of int
        The seeds, in run order.
    run_ids : tuple of str
        The runs' ids, one per seed.
    expect_pass_rate : tuple of (str, float)
        Minimum pass rate per measure (``paper``, ``flight_test``); empty: none stated.
    variant_overrides : tuple of (str, value)
        The overrides the variant adds (part of ``overrides``).
    """

    group_id: str
    scenario: str
    card_path: Path
    controller: str | None
    variant: str | None
    overrides: tuple[tuple[str, Any], ...]
    seeds: tuple[int, ...]
    run_ids: tuple[str, ...]
    expect_pass_rate: tuple[tuple[str, float], ...] = ()
    variant_overrides: tuple[tuple[str, Any], ...] = ()


@dataclass(frozen=True)
class Check:
    """One parsed claim check: ``left op right``."""

    expr: str
    left: Operand
    op: str
    right: Operand


@dataclass(frozen=True)
class Operand:
    """A number, a word, or ``scale * run: metric``."""

    number: float | None = None
    word: str | None = None
    run_id: str | None = None
    metric: str | None = None
    scale: float = 1.0


@dataclass(frozen=True)
class Claim:
    """A claim of a suite file, with its parsed checks."""

    text: str
    checks: tuple[Check, ...]
    source: str = ""
    note: str = ""
    expect: str = "holds"


@dataclass(frozen=True)
class Suite:
    """A resolved suite: its runs, claims and baseline tolerances."""

    name: str
    source: str
    description: str
    runs: tuple[SuiteRun, ...]
    findings: str = ""
    claims: tuple[Claim, ...] = ()
    tolerances: tuple[tuple[str, Tolerance], ...] = field(default_factory=tuple)
    groups: tuple[SeededGroup, ...] = ()
    #: Suites whose results belong with this one's: ``(name, what they show)``; the report
    #: links to their latest results next to its own, or says how to produce them.
    related: tuple[tuple[str, str], ...] = ()


def shipped_suites_dir() -> Path:
    """Folder of the suites shipped with the package (``harness/suites``)."""
    return Path(str(resources.files("harness").joinpath("suites")))


def shipped_suites() -> dict[str, Path]:
    """Shipped suites by name (file stem)."""
    folder = shipped_suites_dir()
    return {p.stem: p for p in sorted(folder.glob("*.yaml"))} if folder.is_dir() else {}


def resolve_card(name: str, base_dir: Path, source: str) -> Path:
    """The card file an entry names: a path relative to the suite file, or a shipped card.

    Parameters
    ----------
    name : str
        The entry's ``card``: a path (``~`` expanded) relative to ``base_dir``, or the name
        of a shipped card (with or without ``.yaml``, no ``/``).
    base_dir : Path
        Folder of the suite file.
    source : str
        Where the entry is, for error messages (``suite.yaml: runs.3``).

    Returns
    -------
    Path
        The resolved card file.

    Raises
    ------
    SuiteError
        When there is neither such a file nor a shipped card of that name.
    """
    candidate = (base_dir / name).expanduser()
    if candidate.is_file():
        return candidate.resolve()

    try:
        return shipped_card(name, "no such file next to the suite").resolve()
    except CardError as exc:
        raise SuiteError(f"{source}: card {exc}") from None


_OPS: dict[str, Callable[[Any, Any], bool]] = {
    "<=": operator.le, ">=": operator.ge, "==": operator.eq, "!=": operator.ne,
    "<": operator.lt, ">": operator.gt,
}
_OP_RE = re.compile(r"\s(<=|>=|==|!=|<|>)\s")
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_OPERAND_RE = re.compile(
    rf"^(?:(?P<number>{_NUMBER})"
    rf"|(?:(?P<scale>{_NUMBER})\s*\*\s*)?(?P<run>[^\s:]+)\s*:\s*(?P<metric>[^\s]+)"
    r"|(?P<word>[A-Za-z_][A-Za-z0-9_+\-]*))$"
)


def parse_check(expr: str) -> Check:
    """Parse one claim check (see the module notes for the grammar).

    Parameters
    ----------
    expr : str
        ``LEFT OP RIGHT``; each side a number, a word (``==``/``!=`` only) or
        ``[SCALE *] RUN: METRIC``.

    Returns
    -------
    Check

    Raises
    ------
    ValueError
        When the expression does not follow the grammar (the message quotes it).
    """
    parts = _OP_RE.split(expr.strip())
    if len(parts) != 3:
        raise ValueError(f"check {expr!r}: expected 'LEFT OP RIGHT' with one of "
                         "< <= > >= == != between spaces")
    left, op, right = (p.strip() for p in parts)
    operands = []
    for side in (left, right):
        match = _OPERAND_RE.match(side)
        if match is None:
            raise ValueError(f"check {expr!r}: {side!r} is not a number, a word, or "
                             "'[SCALE *] RUN: METRIC'")
        if match["number"] is not None:
            operands.append(Operand(number=float(match["number"])))
        elif match["word"] is not None:
            if op not in ("==", "!="):
                raise ValueError(f"check {expr!r}: a word ({side!r}) compares with == or != only")
            operands.append(Operand(word=match["word"]))
        else:
            operands.append(Operand(run_id=match["run"], metric=match["metric"],
                                    scale=float(match["scale"]) if match["scale"] else 1.0))
    return Check(expr=expr.strip(), left=operands[0], op=op, right=operands[1])


def _problem(exc: ValidationError) -> str:
    first = exc.errors()[0]
    where = ".".join(str(p) for p in first["loc"]) or "(top level)"
    return f"field {where}: {str(first['msg']).removeprefix('Value error, ')}"


def _expect_for(entry: _Entry, mode: str | None, default: str) -> str:
    if isinstance(entry.expect, dict):
        unknown = set(entry.expect) - set(entry.controllers or ())
        if unknown:
            raise ValueError(f"expect names {sorted(unknown)}, not among this entry's "
                             "controllers")
        return entry.expect.get(mode or "", default)
    return entry.expect or default


def parse_suite(data: Any, source: str, base_dir: Path, laws: Sequence[str] = ()) -> Suite:
    """Validate suite-file data and resolve its cards and claims.

    Parameters
    ----------
    data : Any
        Parsed suite-file data (a mapping with ``name`` and ``runs``).
    source : str
        Name of the suite for error messages (its file).
    base_dir : Path
        Folder card paths are relative to.
    laws : sequence of str
        Laws (``controller.law`` values) flown as extra controllers of every entry
        (``harness regress --law``; see :func:`extra_law_runs`).

    Returns
    -------
    Suite
        One run per entry and controller, with overrides merged over the defaults.

    Raises
    ------
    SuiteError
        Naming ``source``, the field and the reason.
    """
    if not isinstance(data, Mapping):
        raise SuiteError(f"{source}: a suite file is a YAML mapping with 'name' and 'runs'")
    try:
        model = _SuiteFile.model_validate(data)
    except ValidationError as exc:
        raise SuiteError(f"{source}: {_problem(exc)}") from None
    runs: list[SuiteRun] = []
    groups: list[SeededGroup] = []
    for i, entry in enumerate(model.runs):
        where = f"{source}: runs.{i}"
        card_path = resolve_card(entry.card, base_dir, where)
        try:
            entry_runs, entry_groups = _entry_runs(entry, card_path, model.defaults, laws)
        except ValueError as exc:
            raise SuiteError(f"{where}: {exc}") from None
        runs += entry_runs
        groups += entry_groups
    _check_unique(runs, groups, source)
    ids = {r.run_id for r in runs}
    claims = []
    for i, claim in enumerate(model.claims):
        checks = []
        for j, text in enumerate(claim.checks):
            try:
                check = parse_check(text)
            except ValueError as exc:
                raise SuiteError(f"{source}: claims.{i}.checks.{j}: {exc}") from None
            for side in (check.left, check.right):
                if side.run_id is not None and side.run_id not in ids:
                    raise SuiteError(f"{source}: claims.{i}.checks.{j}: no run {side.run_id!r} "
                                     f"in this suite (runs: {', '.join(sorted(ids))})")
            checks.append(check)
        if claim.expect != "holds" and not claim.note:
            raise SuiteError(f"{source}: claims.{i}: a claim expected not to hold is a "
                             "documented non-reproduction: give its note (numbers, analysis)")
        claims.append(Claim(claim.text, tuple(checks), claim.source, claim.note, claim.expect))
    tolerances = tuple((p, Tolerance(abs=t.abs, rel=t.rel)) for p, t in model.tolerances.items())
    return Suite(model.name, source, model.description, tuple(runs), model.findings,
                 tuple(claims), tolerances, tuple(groups),
                 tuple((r.suite, r.text) for r in model.related))


def _entry_runs(entry: _Entry, card_path: Path, defaults: _Defaults, laws: Sequence[str] = ()
                ) -> tuple[list[SuiteRun], list[SeededGroup]]:
    """The runs of one entry: per controller (and extra law), per variant, one run or one per
    seed.

    Raises ValueError (the message names the field) for an inconsistent entry.
    """
    base_id = entry.id or card_path.stem
    overrides = {**defaults.overrides, **entry.overrides}
    if entry.controllers and {CONTROLLER_MODE_PATH, CONTROLLER_LAW_PATH} & set(overrides):
        raise ValueError(f"give controllers or an override of {CONTROLLER_MODE_PATH} or "
                         f"{CONTROLLER_LAW_PATH}, not both")
    unknown = set(entry.controller_overrides) - set(entry.controllers or ())
    if unknown:
        raise ValueError(f"controller_overrides: {sorted(unknown)} not among this entry's "
                         "controllers")
    seeds = _entry_seeds(entry, defaults.seed)
    if seeds is None and entry.expect_pass_rate is not None:
        raise ValueError("expect_pass_rate: a pass rate needs seeds (give 'seeds')")
    if seeds is not None and entry.expect is not None:
        raise ValueError("expect: a seeded entry is judged by its pass rate "
                         "(expect_pass_rate), not run by run")
    _check_rate_keys(entry)
    variants: dict[str | None, dict[str, Any]] = dict(entry.variants or {None: {}})
    group = entry.group or _default_group(entry, base_id, card_path, overrides)
    # one run per controller and variant, as flown without seeds; rates by (mode, variant)
    flown: list[tuple[SuiteRun, tuple[tuple[str, float], ...]]] = []
    for mode in entry.controllers or [None]:
        for variant, variant_overrides in variants.items():
            run_overrides = {**overrides, **variant_overrides}
            if mode is not None:
                run_overrides.update(controller_overrides(mode))
                run_overrides.update(entry.controller_overrides.get(mode, {}))
            flown.append((SuiteRun(
                run_id="/".join(p for p in (base_id, mode, variant) if p is not None),
                card_path=card_path, overrides=tuple(run_overrides.items()),
                seed=entry.seed if entry.seed is not None else defaults.seed,
                expect=_expect_for(entry, mode, defaults.expect) if seeds is None else "ANY",
                group=f"{group}/{variant}" if variant else group,
                controller=(mode or run_overrides.get(CONTROLLER_MODE_PATH)
                            or run_overrides.get(CONTROLLER_LAW_PATH)), variant=variant,
            ), _rates_for(entry, mode, variant)))
    # extra laws (--law): the entry's expectation, no expected pass rate
    expect = _expect_for(entry, None, defaults.expect) if seeds is None else "ANY"
    for variant in variants:
        same = [run for run, _ in flown if run.variant == variant]
        flown += [(replace(run, variant=variant), ())
                  for run in extra_law_runs(same, laws, base_id, expect, suffix=variant)]
    if seeds is None:
        return [run for run, _ in flown], []
    runs: list[SuiteRun] = []
    groups: list[SeededGroup] = []
    width = max(2, len(str(max(seeds))))
    for unit, rates in flown:
        run_ids = tuple(f"{unit.run_id}/s{seed:0{width}d}" for seed in seeds)
        runs += [replace(unit, run_id=run_id, seed=seed, group=unit.run_id,
                                     seeded_group=unit.run_id)
                 for run_id, seed in zip(run_ids, seeds, strict=True)]
        groups.append(SeededGroup(
            group_id=unit.run_id, scenario=base_id, card_path=card_path,
            controller=unit.controller, variant=unit.variant, overrides=unit.overrides,
            seeds=seeds, run_ids=run_ids, expect_pass_rate=rates,
            variant_overrides=tuple(variants[unit.variant].items()),
        ))
    return runs, groups


def _entry_seeds(entry: _Entry, default_seed: int) -> tuple[int, ...] | None:
    """The seeds of a seeded entry (None: one run): a list, or a count from ``seed``."""
    if entry.seeds is None:
        return None
    if isinstance(entry.seeds, list):
        if entry.seed is not None:
            raise ValueError("seed: with a list of seeds give no 'seed' (it is the first seed "
                             "of a count)")
        return tuple(entry.seeds)
    first = entry.seed if entry.seed is not None else default_seed
    if first + entry.seeds - 1 > MAX_SEED:
        raise ValueError(f"seeds: {entry.seeds} seeds from {first} go beyond {MAX_SEED}")
    return tuple(range(first, first + entry.seeds))


def _check_rate_keys(entry: _Entry) -> None:
    """Every key of ``expect_pass_rate`` names this entry's controllers and variants."""
    controllers = list(entry.controllers or ())
    variants = list(entry.variants or ())
    for key in entry.expect_pass_rate or {}:
        if key == "*" or key in controllers:
            continue
        head, _, variant = key.rpartition("/")
        if (head == "*" or head in controllers) and variant in variants:
            continue
        raise ValueError(
            f"expect_pass_rate: {key!r} is not '*', one of this entry's controllers "
            f"({', '.join(controllers) or 'none'}), or CONTROLLER/VARIANT or */VARIANT with "
            f"one of its variants ({', '.join(variants) or 'none'})")


def _rates_for(entry: _Entry, mode: str | None, variant: str | None
               ) -> tuple[tuple[str, float], ...]:
    """Minimum pass rates of one group: per measure, the most specific key that states it
    (``CONTROLLER/VARIANT``, then ``CONTROLLER``, then ``*/VARIANT``, then ``*``)."""
    spec = entry.expect_pass_rate or {}
    keys = ["*", f"*/{variant}" if variant else None, mode,
            f"{mode}/{variant}" if mode and variant else None]
    merged: dict[str, float] = {}
    for key in keys:
        if key is not None and key in spec:
            merged.update(spec[key])
    return tuple((m, merged[m]) for m in PASS_RATE_MEASURES if m in merged)


def extra_law_runs(flown: Sequence[SuiteRun], laws: Sequence[str], base_id: str,
                   expect: str, suffix: str | None = None) -> list[SuiteRun]:
    """Runs of one entry with each extra law it does not fly already.

    Each flies the entry's card with its overrides, except the controller's
    (``controller.mode``, ``controller.law``), and ``controller.law: LAW``; its id is
    ``ENTRY/LABEL`` (:func:`harness.cards.schema.law_label`), its group the entry's (so the
    report overlays it on the entry's runs), its expectation the entry's default.

    Parameters
    ----------
    flown : sequence of SuiteRun
        The entry's runs (one per controller it lists, or its one run).
    laws : sequence of str
        ``controller.law`` values to add.
    base_id : str
        The entry's id.
    expect : str
        The expectation of the added runs.
    suffix : str, optional
        Appended to the ids (``ENTRY/LABEL/SUFFIX``): the entry's variant.

    Returns
    -------
    list of SuiteRun
    """

    if not flown:
        return []
    first = flown[0]
    have = {law_label(r.controller) for r in flown if r.controller}
    base = {k: v for k, v in first.overrides
            if k not in (CONTROLLER_MODE_PATH, CONTROLLER_LAW_PATH)}
    runs = []
    for law in laws:
        label = law_label(law)
        if label in have:
            continue
        have.add(label)
        runs.append(SuiteRun(
            run_id=f"{base_id}/{label}" + (f"/{suffix}" if suffix else ""),
            card_path=first.card_path,
            overrides=tuple({**base, CONTROLLER_LAW_PATH: law}.items()), seed=first.seed,
            expect=expect, group=first.group, controller=label))
    return runs


def _default_group(entry: _Entry, base_id: str, card_path: Path,
                   overrides: Mapping[str, Any]) -> str:
    """Runs of one card that differ only in controller share a group (overlaid figures)."""
    if entry.controllers or CONTROLLER_MODE_PATH not in overrides:
        return base_id
    others = sorted((k, str(v)) for k, v in overrides.items() if k != CONTROLLER_MODE_PATH)
    return card_path.stem + ("" if not others else " " + ",".join(f"{k}={v}" for k, v in others))


def _check_unique(runs: Sequence[SuiteRun], groups: Sequence[SeededGroup], source: str
                  ) -> None:
    seen: set[str] = set()
    for name in [r.run_id for r in runs] + [g.group_id for g in groups]:
        if name in seen:
            raise SuiteError(f"{source}: run or group id {name!r} appears twice; give the "
                             "entries distinct 'id' fields")
        seen.add(name)


def load_suite_file(path: Path, laws: Sequence[str] = ()) -> Suite:
    """Load a suite file (YAML).

    Parameters
    ----------
    path : Path
        The suite file; its cards are resolved relative to its folder.
    laws : sequence of str
        Extra laws for every entry (see :func:`parse_suite`).

    Returns
    -------
    Suite

    Raises
    ------
    SuiteError
        When the file cannot be read, is not YAML within the limits of
        :mod:`harness.yamlfile`, or does not validate.
    """
    source = str(path)
    try:
        data = read_yaml(path)
    except YamlError as exc:
        raise SuiteError(f"{source}: {exc}") from None
    return parse_suite(data, source, path.parent.resolve(), laws)


def folder_suite(folder: Path, laws: Sequence[str] = ()) -> Suite:
    """A suite of every ``*.yaml`` card in a folder (sorted by name), each expected to pass.

    Parameters
    ----------
    folder : Path
        The folder; each card runs once, seed 0, id and group its file stem.
    laws : sequence of str
        Extra laws: each card also runs with each (see :func:`extra_law_runs`).

    Returns
    -------
    Suite

    Raises
    ------
    SuiteError
        When the folder holds no ``*.yaml`` card.
    """
    cards = sorted(folder.glob("*.yaml"))
    if not cards:
        raise SuiteError(f"{folder}: no *.yaml cards in this folder")
    runs: list[SuiteRun] = []
    for p in cards:
        run = SuiteRun(run_id=p.stem, card_path=p.resolve(), overrides=(), seed=0,
                       expect="PASS", group=p.stem, controller=None)
        runs += [run, *extra_law_runs([run], laws, p.stem, "PASS")]
    return Suite(name=folder.name, source=str(folder), description="", runs=tuple(runs))


def resolve_suite(path: str | None, name: str | None, laws: Sequence[str] = ()) -> Suite:
    """The suite named on the command line: a folder, a suite file, or ``--suite NAME``.

    Parameters
    ----------
    path : str or None
        A folder of cards or a suite file.
    name : str or None
        The name of a shipped suite; give exactly one of ``path`` and ``name``.
    laws : sequence of str
        Laws flown as extra controllers of every entry (``--law``).

    Returns
    -------
    Suite

    Raises
    ------
    SuiteError
        When neither or both are given, or the suite cannot be found or read.
    """
    if (path is None) == (name is None):
        shipped = ", ".join(shipped_suites()) or "none"
        raise SuiteError("give either a SUITE folder or file, or --suite NAME "
                         f"(shipped suites: {shipped})")
    if name is not None:
        suites = shipped_suites()
        if name not in suites:
            hint = difflib.get_close_matches(name, list(suites), n=1)
            raise SuiteError(f"--suite {name}: no shipped suite of that name"
                             + (f" (did you mean '{hint[0]}'?)" if hint else "")
                             + f" (shipped: {', '.join(suites) or 'none'})")
        return load_suite_file(suites[name], laws)
    target = Path(path).expanduser()
    if target.is_dir():
        return folder_suite(target, laws)
    if target.is_file():
        return load_suite_file(target, laws)
    raise SuiteError(f"{path}: no such suite folder or file")


# --- claims ------------------------------------------------------------------------------
def _operand_value(side: Operand, records: Mapping[str, Mapping[str, Any]]
                   ) -> tuple[float | str | None, str]:
    if side.number is not None:
        return side.number, f"{side.number:g}"
    if side.word is not None:
        return side.word, side.word
    value = run_metric(records.get(side.run_id or "", {}), side.metric or "")
    name = f"{side.run_id}: {side.metric}"
    if value is None:
        return None, f"{name} = (missing)"
    if isinstance(value, str):
        return value, f"{name} = {value}"
    if side.scale != 1.0:
        return side.scale * value, f"{side.scale:g} × {name} = {side.scale:g} × {value:.4g}"
    return value, f"{name} = {value:.4g}"


#: Two numbers of a check this close decide it only marginally: a rounding-level change
#: (another CPU's SIMD paths, another BLAS core) could flip it. The same tolerance as a
#: criterion's value in the baselines (:data:`harness.batch.baseline.DEFAULT_TOLERANCES`).
CHECK_TOLERANCE = Tolerance(abs=0.05, rel=0.05)


def evaluate_check(check: Check, records: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """Evaluate a check against run records by id; the numbers go into ``text``.

    Parameters
    ----------
    check : Check
        A parsed check.
    records : mapping of str to mapping
        Run records by run id.

    Returns
    -------
    dict
        ``expr``, ``op``, ``left``, ``right``, ``text``, ``holds`` (True or False, or None
        when an operand is missing or a word is compared with a number) and ``marginal``
        (two numbers within :data:`CHECK_TOLERANCE` of each other, for ``<``, ``<=``, ``>``,
        ``>=``).
    """
    left, left_text = _operand_value(check.left, records)
    right, right_text = _operand_value(check.right, records)
    holds: bool | None
    marginal = False
    if left is None or right is None:
        holds = None
    elif isinstance(left, str) != isinstance(right, str):
        holds = None
    else:
        holds = bool(_OPS[check.op](left, right))
        if isinstance(left, float) and check.op not in ("==", "!="):
            allowed = CHECK_TOLERANCE.allowed(max(abs(left), abs(right)))
            marginal = abs(left - right) <= allowed
    symbol = {True: "holds", False: "does not hold", None: "cannot evaluate"}[holds]
    if marginal:
        symbol += " (marginal)"
    return {
        "expr": check.expr, "op": check.op, "left": left, "right": right, "holds": holds,
        "marginal": marginal, "text": f"{left_text} {check.op} {right_text}: {symbol}",
    }


def evaluate_claims(claims: Sequence[Claim], records: Mapping[str, Mapping[str, Any]]
                    ) -> list[dict[str, Any]]:
    """Evaluate every claim; each result says HOLDS, DOES NOT HOLD or CANNOT BE EVALUATED.

    Parameters
    ----------
    claims : sequence of Claim
        The suite's claims.
    records : mapping of str to mapping
        Run records by run id.

    Returns
    -------
    list of dict
        Per claim: ``text``, ``source``, ``note``, ``status``, ``expect``, ``as_expected``
        and its ``checks`` (see :func:`evaluate_check`). One check that does not hold makes
        the claim not hold; a claim decided only by marginal checks is ``MARGINAL``, which
        meets either expectation (as a marginal verdict does).
    """
    results = []
    for claim in claims:
        checks = [evaluate_check(c, records) for c in claim.checks]
        states = [c["holds"] for c in checks]
        clear_failure = any(c["holds"] is False and not c["marginal"] for c in checks)
        if any(s is None for s in states):
            status = "CANNOT BE EVALUATED"
        elif clear_failure:
            status = "DOES NOT HOLD"
        elif any(c["marginal"] for c in checks if c["holds"] is False) or (
                claim.expect != "holds" and any(c["marginal"] for c in checks)):
            status = "MARGINAL"
        else:
            status = "HOLDS"
        as_expected = status == "MARGINAL" or status == claim.expect.upper()
        results.append({"text": claim.text, "source": claim.source, "note": claim.note,
                        "status": status, "expect": claim.expect,
                        "as_expected": as_expected, "checks": checks})
    return results
