"""Per-call overhead of the Python binding over Rust, beside Pinocchio's own Python binding's overhead.

    cargo xtask python --bench            # builds the wheel and Pinocchio's C++ timing program, runs this
    python crates/mrqp-py/tools/bench_overhead.py [--cpp-json FILE] [--write-state DIR] [--quick]

Every figure is the median over `repeat` batches of `number` calls of the time per call (µs), the minimum
batch beside it; the same inputs on both sides.

* RNEA on JVRC-1 (nq 51, nv 50). mrqp: `mrqp.rnea` called from Python minus the same Rust RNEA looped
  inside Rust (`mrqp._time_rnea`). Pinocchio: `pin.rnea` called from Python minus Pinocchio's C++ RNEA on
  the same model and state, timed by `tools/bench/pinocchio_cpp/pinocchio_timing.cpp` (`--cpp-json`, the
  program's output on the state `--write-state` writes; `cargo xtask python --bench` does both). Without
  the C++ figure, Pinocchio's overhead is estimated by `pin.rnea` on a one-joint model (the same five
  arguments converted, almost no dynamics), and mrqp's the same way for comparison. With `--cpp-serve
  PROGRAM STATE` (what `cargo xtask python --bench` passes) the C++ RNEA is also timed inside every paired
  round by the program's `--serve` mode, so that Pinocchio's overhead is paired round by round like mrqp's.
* `Controller.step` on the three entities of balance-assist (JVRC-1, the human, the pole; 200 Hz): the
  Python call minus `Controller._time_step` (the same steps looped inside Rust), and call by call: each
  call's wall time from Python minus the step's own total timed inside Rust on that call (`step per call`,
  its overhead the median of the differences). Pinocchio has no such call: its RNEA overhead stands
  beside it as the binding's reference.
"""

import argparse
import json
import sys
import timeit
from pathlib import Path

import numpy as np

import mrqp


def per_call_us(f, number, repeat):
    f()
    t = np.array(timeit.repeat(f, number=number, repeat=repeat)) / number * 1e6
    return float(np.median(t)), float(t.min())


def rust_us(f, number, repeat):
    f(1)
    t = np.array([f(number) for _ in range(repeat)]) * 1e6
    return float(np.median(t)), float(t.min())


