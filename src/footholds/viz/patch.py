"""The paper's Fig. 6: geometric (VFA) map beside the dynamic cost map of one foothold patch."""

from __future__ import annotations

import numpy as np

from .figure import agg_figure, write_png

MARGINS = {"left": 0.075, "right": 0.955, "bottom": 0.115, "wspace": 0.2}
"""The figure's margins and the gap between its panels (figure fractions; the top by whether
there is a title): a fixed layout, where matplotlib's constrained one took about as long as
drawing the figure."""


def plot_patch(
    path, cells_w, safe, evaluated, feasible, cost, nominal_w, selected_w=None, title: str = "", unknown=None
) -> None:
    """Write a PNG: left safe (green) / unsafe (black), and cells over unknown ground (``unknown``,
    a boolean map; None: none) purple; right the cost of feasible cells on a colour scale,
    infeasible cells black, unevaluated (geometrically unsafe) cells grey.

    Cells are drawn in world coordinates (x forward to the right, y to the left upwards).
    """
    from matplotlib.colors import ListedColormap  # matplotlib, a heavy import: loaded when a figure is drawn

    cells = np.asarray(cells_w)
    x, y = cells[..., 0], cells[..., 1]
    step = float(np.abs(x[1, 0] - x[0, 0])) if x.shape[0] > 1 else 0.02
    extent = [
        float(x.min() - step / 2),
        float(x.max() + step / 2),
        float(y.min() - step / 2),
        float(y.max() + step / 2),
    ]

    # rows of the grid follow x, columns y: imshow wants rows = y (top = largest y)
    def image(values):
        return np.asarray(values).T[::-1]

    fig = agg_figure(figsize=(10, 4.4))
    fig.subplots_adjust(top=0.86 if title else 0.9, **MARGINS)
    left, right = fig.subplots(1, 2)
    labels = np.asarray(safe, float)  # 0 unsafe, 1 safe, 2 over unknown ground
    holes = unknown is not None and np.asarray(unknown, bool).any()
    if holes:
        labels = np.where(np.asarray(unknown, bool), 2.0, labels)
    colours = ListedColormap(["black", "#3cb44b", "#7b4fa0"])
    left.imshow(image(labels), extent=extent, cmap=colours, vmin=-0.5, vmax=2.5, interpolation="nearest")
    left.set_title(f"geometric (VFA): green safe, black unsafe{', purple unknown' if holes else ''}", fontsize=10)
    background = np.where(np.asarray(evaluated), 0.0, 1.0)  # black infeasible, grey not evaluated
    right.imshow(image(background), extent=extent, cmap=ListedColormap(["black", "#9e9e9e"]), vmin=0, vmax=1)
    shown = np.where(np.asarray(feasible), cost, np.nan)
    if np.isfinite(shown).any():
        heat = right.imshow(image(shown), extent=extent, cmap="viridis")
        fig.colorbar(heat, ax=right, label="cost  Σ‖L̇−L̇ref‖² + ‖c̈‖²")
    right.set_title("dynamic: cost; black infeasible, grey not evaluated", fontsize=10)
    for ax in (left, right):
        ax.plot(nominal_w[0], nominal_w[1], "x", color="red", markersize=11, markeredgewidth=2.5, label="nominal")
        if selected_w is not None:
            ax.plot(
                selected_w[0],
                selected_w[1],
                "o",
                markerfacecolor="none",
                markeredgecolor="white",
                markersize=13,
                markeredgewidth=2.5,
                label="selected",
            )
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    left.legend(loc="upper right", fontsize=8, framealpha=0.8)
    if title:
        fig.suptitle(title, fontsize=11)
    write_png(fig, path, dpi=110)
