"""Exceptions raised by the library.  Each message names the cause and what to try."""


class LmiControlError(Exception):
    """Base class of every error raised by :mod:`lmicontrol`."""


class ConfigError(LmiControlError, ValueError):
    """A configuration value is invalid (negative mass, inverted bounds, bad weight, ...)."""


class SynthesisError(LmiControlError):
    """Controller synthesis failed."""


class InfeasibleError(SynthesisError):
    """The LMIs are infeasible for the requested performance level gamma."""


class SolverError(SynthesisError):
    """The SDP solver failed or returned an inaccurate point."""


class NotStabilizableError(SynthesisError):
    """The plant (A, B2, C2) is not stabilizable/detectable."""


class VerificationError(LmiControlError):
    """An independent check of a synthesized controller failed (unstable loop, norm above gamma)."""


class SimulationError(LmiControlError):
    """A simulation failed (no convergence, state left its admissible set, ...)."""
