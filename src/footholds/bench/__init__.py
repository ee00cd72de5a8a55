"""Reference implementations to compare footholds against (optional dependencies, edge of the tree).

:mod:`footholds.bench.ccroc` solves a :class:`~footholds.TransitionProblem` with C-CROC's own
library, hpp-bezier-com-traj (import it explicitly; it loads nothing until used).
"""
