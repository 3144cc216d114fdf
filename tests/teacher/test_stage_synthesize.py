"""Stage ``synthesize``: pure run() and the command line."""

from __future__ import annotations

from pbd.tasks import task_path
from stages import synthesize as stage


def test_run_and_main(tmp_path, capsys):
    out = tmp_path / "raw_demos" / "grasp_pringles" / "initial"
    paths = stage.run(task_path("grasp_pringles"), "initial", out, n=2, seed=4)
    assert [p.name for p in paths] == ["demo_000.mcap", "demo_001.mcap"]
    assert not list(out.glob(".*.tmp"))
    rc = stage.main(
        [
            str(task_path("grasp_pringles")),
            "--set",
            "initial",
            "--out",
            str(tmp_path / "one"),
            "--n",
            "2",
            "--seed",
            "4",
            "--demo",
            "demo_001",
        ]
    )
    assert rc == 0
    assert (tmp_path / "one" / "demo_001.mcap").read_bytes() == paths[1].read_bytes()
    assert not (tmp_path / "one" / "demo_000.mcap").exists()
    rc = stage.main([str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "x")])
    assert rc == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing.yaml: cannot read task file" in err[0]
