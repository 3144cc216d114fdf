"""Message schemas of pbd recordings: names, JSON Schema text and cached validators.

The JSON Schemas live in ``schemas/mcap/`` at the repository root, one file per schema named
``<schema name>.json`` (Foxglove's well-known schemas are verbatim copies, see the README there).
MCAP stores each schema by name with encoding ``jsonschema``; messages are JSON.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import Any

import jsonschema

SCHEMA_DIR = Path(__file__).resolve().parents[2] / "schemas" / "mcap"

#: Every schema a pbd MCAP file may use, by MCAP schema name.
SCHEMA_NAMES: tuple[str, ...] = (
    "foxglove.PoseInFrame",
    "foxglove.FrameTransform",
    "foxglove.FrameTransforms",
    "foxglove.SceneUpdate",
    "pbd.JointAngles",
    "pbd.FingertipForces",
    "pbd.JointState",
    "pbd.Contacts",
    "pbd.GraspClass",
    "pbd.Velocity",
    "pbd.StreamValidity",
    "pbd.ArrayBlock",
)


@functools.cache
def schema_text(name: str) -> bytes:
    """Return the JSON Schema of message type ``name`` as stored in MCAP (UTF-8 bytes).

    Raises
    ------
    KeyError
        If ``name`` is not one of :data:`SCHEMA_NAMES`.
    """
    if name not in SCHEMA_NAMES:
        raise KeyError(f"unknown message schema {name!r}; known: {', '.join(SCHEMA_NAMES)}")
    return (SCHEMA_DIR / f"{name}.json").read_bytes()


@functools.cache
def _validator(name: str) -> jsonschema.protocols.Validator:
    schema = json.loads(schema_text(name))
    cls = jsonschema.validators.validator_for(schema, default=jsonschema.Draft202012Validator)
    cls.check_schema(schema)
    return cls(schema)


def validate_message(name: str, message: Any) -> str | None:
    """Validate one decoded message against its schema.

    Returns
    -------
    str or None
        ``None`` if valid, else a one-line description of the first violation.
    """
    err = jsonschema.exceptions.best_match(_validator(name).iter_errors(message))
    if err is None:
        return None
    path = "".join(f"[{p!r}]" if isinstance(p, int) else f".{p}" for p in err.absolute_path)
    return f"{path.lstrip('.') or '<message>'}: {err.message}"
