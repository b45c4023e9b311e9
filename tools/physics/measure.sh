#!/usr/bin/env bash
# Every figure of docs/results/physics.md: both paper scenarios under MuJoCo (200 Hz and 1 kHz, position and
# torque control; each run also runs the other method, the hand-target comparison and the hold-posture negative
# control), the fixed-CoM ablation, the human imposed kinematically, the lean sweep and the kinematic runs.
# Usage: tools/physics/measure.sh [OUT_DIR]   (default target/physics-results; about 20 min on 2 cores)
# Then: python3 tools/physics/table.py OUT_DIR > docs/results/physics-tables.md
set -euo pipefail
cd "$(dirname "$0")/../.."
R=${1:-target/physics-results}
mkdir -p "$R"
x() { cargo xtask "$@"; }
for sc in balance-assist pole-placement; do
  for rate in 200 1000; do
    for c in torque position; do
      x scenario "$sc" --sim mujoco --control "$c" --rate "$rate" --out "$R/$sc-$rate-$c" > "$R/$sc-$rate-$c.txt" 2>&1 || true
    done
    x scenario "$sc" --rate "$rate" --out "$R/$sc-$rate-kinematic" > "$R/$sc-$rate-kinematic.txt" 2>&1 || true
  done
done
x scenario balance-assist --sim mujoco --control torque --com-target fixed --out "$R/ablation-fixed" > "$R/ablation-fixed.txt" 2>&1 || true
x scenario balance-assist --sim mujoco --control torque --human kinematic --out "$R/ba-human-kinematic" > "$R/ba-human-kinematic.txt" 2>&1 || true
x sweep balance-assist --sim mujoco --control torque --scales 0.5,1,1.1,1.2,1.3,1.5,2 --out "$R/sweep-torque" > "$R/sweep-torque.txt" 2>&1 || true
