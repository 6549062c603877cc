"""Seeded groups of a suite: pass rates with their 95 % interval, node counts, worst seeds.

A seeded group (:class:`harness.batch.suite.SeededGroup`) flies one card, controller and variant
over many seeds. It is judged by how often it passes, on each of the two measures every run
reports:

- the **paper's measure** (``paper``): every tracking criterion with ``rates: sensed`` and
  ``reference: hedged`` (measure ``sensed-hedged``) passes, gating or not;
- the **flight-test measure** (``flight_test``): every tracking criterion with ``rates: true``
  and ``reference: model`` (``true-model``) passes, gating or not;

and, for both, every *gating* criterion that is not a tracking criterion passes (node counts,
time saturated, bounds, surface activity) and the run was not aborted; the transients, the
aircraft's limits and the envelope count on the flight-test measure only (they judge the
aircraft's true motion, not the paper's measure). Tracking criteria of
another measure do not count. A card with no tracking criterion of a measure has no pass rate
on it. Beside them the **verdict** rate (``verdict``) counts the runs whose own verdict is
PASS (every gating criterion passes): a criterion a card reports without gating (a release
transient, say) counts in its measure's rate but not in the verdict's. A run that crashed (no
result) is left out of the count and puts its group in error.

The pass rate is ``k / n`` with its Wilson score interval at 95 %
(:func:`harness.analysis.stats.wilson_interval`). A group meets its ``expect_pass_rate`` when the
point estimate does, ``k / n >= minimum``, with the interval shown beside it: with 20 seeds
the interval of 20 passes out of 20 starts at 0.84, so a rule on the lower bound could not
accept any minimum above that, however good the law. Rounding-level changes are handled as
for single runs: a criterion within its tolerance of its limit (``criteria.<name>.value``,
0.05 or 5 % by default) decides a run only *marginally*; when counting the marginal runs as
passes meets the minimum and counting them as failures does not, the group is ``MARGINAL``,
which meets the expectation (as a marginal verdict does).

The worst seed of a measure is the one that fails it (an aborted run first), then the one
with the largest error on it (over the windows of the card's gating criteria,
:func:`harness.report.run_row_values`); its ``harness run`` command flies it again alone,
with plots.
"""

from __future__ import annotations

import json
import math
import shlex
import statistics
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from harness.analysis.stats import rate_text, wilson_interval
from harness.batch.baseline import Tolerance
from harness.batch.outcomes import CRITERION_MEASURE, counts_measure, measure_outcome
from harness.batch.suite import PASS_RATE_MEASURES, SeededGroup
from harness.cards.loader import shipped_cards
from harness.core.outdir import run_dir_name
from harness.properties import AXES
from harness.verdict.metrics import run_row_values

#: The measures with an error of their own (errors and worst seeds are given on these).
TRACKING_MEASURES: tuple[str, ...] = tuple(CRITERION_MEASURE)
#: A tracking measure -> the run's largest error on it (:func:`harness.report.run_row_values`).
ERROR_METRIC: dict[str, str] = {"paper": "paper_err_max_dps", "flight_test": "err_max_dps"}
#: Readable names of the pass rates.
MEASURE_TEXT: dict[str, str] = {"paper": "paper's measure", "flight_test": "flight-test measure",
                                "verdict": "verdict"}
#: Statuses of one measure of a group that meet its expectation.
MEETING: frozenset[str] = frozenset({"MEETS", "MARGINAL", "NOT STATED"})


def pass_rate(outcomes: Sequence[str | None], minimum: float | None) -> dict[str, Any] | None:
    """A measure's pass rate over a group's runs, with its interval and its verdict.

    Parameters
    ----------
    outcomes : sequence of str or None
        Each run's :func:`measure_outcome`.
    minimum : float or None
        The expected minimum rate (None: none stated).

    Returns
    -------
    dict or None
        ``passed``, ``of`` (runs with a result), ``rate`` (None when ``of`` is 0),
        ``ci95`` (Wilson), ``marginal`` (runs decided only marginally), ``expect``
        (the minimum) and ``status``: ``MEETS``, ``MARGINAL``, ``BELOW``, ``NOT STATED``
        (no minimum) or ``CANNOT BE EVALUATED`` (a minimum but no result). None when no run
        has a criterion of the measure and no minimum is stated.
    """
    if all(o is None for o in outcomes) and minimum is None:
        return None
    results = [o for o in outcomes if o not in (None, "no result")]
    n = len(results)
    passed = sum(o in ("pass", "marginal pass") for o in results)
    marginal_pass = sum(o == "marginal pass" for o in results)
    marginal_fail = sum(o == "marginal fail" for o in results)
    low, high = wilson_interval(passed, n)
    if minimum is None:
        status = "NOT STATED"
    elif n == 0:
        status = "CANNOT BE EVALUATED"
    elif passed - marginal_pass >= _needed(minimum, n):
        status = "MEETS"
    elif passed + marginal_fail >= _needed(minimum, n):
        status = "MARGINAL"
    else:
        status = "BELOW"
    return {
        "passed": passed, "of": n, "rate": passed / n if n else None, "ci95": [low, high],
        "marginal": marginal_pass + marginal_fail, "expect": minimum, "status": status,
    }


