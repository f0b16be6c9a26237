"""Errors a user can fix, kept apart from internal failures.

Every ``UserError`` message names the offending input (file, key, shape
point, joint) and says what to do. The command line prints it as one line and
exits with status 1; anything else is an internal error (status 2).
"""


class UserError(Exception):
    """Bad input: the message says which input and how to fix it."""


class ConfigError(UserError):
    """A system YAML file (or its URDF) is missing, malformed or inconsistent."""


class ShapeError(UserError):
    """A shape point of the wrong length, non-finite, or outside joint limits."""


class SingularConnectionError(UserError):
    """The aggregate Pfaffian J_g^T W J_g is singular at a shape point."""


class GaitError(UserError):
    """A gait that does not match its system or cannot be used."""


class SimulationStalled(UserError):
    """A simulation whose integrator's steps shrank so far that it no longer advances."""
