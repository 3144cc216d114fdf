"""Evaluation: per-task reports, tables and plots (DESIGN.md §4.5, §10)."""

from pbd.evaluation._report import (
    THESIS_CONSTRAINT_COUNTS,
    TaskReport,
    constraint_counts,
    plan_section,
    plot_regions,
    plot_segmentation,
    write_task_report,
)

__all__ = [
    "THESIS_CONSTRAINT_COUNTS",
    "TaskReport",
    "constraint_counts",
    "plan_section",
    "plot_regions",
    "plot_segmentation",
    "write_task_report",
]