def _needed(minimum: float, n: int) -> int:
    """Fewest passes out of ``n`` whose rate is at least ``minimum`` (0.95 of 20 is 19)."""
    return math.ceil(minimum * n - 1e-9)


def _stats(values: Sequence[Any]) -> dict[str, float | None]:
    numbers = [float(v) for v in values if isinstance(v, int | float) and math.isfinite(v)]
    if not numbers:
        return {"median": None, "max": None}
    return {"median": float(statistics.median(numbers)), "max": max(numbers)}


def rerun_command(card_path: Path, seed: int, overrides: Sequence[tuple[str, Any]],
                  out_dir: str) -> str:
    """The ``harness run`` command that flies one run of a suite alone.

    Parameters
    ----------
    card_path : Path
        The card (a shipped card is named by its name, any other by its path).
    seed : int
        The run's seed.
    overrides : sequence of (str, value)
        The run's card overrides, each a ``--set PATH=VALUE`` (values as YAML flow text).
    out_dir : str
        The command's ``--out`` folder.

    Returns
    -------
    str
        A shell command line.
    """

    shipped = shipped_cards().get(card_path.stem)
    card = card_path.stem if shipped is not None and shipped.resolve() == card_path else (
        str(card_path))
    args = ["harness", "run", card, "--out", out_dir, "--seed", str(seed)]
    for path, value in overrides:
        text = value if isinstance(value, str) else json.dumps(value)
        args += ["--set", f"{path}={text}"]
    return shlex.join(args)


_OUTCOME_RANK = {"fail": 0, "marginal fail": 1, "marginal pass": 2, "pass": 3}


def worst_seed(group: SeededGroup, records: Sequence[Mapping[str, Any]],
               outcomes: Sequence[str | None], measure: str) -> dict[str, Any] | None:
    """The run of a group that does worst on a measure (see the module notes).

    Parameters
    ----------
    group : SeededGroup
        The group.
    records : sequence of mapping
        Its runs' records, in seed order.
    outcomes : sequence of str or None
        Their :func:`measure_outcome` on ``measure``.
    measure : {"paper", "flight_test"}
        A tracking measure.

    Returns
    -------
    dict or None
        ``id``, ``seed``, ``status``, ``outcome``, ``error_dps`` (largest error on the
        measure) and ``rerun`` (:func:`rerun_command`); None when no run has a result on
        the measure.
    """
    candidates = []
    for seed, record, outcome in zip(group.seeds, records, outcomes, strict=True):
        if outcome in (None, "no result"):
            continue
        error = run_row_values(record.get("metrics")).get(ERROR_METRIC[measure])
        error = float(error) if isinstance(error, int | float) else math.inf
        aborted = record.get("status") == "ABORTED"
        candidates.append(((_OUTCOME_RANK[outcome], not aborted, -error, seed),
                           seed, record, outcome, error))
    if not candidates:
        return None
    _, seed, record, outcome, error = min(candidates, key=lambda c: c[0])
    return {
        "id": record["id"], "seed": seed, "status": record.get("status"), "outcome": outcome,
        "error_dps": error if math.isfinite(error) else None,
        "rerun": rerun_command(group.card_path, seed, group.overrides,
                               f"rerun/{run_dir_name(record['id'])}"),
    }


def _has_measure(records: Sequence[Mapping[str, Any]], measure: str) -> bool:
    """Whether the group's card has a rate on the measure (a run with criteria says so)."""
    return any(counts_measure((r.get("metrics") or {}).get("criteria") or [], measure)
               for r in records)


