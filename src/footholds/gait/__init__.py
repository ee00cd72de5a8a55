"""Gait block of the paper's pipeline: periodic contact schedules, CSH and sub-horizons."""

from footholds.gait.schedule import (
    GAITS,
    LEGS,
    SWITCH_TOLERANCE_S,
    ContactPhase,
    ContactSwitch,
    Gait,
    SubHorizon,
    crawl,
    gait_by_name,
    pace,
    trot,
)

__all__ = [
    "GAITS",
    "LEGS",
    "SWITCH_TOLERANCE_S",
    "ContactPhase",
    "ContactSwitch",
    "Gait",
    "SubHorizon",
    "crawl",
    "gait_by_name",
    "pace",
    "trot",
]
