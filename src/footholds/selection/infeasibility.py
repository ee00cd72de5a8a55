"""Why the dynamic check refused a cell: the sub-horizon that fails, and the constraints its
infeasibility certificate rests on (:mod:`footholds.feasibility.convex.certificate`).

A refused cell's problem is solved again by the straightforward path (each sub-horizon in
order, up to the first that fails). A convex sub-horizon proved infeasible gets a Farkas
certificate, re-checked, whose inequalities name the phases, nodes, feet and constraint
families (friction, unilateral contact, normal-force bound, angular bound) that make it
infeasible. Anything else is said as it is: a solver status without a proof, a solution the
re-check refused, or the nonlinear formulation (non-convex: no certificate).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..feasibility.convex.build import build_convex
from ..feasibility.convex.certificate import CertifiedConstraint, InfeasibilityCertificate, infeasibility_certificate
from ..feasibility.problem import TransitionProblem
from ..feasibility.status import Status
from .dynamic import solve_and_verify


@dataclass(frozen=True)
class PhaseLabel:
    """One phase of a failing sub-horizon, for reading a certificate.

    Attributes:
        legs: The feet in contact.
        start_s, end_s: Its span, gait time [s] (from the sub-horizon's start when the gait
            time is not known).
    """

    legs: tuple[str, ...]
    start_s: float
    end_s: float


@dataclass(frozen=True)
class CellInfeasibility:
    """Why one cell's problem is infeasible.

    Attributes:
        subhorizon: The first failing sub-horizon, its index in the horizon problem.
        status: How its solve ended (:class:`~footholds.feasibility.status.Status`), or
            "rejected" for a solution the independent re-check refused.
        phases: Its phases (:class:`PhaseLabel`).
        certificate: The re-checked Farkas certificate of a convex sub-horizon proved
            infeasible; None otherwise.
        formulation: "convex" or "nonlinear" (which solves every sub-horizon together: its
            ``subhorizon`` is the first, and it has no certificate).
    """

    subhorizon: int
    status: str
    phases: tuple[PhaseLabel, ...]
    certificate: InfeasibilityCertificate | None = None
    formulation: str = "convex"

    @property
    def reasons(self) -> list[str]:
        """One line per phase the certificate names (its families and feet), or the status."""
        where = f"sub-horizon {self.subhorizon}"
        if self.certificate is None:
            if self.status == "rejected":
                return [f"{where}: its solution failed the independent re-check"]
            if self.formulation != "convex":
                return [
                    f"from sub-horizon {self.subhorizon}: the NLP ended '{self.status}' (non-convex: no certificate)"
                ]
            return [f"{where}: the solver ended '{self.status}' without a certificate"]
        lines = []
        for p in self.certificate.phases:
            label = self.phases[p]
            named = [c for c in self.certificate.constraints if c.phase == p]
            lines.append(
                f"{where}, phase {p + 1} of {len(self.phases)} ({', '.join(label.legs)} in contact, "
                f"{label.start_s:.2f}-{label.end_s:.2f} s): {_families_text(named)}"
            )
        return lines

    def to_dict(self) -> dict:
        """patch.json's ``infeasibility`` entry of the cell (docs/file-formats.md)."""
        certificate = self.certificate
        return {
            "subhorizon": self.subhorizon,
            "status": str(self.status),
            "formulation": self.formulation,
            "phases": [{"legs": list(p.legs), "start_s": p.start_s, "end_s": p.end_s} for p in self.phases],
            "certificate": None
            if certificate is None
            else [
                {
                    "phase": c.phase,
                    "node": c.node,
                    "time_s": None if c.time_s is None else self.phases[0].start_s + c.time_s,
                    "family": str(c.family),
                    "leg": c.leg,
                    "weight": round(c.weight, 6),
                }
                for c in certificate.constraints
            ],
        }


def _families_text(named: Sequence[CertifiedConstraint]) -> str:
    """'friction (LF, RH); normal-force bound (LH)': each family with its feet, heaviest first."""
    feet: dict = {}
    for c in named:
        feet.setdefault(str(c.family), [])
        if c.leg is not None and c.leg not in feet[str(c.family)]:
            feet[str(c.family)].append(c.leg)
    return "; ".join(f"{family} ({', '.join(legs)})" if legs else family for family, legs in feet.items())


def explain_infeasible(
    problem: TransitionProblem,
    formulation: str = "convex",
    *,
    first_subhorizon: int = 0,
    start_times_s: Sequence[float] | None = None,
) -> CellInfeasibility | None:
    """Why ``problem`` (one cell's, from its patch's first affected sub-horizon) is infeasible,
    or None when its straightforward solve is feasible and passes the re-check
    (:func:`~footholds.selection.dynamic.solve_and_verify`).

    ``first_subhorizon``: the index of ``problem``'s first sub-horizon in its horizon (so that
    the answer names it as the horizon does); ``start_times_s``: the gait times [s] of its
    sub-horizons' starts (default: each sub-horizon's phases timed from its own start).
    """
    result, report = solve_and_verify(problem, formulation)
    if result.feasible and report.ok:
        return None
    # The convex path stops at the first failing sub-horizon; the nonlinear one solves them together.
    index = result.failed_subhorizon or 0
    start = 0.0 if start_times_s is None else float(start_times_s[index])
    labels = _labels(problem, index, start)
    status = "rejected" if result.feasible else str(result.status)
    certificate = None
    if formulation == "convex" and result.status == Status.INFEASIBLE:
        certificate = infeasibility_certificate(build_convex(problem.subproblems()[index]))
    return CellInfeasibility(first_subhorizon + index, status, labels, certificate, formulation)


def _labels(problem: TransitionProblem, subhorizon: int, start_s: float) -> tuple[PhaseLabel, ...]:
    """The phases of ``problem``'s sub-horizon ``subhorizon``, timed from ``start_s``."""
    phases = [problem.phases[j] for j in problem.subhorizon_phase_ranges()[subhorizon]]
    ends = start_s + np.cumsum([0.0] + [p.duration_s for p in phases])
    return tuple(PhaseLabel(p.legs, float(a), float(b)) for p, a, b in zip(phases, ends[:-1], ends[1:]))
