"""The teacher's hands clear the scene: no hand link inside a body it does not grasp or press."""

from __future__ import annotations

import numpy as np
import pytest

from pbd.tasks import list_tasks, load_task, task_path
from pbd.teacher import MAX_PENETRATION, plan_clearance, plan_demo
from pbd.teacher._clearance import scene_body_poses
from pbd.teacher._motion import compose_poses, compose_signal
from pbd.world import CollisionWorld, HumanHand, find_contacts

#: Tasks whose scenes the clearance cannot be reached in yet, and why (strict: a fix must
#: remove the mark).
KNOWN = {
    "cylinder_in_crate": "crate is one concave mesh; its convex hull fills the crate",
    "bottle_in_fridge": "released fingers open into the fridge door",
    "lift_spoon": "pressing with the relaxed posture curls the other fingers into the table",
}
#: Known problems that demo 0 happens to stay within the tolerance of (not strict): lift_spoon's
#: index enters the table by 0.95 mm in demo 0, by 1.6-2.4 mm in demos 1-3.
FLAKY = {"lift_spoon"}
STEP = 0.05  # s


def _params() -> list:
    return [
        pytest.param(
            name,
            marks=[pytest.mark.xfail(reason=KNOWN[name], strict=name not in FLAKY)]
            if name in KNOWN
            else [],
            id=name,
        )
        for name in list_tasks()
    ]


def _deepest(task, set_name: str) -> tuple[float, str]:
    """Deepest penetration (m) of a hand link into a body the hand's phases do not name.

    Independent of the planner's own check: bodies are posed every 50 ms and tested with
    :func:`pbd.world.find_contacts`; a hand may touch only the objects its script grasps or
    presses.
    """
    src = task.demonstrations[set_name]
    script = task.scripts[src.script]
    planner, plan = plan_demo(
        task,
        src.script,
        np.random.default_rng([src.seed, 0]),
        set_name=set_name,
        mistakes=src.mistakes,
        duration_scale=src.duration_scale,
    )
    times = np.arange(0.0, plan.duration, STEP)
    bodies = scene_body_poses(
        planner.scene,
        plan.object_T0,
        plan.object_increments,
        plan.joint0,
        plan.joint_ramps,
        times,
    )
    world = CollisionWorld()
    for name, (shapes, T, _) in bodies.items():
        world.add_body(name, shapes, T[0])
    hand_poses, pairs = {}, []
    for side, h in plan.hands.items():
        allowed = {
            ph.object.split("/", 1)[0]
            for ph in script
            if ph.kind in ("grasp", "press") and side in ph.sides
        }
        hm = HumanHand(side)
        q = compose_signal(h.q0, h.posture_ramps, times)
        for link, T in hm.link_poses(q, compose_poses(h.T0, h.increments, times)).items():
            if hm.link_shapes[link]:
                world.add_body(link, hm.link_shapes[link], T[0])
                hand_poses[link] = T
                pairs += [(link, b) for b, (_, _, inst) in bodies.items() if inst not in allowed]
    worst, where = 0.0, ""
    for i in range(times.shape[0]):
        world.set_poses({k: v[i] for k, v in hand_poses.items()})
        world.set_poses({k: v[1][i] for k, v in bodies.items()})
        for c in find_contacts(world, pairs, threshold=1e-6):
            if -c.dx > worst:
                worst, where = -c.dx, f"{c.o1}/{c.o2} at {times[i]:.2f} s"
    return worst, where


@pytest.mark.parametrize("name", _params())
def test_hands_do_not_enter_the_scene(name):
    task = load_task(task_path(name))
    for set_name in task.sets:
        depth, where = _deepest(task, set_name)
        assert depth <= MAX_PENETRATION, f"{set_name}: {depth * 1e3:.1f} mm ({where})"


def test_pour_in_hands_never_touch_the_table():
    # The script never puts a hand on the table: every hand link keeps more than the 5 mm
    # contact threshold of ingest from it (the planner keeps 9 mm), in both sets.
    task = load_task(task_path("pour_in"))
    for set_name in task.sets:
        src = task.demonstrations[set_name]
        for i in range(2):
            planner, plan = plan_demo(
                task,
                src.script,
                np.random.default_rng([src.seed, i]),
                set_name=set_name,
                mistakes=src.mistakes,
            )
            close = plan_clearance(plan, planner.scene, margin=0.005)
            assert not [p for p in close if p.body == "table"], close
            # Nor any other body the hand does not hold (the cup for the right hand).
            assert not [p for p in close if p.depth > MAX_PENETRATION], close


def test_check_finds_a_hand_in_the_table():
    # The check is not blind: a hand lowered 2 cm into the table top is found at that depth.
    task = load_task(task_path("pour_in"))
    planner, plan = plan_demo(task, "script", np.random.default_rng([1, 0]))
    h = plan.hands["left"]
    top = 0.72
    h.T0 = h.T0.copy()
    h.T0[:3, 3] = [0.8, 0.3, top + 0.014 - 0.02]  # palm box (28 mm thick) 2 cm into the top
    h.increments = []
    h.posture_ramps = []
    pens = plan_clearance(plan, planner.scene, t_range=(0.0, 0.1), sides={"left": None})
    table = [p for p in pens if p.body == "table" and p.link == "left_wrist"]
    assert table and table[0].depth == pytest.approx(0.02, abs=1e-3)
