"""The closed loop's tracking figure (paper Fig. 7 and 8): references against the robot."""

from __future__ import annotations

import numpy as np

from ..closed_loop.metrics import pitch_rates
from ..legs import LEGS
from .figure import agg_figure, write_png


def plot_tracking(log: dict[str, np.ndarray], path, title: str = "") -> None:
    """CoM x and y (reference vs actual), CoM velocities (and the commanded velocity), pitch and
    roll, the heading against the commanded one, and the feet heights over time (PNG)."""
    t = log["t_s"]
    fig = agg_figure(figsize=(8, 11))
    axes = fig.subplots(5, 1, sharex=True)
    for axis, label in ((0, "x"), (1, "y")):
        axes[0].plot(t, log["com_ref"][:, axis], "--", label=f"CoM {label} reference")
        axes[0].plot(t, log["com"][:, axis], label=f"CoM {label}")
    axes[0].set_ylabel("CoM [m]")
    for axis, label in ((0, "x"), (1, "y")):
        axes[1].plot(t, log["com_vel_ref"][:, axis], "--", label=f"v{label} reference")
        axes[1].plot(t, log["com_vel"][:, axis], label=f"v{label}")
        if "vel_cmd" in log:
            axes[1].plot(t, log["vel_cmd"][:, axis], ":", color="k", lw=1, label=f"v{label} command")
    axes[1].set_ylabel("CoM velocity [m/s]")
    axes[2].plot(t, np.degrees(log["rpy_ref"][:, 1]), "--", label="pitch reference")
    axes[2].plot(t, np.degrees(log["rpy"][:, 1]), label="pitch")
    axes[2].plot(t, np.degrees(log["rpy"][:, 0]), ":", label="roll")
    axes[2].set_ylabel("angle [deg]")
    if "yaw_cmd" in log:
        axes[3].plot(t, np.degrees(log["yaw_cmd"]), ":", color="k", label="heading command")
    axes[3].plot(t, np.degrees(np.unwrap(log["rpy"][:, 2])), label="heading (yaw)")
    axes[3].set_ylabel("heading [deg]")
    for i, leg in enumerate(LEGS):
        axes[4].plot(t, log["feet_z"][:, i], label=leg)
    axes[4].set_ylabel("foot height [m]")
    axes[4].set_xlabel("time [s]")
    for axis in axes:
        axis.legend(fontsize=7, ncol=4, loc="upper left")
        axis.grid(alpha=0.3)
    if title:
        axes[0].set_title(title)
    fig.tight_layout()
    write_png(fig, path, dpi=100)


def plot_comparison(logs: dict[str, dict[str, np.ndarray]], path, quantities=("pitch_rate", "com_vel_y")) -> None:
    """Several runs over time, one panel per quantity (PNG): "pitch_rate" [rad/s] (from the
    angular velocity, as the metrics), "com_vel_y" [m/s], "pitch" [rad], "com_y" [m]."""
    labels = {
        "pitch_rate": "pitch rate [rad/s]",
        "com_vel_y": "lateral CoM velocity [m/s]",
        "pitch": "pitch [rad]",
        "com_y": "CoM y [m]",
    }
    fig = agg_figure(figsize=(8, 2.6 * len(quantities)))
    axes = fig.subplots(len(quantities), 1, sharex=True, squeeze=False)
    series = {
        "pitch_rate": lambda log: pitch_rates(log["rpy"], log["ang_vel"]),
        "com_vel_y": lambda log: log["com_vel"][:, 1],
        "pitch": lambda log: log["rpy"][:, 1],
        "com_y": lambda log: log["com"][:, 1],
    }
    for name, log in logs.items():
        for axis, quantity in zip(axes[:, 0], quantities):
            axis.plot(log["t_s"], series[quantity](log), label=name, lw=1)
    for axis, quantity in zip(axes[:, 0], quantities):
        axis.set_ylabel(labels[quantity])
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    write_png(fig, path, dpi=100)
