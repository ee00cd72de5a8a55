"""A figure drawn off screen and written as PNG, without pyplot.

matplotlib's object API (``Figure`` with an Agg canvas) leaves the process's backend and pyplot's
figure registry alone: a notebook or an application that plots with its own backend keeps it
after footholds draws a figure, and nothing needs closing.
"""

from __future__ import annotations

import io

from ..io.files import write_bytes_atomic


def agg_figure(**figure_options):
    """A ``matplotlib.figure.Figure`` (``figure_options`` as it takes them: ``figsize``, ...) on
    an Agg canvas of its own."""
    # matplotlib, a heavy import: loaded when a figure is drawn
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(**figure_options)
    FigureCanvasAgg(figure)
    return figure


def write_png(figure, path, dpi: float) -> None:
    """Render ``figure`` to memory at ``dpi``, then write it to ``path`` atomically: no
    half-written figure."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    write_bytes_atomic(path, buffer.getvalue())
