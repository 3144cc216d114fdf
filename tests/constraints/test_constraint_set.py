"""ConstraintSet: grouped, vectorised evaluation equals per-constraint evaluation."""

from __future__ import annotations

import numpy as np
import pytest
from _cst_helpers import cube, rng

from pbd import ValidationError
from pbd.constraints import (
    STACK_MAX_STATES,
    ArrayWorldState,
    CachedWorldState,
    ConfigurationConstraint,
    ConstraintSet,
    ContactDistanceConstraint,
    ContactQuery,
    DirectionConstraint,
    MomentConstraint,
    OrientationConstraint,
    PositionConstraint,
    TemporalConstraint,
)
from pbd.regions import Hypercube
from pbd.spatial import random_transform

N = 60


def _world(n: int = N):
    g = rng(7)
    frames = ["a", "b", "c", "d"]
    return ArrayWorldState(
        poses={f: random_transform(g, n, scale=0.2) for f in frames},
        joints={"j1": g.uniform(-1, 1, n), "j2": g.uniform(-1, 1, n)},
        moments={"a": g.normal(size=(n, 3))},
        contacts={("a", "b"): ContactQuery(g.normal(size=(n, 3)) * 0.01, g.normal(size=(n, 3)))},
        times=np.linspace(0.0, 3.0, n),
    )


def _set():
    box = Hypercube([0.0, 0.0, 0.0], [-0.2, -0.3, -0.1], [0.25, 0.2, 0.3])
    return ConstraintSet(
        (
            PositionConstraint(id="p1", frames=("a", "b", "c"), region=box),
            OrientationConstraint(id="o1", frames=("a", "b", "b"), region=cube(half=1.5)),
            PositionConstraint(id="p2", frames=("c", "d", "a"), region=box, active=False),
            DirectionConstraint(id="d1", frames=("b", "a", "d"), region=box, axis=(1, 0, 0)),
            MomentConstraint(id="m1", frames=("a", "c", "d"), region=cube(half=1.0)),
            ContactDistanceConstraint(id="cd", frames=("a", "b"), region=cube(half=0.015)),
            ConfigurationConstraint(
                id="q", frames=("robot",), joints=("j2", "j1"), region=cube(2, 0.7)
            ),
            TemporalConstraint.from_interval("t", [0.5, 2.5]),
            PositionConstraint(id="p3", frames=("d", "a", "b"), region=box),
        )
    )


@pytest.mark.parametrize("n", [1, N, STACK_MAX_STATES + 1])  # stacked and per-constraint paths
def test_set_distance_matches_each_constraint(n):
    s, cs = _world(n), _set()
    D = cs.distance(s)
    assert D.shape == (n, len(cs)) and cs.ids[2] == "p2"
    for j, c in enumerate(cs):
        np.testing.assert_allclose(D[:, j], c.distance(s), atol=1e-12)
    V = cs.violations(s)
    for j, c in enumerate(cs):
        np.testing.assert_array_equal(V[:, j], ~c.satisfied(s))
    np.testing.assert_array_equal(cs.satisfied(s), ~V.any(axis=1))
    if n > 1:
        assert 0 < V.sum() < V.size
    # Loose tolerance accepts everything finite.
    assert cs.satisfied(s, tol=1e3).all()
    ids = cs.violated_ids(s)
    assert ids[0] == tuple(i for i, v in zip(cs.ids, V[0], strict=True) if v)


def test_grouped_values_share_lookups_and_equal_single_values():
    s, cs = _world(), _set()
    calls = []

    class Counting(CachedWorldState):
        def frame_poses(self, frame_id):
            calls.append(frame_id)
            return super().frame_poses(frame_id)

    vals = cs.values(Counting(s))
    for c, v in zip(cs, vals, strict=True):
        np.testing.assert_allclose(v, c.value(s), atol=1e-12)
    # Each frame pose reaches the underlying state at most once per evaluation.
    inner = []

    class Inner:
        def __getattr__(self, name):
            return getattr(s, name)

        def frame_poses(self, frame_id):
            inner.append(frame_id)
            return s.frame_poses(frame_id)

    cs.distance(Inner())
    assert sorted(inner) == sorted(set(inner)) == ["a", "b", "c", "d"]


def test_active_only_and_lookup():
    cs = _set()
    act = cs.active_only()
    assert "p2" not in act.ids and len(act) == len(cs) - 1
    assert cs.by_id("q").joints == ("j2", "j1")
    with pytest.raises(KeyError):
        cs.by_id("nope")
    with pytest.raises(ValidationError, match="duplicate"):
        ConstraintSet((cs[0], cs[0]))
    empty = ConstraintSet()
    assert empty.distance(_world()).shape == (N, 0)
    assert empty.satisfied(_world()).all()
