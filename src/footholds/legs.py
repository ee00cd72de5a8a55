"""The legs of a quadruped by the paper's names, in the order every module uses."""

LEGS: tuple[str, ...] = ("LF", "RF", "LH", "RH")
"""Left-front, right-front, left-hind, right-hind."""
