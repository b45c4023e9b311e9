#!/usr/bin/env python3
"""Markdown tables of the physics results written by tools/physics/measure.sh.

Usage: python3 tools/physics/table.py RESULTS_DIR

Reads RESULTS_DIR/<scenario>-<rate>-<control>/summary.json (the `physics` block and its controls) and the
kinematic runs' summaries, and prints one table per scenario plus the grasp-force steps. The summary keys say
which hand: `both_hands` (the two hands summed or pooled), `worst_hand` (the larger of the two hands' values);
summaries written before those names are read too.
"""

import json
import sys
from pathlib import Path


def load(d: Path):
    p = d / "summary.json"
    return json.loads(p.read_text()) if p.is_file() else None


def field(d, name, old):
    """d[name], or d[old] in a summary written before the keys said which hand."""
    return d[name] if name in d else d[old]


def f(x, fmt="{:.3f}"):
    return "–" if x is None else fmt.format(x)


def fell(run, who):
    if run is None:
        return "–"
    if who == "robot":
        return f"falls at {run['robot_fell_at_s']:.2f} s" if run["robot_fell"] else "stands"
    if run["human_fell"]:
        return "falls"
    stopped = run.get("stopped") or ""
    if "CoM is" in stopped:
        return "cannot follow the take"
    if "failed solves" in stopped:
        return "stands (QP infeasible, run stopped)"
    return "stands"


def main():
    root = Path(sys.argv[1])
    for sc in ["balance-assist", "pole-placement"]:
        print(f"\n### {sc}\n")
        print(
            "| rate, control | robot | human | max tilt (deg) | foot slip (m) | CoP at an edge (ticks) | "
            "worse hand vs take max (m) | grasp force measured − QP, both hands, rms / max (N) | "
            "grasp step, worse hand, QP / measured (N) | measured pull, both hands, max (N) | "
            "physics per tick (µs) | real time × |"
        )
        print("|" + "---|" * 12)
        for rate in [200, 1000]:
            for c in ["torque", "position"]:
                s = load(root / f"{sc}-{rate}-{c}")
                if s is None or s.get("physics") is None:
                    continue
                m = s["physics"]
                hand = field(m, "human_hand_error_worst_hand_m", "human_hand_error_m")
                grasp = field(m, "grasp_force_error_both_hands_n", "grasp_force_error_n")
                step_qp = field(m, "grasp_force_max_step_worst_hand_qp_n", "grasp_force_max_step_qp_n")
                step_measured = field(m, "grasp_force_max_step_worst_hand_measured_n", "grasp_force_max_step_measured_n")
                pull = field(m, "robot_pull_force_both_hands_measured_max_n", "robot_pull_force_measured_max_n")
                print(
                    f"| {rate} Hz, {c} | {fell(m, 'robot')} | {fell(m, 'human')} | {f(m['robot_max_tilt_deg'], '{:.1f}')} | "
                    f"{f(m['foot_slip_m'], '{:.4f}')} | {m['robot_cop_at_edge_ticks']} of {s['ticks']} | "
                    f"{f(hand['max'])} | {f(grasp['rms'], '{:.1f}')} / {f(grasp['max'], '{:.1f}')} | "
                    f"{f(step_qp, '{:.2f}')} / {f(step_measured, '{:.2f}')} | {f(pull, '{:.1f}')} | "
                    f"{f(m['physics_step_us']['median'], '{:.0f}')} | {f(m['real_time_factor'], '{:.2f}')} |"
                )
        print("\nThe controls of the same runs (same physics, same human motion):\n")
        print("| rate, control | other method: robot / human | hand target (human imposed): robot | hold posture: robot / human |")
        print("|---|---|---|---|")
        for rate in [200, 1000]:
            for c in ["torque", "position"]:
                s = load(root / f"{sc}-{rate}-{c}")
                if s is None or s.get("physics") is None:
                    continue
                k = s["physics"]["controls"]
                cells = []
                for key in ["other_method", "hand_target", "hold_posture"]:
                    r = k.get(key)
                    if r is None:
                        cells.append("–")
                    elif key == "hand_target":
                        cell = fell(r, "robot")
                        if not r["robot_fell"] and "failed solves" in (r.get("stopped") or ""):
                            cell += " (QP infeasible, run stopped)"
                        cells.append(cell)
                    else:
                        cells.append(f"{fell(r, 'robot')} / {fell(r, 'human')}")
                print(f"| {rate} Hz, {c} | " + " | ".join(cells) + " |")
        print("\nKinematic integrator (the QP's own accelerations), for comparison:\n")
        print("| rate | largest grasp-force step (N) | step time median / p99 (µs) |")
        print("|---|---|---|")
        for rate in [200, 1000]:
            s = load(root / f"{sc}-{rate}-kinematic")
            if s is None:
                continue
            steps = s.get("grasp_force_max_step_n") or {}
            worst = max((v for v in steps.values() if v is not None), default=None)
            print(
                f"| {rate} Hz | {f(worst, '{:.2f}')} | {f(s['step_time_us']['median'], '{:.0f}')} / "
                f"{f(s['step_time_us']['p99'], '{:.0f}')} |"
            )
    for name, label in [("ablation-fixed", "CoM target held fixed"), ("ba-human-kinematic", "human imposed kinematically")]:
        s = load(root / name)
        if s is None or s.get("physics") is None:
            continue
        m = s["physics"]
        print(
            f"\nbalance-assist, 200 Hz, torque control, {label}: robot {fell(m, 'robot')}, human {fell(m, 'human')}, "
            f"max tilt {f(m['robot_max_tilt_deg'], '{:.1f}')} deg, robot CoM backward shift "
            f"{f(s['robot_com_backward_shift_m'])} m, pull of both hands max (QP) "
            f"{f(field(s, 'robot_pull_force_both_hands_n', 'robot_pull_force_n')['max'], '{:.1f}')} N, measured "
            f"{f(field(m, 'robot_pull_force_both_hands_measured_max_n', 'robot_pull_force_measured_max_n'), '{:.1f}')} N, "
            f"grasp force error (both hands) rms "
            f"{f(field(m, 'grasp_force_error_both_hands_n', 'grasp_force_error_n')['rms'], '{:.1f}')} N."
        )
    sweep = root / "sweep-torque" / "sweep.md"
    if sweep.is_file():
        print("\n### Lean sweep\n")
        print(sweep.read_text())


if __name__ == "__main__":
    main()
