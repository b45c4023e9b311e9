"""The notebook-style examples under examples/python/ run as scripts (each cell in order)."""

import runpy

import pytest


@pytest.mark.parametrize("name", ["quickstart.py", "builder.py", "three_entities.py"])
def test_the_example_runs(root, name, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # whatever an example writes stays in the test's directory
    runpy.run_path(str(root / "examples" / "python" / name), run_name="__main__")
    out = capsys.readouterr().out
    assert "Solved" in out
