import pytest
from _graph_helpers import cube, ids, make_graph

from pbd import ValidationError
from pbd.graph import Arc, Node, StrategyGraph


@pytest.fixture
def g3():
    # S -> A -> E; the constraint sets of §3.2.2 for Eq. 3.53
    return make_graph(
        "three",
        [
            ("S", (0.0, 0.0), [cube("s1")]),
            ("A", (1.0, 2.0), [cube("a1"), cube("a2")]),
            ("E", (3.0, 4.0), [cube("e1")]),
        ],
        [("S", "A", (1.0, 2.0), [cube("sa1")]), ("A", "E", (1.0, 3.0), [cube("ae1")])],
    )


def test_structure(g3):
    assert g3.source == "S" and g3.sink == "E"
    assert g3.successors("S") == ("A",) and g3.predecessors("E") == ("A",)
    assert g3.topological_order() == ("S", "A", "E")
    assert g3.is_linear()
    assert g3.arc("S->A").to_node == "A"
    assert g3.node("A").time == (1.0, 2.0)


def test_constraints_at_with_intervals(g3):
    # Without an assignment every constraint that may hold at t (node interval / arc span).
    assert ids(g3.constraints_at(0.0)) == ["s1", "sa1"]
    assert ids(g3.constraints_at(0.5)) == ["sa1"]
    assert ids(g3.constraints_at(1.5)) == ["a1", "a2", "sa1", "ae1"]
    assert ids(g3.constraints_at(2.5)) == ["ae1"]
    assert ids(g3.constraints_at(3.5)) == ["e1", "ae1"]
    assert ids(g3.constraints_at(5.0)) == []


def test_constraints_at_with_assignment(g3):
    # Eq. 3.53 with t_S = 0, t_A = 1.5, t_E = 3.5
    times = {"S": 0.0, "A": 1.5, "E": 3.5}
    assert ids(g3.constraints_at(1.0, times)) == ["sa1"]
    assert ids(g3.constraints_at(1.5, times)) == ["a1", "a2", "sa1", "ae1"]
    assert ids(g3.constraints_at(2.0, times)) == ["ae1"]
    with pytest.raises(ValidationError, match="no time given"):
        g3.constraints_at(1.0, {"S": 0.0})


def test_with_constraint_active_returns_new_graph(g3):
    g = g3.with_constraint_active("a2", False)
    assert g3.constraint("a2").active and not g.constraint("a2").active
    assert ids(g.constraints_at(1.5)) == ["a1", "sa1", "ae1"]
    assert ids(g.constraints_at(1.5, include_inactive=True)) == ["a1", "a2", "sa1", "ae1"]
    assert len(g.active_constraints()) == len(g3.active_constraints()) - 1
    with pytest.raises(KeyError):
        g3.with_constraint_active("nope", False)


def test_non_linear_and_source_sink_errors():
    g = make_graph(
        "fork",
        [("S", (0, 0), []), ("A", (1, 2), []), ("B", (1, 2), [])],
        [("S", "A", (1, 2), []), ("S", "B", (1, 2), [])],
    )
    assert not g.is_linear()
    assert g.source == "S"
    with pytest.raises(ValidationError, match="2 sinks"):
        _ = g.sink


def test_construction_checks():
    with pytest.raises(ValidationError, match="duplicate node id 'S'"):
        StrategyGraph("x", (Node("S", (0, 0)), Node("S", (1, 1))))
    with pytest.raises(ValidationError, match="unknown node 'Z'"):
        StrategyGraph("x", (Node("S", (0, 0)),), (Arc("S", "Z", (0, 1)),))
    with pytest.raises(ValidationError, match="lo > hi"):
        Node("S", (2.0, 1.0))
    with pytest.raises(ValidationError, match="duplicate constraint id 'c'"):
        StrategyGraph("x", (Node("S", (0, 0), (cube("c"),)), Node("E", (1, 1), (cube("c"),))))
    cyc = make_graph(
        "cyc",
        [("A", (0, 1), []), ("B", (0, 1), [])],
        [("A", "B", (0, 1), []), ("B", "A", (0, 1), [])],
    )
    with pytest.raises(ValidationError, match="cycle"):
        cyc.topological_order()


def test_temporal_constraints_as_objects(g3):
    tc = g3.node_time_constraint("A")
    assert tc.interval == (1.0, 2.0) and tc.id == "A.time"
    assert g3.arc_duration_constraint("A->E").interval == (1.0, 3.0)
