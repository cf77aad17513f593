"""Typed errors for bad input.

Every error a user can cause (a bad scenario file, a bad query, a bad LCM message)
is an :class:`InputError`: it names where the problem is (``source``: a file, a
command-line option, an LCM channel), what is wrong (``field``) and why
(``reason``). The CLI turns it into a one-line message and exit code 2.
"""


class DrakeNavError(Exception):
    """Base class of every error raised on purpose by drake_nav."""


class InputError(DrakeNavError, ValueError):
    """Bad input: ``source`` (file or option), ``field`` (path inside it), ``reason``."""

    def __init__(self, reason: str, *, source: str = "", field: str = ""):
        self.source = str(source)
        self.field = field
        self.reason = reason
        where = ": ".join(part for part in (self.source, self.field) if part)
        super().__init__(f"{where}: {reason}" if where else reason)


class ScenarioError(InputError):
    """A scenario or robot-model file that cannot be used."""
