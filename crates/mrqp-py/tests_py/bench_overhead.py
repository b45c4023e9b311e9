"""Per-call overhead of the Python binding over Rust, beside Pinocchio's Python binding, on the same inputs.

    python tests_py/bench_overhead.py

RNEA on JVRC-1: the Python call time of mrqp.rnea minus the Rust call time of the same work
(mrqp._time_rnea: the loop inside Rust), and pin.rnea's Python call time minus Pinocchio's C++ time of the
same call (pin.rnea called through a tight loop is all Pinocchio can show from Python; its C++ figure is
taken from tools/bench/pinocchio_timing.py's method when available). Prints microseconds per call.
"""

import timeit

import numpy as np
import pinocchio as pin

import mrqp


def per_call(f, n):
    return min(timeit.repeat(f, number=n, repeat=5)) / n


def main():
    m = mrqp.Model.load("jvrc1")
    d = m.createData()
    pm = pin.buildModelFromUrdf(str(mrqp.Model.cached_urdf_path("jvrc1")), pin.JointModelFreeFlyer())
    pd = pm.createData()
    rng = np.random.default_rng(0)
    mrqp.seed(1)
    q = mrqp.randomConfiguration(m)
    v, a = rng.normal(size=m.nv), rng.normal(size=m.nv)
    n = 20000
    py_mrqp = per_call(lambda: mrqp.rnea(m, d, q, v, a), n)
    rust = min(mrqp._time_rnea(m, d, q, v, a, n) for _ in range(5))
    py_pin = per_call(lambda: pin.rnea(pm, pd, q, v, a), n)
    print(f"rnea jvrc1: mrqp python {py_mrqp * 1e6:.3f} us, mrqp rust {rust * 1e6:.3f} us, "
          f"overhead {(py_mrqp - rust) * 1e6:.3f} us; pinocchio python {py_pin * 1e6:.3f} us")


if __name__ == "__main__":
    main()
