"""Opening MCAP files with every failure of the ``mcap`` library mapped to a RecordingError."""

from __future__ import annotations

import contextlib
import json
import os
import struct
from collections.abc import Iterator
from typing import IO, Any

import zstandard
from mcap.exceptions import McapError
from mcap.reader import McapReader, make_reader
from mcap.summary import Summary
from mcap.writer import MCAP0_MAGIC as MAGIC

from pbd.io._errors import RecordingError

#: What the mcap library raises on damaged input (it does not wrap everything in McapError).
CORRUPT_ERRORS: tuple[type[BaseException], ...] = (
    McapError,
    struct.error,
    EOFError,
    ValueError,
    KeyError,
    IndexError,
    zstandard.ZstdError,
    UnicodeDecodeError,
    StopIteration,
)


def corrupt(path: str, exc: BaseException) -> RecordingError:
    """The one-line error for a file the mcap library cannot parse."""
    why = f"{type(exc).__name__}: {exc}".strip().rstrip(":")
    return RecordingError(f"corrupt or truncated MCAP ({why})", file=path)


@contextlib.contextmanager
def open_mcap(
    path: str | os.PathLike[str], decoder_factories: tuple[Any, ...] = ()
) -> Iterator[tuple[McapReader, Summary, str]]:
    """Open ``path`` and read its summary section.

    Yields
    ------
    (reader, summary, profile)

    Raises
    ------
    RecordingError
        If the file is missing, not MCAP, truncated (no footer/summary) or corrupt.
    """
    p = os.fspath(path)
    try:
        stream: IO[bytes] = open(p, "rb")  # noqa: SIM115 - closed below
    except OSError as exc:
        raise RecordingError(f"cannot open ({exc.strerror})", file=p) from exc
    with stream:
        # A writer that died leaves no footer: say so instead of the parser's record-length noise.
        size = stream.seek(0, os.SEEK_END)
        stream.seek(max(size - len(MAGIC), 0))
        tail = stream.read(len(MAGIC))
        stream.seek(0)
        if size >= 2 * len(MAGIC) and stream.read(len(MAGIC)) == MAGIC and tail != MAGIC:
            raise RecordingError(
                f"corrupt or truncated MCAP (no closing magic after {size} bytes: the file was "
                "cut short or its writer did not finish)",
                file=p,
            )
        stream.seek(0)
        try:
            reader = make_reader(stream, decoder_factories=decoder_factories)
            profile = reader.get_header().profile
            summary = reader.get_summary()
        except CORRUPT_ERRORS as exc:
            raise corrupt(p, exc) from exc
        if summary is None:
            raise RecordingError(
                "corrupt or truncated MCAP (no summary section: the writer did not finish)", file=p
            )
        if not summary.channels:
            raise RecordingError("MCAP has no channels", file=p)
        yield reader, summary, profile


def read_metadata(reader: McapReader, path: str) -> dict[str, dict[str, Any]]:
    """All metadata records, values JSON-decoded where they are JSON (else kept as strings)."""
    out: dict[str, dict[str, Any]] = {}
    try:
        records = list(reader.iter_metadata())
    except CORRUPT_ERRORS as exc:
        raise corrupt(path, exc) from exc
    for rec in records:
        vals: dict[str, Any] = {}
        for k, v in rec.metadata.items():
            try:
                vals[k] = json.loads(v)
            except json.JSONDecodeError:
                vals[k] = v
        out[rec.name] = vals
    return out


def read_attachments(reader: McapReader, path: str) -> dict[str, bytes]:
    """All attachments by name."""
    try:
        return {a.name: bytes(a.data) for a in reader.iter_attachments()}
    except CORRUPT_ERRORS as exc:
        raise corrupt(path, exc) from exc
