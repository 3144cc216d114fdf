# Shared helpers for the stage rules: task files and their demonstration ids.
from pathlib import Path

from pbd.tasks import load_task


def task_file(task):
    return f"workflows/tasks/{task}.yaml"


def task_attr(task, attr):
    """An attribute of a task's task file (``scene``, ``robot``, ...)."""
    return getattr(load_task(task_file(task)), attr)


def demo_scene(task, set_name="initial"):
    """The scene a demonstration set was recorded in (the task scene unless the set has one)."""
    return load_task(task_file(task)).scene_of(set_name)


def demo_ids(task, set_name):
    """Demo ids (``demo_000``...) of a task's demonstration set, from its task file."""
    return load_task(task_file(task)).demo_ids(set_name)


def raw_demos(task, set_name):
    return [f"raw_demos/{task}/{set_name}/{d}.mcap" for d in demo_ids(task, set_name)]


def ingested_demos(task, set_name):
    return [
        f"results/{task}/ingest/{set_name}/{d}.mcap" for d in demo_ids(task, set_name)
    ]
