"""The benchmark's case set and its scoring, without flying: the 26 cases of the design as
cards, every composed run a card the harness accepts, the published seed's draws, and the
numbers of harness.analysis.benchmark_scores against independent computations."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

from harness.analysis.benchmark_scores import (
    case_class,
    dominance,
    holm,
    median_interval,
    normalized,
    worst_passing_severity,
)
from harness.analysis.stats import wilson_interval
from harness.batch.benchmark import _results as benchmark_results
from harness.batch.benchmark import caseset, list_lines
from harness.batch.benchmark.aggregate import aggregate
from harness.batch.benchmark.caseset import (
    CASES_DIR,
    compose_card,
    draw,
    load_case_set,
    plan_runs,
    task_band_dps,
    twin_id,
)
from harness.batch.benchmark.runner import Law
from harness.core.cards import load_card
from harness.errors import UserError
from harness.report.leaderboard import render_leaderboard

#: The cases of the design notes' table (BENCHMARK.md), in its order.
DESIGN_CASES = ("A1 A2 A3 A4 A5 A6 A7 A8 A9 S1 S2 S3 S4 D1 D2 D3 D4 D5 D6 M1 M2 M3 "
                "C1 C2 C3 C4").split()


def test_the_case_set_holds_the_designs_26_cases_each_citing_its_motivation() -> None:
    cases = load_case_set()
    assert sorted(c.id for c in cases.cases) == sorted(DESIGN_CASES)
    for case in cases.cases:
        assert case.motivation.strip(), case.id
        assert "[S" in case.motivation or "[P]" in case.motivation or "[H]" in case.motivation \
            or "GTM" in case.motivation or "GUAM" in case.motivation, case.id


def test_every_composed_run_is_a_card_the_harness_flies(tmp_path: Path) -> None:
    cases = load_case_set()
    plans = list(plan_runs(cases, quick=True))
    # every case once in the quick subset, and the full run has more seeds of each
    assert {p.case for p in plans if not p.twin} == set(DESIGN_CASES)
    full = list(plan_runs(cases, quick=False))
    assert len(full) > len(plans)
    chosen = plans + [p for p in full if p.seed_index == cases.manifest.seeds - 1]
    import yaml

    for plan in chosen:
        path = tmp_path / f"{plan.run_id}.yaml"
        path.write_text(yaml.safe_dump(plan.card), encoding="utf-8")
        card = load_card(path)
        assert card.duration_s == cases.manifest.duration_s
        if plan.twin:
            assert not card.faults and not card.gyro_faults and not card.disturbances
            assert not card.plant_faults and not card.plant.derivative_scales


def test_the_published_seed_gives_every_case_the_same_seeds_and_onsets() -> None:
    m = load_case_set().manifest
    a, b = draw(m, "FC1", "T1", 3, "A1"), draw(m, "FC1", "T1", 3, "D6")
    assert (a.run_seed, a.onset_s) == (b.run_seed, b.onset_s)
    assert a.magnitude_factor != b.magnitude_factor
    assert draw(m, "FC1", "T1", 3, "A1") == a
    assert abs(a.onset_s - m.onset_s) <= m.onset_jitter_s
    assert abs(a.magnitude_factor - 1) <= m.magnitude_jitter
    onsets = {draw(m, "FC1", "T1", k, "A1").onset_s for k in range(m.seeds)}
    assert len(onsets) == m.seeds


def test_fault_times_are_from_the_onset_and_magnitudes_jittered() -> None:
    cases = load_case_set()
    case = cases.case("A1")
    plan = compose_card(cases, case, "FC1", "T1", 0)
    fault = plan.card["faults"][0]
    assert fault["start_s"] == pytest.approx(plan.draw.onset_s)
    assert fault["end_s"] == pytest.approx(plan.draw.onset_s + 40)
    assert fault["angle_deg"] == pytest.approx(-10 * plan.draw.magnitude_factor)
    sev = compose_card(cases, case, "FC1", "T1", 0, severity=-20)
    assert sev.card["faults"][0]["angle_deg"] == -20
    # the tasks' band: 15 % of the 30 deg/s doublets, the paper's 1 deg/s for 5 deg/s
    assert task_band_dps(cases.manifest.tasks["T1"]) == pytest.approx(4.5)
    assert task_band_dps(cases.manifest.tasks["T2"]) == pytest.approx(1.0)
    k4 = [c for c in plan.card["criteria"] if c["name"] == "K4_roll"][0]
    assert k4["limit_dps"] == pytest.approx(4.5)
    assert k4["window"]["start_s"] == pytest.approx(plan.draw.onset_s + 10)


def test_damage_cases_change_mass_and_derivatives_at_the_onset_not_from_the_trim() -> None:
    cases = load_case_set()
    for case in cases.cases:
        plan = compose_card(cases, case, case.conditions[0], case.tasks[0], 0)
        # no case scales the plant from the trim: every damage starts at its onset
        assert not plan.card.get("plant", {}).get("derivative_scales"), case.id
        for fault in plan.card.get("plant_faults", []):
            assert fault["start_s"] == pytest.approx(plan.draw.onset_s), case.id
    for cid in ("D4", "D5"):
        plan = compose_card(cases, cases.case(cid), "FC1", cases.case(cid).tasks[0], 0)
        kinds = {f["kind"] for f in plan.card["plant_faults"]}
        assert kinds == {"aero", "mass"}, cid
        mass = next(f for f in plan.card["plant_faults"] if f["kind"] == "mass")
        assert all(pm["weight_lbs"] < 0 and pm["y_in"] < 0 for pm in mass["point_masses"])
    sev = compose_card(cases, cases.case("D3"), "FC1", "T1", 0, severity=0.15)
    assert sev.card["plant_faults"][0]["derivative_scales"]["Cnb"] == 0.15


def test_the_hash_changes_with_any_card_and_unknown_names_are_refused(tmp_path: Path) -> None:
    folder = tmp_path / "v1"
    shutil.copytree(CASES_DIR / "v1", folder)
    before = load_case_set(folder=folder).sha256
    assert before == load_case_set().sha256
    path = folder / "S1.yaml"
    path.write_text(path.read_text().replace("bias_dps: 2", "bias_dps: 3"))
    assert load_case_set(folder=folder).sha256 != before
    path.write_text(path.read_text().replace("conditions: [FC1]", "conditions: [FC9]"))
    with pytest.raises(UserError, match="FC9"):
        load_case_set(folder=folder)


def test_the_shipped_version_is_its_published_freeze_and_a_changed_one_is_refused(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert load_case_set().frozen
    assert "case set v1 (frozen) " in list_lines(load_case_set(), quick=True)[0]
    folder = tmp_path / "v1"
    shutil.copytree(CASES_DIR / "v1", folder)
    path = folder / "S1.yaml"
    path.write_text(path.read_text().replace("bias_dps: 2", "bias_dps: 3"))
    assert not load_case_set(folder=folder).frozen  # another folder: read, marked not frozen
    monkeypatch.setattr(caseset, "CASES_DIR", tmp_path)  # the shipped v1, edited
    with pytest.raises(UserError, match=r"differ from its published freeze .*\(cases/v2\)"):
        load_case_set()


def test_list_names_every_case_and_what_is_not_flown() -> None:
    text = "\n".join(list_lines(load_case_set(), quick=True))
    for cid in DESIGN_CASES:
        assert f"\n  {cid} " in text
    for line in ("  T2:", "  T5:", "  K10:"):  # the compensatory pilot flies them
        found = next(x for x in text.splitlines() if x.startswith(line))
        assert "not in v1" not in found, found
    k9 = next(line for line in text.splitlines() if line.startswith("  K9:"))
    assert "full run only" in k9 and "not in v1" not in k9


def _wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


@pytest.mark.parametrize(("k", "n"), [(20, 20), (17, 20), (0, 20), (1, 1), (5, 9)])
def test_wilson_interval_is_the_score_interval(k: int, n: int) -> None:
    assert wilson_interval(k, n) == pytest.approx(_wilson(k, n), abs=1e-12)


def test_case_class_follows_the_interval_bounds() -> None:
    assert case_class(20, 20, 0.8).verdict == "PASS"       # lower 0.839
    assert case_class(19, 20, 0.8).verdict == "INCONCLUSIVE"
    assert case_class(10, 20, 0.8).verdict == "FAIL"       # upper 0.70
    assert case_class(0, 0, 0.8).verdict == "INCONCLUSIVE"


def test_normalized_inverts_minimums_and_median_interval_uses_order_statistics() -> None:
    assert normalized(2.0, 4.0) == 0.5
    assert normalized(12.0, 6.0, at_least=True) == 0.5
    assert math.isnan(normalized(None, 1.0))
    med, lo, hi = median_interval([float(v) for v in range(1, 21)])
    assert (med, lo, hi) == (10.5, 6.0, 15.0)   # x(6), x(15): the n = 20 binomial ranks


def test_worst_passing_severity_stops_at_the_first_failing_level() -> None:
    levels = [(-2, 5, 5), (-5, 5, 5), (-10, 4, 5), (-15, 1, 5), (-20, 5, 5)]
    assert worst_passing_severity(levels, 0.8) == -10
    assert worst_passing_severity([(1.0, 0, 5), (0.5, 5, 5)], 0.8, "higher") is None


def test_dominance_is_a_paired_sign_test_with_holm() -> None:
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    runs = [f"r{i}" for i in range(30)]
    outcomes = {"good": dict.fromkeys(runs, True),
                "bad": {r: i < 5 for i, r in enumerate(runs)},
                "same": dict.fromkeys(runs, True)}
    tests = {(t.a, t.b): t for t in dominance(outcomes)}
    assert tests[("good", "bad")].winner == "good"
    assert tests[("good", "bad")].a_only == 25 and tests[("good", "bad")].b_only == 0
    assert tests[("good", "same")].winner is None and tests[("good", "same")].p_value == 1.0


def test_the_pilot_tasks_compose_a_pilot_section_and_t5_flies_each_gain_scale() -> None:
    cases = load_case_set()
    m = cases.manifest
    plan = compose_card(cases, cases.case("D1"), "FC1", "T2", 0)
    pilot = plan.card["pilot"]
    engaged_s = plan.draw.onset_s + m.windows["W_tr"][1]
    assert pilot["axis"] == "pitch" and pilot["delay_s"] == 0.3
    assert pilot["gain_per_deg"] == 0.05 and not any(plan.card["stick"].values())
    starts = [s["start_s"] for s in pilot["attitude_deg"]]
    assert starts[0] == pytest.approx(engaged_s) and starts[1] - starts[0] == pytest.approx(10)
    assert all(s <= m.duration_s - 6 for s in starts) and "every_s" not in pilot["attitude_deg"][0]
    full = [p for p in plan_runs(cases, quick=False) if p.task == "T5" and p.seed_index == 0]
    a1 = [p for p in full if p.case == "A1" and not p.twin]
    assert [(p.gain_scale, p.card["pilot"]["gain_per_deg"]) for p in a1] == [
        (1.0, 0.05), (2.0, 0.1), (4.0, 0.2)]
    assert [p.run_id.rsplit(".", 1)[1] for p in a1] == ["g1", "g2", "g4"]
    twins = {p.run_id for p in full if p.twin}
    assert {twin_id(p, cases) for p in a1} <= twins  # each scale has its own twin
    assert {p.case for p in full if not p.twin} == {"A1", "D1"}


def test_a_bad_pilot_in_the_manifest_is_refused_in_one_line(tmp_path: Path) -> None:
    folder = tmp_path / "v1"
    shutil.copytree(CASES_DIR / "v1", folder)
    before = load_case_set(folder=folder).sha256
    path = folder / "manifest.yaml"
    text = path.read_text()
    path.write_text(text.replace("gain_scales: [1, 2, 4]", "gain_scales: [1, 2, 3]"))
    assert load_case_set(folder=folder).sha256 != before  # the gain probe is in the hash
    path.write_text(text.replace("delay_s: 0.3", "delay_s: -0.3", 1))
    with pytest.raises(UserError, match=r"manifest.yaml: tasks\.T2\.pilot\.delay_s: ") as exc:
        load_case_set(folder=folder)
    assert "\n" not in str(exc.value)


def _probe_record(scale: float, k: int, passed: bool, pitch_rms: float) -> dict:
    return {"law": "x", "run_id": f"A1.FC1.T5.s{k:02d}.g{scale:g}", "case": "A1",
            "condition": "FC1", "task": "T5", "seed_index": k, "twin": False,
            "severity": None, "gain_scale": scale, "status": "PASS" if passed else "FAIL",
            "survived": True, "passed": passed, "reason": None, "cpu_time_s": 1.0,
            "duration_s": 60.0, "telemetry": None, "command": "",
            "criteria": [{"name": "K4_pitch_rms", "kind": "rms_error", "value": pitch_rms,
                          "limit": 1.0, "passed": True, "gate": False}]}


def test_the_gain_probe_reports_the_largest_passing_scale_and_the_x2_over_x1_ratio() -> None:
    cases = load_case_set()
    records = []
    for k in range(5):
        records.append(_probe_record(1.0, k, True, 0.2))
        records.append(_probe_record(2.0, k, True, 0.2 * (2.0 if k < 4 else 3.0)))
        records.append(_probe_record(4.0, k, k == 0, 1.5))
    agg = aggregate(cases, records, ["x"])
    probe = agg["cases"]["x"]["A1"]["gain_probe"]
    assert [(lv["gain_scale"], lv["passed"], lv["of"]) for lv in probe["levels"]] == [
        (1.0, 5, 5), (2.0, 5, 5), (4.0, 1, 5)]
    assert probe["largest_passing"] == 2.0
    pitch = probe["ratio"]["pitch"]
    assert pitch["median"] == pytest.approx(2.0) and pitch["high"] == pytest.approx(3.0)
    assert (pitch["within_limit"], pitch["of"]) == (4, 5)
    # only the x1 runs are the case's own runs; the probes are reported apart
    assert agg["cases"]["x"]["A1"]["runs"] == 5
    assert agg["cases"]["x"]["D1"]["gain_probe"] is None
    # the page's gain-probe table: the levels, the largest passing scale and the ratio
    law = Law("x", "x", "x", (), False)
    html = render_leaderboard(benchmark_results(cases, [law], records, False, "process", 0, 0.0,
                                                "passive"))
    row = html[html.index("K10 gain probe"):]
    assert "x1: 5/5 x2: 5/5 x4: 1/5" in row and "<td>x2</td>" in row and "4/5 &lt;= 2.5" in row
