import argparse
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from pbd.cli import _graph

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
POUR_IN = FIXTURES / "pour_in_model.yaml"
MINIMAL = FIXTURES / "graph" / "minimal.yaml"
HAVE_FULL_CLI = importlib.util.find_spec("pbd.cli._scene") is not None


def run(argv, capsys):
    """Run a graph subcommand as `pbd` does; the full dispatcher when every module exists."""
    if HAVE_FULL_CLI:
        from pbd.cli import main

        code = main(argv)
    else:
        parser = argparse.ArgumentParser(prog="pbd")
        _graph.register(parser.add_subparsers(dest="command"))
        args = parser.parse_args(argv)
        try:
            code = args.func(args)
        except Exception as exc:  # the dispatcher's PbdError handling
            from pbd import PbdError

            if not isinstance(exc, PbdError):
                raise
            print(f"pbd: {exc}", file=sys.stderr)
            code = 1
    out = capsys.readouterr()
    return code, out.out, out.err


def mutate(tmp_path, name, edit):
    doc = yaml.safe_load(MINIMAL.read_text())
    edit(doc)
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return p


def test_validate_good_files(capsys):
    code, out, _ = run(["validate", str(POUR_IN), str(MINIMAL)], capsys)
    assert code == 0 and out.strip() == "2 file(s) valid"


def bad_files(tmp_path):
    c0 = ["nodes", 1, "constraints", 0]

    def at(doc, path):
        for k in path:
            doc = doc[k]
        return doc

    files = {
        "schema.yaml": (
            lambda d: at(d, c0)["region"].__setitem__("radius", [0.1]),
            "nodes[1].constraints[0].region.radius: [0.1] is too short",
        ),
        "frame.yaml": (
            lambda d: at(d, c0)["frames"].__setitem__(0, "ghost"),
            "nodes[1].constraints[0].frames[0]: unknown frame 'ghost'",
        ),
        "dup.yaml": (
            lambda d: d["frames"].append({"id": "a", "kind": "object"}),
            "frames[2].id: duplicate frame id 'a'",
        ),
        "interval.yaml": (
            lambda d: d["arcs"][0].__setitem__("duration", [2.0, 0.5]),
            "arcs[0].duration: interval [2.0, 0.5] has lo > hi",
        ),
        "range.yaml": (
            lambda d: at(d, c0)["region"].__setitem__("radius", [0.3, 0.1]),
            "nodes[1].constraints[0].region.radius: r0 must be <= r1",
        ),
        "major.yaml": (
            lambda d: d.__setitem__("format", "pbd.strategy_graph/2"),
            "format: 'pbd.strategy_graph/2' has major version 2",
        ),
    }
    out = {}
    for name, (edit, expected) in files.items():
        out[name] = (mutate(tmp_path, name, edit), expected)
    syntax = tmp_path / "syntax.yaml"
    syntax.write_text("format: pbd.strategy_graph/1\nname: [unclosed\nnodes: []\n")
    out["syntax.yaml"] = (syntax, "line 3, column 6: YAML syntax error")
    out["missing.yaml"] = (tmp_path / "missing.yaml", "no such file")
    return out


def test_validate_reports_every_bad_file(tmp_path, capsys):
    files = bad_files(tmp_path)
    paths = [str(p) for p, _ in files.values()]
    code, out, err = run(["validate", str(MINIMAL), *paths], capsys)
    assert code == 1
    assert "Traceback" not in out + err
    lines = out.splitlines()
    for p, expected in files.values():
        mine = [ln for ln in lines if ln.startswith(f"{p}: ")]
        assert mine, (p, lines)
        assert any(ln.startswith(f"{p}: {expected}") for ln in mine), (expected, mine)
    assert not any(ln.startswith(str(MINIMAL)) for ln in lines)


def test_validate_subprocess_no_traceback(tmp_path):
    if not HAVE_FULL_CLI:
        pytest.skip("pbd.cli._scene is not written yet; `python -m pbd` cannot start")
    files = bad_files(tmp_path)
    r = subprocess.run(
        [sys.executable, "-m", "pbd", "validate", *[str(p) for p, _ in files.values()]],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 1
    assert "Traceback" not in r.stdout + r.stderr
    assert len(r.stdout.splitlines()) >= len(files)


def test_info(capsys):
    code, out, _ = run(["info", str(POUR_IN)], capsys)
    assert code == 0
    assert "name: pour_in" in out
    assert "6 nodes, 5 arcs" in out and "linear" in out
    lines = out.splitlines()
    grasp = [ln for ln in lines if ln.startswith("grasp_quality ")]
    assert grasp and grasp[0].split()[-1] == "7"
    assert any(ln.split()[:2] == ["n1", "[1,"] for ln in lines)
    assert any(ln.startswith("bottle/opening ") for ln in lines)


def test_info_bad_file_is_one_line(tmp_path, capsys):
    p = mutate(tmp_path, "x.yaml", lambda d: d["nodes"][1].__setitem__("time", [5.0, 1.0]))
    code, out, err = run(["info", str(p)], capsys)
    assert code == 1
    assert err.strip() == f"pbd: {p}: nodes[1].time: interval [5.0, 1.0] has lo > hi"


def test_diff(tmp_path, capsys):
    doc = yaml.safe_load(POUR_IN.read_text())
    doc["nodes"][1]["constraints"][2]["active"] = False
    p = tmp_path / "edited.yaml"
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    code, out, _ = run(["diff", str(POUR_IN), str(p)], capsys)
    assert code == 0
    assert out.strip() == (
        "~ constraint n1.contact_distance.right/index.tip.bottle: active: True -> False"
    )
    code, out, _ = run(["diff", "--exit-code", str(POUR_IN), str(p)], capsys)
    assert code == 1
    code, out, _ = run(["diff", "--exit-code", str(POUR_IN), str(POUR_IN)], capsys)
    assert code == 0 and out.strip() == "no differences"
