"""The report's HTML and figure helpers: escaping, number format, page, table, an embedded PNG.

Shared by every report page (:mod:`harness.report`, :mod:`harness.report.campaign`) and the
analysis sections (:mod:`harness.report.hq`, :mod:`harness.report.margins`,
:mod:`harness.report.adaptation`).
"""

from __future__ import annotations

import base64
import html
import io
import math
from collections.abc import Iterable, Sequence

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

#: zlib level of every PNG the harness writes (a run's plots, the report's figures): 1 encodes
#: several times faster than PIL's default 6, for files about a tenth larger, the same pixels
#: (measured on ``paper_stab_lock``'s plots; the paper suite report's 40 figures encode in
#: 3.3 s against 5.2 s on a shared 2-core machine, 4.7 MB against 4.4 MB).
PNG_COMPRESSION_LEVEL = 1
RAD_TO_DEG = 180.0 / math.pi
#: Rate, reference, command and error columns per axis (telemetry names, harness.columns).
RATE_LETTER = {"roll": "p", "pitch": "q", "yaw": "r"}
#: Most points drawn per line (about two per pixel column of a report figure); longer
#: records are thinned for the figures only (:func:`envelope`).
MAX_PLOT_POINTS = 2000
FIGURE_DPI = 80

STYLE = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:1.5em;
color:#1a1a1a;max-width:1400px}
h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;padding-bottom:.2em;
margin-top:1.8em}h3{font-size:1.05em}
table{border-collapse:collapse;margin:.5em 0;font-size:.85em}
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:right;vertical-align:top}
th{background:#f0f0f0}td.l,th.l{text-align:left}
.PASS,.HOLDS,.ok,.improved{background:#d9f2d9}.FAIL,.regressed,.missing{background:#f8d0d0}
.ABORTED{background:#fde3c0}.ERROR{background:#e0c0f0}.CANNOT,.UNCHECKED{background:#eee}
.DOES{background:#f8d0d0}.new{background:#e6eefa}.MARGINAL{background:#fff3c4}
.muted{color:#666}.small{font-size:.8em}
img{width:100%;max-width:1100px;height:auto;border:1px solid #ddd;margin:.3em 0}
pre{background:#f6f6f6;padding:.5em;overflow-x:auto;font-size:.8em}
code{background:#f3f3f3;padding:0 .2em}
"""


def esc(value: object) -> str:
    """HTML-escape any value's text.

    Parameters
    ----------
    value : object
        Anything; its ``str`` is escaped, quotes included.

    Returns
    -------
    str
    """
    return html.escape(str(value), quote=True)


def fmt(value: object, digits: int = 3) -> str:
    """A number for a table: ``digits`` significant figures, ``-`` for None.

    Parameters
    ----------
    value : object
        The value: None gives ``-``, booleans ``yes``/``no``, ints their digits, whole
        floats below 1e6 without a decimal point, other floats ``digits`` significant
        figures (``NaN``, ``inf``, ``-inf`` as such); anything else its ``str``.
    digits : int
        Significant figures of a float.

    Returns
    -------
    str
    """
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "NaN"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        if value == int(value) and abs(value) < 1e6:
            return str(int(value))
        return f"{value:.{digits}g}"
    return str(value)


def page(title: str, body: Iterable[str]) -> str:
    """A complete self-contained HTML page.

    Parameters
    ----------
    title : str
        Page title (escaped).
    body : iterable of str
        HTML fragments, one line each.

    Returns
    -------
    str
    """
    return (
        "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'/>"
        f"<title>{esc(title)}</title><style>{STYLE}</style></head><body>\n"
        + "\n".join(body)
        + "\n</body></html>\n"
    )


def table(headers: Sequence[str], rows: Iterable[Sequence[str]], *, left: int = 1) -> str:
    """An HTML table; cells are already-escaped HTML; the first ``left`` columns align left.

    A cell may be a ``(html, css_class)`` pair to color it.

    Parameters
    ----------
    headers : sequence of str
        Header cells (HTML).
    rows : iterable of sequence
        Rows of cells: HTML strings or ``(html, css_class)`` pairs.
    left : int
        Number of leading columns aligned left.

    Returns
    -------
    str
    """
    out = ["<table><tr>"]
    out += [f"<th class='{'l' if i < left else ''}'>{h}</th>" for i, h in enumerate(headers)]
    out.append("</tr>")
    for row in rows:
        out.append("<tr>")
        for i, cell in enumerate(row):
            text, css = cell if isinstance(cell, tuple) else (cell, "")
            classes = " ".join(c for c in ("l" if i < left else "", css) if c)
            out.append(f"<td class='{classes}'>{text}</td>")
        out.append("</tr>")
    out.append("</table>")
    return "".join(out)


def figure(width_in: float, height_in: float, *, constrained: bool = True) -> Figure:
    """A matplotlib figure drawn off-screen (no pyplot, no global state).

    Parameters
    ----------
    width_in, height_in : float
        Size, inches (:data:`FIGURE_DPI`).
    constrained : bool
        Constrained layout (matplotlib places every label; it costs about as much as
        drawing the figure again); False for figures that set their own margins (the suite
        figures, through :func:`_finish`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(width_in, height_in), dpi=FIGURE_DPI,
                 layout="constrained" if constrained else None)
    FigureCanvasAgg(fig)
    return fig


def png_img(fig: Figure, alt: str) -> str:
    """An ``<img>`` element holding the figure as an embedded base64 PNG.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    alt : str
        Alternative text.

    Returns
    -------
    str
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=FIGURE_DPI,
                pil_kwargs={"compress_level": PNG_COMPRESSION_LEVEL})
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return f"<img alt='{esc(alt)}' src='data:image/png;base64,{data}'/>"


