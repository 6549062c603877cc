"""Paper-style plots of one run: rate tracking, surface positions, network contribution.

Plots are in degrees (radians inside the telemetry). Each function returns the figure; the
caller saves and closes it. The Agg backend is used so plots work on machines without a
screen.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from harness.properties import AXES, SURFACES  # noqa: E402

Telemetry = Mapping[str, np.ndarray]
Windows = Mapping[str, tuple[float, float]]

_RATE_OF_AXIS = {"roll": "p", "pitch": "q", "yaw": "r"}


def _shade(ax, windows: Windows) -> None:
    for start_s, end_s in windows.values():
        ax.axvspan(start_s, end_s, color="0.9", zorder=0)


def rate_tracking_figure(tel: Telemetry, windows: Windows, title: str) -> Figure:
    """Body rate, reference-model rate and pilot command per axis, deg/s."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    t = tel["time_s"]
    for ax, axis in zip(axes, AXES, strict=True):
        g = _RATE_OF_AXIS[axis]
        _shade(ax, windows)
        ax.plot(t, np.rad2deg(tel[f"{g}_cmd_radps"]), color="0.6", lw=1, ls=":", label="command")
        ax.plot(t, np.rad2deg(tel[f"{g}_ref_radps"]), color="k", lw=1.2, ls="--", label="reference")
        ax.plot(t, np.rad2deg(tel[f"{g}_radps"]), color="C0", lw=1.2, label="aircraft")
        ax.set_ylabel(f"{g} (deg/s)")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    return fig


def surfaces_figure(
    tel: Telemetry, limits_deg: Mapping[str, tuple[float, float]], windows: Windows, title: str
) -> Figure:
    """Position of every surface with its position limits, deg."""
    fig, axes = plt.subplots(4, 2, figsize=(9, 8), sharex=True)
    t = tel["time_s"]
    for ax, name in zip(axes.flat, SURFACES, strict=True):
        _shade(ax, windows)
        ax.plot(t, np.rad2deg(tel[f"{name}_cmd_rad"]), color="0.6", lw=0.8, ls=":", label="command")
        ax.plot(t, np.rad2deg(tel[f"{name}_pos_rad"]), color="C1", lw=1.1, label="position")
        if name in limits_deg:
            for bound in limits_deg[name]:
                ax.axhline(bound, color="C3", lw=0.8, ls="--")
        ax.set_ylabel(f"{name.replace('_', ' ')} (deg)", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="upper right", fontsize=7)
    fig.suptitle(title)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.tight_layout()
    return fig


def network_figure(tel: Telemetry, windows: Windows, title: str) -> Figure:
    """Network output (deg/s^2) and node count per axis."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    t = tel["time_s"]
    for ax, axis in zip(axes, AXES, strict=True):
        _shade(ax, windows)
        ax.plot(t, np.rad2deg(tel[f"{axis}_net_out_radps2"]), color="C2", lw=1.1)
        ax.set_ylabel(f"{axis} net (deg/s²)", color="C2")
        count = ax.twinx()
        count.step(t, tel[f"{axis}_node_count"], where="post", color="C4", lw=1.0)
        count.set_ylabel("nodes", color="C4")
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    return fig


def write_run_plots(
    out_dir: Path,
    tel: Telemetry,
    limits_deg: Mapping[str, tuple[float, float]],
    windows: Windows,
    title: str,
) -> list[Path]:
    """Write ``rates.png``, ``surfaces.png`` and ``network.png`` of one run.

    Returns
    -------
    list of Path
        The files written (none when the telemetry has no rows).
    """
    if len(tel.get("time_s", ())) == 0:
        return []
    figures = {
        "rates.png": rate_tracking_figure(tel, windows, title),
        "surfaces.png": surfaces_figure(tel, limits_deg, windows, title),
        "network.png": network_figure(tel, windows, title),
    }
    paths = []
    for name, fig in figures.items():
        path = Path(out_dir) / name
        fig.savefig(path, dpi=90)
        plt.close(fig)
        paths.append(path)
    return paths
