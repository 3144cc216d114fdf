"""World-state interface: ArrayWorldState lookups, errors, and the caching wrapper."""

from __future__ import annotations

import numpy as np
import pytest

from pbd import PbdError
from pbd.constraints import ArrayWorldState, CachedWorldState, ContactQuery, WorldState
from pbd.spatial import random_transform


def _state(n: int = 4) -> ArrayWorldState:
    g = np.random.default_rng(3)
    return ArrayWorldState(
        poses={"hand": random_transform(g, n), "table": np.eye(4)},
        joints={"j1": np.arange(n, dtype=float), "j2": -np.arange(n, dtype=float)},
        forces={"tip": g.normal(size=(n, 3))},
        moments={"tip": g.normal(size=(n, 3))},
        contacts={("finger", "cap"): ContactQuery(g.normal(size=(n, 3)), g.normal(size=(n, 3)))},
        collisions={("arm", "table"): np.array([True, False, False, False][:n])},
        grasp_qualities={("cup", "right"): np.linspace(0.0, 1.0, n)},
        times=np.linspace(0.0, 1.5, n),
    )


def test_array_state_implements_protocol_and_infers_n():
    s = _state()
    assert isinstance(s, WorldState)
    assert s.n == 4
    assert s.frame_poses("hand").shape == (4, 4, 4)
    # A single (4, 4) pose is a static frame, broadcast to every state.
    T = s.frame_poses("table")
    assert T.shape == (4, 4, 4)
    np.testing.assert_array_equal(T[2], np.eye(4))
    np.testing.assert_array_equal(s.time, np.linspace(0.0, 1.5, 4))
    assert s.grasp_quality("cup", "right").shape == (4,)
    assert s.force("tip").shape == (4, 3) and s.moment("tip").shape == (4, 3)


def test_joint_values_in_requested_order():
    s = _state()
    np.testing.assert_array_equal(s.joint_values(["j2", "j1"])[3], [-3.0, 3.0])
    assert s.joint_values(["j1"]).shape == (4, 1)


def test_collision_is_symmetric_and_any_pair():
    s = _state()
    np.testing.assert_array_equal(s.collision(["table", "arm"]), [True, False, False, False])
    with pytest.raises(PbdError, match=r"\(arm, cup\)"):
        s.collision(["arm", "table", "cup"])


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda s: s.frame_poses("bottle/opening"), "bottle/opening"),
        (lambda s: s.joint_values(["j1", "elbow"]), "elbow"),
        (lambda s: s.force("thumb"), "thumb"),
        (lambda s: s.moment("wrist"), "wrist"),
        (lambda s: s.grasp_quality("cup", "left"), "left"),
    ],
)
def test_missing_entries_raise_pbd_error_naming_them(call, name):
    with pytest.raises(PbdError, match=name):
        call(_state())


def test_contact_is_directional_with_hint():
    s = _state()
    assert s.contact("finger", "cap").n == 4
    with pytest.raises(PbdError, match=r"directional"):
        s.contact("cap", "finger")


def test_missing_time_raises():
    s = ArrayWorldState(poses={"a": np.eye(4)}, n=2)
    assert s.frame_poses("a").shape == (2, 4, 4)
    with pytest.raises(PbdError, match="time"):
        _ = s.time


def test_inconsistent_sizes_and_shapes_raise_value_error():
    with pytest.raises(ValueError, match="3 states, expected 2"):
        ArrayWorldState(joints={"a": np.zeros(2), "b": np.zeros(3)})
    with pytest.raises(ValueError, match=r"force at 'tip' must have shape \(n, 3\)"):
        ArrayWorldState(forces={"tip": np.zeros((2, 4))})
    with pytest.raises(ValueError, match="infer"):
        ArrayWorldState(poses={"a": np.eye(4)})
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        ContactQuery(np.zeros((2, 3)), np.zeros((3, 3)))


def test_state_is_frozen_and_copies_inputs():
    j = np.zeros(3)
    s = ArrayWorldState(joints={"a": j})
    with pytest.raises(AttributeError):
        s.n = 5  # type: ignore[misc]
    with pytest.raises(TypeError):
        s.joints["b"] = np.zeros(3)  # type: ignore[index]
    j[0] = 7.0
    assert s.joint_values(["a"])[0, 0] == 0.0
    with pytest.raises(ValueError, match="read-only"):
        s.joints["a"][0] = 1.0


class _CountingState:
    """Wraps a state and counts pose lookups."""

    def __init__(self, s):
        self.s = s
        self.calls = 0

    def __getattr__(self, name):
        return getattr(self.s, name)

    def frame_poses(self, frame_id):
        self.calls += 1
        return self.s.frame_poses(frame_id)


def test_cached_state_looks_each_frame_up_once():
    inner = _CountingState(_state())
    c = CachedWorldState(inner)
    a = c.frame_poses("hand")
    b = c.frame_poses("hand")
    assert a is b and inner.calls == 1
    assert c.n == 4
    np.testing.assert_array_equal(c.joint_values(["j1", "j2"]), inner.joint_values(["j1", "j2"]))
    with pytest.raises(PbdError, match="nowhere"):
        c.frame_poses("nowhere")


def test_subset_equals_a_state_built_from_the_rows():
    rng = np.random.default_rng(3)
    n = 12
    full = ArrayWorldState(
        poses={"a": random_transform(rng, n), "static": np.eye(4)},
        joints={"j": rng.normal(size=n)},
        forces={"f": rng.normal(size=(n, 3))},
        contacts={("a", "b"): ContactQuery(rng.normal(size=(n, 3)), rng.normal(size=(n, 3)))},
        collisions={("b", "a"): rng.random(n) > 0.5},
        grasp_qualities={("a", "right"): rng.random(n)},
        times=np.arange(n) * 0.1,
    )
    ix = np.array([0, 3, 4, 11])
    sub = full.subset(ix)
    assert sub.n == 4
    np.testing.assert_array_equal(sub.frame_poses("a"), full.frame_poses("a")[ix])
    np.testing.assert_array_equal(sub.frame_poses("static"), np.broadcast_to(np.eye(4), (4, 4, 4)))
    np.testing.assert_array_equal(sub.joint_values(["j"])[:, 0], full.joints["j"][ix])
    np.testing.assert_array_equal(sub.force("f"), full.force("f")[ix])
    np.testing.assert_array_equal(
        sub.contact("a", "b").distance, full.contacts[("a", "b")].distance[ix]
    )
    np.testing.assert_array_equal(sub.collision(["a", "b"]), full.collision(["a", "b"])[ix])
    np.testing.assert_array_equal(
        sub.grasp_quality("a", "right"), full.grasp_quality("a", "right")[ix]
    )
    np.testing.assert_array_equal(sub.time, full.time[ix])
    with pytest.raises(ValueError):
        sub.poses["a"][0, 0, 0] = 1.0  # rows are read-only like the state they come from
    with pytest.raises(ValueError, match="shape"):
        full.subset(np.zeros((2, 2), dtype=int))
