import pytest
from _graph_helpers import cube, ids, make_graph

from pbd import ValidationError
from pbd.graph import (
    concatenate,
    decompose,
    graph_to_document,
    linearize,
    simplify,
    superimpose,
)


def arcs_of(g):
    return {(a.from_node, a.to_node, a.duration, tuple(ids(a.constraints))) for a in g.arcs}


def model_a():
    # Fig. B.1a: S -> 1 -> E, arc constraint sets c11, c12
    return make_graph(
        "a",
        [("S", (0.0, 1.0), [cube("sa")]), ("1", (1.0, 2.0), [cube("n1")]), ("E", (2.0, 4.0), [])],
        [("S", "1", (1.0, 1.5), [cube("c11")]), ("1", "E", (0.5, 2.0), [cube("c12")])],
    )


def model_b(same_middle: bool):
    # Fig. B.1b: S -> 3 -> E; with same_middle, node 3 and its arcs equal those of model a
    mid = cube("n1") if same_middle else cube("n3", half=0.2)
    first = cube("c11") if same_middle else cube("c31", half=0.3)
    return make_graph(
        "b",
        [
            ("S", (0.5, 2.0), [cube("sb", half=0.05)]),
            ("3", (1.0, 2.0), [mid]),
            ("E", (1.0, 3.0), []),
        ],
        [("S", "3", (1.0, 1.5), [first]), ("3", "E", (0.5, 2.0), [cube("c12")])],
    )


def test_superimpose_fig_b1c():
    g = superimpose(model_a(), model_b(False))
    assert [n.id for n in g.nodes] == ["S", "1", "E", "3"]
    # S and E carry both temporal constraints: intervals intersect
    assert g.node("S").time == (0.5, 1.0) and g.node("E").time == (2.0, 3.0)
    assert ids(g.node("S").constraints) == ["sa", "sb"]
    # the colliding constraint id c12 of b is primed
    assert arcs_of(g) == {
        ("S", "1", (1.0, 1.5), ("c11",)),
        ("1", "E", (0.5, 2.0), ("c12",)),
        ("S", "3", (1.0, 1.5), ("c31",)),
        ("3", "E", (0.5, 2.0), ("c12'",)),
    }
    assert g.source == "S" and g.sink == "E"


def test_superimpose_disjoint_source_times_fail():
    b = make_graph(
        "b", [("S", (5.0, 6.0), []), ("E", (7.0, 8.0), [])], [("S", "E", (1.0, 2.0), [])]
    )
    with pytest.raises(ValidationError, match="do not overlap"):
        superimpose(model_a(), b)


def test_simplify_fig_b1d_merges_identical_nodes_and_arcs():
    g = superimpose(model_a(), model_b(True))
    # b's middle node "3" got id "3"; its constraint ids n1, c11, c12 were primed
    assert {n.id for n in g.nodes} == {"S", "1", "3", "E"}
    s = simplify(g)
    assert [n.id for n in s.nodes] == ["S", "1", "E"]
    assert arcs_of(s) == {("S", "1", (1.0, 1.5), ("c11",)), ("1", "E", (0.5, 2.0), ("c12",))}
    assert s.is_linear()


def test_simplify_keeps_different_parallel_arcs():
    g = superimpose(model_a(), model_b(True))
    # make b's first arc differ: nodes still merge (identical), the arcs stay parallel
    g = g.map_constraints(lambda c: cube("c11x", half=0.3) if c.id == "c11'" else c)
    s = simplify(g)
    assert [n.id for n in s.nodes] == ["S", "1", "E"]
    assert arcs_of(s) == {
        ("S", "1", (1.0, 1.5), ("c11",)),
        ("S", "1", (1.0, 1.5), ("c11x",)),
        ("1", "E", (0.5, 2.0), ("c12",)),
    }
    assert len({a.id for a in s.arcs}) == 3


def test_simplify_does_not_merge_along_a_path():
    c = [cube("x")]
    g = make_graph(
        "p",
        [("S", (0, 0), []), ("A", (1, 1), c), ("B", (1, 1), [cube("y")]), ("E", (2, 2), [])],
        [("S", "A", (1, 1), []), ("A", "B", (0, 0), []), ("B", "E", (1, 1), [])],
    )
    assert [n.id for n in simplify(g).nodes] == ["S", "A", "B", "E"]


def test_concatenate_fig_b1e():
    a = model_a()
    b = make_graph(
        "b",
        [("S2", (0.0, 0.0), [cube("s2")]), ("2", (1.0, 1.5), [cube("n2")]), ("E2", (2.0, 3.0), [])],
        [("S2", "2", (1.0, 1.5), [cube("c21")]), ("2", "E2", (0.5, 1.5), [])],
    )
    g = concatenate(a, b)
    assert [n.id for n in g.nodes] == ["S", "1", "E", "2", "E2"]
    # b is shifted by lo(E) - lo(S2) = 2 s; the joined node keeps both intervals' intersection
    assert g.node("E").time == (2.0, 2.0)
    assert ids(g.node("E").constraints) == ["s2"]
    assert g.node("2").time == (3.0, 3.5) and g.node("E2").time == (4.0, 5.0)
    assert arcs_of(g) == {
        ("S", "1", (1.0, 1.5), ("c11",)),
        ("1", "E", (0.5, 2.0), ("c12",)),
        ("E", "2", (1.0, 1.5), ("c21",)),
        ("2", "E2", (0.5, 1.5), ()),
    }
    assert g.is_linear() and g.source == "S" and g.sink == "E2"


