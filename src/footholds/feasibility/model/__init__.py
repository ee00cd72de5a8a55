"""The model layer (paper Sec. III): Bezier curves, single-rigid-body dynamics and the designed
references (orientation, L_dot). :mod:`.symbolic` holds CasADi versions of the SRBD pieces and
is imported by the modules that need CasADi, not here."""

from .bezier import Bezier, BoundaryCurve
from .references import com_curve, l_dot_reference, orientation_reference

__all__ = ["Bezier", "BoundaryCurve", "com_curve", "l_dot_reference", "orientation_reference"]
