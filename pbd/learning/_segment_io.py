"""Reading and writing ``segmentation.yaml`` and ``contact_frames.yaml`` (schema-validated,
atomic writes; DESIGN §8)."""

from __future__ import annotations

import functools
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml
from jsonschema import Draft202012Validator
from jsonschema.exceptions import best_match

from pbd._atomic import write_text_atomic
from pbd._errors import PbdError, SchemaError
from pbd.learning._contact_frames import ContactFrameSet
from pbd.learning._segment import SegmentationResult

__all__ = ["load_segmentation", "save_contact_frames", "save_segmentation", "validate_document"]

SCHEMA_DIR = Path(__file__).resolve().parents[2] / "schemas"
_SCHEMAS = {
    "pbd.segmentation/1": "segmentation.schema.json",
    "pbd.contact_frames/1": "contact_frames.schema.json",
}


@functools.cache
def _validator(name: str) -> Draft202012Validator:
    return Draft202012Validator(json.loads((SCHEMA_DIR / name).read_text()))


def _yaml_path(parts: list[Any]) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "(document)"


def validate_document(doc: Any, schema: str, file: str | None = None) -> None:
    """Validate ``doc`` against ``schemas/<schema>``; raise :class:`SchemaError` naming the
    YAML path of the most relevant violation."""
    err = best_match(_validator(schema).iter_errors(doc))
    if err is not None:
        raise SchemaError(err.message, file=file, where=_yaml_path(list(err.absolute_path)))


def _write_yaml(doc: Mapping[str, Any], path: str | os.PathLike[str], schema: str) -> None:
    path = Path(path)
    validate_document(doc, schema, str(path))
    write_text_atomic(
        path, yaml.safe_dump(dict(doc), sort_keys=False, default_flow_style=None, width=100)
    )


def save_segmentation(
    result: SegmentationResult,
    path: str | os.PathLike[str],
    provenance: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Write ``segmentation.yaml`` atomically after schema validation; returns the document."""
    doc = result.to_dict()
    if provenance is not None:
        doc["provenance"] = dict(provenance)
    _write_yaml(doc, path, _SCHEMAS["pbd.segmentation/1"])
    return doc


def load_segmentation(path: str | os.PathLike[str]) -> SegmentationResult:
    """Read and validate ``segmentation.yaml``.

    Raises
    ------
    PbdError
        If the file cannot be read or is not YAML; :class:`SchemaError` for schema violations.
    """
    p = str(path)
    try:
        doc = yaml.safe_load(Path(path).read_text())
    except OSError as exc:
        raise PbdError(f"cannot read: {exc.strerror}", file=p) from exc
    except yaml.YAMLError as exc:
        raise PbdError(f"not valid YAML: {str(exc).splitlines()[0]}", file=p) from exc
    validate_document(doc, _SCHEMAS["pbd.segmentation/1"], p)
    ids = [d["id"] for d in doc["demos"]]
    if doc["reference"] not in ids:
        raise PbdError(
            f"reference {doc['reference']!r} is not among the demos", file=p, where="reference"
        )
    return SegmentationResult.from_dict(doc)


def save_contact_frames(
    frames: ContactFrameSet,
    path: str | os.PathLike[str],
    segmentation: Mapping[str, Any] | None = None,
    provenance: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Write ``contact_frames.yaml`` atomically after schema validation; returns the document."""
    doc = frames.to_dict(segmentation)
    if provenance is not None:
        doc["provenance"] = dict(provenance)
    _write_yaml(doc, path, _SCHEMAS["pbd.contact_frames/1"])
    return doc
