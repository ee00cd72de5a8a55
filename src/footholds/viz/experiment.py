"""The selector experiment's figure: success rate per foothold selector, with each trial's outcome."""

from __future__ import annotations

from .figure import agg_figure, write_png


def plot_success_rates(summary: dict, path) -> None:
    """Bars of ``summary["selectors"][name]["success_rate"]`` (of
    :func:`footholds.experiments.selectors.run_experiment`) and, under them, each seed's outcome
    per selector (filled: crossed), as PNG."""
    names = list(summary["selectors"])
    fig = agg_figure(figsize=(7, 5))
    bars, seeds = fig.subplots(2, 1, height_ratios=(2, 1))
    rates = [100 * summary["selectors"][n]["success_rate"] for n in names]
    bars.bar(names, rates, color="tab:blue")
    bars.set(ylabel="success rate [%]", ylim=(0, 105))
    bars.set_title(f"{summary['robot']} {summary['gait']} on {summary['scenario']}, {summary['trials']} paired trials")
    for row, name in enumerate(names):
        outcomes = [t["success"] for t in summary["per_trial"][name]]
        xs = [summary["seed"] + i for i in range(len(outcomes))]
        seeds.scatter(xs, [row] * len(xs), c=["tab:green" if ok else "white" for ok in outcomes], edgecolors="k")
    seeds.set(yticks=range(len(names)), yticklabels=names, xlabel="seed (filled: succeeded)")
    fig.tight_layout()
    write_png(fig, path, dpi=110)
