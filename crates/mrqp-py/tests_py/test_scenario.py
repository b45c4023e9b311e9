"""A scenario run from Python gives the summary of the `mrqp scenario` command (`cargo xtask scenario
pole-placement --duration 1 --out DIR`, its summary.json), wall-clock fields aside."""

import json
import subprocess
from pathlib import Path

import mrqp

WALL_CLOCK = ("step_time_us", "wall", "elapsed")


def strip_wall_clock(x):
    if isinstance(x, dict):
        return {k: strip_wall_clock(v) for k, v in x.items() if not any(w in k for w in WALL_CLOCK)}
    if isinstance(x, list):
        return [strip_wall_clock(v) for v in x]
    return x


def test_python_run_equals_the_command_line(root, tmp_path):
    py = mrqp.run_scenario("pole-placement", out=tmp_path / "py", duration_s=1.0)
    assert py["completed"], py["stopped"]
    cli_out = tmp_path / "cli"
    subprocess.run(
        ["cargo", "xtask", "scenario", "pole-placement", "--duration", "1", "--out", str(cli_out)],
        cwd=root, check=True,
    )
    cli = json.loads((cli_out / "summary.json").read_text())
    assert strip_wall_clock(py["summary"]) == strip_wall_clock(cli)
    # Negative control: another duration is another summary.
    other = mrqp.run_scenario("pole-placement", out=tmp_path / "py2", duration_s=0.5)
    assert strip_wall_clock(other["summary"]) != strip_wall_clock(cli)
    assert len(py["log"]) == py["summary"]["ticks"]
    assert any(p.endswith(".png") for p in py["plots"])
    # The library writes the 3D replay beside the plots (mrqp_scenario::run::run_scenario), as the CLI does.
    assert py["replay"] is not None and py["replay"].endswith("replay.html"), py["summary"].get("notes")
    assert all(Path(p).is_file() for p in py["plots"] + [py["replay"]])


def test_mujoco_is_refused_with_the_reason():
    import pytest

    with pytest.raises(ValueError, match="kinematic integrator"):
        mrqp.run_scenario("pole-placement", duration_s=0.1, simulator={"engine": "mujoco"})
