"""``harness run``: fly a test card in-process, faster than real time, and judge it.

A run writes, into its output folder:

- ``telemetry.parquet``: every recorded signal, units in the column names;
- ``metrics.json``: verdict, abort reason, criteria and summary metrics (see DESIGN.md);
- ``card.yaml``: the card as flown (overrides applied);
- ``rates.png``, ``surfaces.png``, ``network.png``: paper-style plots.

A run that stops halfway (abort, exception, Ctrl-C) still writes a readable telemetry file
and a metrics file that says how it ended.
"""

from __future__ import annotations

import argparse
import json
import math
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from harness.cards import (
    Card,
    apply_overrides,
    criterion_windows_s,
    evaluate_criteria,
    load_card,
    parse_set_options,
    shipped_cards,
    window_mask,
)
from harness.cli import UserError
from harness.loop import ClosedLoop, ConfigError, controller_config
from harness.properties import AXES
from harness.record import TELEMETRY_FILE, write_telemetry

METRICS_FILE = "metrics.json"
CARD_FILE = "card.yaml"

_RATE_OF_AXIS = {"roll": "p", "pitch": "q", "yaw": "r"}


@dataclass(frozen=True)
class RunResult:
    """Outcome of one run; ``metrics`` is exactly what ``metrics.json`` holds."""

    card: str
    controller: str
    verdict: str
    abort_reason: str | None
    metrics: dict[str, Any]
    out_dir: Path | None


def resolve_card_path(name: str) -> Path:
    """A card file path, or the shipped card of that name (file stem)."""
    path = Path(name)
    if path.exists():
        return path
    shipped = shipped_cards()
    if name in shipped:
        return shipped[name]
    raise UserError(f"{name}: no such card file, and no shipped card of that name")


def summary_metrics(
    card: Card, tel: dict[str, np.ndarray], windows: dict[str, tuple[float, float]]
) -> dict[str, Any]:
    """Per-window tracking errors, node counts and saturation time of recorded telemetry."""
    t = tel["time_s"]
    max_error: dict[str, dict[str, float | None]] = {}
    for name, (start_s, end_s) in criterion_windows_s(card, windows).items():
        mask = window_mask(t, start_s, end_s)
        max_error[name] = {
            axis: (
                float(np.rad2deg(np.max(np.abs(tel[f"{_RATE_OF_AXIS[axis]}_err_radps"][mask]))))
                if mask.any()
                else None
            )
            for axis in AXES
        }
    nodes = {
        axis: {
            "max": int(np.max(tel[f"{axis}_node_count"])) if len(t) else 0,
            "final": int(tel[f"{axis}_node_count"][-1]) if len(t) else 0,
        }
        for axis in AXES
    }
    record_dt_s = 1.0 / card.record_rate_hz
    return {
        "max_error_dps": max_error,
        "node_count": nodes,
        "time_saturated_s": float(np.sum(tel["alloc_saturated"]) * record_dt_s),
    }


def _verdict(abort_reason: str | None, criteria: list[dict[str, Any]]) -> str:
    if abort_reason is not None:
        return "ABORTED"
    return "PASS" if all(c["passed"] for c in criteria) else "FAIL"


def _finite_or_none(value: float) -> float | None:
    return value if math.isfinite(value) else None


def run_card(
    card: Card,
    *,
    seed: int | None = None,
    out_dir: Path | None = None,
    progress: bool = False,
    plots: bool = True,
) -> RunResult:
    """Fly a card in-process and judge it (``duration_s`` counts the completed frames).

    Parameters
    ----------
    card : Card
        The test card.
    seed : int, optional
        Run seed; the card's seed when omitted.
    out_dir : Path, optional
        Folder for telemetry, metrics, the card copy and plots; nothing is written if None.
    progress : bool
        Show a progress bar.
    plots : bool
        Write the PNG plots (when ``out_dir`` is given).

    Raises
    ------
    UserError
        When the card asks for a controller setting that does not exist (nothing is run).
    """
    try:
        controller_config(card)
    except ConfigError as exc:
        raise UserError(f"{card.name}: {exc}") from None
    run_seed = card.seed if seed is None else seed
    started = time.perf_counter()
    loop: ClosedLoop | None = None
    abort_reason: str | None = None
    error_text: str | None = None
    try:
        loop = ClosedLoop(card, seed=run_seed)
        _fly(loop, progress)
        abort_reason = loop.abort_reason
    except KeyboardInterrupt:
        abort_reason = "interrupted (Ctrl-C)"
    except Exception as exc:  # a crash ends the run, never loses what was recorded
        abort_reason = f"crash: {type(exc).__name__}: {exc}"
        error_text = traceback.format_exc()
    wall_s = time.perf_counter() - started

    tel = loop.recorder.arrays() if loop is not None else {}
    flown_s = loop.time_s if loop is not None else 0.0
    windows = card.timeline_windows_s()
    if tel and len(tel["time_s"]):
        criteria = [vars(c) for c in evaluate_criteria(card, tel, windows)]
        summary = summary_metrics(card, tel, windows)
    else:
        criteria, summary = [], {"max_error_dps": {}, "node_count": {}, "time_saturated_s": 0.0}
    for c in criteria:
        c["value"] = _finite_or_none(float(c["value"]))
    metrics: dict[str, Any] = {
        "card": card.name,
        "controller": card.controller.mode,
        "seed": run_seed,
        "verdict": _verdict(abort_reason, criteria),
        "abort_reason": abort_reason,
        "criteria": criteria,
        **summary,
        "duration_s": flown_s,
        "wall_time_s": wall_s,
        "realtime_factor": flown_s / wall_s if wall_s > 0 else None,
        "trim": _trim_summary(loop),
        "events": [{"time_s": t, "text": text} for t, text in (loop.events if loop else [])],
    }
    if out_dir is not None:
        _write_outputs(Path(out_dir), card, loop, tel, metrics, error_text, plots)
    return RunResult(
        card=card.name,
        controller=card.controller.mode,
        verdict=metrics["verdict"],
        abort_reason=abort_reason,
        metrics=metrics,
        out_dir=Path(out_dir) if out_dir is not None else None,
    )


