"""Notebook display of result objects: one HTML table builder and one number format.

Result objects (:class:`~nrotor.analysis.performance.Evaluation`,
:class:`~nrotor.analysis.simulation.SimulationResult`, :class:`~nrotor.controllability.result.DocResult`,
:class:`~nrotor.design.optimize.StudyResult`) give a short ``repr`` and an ``_repr_html_`` built here, so
that a notebook shows a table with units instead of a dataclass dump.

Examples
--------
>>> html_table([("hover time", 15.53, "min"), ("warnings", "none", "")], title="quad")
'<table><caption>quad</caption><tr><th>quantity</th><th>value</th><th>unit</th></tr><tr><td>hover time</td><td>15.53</td><td>min</td></tr><tr><td>warnings</td><td>none</td><td></td></tr></table>'
>>> fmt(0.000587392), fmt(None), fmt(float("nan")), fmt(1234.5)
('0.0005874', '-', '-', '1234')
"""

from __future__ import annotations

import html
import math
from typing import Iterable

__all__ = ["html_table", "fmt"]


def fmt(v, digits: int = 4) -> str:
    """A number with ``digits`` significant digits (``"-"`` for None or not finite); text as given."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, float)):
        return f"{v:.{digits}g}" if math.isfinite(float(v)) else "-"
    return str(v)


def html_table(rows: Iterable[tuple], title: str | None = None, header=("quantity", "value", "unit")) -> str:
    """An HTML table of ``(label, value, unit)`` rows (values through :func:`fmt`, text escaped)."""
    out = ["<table>"]
    if title:
        out.append(f"<caption>{html.escape(title)}</caption>")
    out.append("<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>")
    for row in rows:
        out.append("<tr>" + "".join(f"<td>{html.escape(fmt(c) if not isinstance(c, str) else c)}</td>"
                                    for c in row) + "</tr>")
    out.append("</table>")
    return "".join(out)