def fork_join():
    # Fig. B.2: two parallel branches before the split node M, one after
    return make_graph(
        "fj",
        [
            ("S", (0, 0), []),
            ("A", (1, 2), [cube("a")]),
            ("B", (1, 3), [cube("b")]),
            ("M", (3, 4), [cube("m")]),
            ("C", (5, 6), []),
            ("E", (7, 8), [cube("e")]),
        ],
        [
            ("S", "A", (1, 2), [cube("sa")]),
            ("S", "B", (1, 3), []),
            ("A", "M", (1, 2), []),
            ("B", "M", (0, 2), [cube("bm")]),
            ("M", "C", (1, 3), []),
            ("C", "E", (1, 3), []),
        ],
    )


def test_decompose_fig_b2_and_back():
    g = fork_join()
    g1, g2 = decompose(g, "M")
    assert [n.id for n in g1.nodes] == ["S", "A", "B", "M"]
    assert [n.id for n in g2.nodes] == ["M", "C", "E"]
    assert (g1.source, g1.sink, g2.source, g2.sink) == ("S", "M", "M", "E")
    assert {a.id for a in g1.arcs} == {"S->A", "S->B", "A->M", "B->M"}
    assert {a.id for a in g2.arcs} == {"M->C", "C->E"}
    assert g2.node("M").time == (3.0, 4.0)
    # concatenating the parts restores the graph, except that M's constraint now comes twice
    back = concatenate(g1, g2, name="fj")
    assert ids(back.node("M").constraints) == ["m", "m'"]
    back = back.map_constraints(lambda c: c)
    doc, want = graph_to_document(back), graph_to_document(g)
    doc["nodes"][3]["constraints"] = doc["nodes"][3]["constraints"][:1]
    assert doc == want


@pytest.mark.parametrize("node", ["A", "S", "E"])
def test_decompose_needs_a_cut_node(node):
    with pytest.raises(ValidationError):
        decompose(fork_join(), node)


def diamond():
    return make_graph(
        "diamond",
        [
            ("S", (0.0, 0.0), [cube("s")]),
            ("A", (1.0, 2.0), [cube("a")]),
            ("B", (2.0, 4.0), [cube("b")]),
            ("E", (5.0, 6.0), [cube("e")]),
        ],
        [
            ("S", "A", (1.0, 2.0), [cube("c1")]),
            ("S", "B", (2.0, 3.0), [cube("c2")]),
            ("A", "E", (3.0, 4.0), [cube("c3")]),
            ("B", "E", (1.0, 2.0), [cube("c4")]),
        ],
    )


def test_linearize_diamond_eq_b5_b10():
    g = diamond()
    lin = linearize(g)
    assert [n.id for n in lin.nodes] == ["S", "A", "B", "E"]  # by interval centres (B.3)
    assert lin.is_linear()
    steps = [(a.from_node, a.to_node, a.duration, ids(a.constraints)) for a in lin.arcs]
    assert steps == [
        # B.5: union of spanning arcs; B.7: [min l, max u] of the arcs into the target
        ("S", "A", (1.0, 2.0), ["c1", "c2@S->A"]),
        ("A", "B", (2.0, 3.0), ["c2@A->B", "c3@A->B"]),
        ("B", "E", (1.0, 4.0), ["c3@B->E", "c4"]),
    ]
    # B.6: node constraints unchanged; B.8-B.10: times accumulate from the first node
    assert [ids(n.constraints) for n in lin.nodes] == [["s"], ["a"], ["b"], ["e"]]
    assert [n.time for n in lin.nodes] == [(0.0, 0.0), (1.0, 2.0), (3.0, 5.0), (4.0, 9.0)]
    # a copied constraint keeps its region
    assert lin.constraint("c2@A->B").region.to_dict() == g.constraint("c2").region.to_dict()


def test_linearize_explicit_order_and_errors():
    lin = linearize(diamond(), ["S", "B", "A", "E"])
    steps = [(a.from_node, a.to_node, a.duration, ids(a.constraints)) for a in lin.arcs]
    assert steps == [
        ("S", "B", (2.0, 3.0), ["c1@S->B", "c2"]),
        ("B", "A", (1.0, 2.0), ["c1@B->A", "c4@B->A"]),
        ("A", "E", (1.0, 4.0), ["c3", "c4@A->E"]),
    ]
    with pytest.raises(ValidationError, match="not topological"):
        linearize(diamond(), ["S", "E", "A", "B"])
    with pytest.raises(ValidationError, match="permutation"):
        linearize(diamond(), ["S", "A", "E"])
