"""Experiments that run the pipeline and write a report (figures, JSON, Markdown): the paper's
comparisons re-run in simulation (:mod:`.reproduce`)."""

from .reproduce import reproduce, write_report

__all__ = ["reproduce", "write_report"]
