"""The nonlinear formulation (paper Sec. IV-B): options (:mod:`.options`), the NLP built once per
structure (:mod:`.nlp`), its lifted derivatives and compiled functions (:mod:`.lifted`,
:mod:`.compiled`), the initial guess (:mod:`.guess`), the IPOPT solve (:mod:`.solve`) and the
read-back (:mod:`.readback`).

Importing this package does not import CasADi (a heavy import); the solver's names below are
loaded at their first use.
"""

from importlib import import_module

from .options import STARTS, NonlinearOptions

_LAZY = {
    "solve_nonlinear": ".solve",
    "nonlinear_verdict": ".solve",
    "NonlinearVerdict": ".solve",
    "NonlinearSolverState": ".solve",
    "clear_structures": ".nlp",
}

__all__ = ["STARTS", "NonlinearOptions", *_LAZY]


def __getattr__(name: str):
    # CasADi is imported with the solver's modules, at the first use of one of their names.
    if name in _LAZY:
        return getattr(import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
