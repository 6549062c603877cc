"""``harness benchmark`` flown for real on a tiny quick subset: the four shipped laws and
three laws written outside the repository (one sound, one that returns NaN commands and one
that returns too few commands mid-flight), resumed, reused from the reference cache,
compared, its page opened in headless chromium; and the bad inputs that must be refused with
one line before anything is flown."""

from __future__ import annotations

import json
import os
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest

from harness.batch.benchmark import run_benchmark
from harness.batch.benchmark.caseset import CASES_DIR, load_case_set

# pytest-xdist's --dist loadgroup: this module's tests on one worker, its module fixture made once
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("test_benchmark_flight")]

LAWS = '''
import math
from adaptive.indi import indi_law
from adaptive.law import LawOutput


def make(model, dt_s, params):
    return indi_law(model, dt_s, params)


class _Broken:
    """INDI until 12 s, then commands it cannot fly."""

    def __init__(self, law, bad):
        self._law, self._bad = law, bad
        self.internals = law.internals

    def parameters(self):
        return self._law.parameters()

    def reset(self):
        self._law.reset()

    def set_parameters(self, values):
        self._law.set_parameters(values)

    def step(self, meas, cmd):
        out = self._law.step(meas, cmd)
        if meas.time_s < 12.0:
            return out
        return LawOutput(self._bad(out.surface_cmd_rad), out.internals)


def nan_law(model, dt_s, params):
    return _Broken(indi_law(model, dt_s, params), lambda c: (math.nan,) * len(c))


def short_law(model, dt_s, params):
    return _Broken(indi_law(model, dt_s, params), lambda c: tuple(c[:5]))


def raising(model, dt_s, params):
    raise RuntimeError("no law today")


def not_a_law(model, dt_s, params):
    return 42
'''

OUTSIDE = ["laws.py:make", "laws.py:nan_law", "laws.py:short_law"]
def _tiny_case_set(folder: Path) -> Path:
    """The shipped manifest with 30 s runs and one case (S1): one run and its twin a law."""
    folder.mkdir()
    text = (CASES_DIR / "v1" / "manifest.yaml").read_text()
    assert "\nduration_s: 60 " in text
    (folder / "manifest.yaml").write_text(text.replace("\nduration_s: 60 ", "\nduration_s: 30 "))
    shutil.copy(CASES_DIR / "v1" / "S1.yaml", folder / "S1.yaml")
    return folder


