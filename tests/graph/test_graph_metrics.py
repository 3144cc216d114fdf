import numpy as np
import pytest
from _graph_helpers import cube, make_graph

from pbd.constraints import ArrayWorldState, constraint_from_dict
from pbd.graph import constraint_distance, hausdorff_distance, path_model_distance


def box(cid, half, frames=("a", "b", "b"), kind="position"):
    return constraint_from_dict(
        {
            "id": cid,
            "type": kind,
            "frames": list(frames),
            "region": {
                "type": "box",
                "center": [0.3, -0.2, 0.1],
                "rotation": [0.2, 0.4, -0.1],
                "lower": [-h for h in half],
                "upper": list(half),
            },
        }
    )


def test_hausdorff_concentric_boxes_one_axis():
    # Farthest points lie on the extended faces: d_H = difference of the half-extents (0.05 m).
    c1, c2 = box("c1", [0.1, 0.1, 0.1]), box("c2", [0.1, 0.1, 0.15])
    d = constraint_distance(c1, c2, n=4000, rng=np.random.default_rng(1))
    assert d == pytest.approx(0.05, abs=2e-3)
    assert d <= 0.05 + 1e-9  # a sample estimate never exceeds the supremum
    assert constraint_distance(c2, c1, n=4000, rng=np.random.default_rng(1)) == pytest.approx(
        0.05, abs=2e-3
    )
    assert constraint_distance(c1, c1, n=500) == 0.0


def test_hausdorff_concentric_cubes_corner_bound():
    # All half-extents differ by 0.1: the supremum sqrt(3) * 0.1 is attained at the corners.
    r1, r2 = cube("a", half=0.1).region, cube("b", half=0.2).region
    d = hausdorff_distance(r1, r2, n=4000, rng=np.random.default_rng(2))
    assert 0.1 < d <= np.sqrt(3) * 0.1 + 1e-9
    assert d == pytest.approx(np.sqrt(3) * 0.1, rel=0.15)


def test_constraint_distance_infinite_for_other_function():
    assert constraint_distance(box("x", [0.1] * 3), box("y", [0.1] * 3, ("a", "c", "c"))) == np.inf
    assert constraint_distance(box("x", [0.1] * 3), box("y", [0.1] * 3, kind="force")) == np.inf


@pytest.fixture
def moving():
    # frame a moves along x of b at 0.1 m/s for 2 s, sampled at 101 states
    t = np.linspace(0.0, 2.0, 101)
    T = np.tile(np.eye(4), (t.size, 1, 1))
    T[:, 0, 3] = 0.1 * t
    return ArrayWorldState(poses={"a": T, "b": np.eye(4)}, times=t)


def path_graph():
    return make_graph(
        "p",
        [
            ("S", (0.0, 0.0), [cube("s", half=0.05)]),
            ("E", (1.5, 2.5), [cube("e", half=0.05, center=(0.2, 0.0, 0.0))]),
        ],
        [("S", "E", (1.0, 3.0), [cube("arc", half=0.15)])],
    )


def test_path_model_distance_eq_b2(moving):
    g = path_graph()
    # nodes obeyed; the arc cube ends at x = 0.15, the path reaches 0.2
    assert path_model_distance(moving, g, {"S": 0.0, "E": 2.0}) == pytest.approx(0.05, abs=1e-9)
    # inactive constraints do not count unless asked
    g2 = g.with_constraint_active("arc", False)
    assert path_model_distance(moving, g2, {"S": 0.0, "E": 2.0}) == pytest.approx(0.0, abs=1e-12)
    assert path_model_distance(
        moving, g2, {"S": 0.0, "E": 2.0}, include_inactive=True
    ) == pytest.approx(0.05, abs=1e-9)
    # segmenting E at 1.5 s puts the path 0.05 m short of E's cube and keeps the arc inside
    assert path_model_distance(moving, g, {"S": 0.0, "E": 1.5}) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("times", [{"S": 0.0}, {"S": 0.0, "E": 3.0}, {"S": 0.5, "E": 2.0}])
def test_path_model_distance_inconsistent_segmentation(moving, times):
    assert path_model_distance(moving, path_graph(), times) == np.inf
