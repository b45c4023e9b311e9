#!/usr/bin/env python3
"""Times Pinocchio's dynamics algorithms through its Python binding, for `cargo xtask bench`.

Loads a URDF with a free-flyer root (`pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())`), draws a
random state (q within the position limits, the free-flyer translation and every unbounded limit within
[-1, 1] m / [-pi, pi]; v, a, tau uniform in [-1, 1]) and times each call with `timeit`: the median over
repeats of the time per call, in microseconds. Prints JSON on stdout:

    {"pinocchio": "4.1.0", "python": "3.11.7", "model": "jvrc1", "nq": 51, "nv": 50,
     "repeat": 31, "number": 500, "results_us": {"rnea/jvrc1": 8.4, ...}}

The keys of `results_us` are the criterion benchmark ids of `crates/mrqp-urdf/benches/algorithms.rs`.
Times include the binding's per-call overhead (about 0.1-1 us over C++).

    python3 tools/bench/pinocchio_timing.py --urdf ~/.cache/mrqp/models/jvrc1/jvrc1.urdf [--quick]
"""

import argparse
import json
import platform
import statistics
import sys
import timeit

import numpy as np
import pinocchio as pin


def random_state(model, seed):
    rng = np.random.default_rng(seed)
    pin.seed(seed)
    lower = model.lowerPositionLimit.copy()
    upper = model.upperPositionLimit.copy()
    unbounded = (np.abs(lower) >= 1e300) | (np.abs(upper) >= 1e300)
    lower[unbounded] = -np.pi
    upper[unbounded] = np.pi
    if model.nq >= 7 and model.joints[1].shortname() == "JointModelFreeFlyer":
        lower[:3] = -1.0
        upper[:3] = 1.0
    q = pin.randomConfiguration(model, lower, upper)
    v = rng.uniform(-1.0, 1.0, model.nv)
    a = rng.uniform(-1.0, 1.0, model.nv)
    tau = rng.uniform(-1.0, 1.0, model.nv)
    return q, v, a, tau


def com_and_jacobian(model, data, q):
    pin.centerOfMass(model, data, q)
    pin.jacobianCenterOfMass(model, data, q)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--urdf", required=True, help="URDF file (free-flyer root added)")
    ap.add_argument("--model-name", default="jvrc1", help="model part of the benchmark ids (default: jvrc1)")
    ap.add_argument("--quick", action="store_true", help="fewer repeats (as MRQP_BENCH_QUICK=1)")
    ap.add_argument("--seed", type=int, default=42)
    args = ap.parse_args()

    model = pin.buildModelFromUrdf(args.urdf, pin.JointModelFreeFlyer())
    data = model.createData()
    q, v, a, tau = random_state(model, args.seed)
    calls = {
        "rnea": lambda: pin.rnea(model, data, q, v, a),
        "nle": lambda: pin.nonLinearEffects(model, data, q, v),
        "crba": lambda: pin.crba(model, data, q),
        "aba": lambda: pin.aba(model, data, q, v, tau),
        "joint_jacobians": lambda: pin.computeJointJacobians(model, data, q),
        "com_jacobian": lambda: com_and_jacobian(model, data, q),
        "forward_kinematics": lambda: pin.forwardKinematics(model, data, q, v, a),
        "frames_forward_kinematics": lambda: pin.framesForwardKinematics(model, data, q),
        "ccrba": lambda: pin.ccrba(model, data, q, v),
    }
    repeat, number = (11, 200) if args.quick else (31, 1000)
    results = {}
    for name, f in calls.items():
        f()  # warm up (allocations, caches)
        times = timeit.Timer(f).repeat(repeat=repeat, number=number)
        results[f"{name}/{args.model_name}"] = statistics.median(times) / number * 1e6
    json.dump(
        {
            "pinocchio": pin.__version__,
            "python": platform.python_version(),
            "model": args.model_name,
            "nq": model.nq,
            "nv": model.nv,
            "repeat": repeat,
            "number": number,
            "results_us": results,
        },
        sys.stdout,
        indent=1,
    )
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
