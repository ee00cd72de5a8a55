"""The convex formulation (paper Sec. IV-A): the foothold-free terms, the rows, the build (by
NumPy or a structure's CasADi assembler), the solve and the read-back."""

from .build import BuildMethod, ConvexBuild, build_convex, clear_assemblers
from .options import ConvexOptions
from .solve import solve_convex, solve_subhorizons

__all__ = [
    "BuildMethod",
    "ConvexBuild",
    "ConvexOptions",
    "build_convex",
    "clear_assemblers",
    "solve_convex",
    "solve_subhorizons",
]
