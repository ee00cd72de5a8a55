"""Experiments that run the pipeline and write a report (figures, JSON, Markdown): the paper's
comparisons re-run in simulation (:mod:`.reproduce`), and foothold selectors compared in paired
closed-loop trials (:mod:`.selectors`)."""

from .reproduce import reproduce, write_report
from .selectors import mcnemar_exact, run_experiment, write_experiment

__all__ = ["mcnemar_exact", "reproduce", "run_experiment", "write_experiment", "write_report"]
