"""The benchmark's scaling figure: time vs candidates and vs horizon length."""

from __future__ import annotations

import io

from ..io.files import write_bytes_atomic


def plot_scaling(report: dict, path) -> None:
    """Two panels from ``report["scaling"]`` of :func:`footholds.bench.runner.run`, as PNG."""
    import matplotlib  # matplotlib, a heavy import: loaded when a figure is drawn

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # matplotlib, a heavy import: loaded when a figure is drawn

    scaling = report["scaling"]
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.5))
    rows = scaling["by_candidates"]
    left.plot([r["candidates"] for r in rows], [r["serial_ms"] for r in rows], "o-")
    left.set(xlabel="candidates", ylabel="convex patch, one core [ms]", title="time vs candidates")
    rows = scaling["by_horizon"]
    switches = [r["contact_switches"] for r in rows]
    right.plot(switches, [r["convex_ms"] for r in rows], "o-", label="convex")
    right.plot(switches, [r["nonlinear_ms"] for r in rows], "s-", label="nonlinear")
    right.set(xlabel="contact switches in the horizon (CSH)", ylabel="solve [ms]", title="time vs horizon length")
    right.legend()
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    write_bytes_atomic(path, buffer.getvalue())
