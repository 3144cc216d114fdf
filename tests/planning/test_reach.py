"""Reachability of demonstrated wrist poses (pbd.planning._reach; pbd issue 6)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pbd.planning import WristReach, demo_reachability, wrist_reachability
from pbd.spatial import transform_from_pq
from pbd.tasks import load_task
from pbd.teacher import synthesize_set_demo
from pbd.world import load_robot

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def pringles():
    task = load_task(ROOT / "workflows" / "tasks" / "grasp_pringles.yaml")
    robot = load_robot(task.robot)
    return synthesize_set_demo(task, "initial", 0, careful=True), robot


def _right_wrist(demo, k: int = 20):
    """Every 10th right wrist sample of the reach into the first pause: times, poses."""
    tw, p, q = demo.wrist["right"]
    a = demo.ground_truth["pauses"][0][0]
    idx = np.flatnonzero(tw <= a)[-10 * k :: 10][:k]
    return tw[idx], transform_from_pq(p[idx], q[idx])


def test_subgoals_of_the_reference_demo_are_free(pringles):
    demo, robot = pringles
    res = demo_reachability(demo, robot, subgoals_only=True)
    assert set(res) == {"right"}
    w = res["right"]
    assert isinstance(w, WristReach)
    # grasp_pringles has two pauses (after pregrasp and after grasp), both inside the reach.
    assert w.times.shape == (2,)
    assert w.is_subgoal.all()
    assert list(w.subgoals) == ["pregrasp", "grasp"]
    assert (w.phases == "pause").all()
    assert w.reachable.all() and w.free.all()
    assert w.q.shape == (2, robot.dof)


def test_sampling_covers_the_active_interval(pringles):
    demo, robot = pringles
    w = demo_reachability(demo, robot, step=0.25, collision=False)["right"]
    phases = demo.ground_truth["phases"]
    assert w.times[0] == pytest.approx(phases[0]["t"][0], abs=1e-12)
    assert w.times[-1] <= phases[-1]["t"][1] + 1e-9
    assert set(w.phases) <= {ph["name"] for ph in phases} | {"pause"}
    assert int(w.is_subgoal.sum()) == 2
    np.testing.assert_array_equal(w.free, w.reachable)  # collision=False


def test_far_poses_are_unreachable_and_deterministic(pringles):
    demo, robot = pringles
    t, T = _right_wrist(demo, 6)
    far = T.copy()
    far[:, 0, 3] += 2.0
    w = wrist_reachability(robot, demo.scene, "right", t, far, restarts=2, collision=False)
    assert not w.reachable.any() and not w.free.any()
    kw = {"seed": 3, "restarts": 3}
    a = wrist_reachability(robot, demo.scene, "right", t, T, **kw)
    b = wrist_reachability(robot, demo.scene, "right", t, T, **kw)
    np.testing.assert_array_equal(a.reachable, b.reachable)
    np.testing.assert_array_equal(a.free, b.free)
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=0)


def test_bad_shapes_raise(pringles):
    demo, robot = pringles
    t, T = _right_wrist(demo, 3)
    with pytest.raises(ValueError, match=r"\(3, 4, 4\)"):
        wrist_reachability(robot, demo.scene, "right", t, T[:, :3, 3])
    with pytest.raises(ValueError, match="times"):
        wrist_reachability(robot, demo.scene, "right", t[:, None], T)
    with pytest.raises(ValueError, match="arm"):
        wrist_reachability(robot, demo.scene, "middle", t, T)
    with pytest.raises(ValueError, match="step"):
        demo_reachability(demo, robot, step=0.0)
