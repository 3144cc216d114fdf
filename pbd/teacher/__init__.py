"""The synthetic teacher: demonstrations from declarative task scripts (DESIGN.md §7; thesis §4.1).

We have no sensor lab, so demonstrations are synthesized from the ``script`` of a task file
(:mod:`pbd.tasks`): minimum-jerk submovements between targets relative to object frames
(:mod:`pbd.teacher._motion`), explicit subgoal pauses, fingers closing until contact, rigidly
carried objects and teacher mistakes (:mod:`pbd.teacher._plan`), a hand that clears the scene
(:mod:`pbd.teacher._clearance`), and the sensor environment of
§4.1.1 with its rates, noise, tremor and vision dropouts (:mod:`pbd.teacher._sensors`).
Synthetic recordings carry ``pbd.ground_truth`` metadata (true pause times, subgoal constraints,
contacts, mistakes) that only evaluation may read.
"""

from pbd.teacher._clearance import MAX_PENETRATION, Penetration, plan_clearance
from pbd.teacher._motion import Increment, Ramp, compose_poses, compose_signal, min_jerk
from pbd.teacher._plan import Plan, Planner
from pbd.teacher._sensors import SENSOR_SPECS
from pbd.teacher._synth import (
    Demo,
    plan_demo,
    synthesize,
    synthesize_demo,
    synthesize_set_demo,
    write_demo,
)

__all__ = [
    "MAX_PENETRATION",
    "SENSOR_SPECS",
    "Demo",
    "Increment",
    "Penetration",
    "Plan",
    "Planner",
    "Ramp",
    "compose_poses",
    "compose_signal",
    "min_jerk",
    "plan_clearance",
    "plan_demo",
    "synthesize",
    "synthesize_demo",
    "synthesize_set_demo",
    "write_demo",
]
