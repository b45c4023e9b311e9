"""Run by `cargo xtask python` in a fresh venv after `pip install crates/mrqp-py`: the package installed from
the repository (maturin as the build backend of pyproject.toml) imports, finds the model cache and the
repository's takes and scenarios, and ships its type stubs."""

import sys
from pathlib import Path

import numpy as np

import mrqp


def main():
    here = Path(mrqp.__file__).parent
    assert "site-packages" in str(here), f"mrqp imported from {here}, not from the installed package"
    assert (here / "_mrqp.pyi").is_file() and (here / "py.typed").is_file(), "type stubs not installed"
    m = mrqp.Model.load("jvrc1")
    tau = mrqp.rnea(m, m.createData(), mrqp.neutral(m), np.zeros(m.nv), np.zeros(m.nv))
    assert tau.shape == (m.nv,) and abs(tau[2] - 9.81 * m.total_mass()) < 1e-6 * m.total_mass()
    take = mrqp.read_take(Path(mrqp.repository_root()) / "fixtures" / "mocap" / "balance-assist.mvnx")
    r = mrqp.retarget(take, height_m=1.75)
    assert r.q.shape == (481, 73) and r.max_segment_residual_m < 1e-6
    c = mrqp.Controller.from_scenario("balance-assist")
    status = c.step(c.initial_states()).status
    assert status in ("Solved", "AlmostSolved"), status
    print(f"pip install crates/mrqp-py: mrqp {mrqp.__version__} from {here}: rnea, read_take, retarget, "
          f"Controller.step ({status}) work")
    return 0


if __name__ == "__main__":
    sys.exit(main())
