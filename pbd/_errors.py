"""The error hierarchy: every error pbd raises on purpose derives from :class:`PbdError`.

Errors carry the place they refer to (file, YAML path, MCAP channel, timestamp) so the CLI can
print one line ``file: place: message`` and exit non-zero without a traceback.
"""

from __future__ import annotations


class PbdError(Exception):
    """Base class of all pbd errors.

    Parameters
    ----------
    message : str
        What went wrong, for a person.
    file : str, optional
        The file the error refers to.
    where : str, optional
        The place inside the file: a YAML path (``nodes[2].constraints[0].region``), an MCAP
        channel and timestamp, ...
    """

    def __init__(self, message: str, *, file: str | None = None, where: str | None = None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.where = where

    def __str__(self) -> str:
        parts = [p for p in (self.file, self.where) if p]
        return ": ".join([*parts, self.message])


class ValidationError(PbdError):
    """A document or value breaks a rule (schema, reference, range)."""


class SchemaError(ValidationError):
    """A document does not match its JSON Schema."""
