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


class UndeclaredConfigError(LmiControlError, KeyError):
    """A workflow script read a config section that its rule does not declare in its ``params``.

    Raised by :class:`lmicontrol.pipeline.ConfigView`; a ``KeyError`` so that mapping
    code treats it as a missing key, but never swallowed by ``get`` or ``in``.
    """

    def __init__(self, rule: str, section: str, declared):
        self.rule, self.section, self.declared = rule, section, sorted(declared)
        super().__init__(
            f"rule {rule!r} reads config section '{section}' but does not declare it: add \"{section}\" (or a "
            f"section above it) to config_sections(...) in the rule's params, so that a change of it reruns "
            f"the rule. Declared: {self.declared or 'nothing'}")

    def __str__(self):
        return self.args[0]
