"""Loading task files: YAML (``safe_load``), JSON Schema, then cross-references.

Errors are one line ``file: yaml.path: message`` (DESIGN.md §8): schema violations name the
offending key; references that the schema cannot check (a set naming a missing script, a phase
of a hand the task does not use, a grasp without an object) name the phase.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path
from types import MappingProxyType
from typing import Any

import yaml
from jsonschema import Draft202012Validator
from jsonschema.exceptions import best_match

from pbd._errors import PbdError, SchemaError, ValidationError
from pbd.io import RecordingError, validate_topics
from pbd.tasks._model import Phase, Recorded, Synthesize, Target, Task, _frozen

REPO_ROOT = Path(__file__).resolve().parents[2]
#: Where task files live.
TASKS_DIR = REPO_ROOT / "workflows" / "tasks"
SCHEMA_PATH = REPO_ROOT / "schemas" / "task.schema.json"

__all__ = ["TASKS_DIR", "list_tasks", "load_task", "task_path"]


def task_path(name: str) -> Path:
    """Path of the task file of task ``name`` (``workflows/tasks/<name>.yaml``)."""
    return TASKS_DIR / f"{name}.yaml"


def list_tasks() -> list[str]:
    """Names of every task file in :data:`TASKS_DIR`, sorted."""
    return sorted(p.stem for p in TASKS_DIR.glob("*.yaml"))


@functools.lru_cache(maxsize=1)
def _validator() -> Draft202012Validator:
    schema = json.loads(SCHEMA_PATH.read_text())
    Draft202012Validator.check_schema(schema)
    return Draft202012Validator(schema)


def _yaml_path(parts: list[Any]) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "(top level)"


def _range(r: Any) -> tuple[float, float] | None:
    return None if r is None else (float(r[0]), float(r[1]))


def _target(d: dict[str, Any]) -> Target:
    return Target(
        frame=d["frame"],
        offset=_frozen(d.get("offset", [0.0] * 6)),
        orient=d.get("orient", "frame"),
        yaw=_range(d.get("yaw")),
        jitter=float(d.get("jitter", 0.0)),
        tip=d.get("tip"),
    )


def _check_range(r: Any, file: str, where: str, low: float = 0.0) -> None:
    if r is not None and not (low <= r[0] <= r[1]):
        raise ValidationError(
            f"range {list(r)} must be increasing and >= {low}", file=file, where=where
        )


def _phase(d: dict[str, Any], i: int, hands: tuple[str, ...], file: str, where: str) -> Phase:
    kind, hand = d["kind"], d["hand"]
    sides = ("left", "right") if hand == "both" else (hand,)
    for s in sides:
        if s not in hands:
            raise ValidationError(
                f"hand {s!r} does not act in this task (hands: {list(hands)})",
                file=file,
                where=f"{where}.hand",
            )
    _check_range(d["duration"], file, f"{where}.duration", low=1e-3)
    _check_range(d.get("pause"), file, f"{where}.pause")
    _check_range(d.get("force"), file, f"{where}.force")
    raw = d.get("target")
    targets: dict[str, Target] = {}
    if raw is not None:
        if hand == "both" and "frame" in raw:
            targets = {s: _target(raw) for s in sides}
        elif hand == "both":
            if set(raw) != {"left", "right"}:
                raise ValidationError(
                    "a phase of both hands needs target: {left: ..., right: ...}",
                    file=file,
                    where=f"{where}.target",
                )
            targets = {s: _target(raw[s]) for s in sides}
        else:
            if "frame" not in raw:
                raise ValidationError(
                    "a one-hand phase needs a single target with a frame",
                    file=file,
                    where=f"{where}.target",
                )
            targets = {hand: _target(raw)}
    needs = {
        "reach": ("target",),
        "retreat": ("target",),
        "transport": ("target",),
        "place": ("target",),
        "press": ("target",),
        "grasp": ("object", "posture"),
        "preshape": ("posture",),
        "pour": ("toward", "angle"),
        "rotate": ("frame", "angle"),
    }.get(kind, ())
    for key in needs:
        if key not in d:
            raise ValidationError(f"a {kind} phase needs {key!r}", file=file, where=where)
    if d.get("tilt") and not ("frame" in d and "angle" in d and "object" in d):
        raise ValidationError(
            "a press with tilt needs object, frame and angle", file=file, where=where
        )
    return Phase(
        kind=kind,
        hand=hand,
        duration=_range(d["duration"]),
        pause=_range(d.get("pause")),
        targets=MappingProxyType(targets),
        via=tuple(_target(v) for v in d.get("via", [])),
        name=d.get("name", f"{kind}_{i}"),
        posture=d.get("posture"),
        object=d.get("object"),
        moving=d.get("moving"),
        fingers=tuple(d["fingers"]) if "fingers" in d else None,
        force=_range(d.get("force")),
        toward=d.get("toward"),
        angle=_range(d.get("angle")),
        frame=d.get("frame"),
        axis=_frozen(d.get("axis", [0.0, 0.0, 1.0])),
        joint=d.get("joint"),
        depth=float(d.get("depth", 0.0)),
        tilt=bool(d.get("tilt", False)),
        index=i,
    )


def load_task(path: str | Path) -> Task:
    """Load and check a task file.

    Parameters
    ----------
    path : str or Path
        ``workflows/tasks/<task>.yaml`` (see :func:`task_path`).

    Returns
    -------
    Task

    Raises
    ------
    PbdError
        The file is missing or not YAML.
    SchemaError
        ``file: yaml.path: message`` for a schema violation.
    ValidationError
        For broken references (a set naming a script that is not in the file, a phase of a
        hand the task does not use, a decreasing range, bad topics).
    """
    path = Path(path)
    file = str(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise PbdError(f"cannot read task file: {exc.strerror}", file=file) from exc
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else None
        raise PbdError(f"not valid YAML: {exc}".splitlines()[0], file=file, where=where) from exc
    errors = list(_validator().iter_errors(doc))
    if errors:
        err = best_match(errors)
        raise SchemaError(err.message, file=file, where=_yaml_path(list(err.absolute_path)))

    hands = tuple(doc["hands"])
    scripts: dict[str, tuple[Phase, ...]] = {}
    for key in ("script", "second_script"):
        if key in doc:
            scripts[key] = tuple(
                _phase(p, i, hands, file, f"{key}[{i}]") for i, p in enumerate(doc[key])
            )
    demos: dict[str, Synthesize | Recorded] = {}
    for set_name, src in doc["demonstrations"].items():
        if "recorded" in src:
            demos[set_name] = Recorded(tuple(src["recorded"]))
            continue
        s = src["synthesize"]
        if s["script"] not in scripts:
            raise ValidationError(
                f"script {s['script']!r} is not defined in this file",
                file=file,
                where=f"demonstrations.{set_name}.synthesize.script",
            )
        demos[set_name] = Synthesize(
            script=s["script"],
            n=int(s["n"]),
            seed=int(s["seed"]),
            mistakes=float(s.get("mistakes", 0.0)),
            scene=s.get("scene"),
            duration_scale=float(s.get("duration_scale", 1.0)),
        )
    topics = doc.get("topics")
    if topics is not None:
        try:
            validate_topics(topics, file=file)
        except RecordingError as exc:
            raise ValidationError(exc.message, file=file, where=exc.where) from exc
    return Task(
        name=doc["task"],
        scene=doc["scene"],
        robot=doc["robot"],
        constraint_set=int(doc["constraint_set"]),
        hands=hands,
        demonstrations=MappingProxyType(demos),
        scripts=MappingProxyType(scripts),
        topics=MappingProxyType(topics) if topics is not None else None,
        ingest=MappingProxyType(dict(doc.get("ingest", {}))),
        segment=MappingProxyType(dict(doc.get("segment", {}))),
        params=MappingProxyType(dict(doc.get("params", {}))),
        description=str(doc.get("description", "")),
        file=file,
    )
