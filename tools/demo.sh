#!/usr/bin/env bash
# `make demo`: the main job on the bundled data.
#  1. simulate a built-in 1.1 g braking manoeuvre to CSV;
#  2. replay every bundled recording with the double-pendulum family and write
#     the validation report (metrics.json, report.md, plots);
#  3. play a recording onto live topics through a running occupant_node and
#     compare what the node published with the offline replay.
# Run through make (it sets VENV, AMENT_PREFIX_PATH and ROS_AUTOMATIC_DISCOVERY_RANGE).
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${VENV:-$repo_root/.venv}"
out="$repo_root/build/demo"
mkdir -p "$out"
export PATH="$venv/bin:$PATH"
# DDS stays on this machine, on a domain of its own
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( 120 + $$ % 80 ))}"

echo "== 1. occupant simulate --manoeuvre braking (1.1 g, double pendulum, set DD)"
occupant simulate --manoeuvre braking --severity 1.1 --output "$out/braking.csv"
"$venv/bin/python" - "$out/braking.csv" <<'PY'
import sys, numpy as np
d = np.genfromtxt(sys.argv[1], delimiter=",", names=True)
k = int(np.argmax(d["head_x"]))
print(f"   peak forward head {d['head_x'][k]*1e3:.1f} mm at {d['t'][k]:.3f} s, "
      f"T1 {d['t1_x'].max()*1e3:.1f} mm, belt {d['belt_force'].max():.0f} N -> {sys.argv[1]}")
PY

echo "== 2. occupant replay bags/*.mcap --family (reconstructed volunteer corridors)"
occupant replay "$repo_root"/bags/*.mcap --family --report "$out/report"
echo "   report: $out/report/report.md"

echo "== 3. occupant play -> occupant_node, compared with the offline replay"
"$venv/bin/python" "$repo_root/tools/demo_play.py"
