"""Reading the deduction's inputs: contact frames in their several forms (§4.2.2).

``contact_frames.yaml`` (format ``pbd.contact_frames/1``, ``schemas/contact_frames.schema.json``,
written by the ``contact_frames`` stage) lists frames ``{id, o1, parent, segment, pose,
features, ...}``; the deduction needs id, parent (the touched body o2), the pose in the parent,
the touching body o1 and the features (:class:`ContactFrameSpec`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping
from functools import cache
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import yaml

from pbd._errors import PbdError, SchemaError
from pbd.learning._contact_frames import ContactFrame, ContactFrameSet
from pbd.learning._deduce_state import ContactFrameSpec

__all__ = ["as_contact_frame_specs", "load_contact_frame_specs"]

_SCHEMA = Path(__file__).resolve().parents[2] / "schemas" / "contact_frames.schema.json"


@cache
def _validator() -> jsonschema.Draft202012Validator:
    return jsonschema.Draft202012Validator(json.loads(_SCHEMA.read_text()))


def as_contact_frame_specs(frames: Any) -> list[ContactFrameSpec]:
    """Contact frames as :class:`ContactFrameSpec`.

    Accepts a :class:`pbd.learning.ContactFrameSet`, an iterable of
    :class:`pbd.learning.ContactFrame` or :class:`ContactFrameSpec`, a ``contact_frames.yaml``
    document (mapping with ``frames``) or None (no frames).
    """
    if frames is None:
        return []
    if isinstance(frames, ContactFrameSet):
        frames = frames.frames
    if isinstance(frames, Mapping):
        frames = frames.get("frames", [])
    out: list[ContactFrameSpec] = []
    for i, f in enumerate(frames if isinstance(frames, Iterable) else ()):
        if isinstance(f, ContactFrameSpec):
            out.append(f)
        elif isinstance(f, ContactFrame):
            out.append(
                ContactFrameSpec(f.frame_id, f.o2, np.asarray(f.T_o2_frame), dict(f.features), f.o1)
            )
        elif isinstance(f, Mapping):
            try:
                out.append(
                    ContactFrameSpec.from_pose(
                        str(f["id"]),
                        str(f["parent"]),
                        f["pose"],
                        f.get("features"),
                        f.get("o1", ""),
                    )
                )
            except (KeyError, TypeError, ValueError) as exc:
                raise PbdError(f"bad contact frame ({exc})", where=f"frames[{i}]") from None
        else:
            raise PbdError(
                f"cannot read a contact frame from {type(f).__name__}", where=f"frames[{i}]"
            )
    ids = [f.id for f in out]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise PbdError(f"duplicate contact frame id {dup[0]!r}")
    return out


def load_contact_frame_specs(path: str | os.PathLike[str]) -> list[ContactFrameSpec]:
    """Read and schema-check ``contact_frames.yaml``.

    Raises
    ------
    PbdError
        Unreadable file or invalid YAML; :class:`~pbd.SchemaError` naming the YAML path of the
        first schema violation.
    """
    p = os.fspath(path)
    try:
        doc = yaml.safe_load(Path(p).read_text())
    except OSError as exc:
        raise PbdError(f"cannot read: {exc.strerror}", file=p) from exc
    except yaml.YAMLError as exc:
        raise PbdError(f"not valid YAML: {str(exc).splitlines()[0]}", file=p) from exc
    errors = sorted(_validator().iter_errors(doc), key=lambda e: list(e.absolute_path))
    if errors:
        e = errors[0]
        where = "".join(f"[{x}]" if isinstance(x, int) else f".{x}" for x in e.absolute_path)
        raise SchemaError(e.message[:240], file=p, where=where.lstrip(".") or None)
    try:
        return as_contact_frame_specs(doc)
    except PbdError as exc:
        raise PbdError(exc.message, file=p, where=exc.where) from None
