"""The benchmark's scaling figure: time vs candidates and vs horizon length."""

from __future__ import annotations

from .figure import agg_figure, write_png


def plot_scaling(report: dict, path) -> None:
    """Two panels from ``report["scaling"]`` of :func:`footholds.bench.runner.run`, as PNG."""
    scaling = report["scaling"]
    fig = agg_figure(figsize=(9, 3.5))
    left, right = fig.subplots(1, 2)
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
    write_png(fig, path, dpi=110)
