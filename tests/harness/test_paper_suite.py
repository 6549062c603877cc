"""The paper suite's single runs: every run and every claim ends as the suite file expects.

The expectations live in ``harness/suites/paper.yaml`` (verdicts per run, ``expect`` per
claim) and are met within the suite's tolerances (a verdict decided by a criterion within its
tolerance of the limit is marginal, see :mod:`harness.batch.regress`). A change to the plant, the
law or the cards that loses (or silently gains) one of these results fails here.

The suite's seeded groups (120 runs, minutes on two cores) are left to ``harness regress
--suite paper`` itself, which gates on their pass rates; here their form is checked, and that
their 200 Hz versions are the ``robustness`` suite (flown whole by a slow test).
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml
from scipy.stats import binomtest

from harness.batch.suite import resolve_suite, shipped_suites
from harness.cli import main
from harness.report.doctables import group_figures, key_figures

# pytest-xdist's --dist loadgroup: this module's tests on one worker, its module fixture made once
pytestmark = pytest.mark.xdist_group("test_paper_suite")


def single_runs_file(folder: Path) -> Path:
    """The paper suite without its seeded entries, as a suite file in ``folder``."""
    data = yaml.safe_load(shipped_suites()["paper"].read_text(encoding="utf-8"))
    data["runs"] = [entry for entry in data["runs"] if "seeds" not in entry]
    path = folder / "paper.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def paper_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return single_runs_file(tmp_path_factory.mktemp("suite"))


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory: pytest.TempPathFactory, paper_file: Path) -> tuple[int, Path]:
    out = tmp_path_factory.mktemp("paper")
    code = main(["regress", str(paper_file), "--out", str(out), "--no-progress"])
    return code, out


SCENARIOS = ("stab_lock", "disturbance", "clp_error")


def test_the_robustness_groups_are_the_three_scenarios_over_20_noisy_seeds() -> None:
    paper, robustness = resolve_suite(None, "paper"), resolve_suite(None, "robustness")
    assert {g.variant for g in paper.groups} == {"noise_0.02"}  # 100 Hz in the main job
    assert {g.variant for g in robustness.groups} == {"noise_0.02_200hz"}
    assert not [r for r in robustness.runs if r.seeded_group is None]
    assert ("robustness", paper.related[0][1]) == paper.related[0]
    groups = {(g.scenario, g.controller, g.variant): g
              for g in (*paper.groups, *robustness.groups)}
    assert set(groups) == {(s, c, v) for s in SCENARIOS
                           for c in ("di+rbf", "di+sorbfn")
                           for v in ("noise_0.02", "noise_0.02_200hz")}
    for (_, controller, variant), group in groups.items():
        overrides = dict(group.overrides)
        assert group.seeds == tuple(range(20))
        assert all(overrides[f"sensors.gyro_noise_dps.{g}"] == 0.02 for g in "pqr")
        rates = (overrides.get("controller_rate_hz"), overrides.get("sim_rate_hz"))
        assert rates == ((200, 400) if variant.endswith("200hz") else (None, None))
        if controller == "di+sorbfn":  # the paper's law: its rates are gated
            assert dict(group.expect_pass_rate).get("paper") is not None
    single = {r.run_id: dict(r.overrides) for r in paper.runs if r.seeded_group is None}
    for scenario in SCENARIOS:
        for law in ("di+rbf", "di+sorbfn"):
            overrides = single[f"{scenario}/{law}/rate_200hz"]
            assert (overrides["controller_rate_hz"], overrides["sim_rate_hz"]) == (200, 400)


def _summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


@pytest.mark.slow
def test_every_run_and_claim_ends_as_the_suite_expects(paper_run: tuple[int, Path]) -> None:
    code, out = paper_run
    summary = _summary(out)
    unexpected = [(r["id"], r["status"], r["expect"]) for r in summary["runs"]
                  if not r["as_expected"]]
    assert unexpected == []
    wrong_claims = [(c["text"], c["status"]) for c in summary["claims"] if not c["as_expected"]]
    assert wrong_claims == []
    assert code == 0
    for run in summary["runs"]:
        assert run["metrics"]["duration_s"] == pytest.approx(60.0) or run["id"] == "stab_lock/di"


@pytest.mark.slow
def test_both_measures_are_recorded_for_every_run(paper_run: tuple[int, Path]) -> None:
    _, out = paper_run
    for run in _summary(out)["runs"]:
        metrics = run["metrics"]
        names = {c["name"] for c in metrics["criteria"] if c["origin"] == "card"}
        assert {"roll_error", "roll_error_paper"} <= names
        flight, paper = metrics["max_error_dps"], metrics["max_error_paper_dps"]
        assert set(flight) == set(paper) == names
        # every tracking criterion carries both measures; the aircraft's limits and the
        # envelope are judged on every run beside the card's criteria
        tracking = [c for c in metrics["criteria"] if c["kind"] == "max_abs_error"]
        assert all("flight_test_value" in c and "paper_value" in c for c in tracking)
        assert {"envelope", "aircraft_mach_max"} <= {c["name"] for c in metrics["criteria"]}
        if run["status"] != "ABORTED":  # an aborted run has no samples in later windows
            assert all(v is not None for w in paper.values() for v in w.values()), run["id"]


@pytest.mark.slow
def test_paper_suite_sorbfn_stays_small(paper_run: tuple[int, Path]) -> None:
    _, out = paper_run
    for run in _summary(out)["runs"]:
        nodes = run["metrics"]["node_count"]
        if run["controller"] == "di+sorbfn":  # the paper: fewer than 15 under the failure
            assert max(axis["max"] for axis in nodes.values()) <= 15, run["id"]
        elif run["controller"] == "di+rbf":
            assert {axis["max"] for axis in nodes.values()} == {36}


@pytest.mark.slow
def test_paper_suite_report_files(paper_run: tuple[int, Path]) -> None:
    _, out = paper_run
    suite = resolve_suite(None, "paper")
    assert suite.groups  # left out of this run of the suite
    root = ET.parse(out / "junit.xml").getroot()
    runs = root.find("testsuite[@name='paper']")
    claims = root.find("testsuite[@name='paper.claims']")
    assert sorted(c.get("name") for c in runs.iter("testcase")) == sorted(
        r.run_id for r in suite.runs if r.seeded_group is None)
    # documented non-reproductions are skipped with their note, nothing fails
    skipped = [c for c in claims.iter("testcase") if c.find("skipped") is not None]
    assert len(skipped) == sum(c.expect != "holds" for c in suite.claims) > 0
    assert claims.get("failures") == "0" and claims.get("errors") == "0"
    assert all("Not reproduced" in c.find("skipped").get("message") for c in skipped)
    html = (out / "report.html").read_text()
    assert "flight-test" in html and "stab_lock/di+sorbfn" in html
    # no robustness results next to this folder: the report says how to produce them
    assert "harness regress --suite robustness --out" in html


@pytest.mark.slow
@pytest.mark.suite
def test_the_robustness_suite_flies_its_200hz_groups_as_expected(tmp_path: Path) -> None:
    out = tmp_path / "robustness"
    code = main(["regress", "--suite", "robustness", "--out", str(out), "--no-progress"])
    summary = _summary(out)
    assert code == 0
    groups = summary["robustness"]
    assert len(groups) == 6 and all(g["as_expected"] for g in groups)
    assert all(len(g["seeds"]) == 20 and not g["crashed"] for g in groups)
    sorbfn = next(g for g in groups if g["id"] == "stab_lock/di+sorbfn/noise_0.02_200hz")
    assert sorbfn["pass_rate"]["paper"]["ci95"][0] < sorbfn["pass_rate"]["paper"]["rate"]
    assert all(g["nodes"] for g in groups)  # node counts over the seeds, as before
    html = (out / "report.html").read_text()
    assert "Robustness: pass rates over seeds" in html
    golden = json.loads(GROUPS_GOLDEN_FILE.read_text(encoding="utf-8"))["groups"]
    assert _group_differences(golden, group_figures(summary)) == []


def _seeded_groups_file(folder: Path) -> Path:
    """The paper suite's seeded entries alone (its 100 Hz groups), as a suite file."""
    data = yaml.safe_load(shipped_suites()["paper"].read_text(encoding="utf-8"))
    data["runs"] = [entry for entry in data["runs"] if "seeds" in entry]
    data.pop("claims", None)
    path = folder / "paper_groups.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


