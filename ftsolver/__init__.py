"""ftsolver: minimum-time rest-to-rest motion by the floating-time method.

>>> from ftsolver import SlidingMass, solve
>>> res = solve(SlidingMass(mass=1.0, force_limits=(-10, 10), distance=10.0), segments=200)
>>> round(res.t_f, 4)
2.0
"""

from .systems import (
    InverseDynamicsSystem,
    MechanicalSystem,
    Path,
    SlidingMass,
    TwoLinkArm,
    polar_line,
    polar_manipulator,
)
from .solver import STENCILS, Result, Status, SwitchPoint, Verification, solve
from .articulated import ArticulatedArm, from_urdf
from ._jit import drop_stale_kernel_caches

__all__ = [
    "solve", "Result", "Status", "SwitchPoint", "STENCILS", "Path", "MechanicalSystem",
    "SlidingMass", "TwoLinkArm", "InverseDynamicsSystem", "polar_manipulator", "polar_line",
    "ArticulatedArm", "from_urdf", "Verification", "drop_stale_kernel_caches",
]
__version__ = "0.1.0"
