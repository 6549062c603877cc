"""The failure benchmark's tables of the documentation, from a ``results.json``.

``harness benchmark [--quick] --out DIR`` writes ``DIR/results.json`` (the format is
:mod:`harness.batch.benchmark.outputs`'); :func:`benchmark_figures` keeps of it what the
pages show, the same figures the golden files hold, and the tables here draw on them. A
quick run's figures go under ``benchmark`` (``docs/benchmark.md``, golden
``tests/harness/data/benchmark_golden.json``), a full run's under ``benchmark_full``
(``docs/benchmark-results.md``, golden ``benchmark_full_golden.json``). The command that
rewrites the pages is :mod:`harness.report.doctables`'.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Mapping, Sequence
from functools import partial
from typing import Any

#: The key of a quick run's figures, and of a full run's (:func:`figures_key`).
QUICK_KEY, FULL_KEY = "benchmark", "benchmark_full"
#: The margins criteria a full run judges on each case's first seed (K8 frozen, K9 delay).
MARGIN_CRITERIA = ("K8_gain_frozen", "K8_phase_frozen", "K8_disk_frozen", "K9_delay")


def figures_key(results: Mapping[str, Any]) -> str:
    """Where a ``results.json``'s figures go: :data:`QUICK_KEY` or :data:`FULL_KEY`."""
    return QUICK_KEY if results.get("quick") else FULL_KEY


def _failed(run: Mapping[str, Any], group: str) -> bool:
    """Whether a gating criterion of the group (``K4`` -> ``K4_*``) failed in the run."""
    return any(c.get("gate", True) and not c.get("passed")
               for c in run.get("criteria") or [] if c["name"].startswith(f"{group}_"))


def _law_figures(runs: Sequence[Mapping[str, Any]], per_law: Mapping[str, Any]
                 ) -> dict[str, Any]:
    """One law's counts over its case runs (neither twin, nor severity level, nor a gain
    probe's run at another scale than x1: the runs a case's class counts) and twins."""
    cases = [r for r in runs if not r.get("twin") and r.get("severity") is None
             and r.get("gain_scale") in (None, 1.0)]
    twins = [r for r in runs if r.get("twin")]
    return {
        "runs": len(runs), "case_runs": len(cases),
        "survived": sum(bool(r.get("survived")) for r in cases),
        "passed": sum(bool(r.get("passed")) for r in cases),
        "cases": per_law["cases"], "cases_pass": per_law["cases_pass"],
        "cases_fail": per_law["cases_fail"], "cases_inconclusive": per_law["cases_inconclusive"],
        "twins": len(twins), "twins_k4": sum(not _failed(r, "K4") for r in twins),
        "failed_k4": sum(_failed(r, "K4") for r in cases),
        "failed_k2": sum(_failed(r, "K2") for r in cases),
        "cpu_time_s": per_law.get("cpu_time_s"),
        "cpu_s_per_simulated_s": per_law.get("cpu_s_per_simulated_s"),
    }


def _sweeps(runs: Sequence[Mapping[str, Any]], cases: Mapping[str, Any]) -> dict[str, Any]:
    """A law's severity sweeps: case -> runs flown (``levels``), survived, the severities of
    the runs passed, each level's passed runs of its runs (``rates``: severity, passed, of)
    and the worst severity passing with every milder one (``worst_passing``, the
    aggregates')."""
    sweeps: dict[str, Any] = {}
    for run in runs:
        if run.get("severity") is None:
            continue
        sweep = sweeps.setdefault(run["case"], {"levels": 0, "passed": [], "survived": 0,
                                                "rates": {}})
        sweep["levels"] += 1
        sweep["survived"] += bool(run.get("survived"))
        rate = sweep["rates"].setdefault(run["severity"], [0, 0])
        rate[0] += bool(run.get("passed"))
        rate[1] += 1
        if run.get("passed"):
            sweep["passed"].append(run["severity"])
    for case, sweep in sweeps.items():
        sweep["passed"].sort()
        sweep["rates"] = [[s, k, n] for s, (k, n) in sorted(sweep["rates"].items())]
        sweep["worst_passing"] = (cases.get(case, {}).get("severity") or {}).get("worst_passing")
    return sweeps


def _classes(cases: Mapping[str, Any]) -> dict[str, Any]:
    """A law's cases: class and pass count with its Wilson interval, by case id."""
    return {case: {"class": c["class"], **{key: c["pass_rate"][key]
                                           for key in ("passed", "of", "low", "high")}}
            for case, c in cases.items()}