@pytest.mark.slow
@pytest.mark.suite
def test_the_main_jobs_seeded_groups_match_the_golden_groups(tmp_path: Path) -> None:
    out = tmp_path / "groups"
    code = main(["regress", str(_seeded_groups_file(tmp_path)), "--out", str(out),
                 "--no-progress"])
    summary = _summary(out)
    assert code == 0 and len(summary["robustness"]) == 6
    golden = json.loads(GROUPS_GOLDEN_FILE.read_text(encoding="utf-8"))["groups"]
    assert _group_differences(golden, group_figures(summary)) == []


@pytest.mark.slow
def test_verdicts_do_not_depend_on_numpys_avx512_code_paths(
        paper_run: tuple[int, Path], paper_file: Path, tmp_path: Path) -> None:
    # numpy picks SIMD kernels by CPU at run time; switching off its AVX-512 paths changes
    # rounding the way another CPU would. Same verdicts, same claims, exit 0.
    import os
    import subprocess
    import sys

    _, out = paper_run
    disabled = ("X86_V4", "AVX512_ICL", "AVX512_SPR")
    if not set(disabled) & set(_summary(out)["environment"]["cpu"]["dispatched"]):
        # numpy's dispatch is then the same with and without the variable: the second
        # flight would compare the suite with itself (the standard 2-core machine's CPU has
        # no AVX-512); reproducibility between processes is tested on its own (test_run,
        # test_executors, test_campaign)
        pytest.skip(f"numpy dispatches none of {', '.join(disabled)} on this CPU: nothing to "
                    "switch off")
    env = {**os.environ, "NPY_DISABLE_CPU_FEATURES": " ".join(disabled)}
    other = tmp_path / "no_avx512"
    proc = subprocess.run(
        [sys.executable, "-m", "harness", "regress", str(paper_file), "--out", str(other),
         "--no-progress"], env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    base, changed = _summary(out), _summary(other)
    assert "AVX512_ICL" not in changed["environment"]["cpu"]["dispatched"]
    assert ({r["id"]: r["status"] for r in changed["runs"]}
            == {r["id"]: r["status"] for r in base["runs"]})
    assert ([c["status"] for c in changed["claims"]] == [c["status"] for c in base["claims"]])


# --- the golden summary -------------------------------------------------------------------
#: The paper suite's single runs as they were flown when the golden file was written: each
#: run's verdict, the limit it aborted on, its criteria's values, its table errors per
#: measure and axis, node counts and time saturated, and each claim's status. A
#: restructuring of the code (issue 23) must leave them as they are. Written by
#: ``python -m harness.report.doctables PAPER_SUMMARY --figures THIS_FILE`` from a flight of
#: the single runs (:func:`single_runs_file`).
GOLDEN_FILE = Path(__file__).parent / "data" / "paper_golden.json"

#: The tolerances of a metric, from the baselines' defaults
#: (:data:`harness.batch.baseline.DEFAULT_TOLERANCES`): a criterion's value 0.05 deg/s or 5 %, a
#: node count 2, the time saturated 0.1 s or 5 %.
GOLDEN_TOLERANCES = {"criteria": (0.05, 0.05), "nodes_max": (2.0, 0.0),
                     "time_saturated_s": (0.1, 0.05)}


def _abort_limit(run: dict) -> str | None:
    """The limit that ended an aborted run (the first word of its reason: ``alpha``, ...)."""
    words = str(run.get("abort_reason") or "").split()
    return words[0] if words else None


def _golden_differences(golden: dict, now: dict) -> list[str]:
    """Every figure of ``now`` outside its tolerance of ``golden``, as one line each."""
    out = []
    if set(golden["runs"]) != set(now["runs"]):
        out.append(f"runs: {sorted(set(golden['runs']) ^ set(now['runs']))}")
    for run_id in sorted(set(golden["runs"]) & set(now["runs"])):
        old, new = golden["runs"][run_id], now["runs"][run_id]
        if old["status"] != new["status"]:
            out.append(f"{run_id}: status {old['status']} -> {new['status']}")
        pairs = [("criteria", f"criteria.{k}", old["criteria"].get(k), new["criteria"].get(k))
                 for k in set(old["criteria"]) | set(new["criteria"])]
        pairs += [("nodes_max", f"nodes_max.{k}", old["nodes_max"].get(k),
                   new["nodes_max"].get(k)) for k in set(old["nodes_max"]) | set(new["nodes_max"])]
        pairs.append(("time_saturated_s", "time_saturated_s", old["time_saturated_s"],
                      new["time_saturated_s"]))
        for measure in ("paper", "flight_test"):  # the tables' errors, a criterion's tolerance
            was, now_errors = (old.get("errors") or {}).get(measure) or {}, \
                (new.get("errors") or {}).get(measure) or {}
            pairs += [("criteria", f"errors.{measure}.{axis}", was.get(axis), now_errors.get(axis))
                      for axis in set(was) | set(now_errors)]
        if _abort_limit(old) != _abort_limit(new):
            out.append(f"{run_id}: aborted on {_abort_limit(old)} -> {_abort_limit(new)}")
        for kind, name, a, b in pairs:
            if a is None or b is None or isinstance(a, bool) or isinstance(b, bool):
                if a != b:
                    out.append(f"{run_id}: {name} {a} -> {b}")
                continue
            abs_tol, rel_tol = GOLDEN_TOLERANCES[kind]
            if abs(a - b) > max(abs_tol, rel_tol * abs(a)):
                out.append(f"{run_id}: {name} {a:.4g} -> {b:.4g}")
    if golden["claims"] != now["claims"]:
        out.append(f"claims: {golden['claims']} -> {now['claims']}")
    return out


#: The seeded groups of the paper suite (100 Hz) and the robustness suite (200 Hz): passes
#: per measure out of the group's seeds, and median node counts (``group_figures``).
GROUPS_GOLDEN_FILE = Path(__file__).parent / "data" / "groups_golden.json"


def _group_differences(golden: dict, now: dict) -> list[str]:
    """Every group of ``now`` (those ``golden`` has too) outside its tolerance, one line each.

    A pass count is within tolerance when its rate lies in the golden count's Wilson 95 %
    interval (scipy's ``binomtest(k, n).proportion_ci(method="wilson")``): a seed or two
    decided by rounding moves it less; a law that loses or gains a third of its seeds does
    not. A median node count is within 2 nodes, as a run's largest count in the golden
    summary.
    """
    out = []
    for group_id in sorted(set(golden) & set(now)):
        old, new = golden[group_id], now[group_id]
        if old["of"] != new["of"]:
            out.append(f"{group_id}: {old['of']} -> {new['of']} runs")
            continue
        for measure, k_old in old["passed"].items():
            k_new = new["passed"].get(measure)
            low, high = binomtest(k_old, old["of"]).proportion_ci(method="wilson")
            if k_new is None or not low - 1e-12 <= k_new / new["of"] <= high + 1e-12:
                out.append(f"{group_id}: {measure} passed {k_old} -> {k_new} of {old['of']}")
        for axis, median in old["nodes_median"].items():
            now_median = new["nodes_median"].get(axis)
            if now_median is None or abs(now_median - median) > 2.0:
                out.append(f"{group_id}: nodes_median.{axis} {median} -> {now_median}")
    return out


def test_the_group_comparison_sees_a_lost_third_of_the_seeds() -> None:
    golden = json.loads(GROUPS_GOLDEN_FILE.read_text(encoding="utf-8"))["groups"]
    group_id = next(g for g, v in sorted(golden.items()) if v["passed"]["paper"] == v["of"])
    changed = json.loads(json.dumps(golden))
    changed[group_id]["passed"]["paper"] -= 7
    changed[group_id]["nodes_median"]["roll"] += 3
    assert _group_differences(golden, changed) == [
        f"{group_id}: paper passed {golden[group_id]['of']} -> "
        f"{golden[group_id]['of'] - 7} of {golden[group_id]['of']}",
        f"{group_id}: nodes_median.roll {golden[group_id]['nodes_median']['roll']} -> "
        f"{golden[group_id]['nodes_median']['roll'] + 3}"]
    changed = json.loads(json.dumps(golden))
    changed[group_id]["passed"]["paper"] -= 1  # one seed: within the interval of 20/20
    assert _group_differences(golden, changed) == []


@pytest.mark.slow
def test_the_single_runs_match_the_golden_summary(paper_run: tuple[int, Path]) -> None:
    code, out = paper_run
    golden = json.loads(GOLDEN_FILE.read_text(encoding="utf-8"))
    assert _golden_differences(golden, key_figures(_summary(out))) == []
    assert code == 0


def test_the_golden_comparison_sees_a_changed_figure() -> None:
    golden = json.loads(GOLDEN_FILE.read_text(encoding="utf-8"))
    changed = json.loads(json.dumps(golden))
    run_id = sorted(changed["runs"])[0]
    run = changed["runs"][run_id]
    name = next(k for k, v in run["criteria"].items() if isinstance(v, float))
    run["criteria"][name] += 0.2 + 0.1 * abs(run["criteria"][name])
    run["status"] = "PASS" if run["status"] != "PASS" else "FAIL"
    assert _golden_differences(golden, changed) == [
        f"{run_id}: status {golden['runs'][run_id]['status']} -> {run['status']}",
        f"{run_id}: criteria.{name} {golden['runs'][run_id]['criteria'][name]:.4g} -> "
        f"{run['criteria'][name]:.4g}"]
    assert _golden_differences(golden, golden) == []


if __name__ == "__main__":
    # write the golden files from summaries: python THIS PAPER_SUMMARY [ROBUSTNESS_SUMMARY]
    # (the paper suite's summary of the main job and the robustness suite's)
    import sys

    summaries = [json.loads(Path(arg).read_text(encoding="utf-8")) for arg in sys.argv[1:]]
    single = key_figures(summaries[0])
    single.pop("groups")
    GOLDEN_FILE.write_text(json.dumps(single, indent=1, sort_keys=True) + "\n",
                           encoding="utf-8")
    groups = {g: v for summary in summaries for g, v in group_figures(summary).items()}
    GROUPS_GOLDEN_FILE.write_text(json.dumps({"groups": groups}, indent=1, sort_keys=True) + "\n",
                                  encoding="utf-8")
