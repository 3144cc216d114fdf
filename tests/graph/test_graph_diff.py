import yaml
from _graph_helpers import POUR_IN

from pbd.graph import diff_graphs, load_graph


def test_diff_reports_edits(tmp_path):
    doc = yaml.safe_load(POUR_IN.read_text())
    doc["nodes"][2]["constraints"][0]["region"]["radius"] = [0.0, 0.06]  # widen a region
    doc["nodes"][1]["constraints"][0]["active"] = False  # deactivate a constraint
    del doc["arcs"][4]["constraints"][1]  # remove one
    doc["nodes"][3]["time"] = [3.9, 5.2]
    doc["arcs"][0]["duration"] = [0.7, 1.8]
    p = tmp_path / "edited.yaml"
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    a, b = load_graph(POUR_IN), load_graph(p)
    d = diff_graphs(a, b)
    changed = {c.id: c for c in d.changed_constraints}
    assert set(changed) == {
        "n2.position.bottle/opening.cup/opening",
        "n1.position.right/palm.bottle",
    }
    widened = changed["n2.position.bottle/opening.cup/opening"]
    assert widened.fields == ("region",)
    assert widened.before["region"]["radius"] == [0.0, 0.04]
    assert widened.after["region"]["radius"] == [0.0, 0.06]
    off = changed["n1.position.right/palm.bottle"]
    assert off.fields == ("active",) and off.before == {"active": True}
    assert d.removed_constraints == ("put_back.collision.bottle.cup",)
    assert d.added_constraints == ()
    assert [(c.id, c.fields) for c in d.changed_nodes] == [("n3", ("time",))]
    assert [(c.id, c.fields) for c in d.changed_arcs] == [("reach", ("duration",))]
    lines = d.lines()
    assert "- constraint put_back.collision.bottle.cup" in lines
    assert "~ constraint n1.position.right/palm.bottle: active: True -> False" in lines
    assert (
        "~ constraint n2.position.bottle/opening.cup/opening: region.radius: [0.0, 0.04] -> "
        "[0.0, 0.06]" in lines
    )
    assert not d.empty
    assert diff_graphs(a, a).empty and diff_graphs(a, a).lines() == []


def test_diff_detects_moved_and_added(tmp_path):
    doc = yaml.safe_load(POUR_IN.read_text())
    moved = doc["nodes"][4]["constraints"].pop(0)
    doc["nodes"][5]["constraints"].append(moved)
    doc["nodes"][5]["constraints"][0]["id"] = "n5.position.renamed"
    p = tmp_path / "moved.yaml"
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    d = diff_graphs(load_graph(POUR_IN), load_graph(p))
    assert d.added_constraints == ("n5.position.renamed",)
    assert d.removed_constraints == ("n5.position.bottle/bottom.start@n1/bottle/bottom",)
    [mv] = d.changed_constraints
    assert mv.id == "n4.direction.bottle.world" and mv.fields == ("location",)
    assert mv.before["location"] == "node n4" and mv.after["location"] == "node n5"