def _margins(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """A law's margins criteria over the runs that judged them (the first seeds): by name,
    the runs judging it, how many passed, and the median and least value of the runs that
    gave one (an aborted run gives none)."""
    out: dict[str, Any] = {}
    for name in MARGIN_CRITERIA:
        judged = [c for r in runs for c in r.get("criteria") or [] if c["name"] == name]
        if not judged:
            continue
        values = [c["value"] for c in judged
                  if isinstance(c["value"], int | float) and math.isfinite(c["value"])]
        out[name] = {"judged": len(judged), "passed": sum(bool(c["passed"]) for c in judged),
                     "valued": len(values), "limit": judged[0]["limit"],
                     "unit": judged[0].get("unit"),
                     "median": statistics.median(values) if values else None,
                     "least": min(values) if values else None}
    return out


def _gain_probes(cases: Mapping[str, Any]) -> dict[str, Any]:
    """A law's gain probes (K10), by case: the largest gain scale passing with every smaller
    one, and the pitch RMS ratio x2 / x1 (median, of how many pairs, within the limit)."""
    out = {}
    for case, c in cases.items():
        probe = c.get("gain_probe")
        if not probe:
            continue
        pitch = probe["ratio"].get("pitch") or {}
        out[case] = {"largest_passing": probe["largest_passing"],
                     "levels": [{key: level[key] for key in ("gain_scale", "passed", "of")}
                                for level in probe["levels"]],
                     "ratio_median": pitch.get("median"), "ratio_of": pitch.get("of", 0),
                     "ratio_within": pitch.get("within_limit", 0),
                     "ratio_limit": probe["ratio_limit"]}
    return out


def benchmark_figures(results: Mapping[str, Any]) -> dict[str, Any]:
    """The figures of a benchmark's ``results.json`` that the documentation keeps.

    Parameters
    ----------
    results : mapping
        What ``harness benchmark`` writes to ``results.json``.

    Returns
    -------
    dict
        ``quick``, ``case_set_version``, ``runs`` (all laws'), ``laws`` by name (per law:
        ``runs``; over its case runs, neither no-fault twin, nor severity level, nor gain
        probe at a scale other than x1: ``case_runs``,
        ``survived``, ``passed``, ``failed_k4`` and ``failed_k2``, the runs where a gating
        criterion of K4 or K2 failed; ``cases`` and ``cases_pass``/``_fail``/``_inconclusive``
        from the aggregates; ``twins`` and ``twins_k4``, the twins that met every K4
        criterion; ``cpu_time_s`` and ``cpu_s_per_simulated_s``, the machine's, not compared
        by any test), ``sweeps`` (law -> case -> ``levels``, the runs flown, ``survived``, the
        severities of the runs ``passed``, ``rates``, each level's passed runs of its runs,
        and ``worst_passing``), ``pairs`` (the paired comparisons: ``a``, ``b``, ``a_only``,
        ``b_only``, ``p_holm``, ``winner``) and ``aborted_by_all`` (the cases whose case runs
        every law aborted at least once: twins and severity levels left out); and by law:
        ``cases``
        (case -> ``class``, ``passed``, ``of``, ``low``, ``high``), ``margins`` (criterion
        name of :data:`MARGIN_CRITERIA` -> ``judged``, ``passed``, ``valued``, ``limit``,
        ``unit``, ``median``, ``least``; empty in a quick run) and ``gain_probes`` (case ->
        ``largest_passing``, ``levels``, ``ratio_median``, ``ratio_of``, ``ratio_within``,
        ``ratio_limit``).
    """
    laws = [law["name"] for law in results["laws"]]
    by_law = {law: [r for r in results["runs"] if r["law"] == law] for law in laws}
    per_law = results["aggregates"]["per_law"]
    aborted = [{r["case"] for r in runs if r.get("status") == "ABORTED"
                and not r.get("twin") and r.get("severity") is None}
               for runs in by_law.values()]
    return {
        "quick": bool(results.get("quick")),
        "case_set_version": results["case_set"]["version"],
        "runs": len(results["runs"]),
        "laws": {law: _law_figures(by_law[law], per_law[law]) for law in laws},
        "sweeps": {law: _sweeps(by_law[law], results["aggregates"]["cases"][law])
                   for law in laws},
        "pairs": [{key: pair[key] for key in ("a", "b", "a_only", "b_only", "p_holm", "winner")}
                  for pair in results["aggregates"]["dominance"]],
        "aborted_by_all": sorted(set.intersection(*aborted)) if aborted else [],
        "cases": {law: _classes(results["aggregates"]["cases"][law]) for law in laws},
        "margins": {law: _margins(by_law[law]) for law in laws},
        "gain_probes": {law: _gain_probes(results["aggregates"]["cases"][law]) for law in laws},
    }


def _figures(figures: Mapping[str, Any], key: str = QUICK_KEY) -> Mapping[str, Any]:
    return figures.get(key) or {"laws": {}, "sweeps": {}, "pairs": [], "runs": 0,
                                "aborted_by_all": [], "cases": {}, "margins": {},
                                "gain_probes": {}}


def laws_table(figures: Mapping[str, Any], key: str = QUICK_KEY) -> str:
    """Per law: case runs survived and passed, cases by class, twins and the failed groups.

    Parameters
    ----------
    figures : mapping
        Figures with ``key`` (:func:`benchmark_figures`).
    key : str
        :data:`QUICK_KEY` or :data:`FULL_KEY`.

    Returns
    -------
    str
        A Markdown table, one row a law, in the order they were scored.
    """
    lines = ["| law | runs survived | runs passed | cases FAIL / INCONCLUSIVE / PASS | "
             "no-fault twins meeting K4 | failed K4 (tracking) | failed K2 (transient) | "
             "CPU s (per simulated s) |", "|---|---|---|---|---|---|---|---|"]
    for name, law in _figures(figures, key)["laws"].items():
        of = law["case_runs"]
        cpu = law.get("cpu_time_s")
        cost = "–" if cpu is None else f"{cpu:.0f} ({law['cpu_s_per_simulated_s']:.3f})"
        lines.append(
            f"| {name} | {law['survived']} of {of} | {law['passed']} of {of} | "
            f"{law['cases_fail']} / {law['cases_inconclusive']} / {law['cases_pass']} of "
            f"{law['cases']} | {law['twins_k4']} of {law['twins']} | {law['failed_k4']} | "
            f"{law['failed_k2']} | {cost} |")
    return "\n".join(lines) + "\n"


def pairs_table(figures: Mapping[str, Any], key: str = QUICK_KEY) -> str:
    """The paired comparisons of the laws: discordant runs, Holm-corrected p, winner.

    Parameters
    ----------
    figures : mapping
        Figures with ``key`` (:func:`benchmark_figures`).
    key : str
        :data:`QUICK_KEY` or :data:`FULL_KEY`.

    Returns
    -------
    str
        A Markdown table, one row a pair.
    """
    lines = ["| law A | law B | runs only A passed | runs only B passed | p (Holm) | better |",
             "|---|---|---|---|---|---|"]
    for pair in _figures(figures, key)["pairs"]:
        lines.append(f"| {pair['a']} | {pair['b']} | {pair['a_only']} | {pair['b_only']} | "
                     f"{pair['p_holm']:.2g} | {pair['winner'] or 'not separable'} |")
    return "\n".join(lines) + "\n"


def sweeps_table(figures: Mapping[str, Any], key: str = QUICK_KEY) -> str:
    """Per law and severity sweep: runs survived, each level's runs passed, the worst
    severity passing.

    Parameters
    ----------
    figures : mapping
        Figures with ``key`` (:func:`benchmark_figures`).
    key : str
        :data:`QUICK_KEY` or :data:`FULL_KEY`.

    Returns
    -------
    str
        A Markdown table, one row a law, a column a swept case; then the cases every law
        aborted in a case run, and the runs in all.
    """
    data = _figures(figures, key)
    sweeps = data["sweeps"]
    cases = sorted({case for law in sweeps.values() for case in law})
    lines = ["| law | " + " | ".join(f"{c}: survived; passed per level; worst passing"
                                     for c in cases) + " |",
             "|---|" + "---|" * len(cases)]
    for name, law in sweeps.items():
        cells = []
        for case in cases:
            sweep = law.get(case)
            cells.append("–" if sweep is None else _sweep_cell(sweep))
        lines.append(f"| {name} | {' | '.join(cells)} |")
    aborted = ", ".join(data["aborted_by_all"]) or "none"
    return ("\n".join(lines) + "\n\nCases every law aborted in at least one of its case runs "
            f"(twins and severity levels left out): {aborted}; {data['runs']} runs in all.\n")


def _sweep_cell(sweep: Mapping[str, Any]) -> str:
    """``survived of runs; severity passed/of ...; worst passing``: one law's sweep."""
    rates = ", ".join(f"{s:g}: {k}/{n}" for s, k, n in sweep["rates"])
    worst = sweep["worst_passing"]
    return (f"{sweep['survived']} of {sweep['levels']}; {rates}; "
            f"{'none' if worst is None else f'{worst:g}'}")


def cases_table(figures: Mapping[str, Any], key: str = FULL_KEY) -> str:
    """The case x law matrix: each case's class with its pass count and Wilson interval.

    Parameters
    ----------
    figures : mapping
        Figures with ``key`` (:func:`benchmark_figures`).
    key : str
        :data:`QUICK_KEY` or :data:`FULL_KEY`.

    Returns
    -------
    str
        A Markdown table, one row a case, a column a law.
    """
    classes = _figures(figures, key)["cases"]
    laws = list(classes)
    lines = ["| case | " + " | ".join(laws) + " |", "|---|" + "---|" * len(laws)]
    for case in (next(iter(classes.values())) if classes else {}):
        cells = []
        for law in laws:
            c = classes[law][case]
            cells.append(f"{c['class']} {c['passed']}/{c['of']} "
                         f"[{c['low']:.2f}, {c['high']:.2f}]")
        lines.append(f"| {case} | {' | '.join(cells)} |")
    return "\n".join(lines) + "\n"


def _value(value: float | None, unit: str | None) -> str:
    if value is None:
        return "–"
    return f"{value * 1000:.0f} ms" if unit == "s" else f"{value:.3g} {unit or ''}".rstrip()


def margins_table(figures: Mapping[str, Any], key: str = FULL_KEY) -> str:
    """Per law and margins criterion (K8 frozen, K9 delay): runs passing of those judging
    it, and the median and least value of the runs that gave one.

    Parameters
    ----------
    figures : mapping
        Figures with ``key`` (:func:`benchmark_figures`).
    key : str
        :data:`QUICK_KEY` or :data:`FULL_KEY`.

    Returns
    -------
    str
        A Markdown table, one row a law, a column a criterion.
    """
    margins = _figures(figures, key)["margins"]
    lines = ["| law | " + " | ".join(f"{name}: passed, median, least" for name in
                                     MARGIN_CRITERIA) + " |",
             "|---|" + "---|" * len(MARGIN_CRITERIA)]
    for law, criteria in margins.items():
        cells = []
        for name in MARGIN_CRITERIA:
            c = criteria.get(name)
            cells.append("–" if c is None else
                         f"{c['passed']} of {c['judged']}, {_value(c['median'], c['unit'])}, "
                         f"{_value(c['least'], c['unit'])}")
        lines.append(f"| {law} | {' | '.join(cells)} |")
    return "\n".join(lines) + "\n"


def probe_table(figures: Mapping[str, Any], key: str = FULL_KEY) -> str:
    """Per law and probed case (K10): runs passed at each pilot-gain scale, the largest
    scale passing with every smaller one, and the pitch RMS ratio x2 / x1.

    Parameters
    ----------
    figures : mapping
        Figures with ``key`` (:func:`benchmark_figures`).
    key : str
        :data:`QUICK_KEY` or :data:`FULL_KEY`.

    Returns
    -------
    str
        A Markdown table, one row a law and case.
    """
    probes = _figures(figures, key)["gain_probes"]
    lines = ["| law | case | passed at x1 / x2 / x4 | largest gain passing | "
             "pitch RMS x2 / x1: median, pairs within the limit |", "|---|---|---|---|---|"]
    for law, cases in probes.items():
        for case, p in cases.items():
            levels = " / ".join(f"{level['passed']} of {level['of']}" for level in p["levels"])
            largest = "none" if p["largest_passing"] is None else f"x{p['largest_passing']:g}"
            ratio = ("–" if p["ratio_median"] is None else
                     f"{p['ratio_median']:.2f}, {p['ratio_within']} of {p['ratio_of']} "
                     f"within {p['ratio_limit']:g}")
            lines.append(f"| {law} | {case} | {levels} | {largest} | {ratio} |")
    return "\n".join(lines) + "\n"


#: The benchmark's tables, by block name (:data:`harness.report.doctables.TABLES`): the
#: quick run's in docs/benchmark.md, the full run's (``benchmark-full-*``) in
#: docs/benchmark-results.md.
TABLES: dict[str, Callable[[Mapping[str, Any]], str]] = {
    "benchmark-laws": laws_table, "benchmark-pairs": pairs_table,
    "benchmark-sweeps": sweeps_table,
    "benchmark-full-laws": partial(laws_table, key=FULL_KEY),
    "benchmark-full-cases": cases_table,
    "benchmark-full-pairs": partial(pairs_table, key=FULL_KEY),
    "benchmark-full-sweeps": partial(sweeps_table, key=FULL_KEY),
    "benchmark-full-margins": margins_table,
    "benchmark-full-probe": probe_table,
}
