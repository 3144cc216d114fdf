"""The error raised for unreadable or inconsistent recordings."""

from __future__ import annotations

from pbd._errors import PbdError


class RecordingError(PbdError):
    """A recording cannot be read: corrupt file, missing channel, bad sample, bad topic map.

    ``str(err)`` is one line ``file: place: message`` where the place names the MCAP channel
    and, for sample errors, the timestamp.
    """