def evaluate_group(group: SeededGroup, records_by_id: Mapping[str, Mapping[str, Any]],
                   tolerances: Sequence[tuple[str, Tolerance]]) -> dict[str, Any]:
    """Pass rates, node counts, errors and worst seeds of one seeded group.

    Parameters
    ----------
    group : SeededGroup
        The group.
    records_by_id : mapping of str to mapping
        Run records by run id (every run of the group must be there).
    tolerances : sequence of (pattern, Tolerance)
        Tolerances deciding which criteria are marginal.

    Returns
    -------
    dict
        The group's entry of ``summary.json``'s ``robustness``: ``id``, ``scenario``,
        ``card``, ``controller``, ``variant``, ``variant_overrides``, ``overrides`` (all of
        the runs'), ``seeds``, ``runs`` (per seed:
        ``id``, ``seed``, ``status`` and the outcome per measure), ``crashed`` (run ids),
        ``pass_rate`` (paper, flight_test, verdict: :func:`pass_rate`), ``error_dps`` (paper,
        flight_test: median and max over the seeds of each run's largest error), ``nodes``
        (per axis: median and max over the seeds of each run's maximum node count),
        ``worst`` (paper, flight_test: :func:`worst_seed`), ``status`` and ``as_expected``.
    """
    records = [records_by_id[run_id] for run_id in group.run_ids]
    values = [run_row_values(r.get("metrics")) if r.get("metrics") else {} for r in records]
    expect = dict(group.expect_pass_rate)
    outcomes = {m: [measure_outcome(r, m, tolerances) for r in records]
                if _has_measure(records, m) else [None] * len(records)
                for m in PASS_RATE_MEASURES}
    rates = {m: pass_rate(outcomes[m], expect.get(m)) for m in PASS_RATE_MEASURES}
    crashed = [r["id"] for r in records
               if r.get("crashed") or r.get("status") == "ERROR" or r.get("metrics") is None]
    statuses = [r["status"] for r in rates.values() if r is not None]
    as_expected = not crashed and all(s in MEETING for s in statuses)
    if crashed:
        status = "ERROR"
    elif any(s == "CANNOT BE EVALUATED" for s in statuses):
        status = "CANNOT BE EVALUATED"
    elif any(s == "BELOW" for s in statuses):
        status = "BELOW"
    elif any(s == "MARGINAL" for s in statuses):
        status = "MARGINAL"
    elif any(s == "MEETS" for s in statuses):
        status = "MEETS"
    else:
        status = "NOT STATED"
    return {
        "id": group.group_id,
        "scenario": group.scenario,
        "card": str(group.card_path),
        "controller": group.controller,
        "variant": group.variant,
        "variant_overrides": dict(group.variant_overrides),
        "overrides": dict(group.overrides),
        "seeds": list(group.seeds),
        "runs": [{"id": r["id"], "seed": seed, "status": r.get("status"),
                  **{m: outcomes[m][k] for m in PASS_RATE_MEASURES}}
                 for k, (seed, r) in enumerate(zip(group.seeds, records, strict=True))],
        "crashed": crashed,
        "pass_rate": rates,
        "error_dps": {m: _stats([v.get(ERROR_METRIC[m]) for v in values])
                      for m in TRACKING_MEASURES},
        "nodes": {axis: _stats([v.get(f"nodes_{axis}_max") for v in values]) for axis in AXES},
        "worst": {m: worst_seed(group, records, outcomes[m], m) for m in TRACKING_MEASURES},
        "status": status,
        "as_expected": as_expected,
    }


def evaluate_groups(groups: Sequence[SeededGroup],
                    records_by_id: Mapping[str, Mapping[str, Any]],
                    tolerances: Sequence[tuple[str, Tolerance]]) -> list[dict[str, Any]]:
    """:func:`evaluate_group` of every seeded group, in suite order.

    Parameters
    ----------
    groups : sequence of SeededGroup
        The suite's seeded groups.
    records_by_id : mapping of str to mapping
        Run records by run id.
    tolerances : sequence of (pattern, Tolerance)
        Tolerances deciding which criteria are marginal.

    Returns
    -------
    list of dict
    """
    return [evaluate_group(g, records_by_id, tolerances) for g in groups]


def group_message(group: Mapping[str, Any]) -> str:
    """One line saying how a group ended: its rates against their minimums, or its crashes.

    Parameters
    ----------
    group : mapping
        What :func:`evaluate_group` returned.

    Returns
    -------
    str
    """
    if group["crashed"]:
        return f"{len(group['crashed'])} run(s) crashed: {', '.join(group['crashed'])}"
    parts = []
    for measure, rate in group["pass_rate"].items():
        if rate is None:
            continue
        text = f"{MEASURE_TEXT[measure]} {rate_text(rate)}"
        if rate["expect"] is not None:
            text += f", expected >= {rate['expect']:g}: {rate['status']}"
        parts.append(text)
    return "; ".join(parts) or "no pass rate"


__all__ = [
    "CRITERION_MEASURE",
    "ERROR_METRIC",
    "MEASURE_TEXT",
    "TRACKING_MEASURES",
    "evaluate_group",
    "evaluate_groups",
    "group_message",
    "measure_outcome",
    "pass_rate",
    "rate_text",
    "rerun_command",
    "worst_seed",
]
