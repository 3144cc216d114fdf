"""Task files (DESIGN.md §4.4): ``workflows/tasks/<task>.yaml``, ``schemas/task.schema.json``.

A task file names the scene and robot, the constraint set (§4.2.3), where the demonstrations of
each set come from (recorded MCAP files or the synthetic teacher with a declarative script and a
seed, §4.1 and §4.4) and per-stage parameters. This low-level package depends only on
``pbd._errors``, ``pbd.spatial`` and ``pbd.io``; the teacher (:mod:`pbd.teacher`) interprets the
scripts.
"""

from pbd.tasks._load import TASKS_DIR, list_tasks, load_task, task_path
from pbd.tasks._model import (
    PHASE_KINDS,
    SETS,
    TARGET_KINDS,
    Phase,
    Recorded,
    Synthesize,
    Target,
    Task,
)

__all__ = [
    "PHASE_KINDS",
    "SETS",
    "TARGET_KINDS",
    "TASKS_DIR",
    "Phase",
    "Recorded",
    "Synthesize",
    "Target",
    "Task",
    "list_tasks",
    "load_task",
    "task_path",
]
