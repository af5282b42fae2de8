"""Leaf pieces of vib's HTML pages: a table, a figure element, a figure written as PNG.

The report (:mod:`vib.report`) and the sections the optimisation and the uncertainty study
add to it (:mod:`vib.optimize_report`, :mod:`vib.uncertainty_report`) share them, so every
table is aligned and every PNG is encoded the same way. Standard library at import;
matplotlib and Pillow only when a figure is written.
"""

from __future__ import annotations

import html
import io
import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from vib.errors import ReportError
from vib.fileio import atomic_write_bytes

if TYPE_CHECKING:
    from matplotlib.figure import Figure

NUMERIC = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def table(head: Sequence[str], rows: Sequence[Sequence[str]], *, cls: str = "") -> str:
    """An HTML table of plain-text cells; numbers and the headers of number columns right-aligned.

    ``cls`` is a class of the wrapping ``div`` (e.g. ``comparison``: a sticky first column).
    """

    def number(text: str) -> bool:
        return bool(NUMERIC.match(text.strip()))

    def cell(text: str, tag: str, right: bool) -> str:
        attr = ' class="n"' if right else ""
        return f"<{tag}{attr}>{html.escape(text)}</{tag}>"

    numeric = []
    for j in range(len(head)):
        column = [r[j] for r in rows if j < len(r) and r[j].strip() not in ("", "-")]
        numeric.append(bool(column) and all(number(c) for c in column))
    classes = " ".join(["scroll", *([cls] if cls else [])])
    lines = [f'<div class="{classes}"><table>']
    lines.append("<tr>" + "".join(cell(h, "th", numeric[j]) for j, h in enumerate(head)) + "</tr>")
    lines += ["<tr>" + "".join(cell(c, "td", number(c)) for c in row) + "</tr>" for row in rows]
    lines.append("</table></div>")
    return "\n".join(lines)


def figure_html(name: str, alt: str) -> str:
    """An image with ``alt`` as its alternative text and its caption."""
    return (f'<figure><img src="{html.escape(name)}" alt="{html.escape(alt)}">'
            f"<figcaption>{html.escape(alt)}</figcaption></figure>")


def png_bytes(fig: Figure) -> bytes:
    """``fig`` as PNG: one draw of its Agg canvas, encoded by Pillow.

    ``Figure.savefig`` draws a constrained-layout figure twice (once to lay it out, once to
    render it); one ``canvas.draw()`` does both, about half the time for the same pixels.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    canvas.draw()  # type: ignore[no-untyped-call]  # matplotlib leaves it unannotated
    width, height = canvas.get_width_height(physical=True)
    image = Image.frombuffer("RGBA", (width, height), canvas.buffer_rgba(),  # type: ignore[no-untyped-call]
                             "raw", "RGBA", 0, 1)
    buffer = io.BytesIO()
    image.save(buffer, format="png", dpi=(fig.dpi, fig.dpi))
    return buffer.getvalue()


def save_png(fig: Figure, path: Path) -> None:
    """Write ``fig`` to ``path`` as PNG (atomically), then clear it.

    Raises
    ------
    ReportError
        ``path`` cannot be written.
    """
    try:
        data = png_bytes(fig)
    finally:
        fig.clear()
    try:
        atomic_write_bytes(path, data)
    except OSError as e:
        msg = f"{path}: cannot write the figure: {e.strerror or e}"
        raise ReportError(msg) from e