def one_joint_urdf():
    return """<robot name="one">
  <link name="base"><inertial><mass value="1"/><origin xyz="0 0 0"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="arm"><inertial><mass value="1"/><origin xyz="0 0 0.1"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""


def jvrc1_state():
    m = mrqp.Model.load("jvrc1")
    d = m.createData()
    mrqp.seed(1)
    q = mrqp.randomConfiguration(m)
    rng = np.random.default_rng(0)
    v, a = rng.normal(size=m.nv), rng.normal(size=m.nv)
    return m, d, q, v, a


def write_state(directory):
    """The state file of tools/bench/pinocchio_cpp (format in its header comment) for JVRC-1."""
    m, d, q, v, a = jvrc1_state()
    tau = mrqp.rnea(m, d, q, v, a)
    lines = [
        "mrqp-bench-state 1",
        "name jvrc1",
        f"urdf {mrqp.Model.cached_urdf_path('jvrc1')}",
        "frame L_WRIST_Y_S",
        f"nq {m.nq}",
        f"nv {m.nv}",
    ]
    for key, x in (("q", q), ("v", v), ("a", a), ("tau", tau), ("rnea", tau)):
        lines.append(key + " " + " ".join(repr(float(y)) for y in x))
    Path(directory).mkdir(parents=True, exist_ok=True)
    path = Path(directory) / "jvrc1.state"
    path.write_text("\n".join(lines) + "\n")
    return path


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cpp-json", help="pinocchio_timing's output on the JVRC-1 state (--write-state)")
    ap.add_argument("--cpp-serve", nargs=2, metavar=("PROGRAM", "STATE"),
                    help="pinocchio_timing and the JVRC-1 state: its C++ RNEA timed within each paired round")
    ap.add_argument("--write-state", metavar="DIR", help="write DIR/jvrc1.state and exit")
    ap.add_argument("--quick", action="store_true", help="fewer calls (a smoke run)")
    args = ap.parse_args()
    if args.write_state:
        print(write_state(args.write_state))
        return 0
    import pinocchio as pin

    number, repeat = (2000, 5) if args.quick else (20000, 15)
    step_number, step_repeat = (50, 5) if args.quick else (400, 11)

    m, d, q, v, a = jvrc1_state()
    pm = pin.buildModelFromUrdf(str(mrqp.Model.cached_urdf_path("jvrc1")), pin.JointModelFreeFlyer())
    pd = pm.createData()
    assert np.allclose(mrqp.rnea(m, d, q, v, a), pin.rnea(pm, pd, q, v, a), rtol=1e-9, atol=1e-9)
    rows = []

    # Paired: every round times mrqp.rnea, pin.rnea, the Rust loop and (with --cpp-serve) Pinocchio's C++
    # RNEA back to back, so that the machine's load changes all of them alike; each library's overhead is the
    # median of the rounds' differences.
    serve = None
    if args.cpp_serve:
        import subprocess

        serve = subprocess.Popen([args.cpp_serve[0], args.cpp_serve[1], "--serve"], stdin=subprocess.PIPE,
                                 stdout=subprocess.PIPE, text=True)
        header = json.loads(serve.stdout.readline())
        check = header["rnea_check"]
        if not check["max_rel_error"] <= check["tolerance"]:
            raise SystemExit(f"pinocchio_timing: its RNEA differs from mrqp's on the state ({check})")

    def cpp_us():
        serve.stdin.write(f"rnea 1 {number}\n")
        serve.stdin.flush()
        line = serve.stdout.readline().split()
        if len(line) != 2:
            raise SystemExit(f"pinocchio_timing --serve answered {' '.join(line)!r}")
        return float(line[0])

    paired = []
    for _ in range(repeat):
        paired.append((
            per_call_us(lambda: mrqp.rnea(m, d, q, v, a), number, 1)[0],
            per_call_us(lambda: pin.rnea(pm, pd, q, v, a), number, 1)[0],
            rust_us(lambda n: mrqp._time_rnea(m, d, q, v, a, n), number, 1)[0],
            cpp_us() if serve else float("nan"),
        ))
    if serve:
        serve.stdin.close()
        serve.wait()
    paired = np.array(paired)
    pin_paired_overhead = float(np.median(paired[:, 1] - paired[:, 3])) if serve else None
    py_mrqp = (float(np.median(paired[:, 0])), float(paired[:, 0].min()))
    py_pin = (float(np.median(paired[:, 1])), float(paired[:, 1].min()))
    rs_mrqp = (float(np.median(paired[:, 2])), float(paired[:, 2].min()))
    paired_overhead = float(np.median(paired[:, 0] - paired[:, 2]))
    # Where mrqp's overhead goes (mrqp._probe_rnea, each stage a complete call from Python).
    stages = [
        "arguments parsed (model, data borrowed, 3 objects)",
        "+ data checked, q v a read (copied: as rnea)",
        "+ data checked, q v a read through numpy views",
        "+ data checked, q v a read through to_vec copies",
        "+ q v a read and the output array (no dynamics)",
        "rnea (everything)",
        "+ q v a read, the GIL released and taken back",
    ]
    parts = [per_call_us(lambda st=st: mrqp._probe_rnea(m, d, q, v, a, st), number, repeat)[0]
             for st in range(len(stages))]
    cpp = None
    if args.cpp_json:
        out = json.loads(Path(args.cpp_json).read_text())
        us = out["results_us"]["rnea/jvrc1"]
        cpp = (us, out.get("results_min_us", {}).get("rnea/jvrc1", us))
    rows.append(("rnea jvrc1", "mrqp", py_mrqp, rs_mrqp, "Rust loop (mrqp._time_rnea)"))
    if cpp is not None:
        rows.append(("rnea jvrc1", "pinocchio", py_pin, cpp, "C++ (tools/bench/pinocchio_cpp)"))
    else:
        rows.append(("rnea jvrc1", "pinocchio", py_pin, None, "no C++ figure: see the one-joint rows"))

    one = mrqp.Model.from_urdf_string(one_joint_urdf(), free_flyer=False)
    one_d = one.createData()
    pone = pin.buildModelFromXML(one_joint_urdf())
    pone_d = pone.createData()
    x1 = np.array([0.3])
    rows.append(("rnea one joint", "mrqp", per_call_us(lambda: mrqp.rnea(one, one_d, x1, x1, x1), number, repeat),
                 rust_us(lambda n: mrqp._time_rnea(one, one_d, x1, x1, x1, n), number, repeat),
                 "Rust loop"))
    rows.append(("rnea one joint", "pinocchio",
                 per_call_us(lambda: pin.rnea(pone, pone_d, x1, x1, x1), number, repeat), None,
                 "call time ~ binding overhead (almost no dynamics)"))

    c = mrqp.Controller.from_scenario("balance-assist")
    states = [(np.ascontiguousarray(x), np.ascontiguousarray(y)) for x, y in c.initial_states()]
    py_step = per_call_us(lambda: c.step(states), step_number, step_repeat)
    rs_step = rust_us(lambda n: c._time_step(states, n), step_number, step_repeat)
    rows.append(("step 3 entities", "mrqp", py_step, rs_step, "Rust loop (Controller._time_step)"))
    # The same, call by call: each call's wall time from Python minus the step's own total (timed inside
    # Rust on that very call), which is not blurred by the solver's call-to-call spread on a loaded machine.
    from time import perf_counter

    each = []
    for _ in range(step_number * step_repeat):
        t0 = perf_counter()
        out = c.step(states)
        each.append((perf_counter() - t0) * 1e6 - out.timings_us[-1])
    each = np.array(each)
    step_total = np.median([c.step(states).timings_us[-1] for _ in range(step_number)])
    rows.append(("step per call", "mrqp", (float(step_total + np.median(each)), float(step_total + each.min())),
                 (float(step_total), float(step_total)), "the step's own total (Step.timings_us[-1])"))

    print(f"{'call':<16} {'library':<10} {'python us':>18} {'native us':>18} {'overhead us':>12}  native")
    for call, lib, py, native, what in rows:
        fmt = lambda t: f"{t[0]:8.3f} ({t[1]:7.3f})" if t else f"{'-':>18}"  # noqa: E731
        over = f"{py[0] - native[0]:12.3f}" if native else f"{'-':>12}"
        print(f"{call:<16} {lib:<10} {fmt(py):>18} {fmt(native):>18} {over}  {what}")
    print("(median per call over the batches, the fastest batch in parentheses)")
    print(f"rnea jvrc1, mrqp overhead paired round by round: {paired_overhead:.3f} us (median of {repeat} rounds)")
    if pin_paired_overhead is not None:
        print(f"rnea jvrc1, pinocchio overhead paired round by round (its C++ RNEA timed in each round): "
              f"{pin_paired_overhead:.3f} us (median of {repeat} rounds)")
    print("where mrqp.rnea's time goes (jvrc1, us per call from Python):")
    for what, t in zip(stages, parts):
        print(f"  {t:7.3f}  {what}")
    result = {
        "rnea_paired_overhead_us": paired_overhead,
        "rnea_pinocchio_paired_overhead_us": pin_paired_overhead,
        "rnea_parts_us": dict(zip(stages, parts)),
        "rows": [
            {"call": call, "library": lib, "python_us": py, "native_us": native,
             "overhead_us": (py[0] - native[0]) if native else None, "native": what}
            for call, lib, py, native, what in rows
        ]
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
