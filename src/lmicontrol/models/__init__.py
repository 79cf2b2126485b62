"""Plant models of the three case studies (chapters 5, 6 and 7)."""
from .manipulator import ManipulatorParameters, TwoLinkManipulator
from .rtac import RTAC, RTACParameters
from .missile import MissileModel

__all__ = ["ManipulatorParameters", "TwoLinkManipulator", "RTAC", "RTACParameters", "MissileModel"]