def _trim_summary(loop: ClosedLoop | None) -> dict[str, float] | None:
    if loop is None:
        return None
    trim = loop.trim
    return {
        "alpha_deg": math.degrees(trim.alpha_rad),
        "stab_deg": math.degrees(trim.stab_rad),
        "throttle_norm": trim.throttle_norm,
    }


def _fly(loop: ClosedLoop, progress: bool) -> None:
    if not progress:
        loop.run()
        return
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    columns = (TextColumn("{task.description}"), BarColumn(), TextColumn("{task.fields[t]:6.1f} s"),
               TimeRemainingColumn())  # fmt: skip
    with Progress(*columns, transient=True) as bar:
        task = bar.add_task(loop.card.name, total=loop.frame_count, t=0.0)
        chunk = max(loop.frame_count // 100, 1)
        while not loop.done:
            for _ in range(chunk):
                loop.step_frame()
            bar.update(task, completed=loop.frame, t=loop.time_s)


def _write_outputs(
    out_dir: Path,
    card: Card,
    loop: ClosedLoop | None,
    tel: dict[str, np.ndarray],
    metrics: dict[str, Any],
    error_text: str | None,
    plots: bool,
) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    if loop is not None:
        write_telemetry(out_dir / TELEMETRY_FILE, tel)
    (out_dir / CARD_FILE).write_text(
        yaml.safe_dump(
            card.model_dump(mode="json", by_alias=True, exclude_defaults=True), sort_keys=False
        )
    )
    if error_text is not None:
        (out_dir / "error.txt").write_text(error_text)
    tmp = out_dir / (METRICS_FILE + ".part")
    tmp.write_text(json.dumps(metrics, indent=2) + "\n")
    tmp.replace(out_dir / METRICS_FILE)
    if plots and loop is not None and tel:
        from harness.plots import write_run_plots

        limits = {
            name: (math.degrees(lim.min_rad), math.degrees(lim.max_rad))
            for name, lim in loop.model.limits.items()
        }
        title = f"{card.name} ({card.controller.mode})"
        write_run_plots(out_dir, tel, limits, card.timeline_windows_s(), title)


def run_card_file(
    card_path: str,
    out_dir: str | None,
    seed: int | None = None,
    overrides: dict[str, str] | None = None,
    plots: bool = True,
) -> dict[str, Any]:
    """Load, override and fly a card; the picklable entry point of process and Dask workers.

    Never raises for a problem inside the run: a bad card or a crash comes back as metrics
    with verdict ``ABORTED`` and the reason.

    Returns
    -------
    dict
        The run's metrics (what ``metrics.json`` holds).
    """
    try:
        card = load_card(card_path)
        if overrides:
            card = apply_overrides(card, overrides, source=str(card_path))
        result = run_card(card, seed=seed, out_dir=Path(out_dir) if out_dir else None, plots=plots)
        return result.metrics
    except UserError as exc:
        reason = f"bad input: {exc}"
    except Exception as exc:
        reason = f"crash: {type(exc).__name__}: {exc}"
    return {
        "card": Path(card_path).stem,
        "controller": None,
        "seed": seed,
        "verdict": "ABORTED",
        "abort_reason": reason,
        "criteria": [],
        "max_error_dps": {},
        "node_count": {},
        "time_saturated_s": 0.0,
        "duration_s": 0.0,
        "wall_time_s": 0.0,
        "realtime_factor": None,
    }


# --- command line ----------------------------------------------------------------------
def configure(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``harness run``."""
    parser.add_argument("card", help="card file, or the name of a shipped card")
    parser.add_argument("--out", required=True, type=Path, help="output folder")
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
        help="override a card field by dotted path, e.g. controller.mode=di (repeatable)",
    )  # fmt: skip
    parser.add_argument("--seed", type=int, default=None, help="run seed (default: the card's)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")


def main(args: argparse.Namespace) -> int:
    """Run ``harness run``: exit 0 PASS, 1 FAIL or ABORTED, 2 bad input."""
    path = resolve_card_path(args.card)
    card = load_card(path)  # a CardError is a UserError: one line, exit 2
    if args.overrides:
        card = apply_overrides(card, parse_set_options(args.overrides), source=str(path))
    result = run_card(
        card, seed=args.seed, out_dir=args.out, progress=not args.quiet, plots=not args.no_plots
    )
    if not args.quiet:
        _print_summary(result)
    return 0 if result.verdict == "PASS" else 1


def _print_summary(result: RunResult) -> None:
    m = result.metrics
    print(f"{result.card} [{result.controller}]: {result.verdict}", end="")
    print(f" ({result.abort_reason})" if result.abort_reason else "")
    for c in m["criteria"]:
        mark = "ok  " if c["passed"] else "FAIL"
        value = "nan" if c["value"] is None else f"{c['value']:.3g}"
        print(f"  {mark} {c['name']}: {value} {c['unit']} (limit {c['limit']:.3g})")
    rtf = m["realtime_factor"]
    print(
        f"  {m['duration_s']:.1f} s flown in {m['wall_time_s']:.2f} s"
        + (f" ({rtf:.0f}x real time)" if rtf else "")
    )
    if result.out_dir is not None:
        print(f"  results in {result.out_dir}")