@pytest.fixture(scope="module")
def flown(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    root = tmp_path_factory.mktemp("bench")
    (root / "laws.py").write_text(LAWS)
    cases = load_case_set(folder=_tiny_case_set(root / "cases"))
    old = os.environ.get("HARNESS_BENCHMARK_CACHE")
    os.environ["HARNESS_BENCHMARK_CACHE"] = str(root / "cache")
    try:
        kwargs = dict(quick=True, workers=2, progress=False, cases=cases, base_dir=root)
        results, code = run_benchmark(OUTSIDE, root / "out", **kwargs)
        again, code_again = run_benchmark(OUTSIDE, root / "out", **kwargs)
        cached, code_cached = run_benchmark(OUTSIDE[:1], root / "out2", **kwargs)
    finally:
        if old is None:
            os.environ.pop("HARNESS_BENCHMARK_CACHE", None)
        else:
            os.environ["HARNESS_BENCHMARK_CACHE"] = old
    return {"root": root, "results": results, "code": code, "again": again,
            "code_again": code_again, "cached": cached, "code_cached": code_cached}


def test_every_law_is_scored_with_the_reference_rows(flown: dict[str, Any]) -> None:
    results = flown["results"]
    assert flown["code"] == 0
    names = [law["name"] for law in results["laws"]]
    assert names == ["di", "di+rbf", "di+sorbfn", "indi", *OUTSIDE]
    assert [law["reference"] for law in results["laws"]] == [True] * 4 + [False] * 3
    assert results["laws"][4]["parameters"], "the outside law's parameters are recorded"
    assert results["case_set"]["sha256"] and results["harness"]["version"]
    by_law: dict[str, list[dict[str, Any]]] = {}
    for record in results["runs"]:
        by_law.setdefault(record["law"], []).append(record)
    assert {law: len(v) for law, v in by_law.items()} == dict.fromkeys(names, 2)
    for record in results["runs"]:
        assert record["status"] != "ERROR", record
        assert (flown["root"] / "out" / record["card"]).is_file()
        assert (flown["root"] / "out" / record["telemetry"] / "telemetry.parquet").is_file()
    sound = by_law["laws.py:make"]
    assert all(r["survived"] for r in sound)
    assert any(c["name"] == "K4_roll" for c in sound[0]["criteria"])


def test_a_law_returning_nan_or_too_few_commands_fails_its_runs_with_the_reason(
        flown: dict[str, Any]) -> None:
    runs = {(r["law"], r["twin"]): r for r in flown["results"]["runs"]}
    nan = runs[("laws.py:nan_law", False)]
    short = runs[("laws.py:short_law", False)]
    assert nan["status"] == "ABORTED" and not nan["passed"]
    assert "not finite" in nan["reason"]
    assert short["status"] == "ABORTED" and "5 surface commands, expected 6" in short["reason"]
    agg = flown["results"]["aggregates"]
    assert agg["cases"]["laws.py:nan_law"]["S1"]["survival"]["passed"] == 0
    assert {a["law"] for a in agg["aborts"]} >= {"laws.py:nan_law", "laws.py:short_law"}
    assert not agg["host_errors"]


def test_resume_flies_nothing_again_and_the_cache_serves_the_reference_rows(
        flown: dict[str, Any]) -> None:
    assert flown["code_again"] == 0 and flown["again"]["flown_now"] == 0
    assert flown["again"]["aggregates"]["cases"] == flown["results"]["aggregates"]["cases"]
    # a new folder: only the outside law is flown, the shipped laws come from the cache
    assert flown["code_cached"] == 0 and flown["cached"]["flown_now"] == 2
    first = {(r["law"], r["run_id"]): r["criteria"] for r in flown["results"]["runs"]}
    for record in flown["cached"]["runs"]:
        assert record["criteria"] == first[(record["law"], record["run_id"])]


def test_junit_has_one_test_per_law_and_case(flown: dict[str, Any]) -> None:
    tree = ET.parse(flown["root"] / "out" / "junit.xml")
    cases = [(s.get("name"), c.get("name")) for s in tree.getroot() for c in s.iter("testcase")]
    assert cases == [(law, "S1") for law in ["di", "di+rbf", "di+sorbfn", "indi", *OUTSIDE]]
    nan_case = [c for s in tree.getroot() if s.get("name") == "laws.py:nan_law"
                for c in s.iter("testcase")][0]
    # each law's suite says the track it was scored on (passive unless --track informed)
    assert {p.get("value") for p in tree.getroot().iter("property")
            if p.get("name") == "track"} == {"passive"}
    assert nan_case.find("failure") is not None


def _harness(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, *args: str,
             cwd: Path) -> tuple[int, str, str]:
    """``harness benchmark ARGS`` through the real command line in this process, run in
    ``cwd``: its exit code, stdout and stderr."""
    from harness.cli import main

    monkeypatch.chdir(cwd)
    capsys.readouterr()
    code = main(["benchmark", *args])
    out, err = capsys.readouterr()
    return code, out, err


def test_compare_refuses_another_case_set_in_one_line(
        flown: dict[str, Any], capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    root = flown["root"]
    code, out, err = _harness(capsys, monkeypatch, "--compare", "out", "out2", cwd=root)
    assert code == 0, err
    assert out.startswith("case set v1 ")
    other = root / "other"
    other.mkdir(exist_ok=True)
    data = json.loads((root / "out" / "results.json").read_text())
    data["case_set"]["sha256"] = "0" * 64
    (other / "results.json").write_text(json.dumps(data))
    code, _, err = _harness(capsys, monkeypatch, "--compare", "out", "other", cwd=root)
    assert code == 2
    assert err.count("\n") == 1 and "different case sets" in err
    code, _, err = _harness(capsys, monkeypatch, "--compare", "out", "nowhere", cwd=root)
    assert code == 2 and err.count("\n") == 1


@pytest.mark.parametrize(("law", "says"), [
    ("nosuch", "unknown law"),
    ("laws.py:raising", "no law today"),
    ("laws.py:not_a_law", "did not return a control law"),
    ("missing.py:make", "no file"),
])
def test_bad_laws_are_refused_in_one_line_before_anything_is_written(
        flown: dict[str, Any], law: str, says: str, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    root = flown["root"]
    out = root / f"refused-{abs(hash(law))}"
    code, _, err = _harness(capsys, monkeypatch, "--quick", "--law", law, "--out", str(out),
                            cwd=root)
    assert code == 2, err
    assert err.count("\n") == 1 and says in err, err
    assert not out.exists()


def test_the_leaderboard_renders_in_headless_chromium_without_console_errors(
        flown: dict[str, Any], chromium: Any, tmp_path: Path) -> None:
    page = chromium.open(flown["root"] / "out" / "leaderboard.html")
    assert page.console == []
    assert page.rendered == "yes"          # the page's script ran to its end
    assert "<h2>Cases x laws</h2>" in page.dom
    for law in ["di+sorbfn", "indi", *OUTSIDE]:
        assert f"<th>{law}</th>" in page.dom
    assert 'href="runs/' in page.dom and "harness run cards/" in page.dom
    # the check can fail: a page with a script error shows on the console
    bad = tmp_path / "bad.html"
    bad.write_text("<html><body><script>undefinedFunction();</script></body></html>")
    assert any("undefinedFunction" in line for line in chromium.open(bad).console)


def test_a_local_dask_cluster_gives_the_process_pools_aggregates(flown: dict[str, Any]) -> None:
    from dask.distributed import LocalCluster

    root = flown["root"]
    cases = load_case_set(folder=root / "cases")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        results, code = run_benchmark(OUTSIDE[:1], root / "dask", quick=True, reference=False,
                                      scheduler=cluster.scheduler_address, progress=False,
                                      cases=cases, base_dir=root)
    assert code == 0 and "Dask" in results["executor"] and results["flown_now"] == 2
    law = OUTSIDE[0]
    assert results["aggregates"]["cases"][law] == flown["results"]["aggregates"]["cases"][law]
    pool_runs = {r["run_id"]: r for r in flown["results"]["runs"] if r["law"] == law}
    for record in results["runs"]:
        assert record["criteria"] == pool_runs[record["run_id"]]["criteria"]


def test_an_interrupted_benchmark_flies_only_what_is_missing(flown: dict[str, Any],
                                                             monkeypatch: pytest.MonkeyPatch
                                                             ) -> None:
    root = flown["root"]
    monkeypatch.setenv("HARNESS_BENCHMARK_CACHE", str(root / "cache"))
    out = root / "out2"
    slug = flown["cached"]["laws"][4]["slug"]
    lost = sorted((out / "runs" / slug).glob("*.json"))[0]
    lost.unlink()   # as if the benchmark had stopped before this run finished
    results, code = run_benchmark(OUTSIDE[:1], out, quick=True, workers=2, progress=False,
                                  cases=load_case_set(folder=root / "cases"), base_dir=root)
    assert code == 0 and results["flown_now"] == 1 and lost.is_file()
    assert results["aggregates"]["cases"] == flown["cached"]["aggregates"]["cases"]
