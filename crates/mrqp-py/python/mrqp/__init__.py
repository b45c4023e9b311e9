"""mrqp from Python: multi-robot QP whole-body control on numpy arrays.

The dynamics functions carry Pinocchio's Python names, argument orders and conventions, so that a Pinocchio
user swaps calls one for one::

    import numpy as np
    import mrqp

    model = mrqp.Model.load("jvrc1")          # or mrqp.Model.from_urdf("robot.urdf")
    data = model.createData()
    q = mrqp.randomConfiguration(model)
    tau = mrqp.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv))

Conventions (equal to Pinocchio's, see docs/conventions.md): SI units; a free flyer's configuration is
``[x, y, z, qx, qy, qz, qw]`` (quaternion xyzw) and its velocity ``[v; w]`` is expressed in the base's local
frame; spatial vectors are ``[linear; angular]``; gravity ``(0, 0, -9.81)``.

Arrays: inputs are float64 numpy arrays. A contiguous vector of more than 128 elements is read in place (no
copy); a shorter one (every state of JVRC-1 and the human) is copied once, which costs less than numpy's
borrow check of a view; a strided view is copied once; another dtype raises ``TypeError`` (never converted), a wrong shape ``ValueError``, NaN or a
non-unit quaternion ``mrqp.MrqpError`` (a ``ValueError``) with the Rust message; an unreadable file
``OSError``; an unknown frame or joint name ``KeyError``.
"""

import os

from . import _mrqp
from ._mrqp import *  # noqa: F401,F403
from ._mrqp import __version__  # noqa: F401

__all__ = [name for name in dir(_mrqp) if not name.startswith("_")]


def _toml_value(value):
    """A Python value as a TOML value for a `--set` assignment."""
    import json

    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, (str, os.PathLike)):
        return json.dumps(str(value))
    raise TypeError(f"override value {value!r} must be a number, a bool or a string")


def _assignments(overrides, prefix=""):
    out = []
    for key, value in overrides.items():
        if isinstance(value, dict):
            out += _assignments(value, f"{prefix}{key}.")
        else:
            out.append(f"{prefix}{key}={_toml_value(value)}")
    return out


def _read_csv(path):
    """A CSV log as a pandas DataFrame when pandas is installed, else a dict column -> float64 array."""
    try:
        import pandas
    except ImportError:
        pandas = None
    if pandas is not None:
        return pandas.read_csv(path)
    import numpy as np

    with open(path) as f:
        header = f.readline().strip().split(",")
    values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: values[:, i] for i, name in enumerate(header)}


def _scenario_path(path_or_name):
    """A scenario file, or the shipped scenario of that name (``scenarios/<name>.toml``)."""
    from pathlib import Path

    p = Path(path_or_name)
    if p.suffix != ".toml" and not p.exists():
        p = Path(repository_root()) / "scenarios" / f"{path_or_name}.toml"
    return p


def _controller_from_scenario(path_or_name: "str | os.PathLike[str]", **overrides: object) -> "Controller":
    """The controller ``mrqp scenario FILE`` runs for a scenario file (robot, human, pole; the file's
    method, rate, take, subject, weights and gains), built by the scenario crate's own system builder.

    path_or_name: a scenario file (``.toml``) or a shipped scenario's name (``"balance-assist"``).
    overrides: the file's keys, as for ``run_scenario`` (``rate_hz=1000.0, human={"mass_kg": 80.0}``).

    The take is read, checked and retargeted as the run does it; ``initial_states()`` gives the run's
    first states, one ``(q, v)`` pair per entity in ``entity_names`` order. Raises ``FileNotFoundError``
    for a missing file and ``mrqp.MrqpError`` for an invalid value (``file:line: key ...``).
    """
    return Controller._from_scenario_file(str(_scenario_path(path_or_name)), _assignments(overrides))


Controller.from_scenario = staticmethod(_controller_from_scenario)


def run_scenario(path_or_name: "str | os.PathLike[str]", out: "str | os.PathLike[str] | None" = None,
                 **overrides: object) -> dict:
    """Runs a scenario file as `mrqp scenario FILE` does, with the kinematic integrator.

    path_or_name: a scenario file (``.toml``) or the name of a shipped one (``"pole-placement"`` for
    ``scenarios/pole-placement.toml`` of the repository, see ``repository_root()``).
    out: the output folder (default ``target/scenarios/python-<name>`` in the repository).
    overrides: the file's keys, e.g. ``duration_s=1.0, method="cascaded", human={"mass_kg": 80.0}``
    (``--set`` of the command line; values in the file's units: s, Hz, m, kg).

    Physics (``simulator.engine = "mujoco"``) is not available from Python: MuJoCo's shared library is not on
    a Python user's path; use ``cargo xtask scenario FILE --sim mujoco``.

    Returns a dict: ``summary`` (``summary.json`` as a dict, NaN as None), ``completed`` (bool),
    ``stopped`` (why a run stopped early, or None), ``log`` (``log.csv``: one row per control tick, a pandas
    DataFrame when pandas is installed, else a dict column -> float64 array), ``logs`` (every CSV log of the
    folder by file name), ``plots`` (paths of the PNG and SVG figures), ``replay`` (path of
    ``replay.html`` or None) and ``out`` (the folder). The GIL is released during the run.
    """
    import json
    from pathlib import Path

    p = _scenario_path(path_or_name)
    name = p.stem
    out = Path(out) if out is not None else Path(repository_root()) / "target" / "scenarios" / f"python-{name}"
    completed, stopped, _scenario, _method, _rate = _mrqp._run_scenario_files(
        str(p), _assignments(overrides), str(out)
    )
    summary = json.loads((out / "summary.json").read_text())
    logs = {f.name: _read_csv(f) for f in sorted(out.glob("*.csv"))}
    replay = out / "replay.html"
    return {
        "summary": summary,
        "completed": completed,
        "stopped": stopped,
        "log": logs.get("log.csv"),
        "logs": logs,
        "plots": sorted(str(f) for f in out.iterdir() if f.suffix in (".png", ".svg")),
        "replay": str(replay) if replay.exists() else None,
        "out": str(out),
    }


__all__ += ["run_scenario"]
