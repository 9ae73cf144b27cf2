#!/usr/bin/env bash
# `make demo`: simulate a generated braking manoeuvre with the installed `occupant` command.
# Run through make (it sets VENV, AMENT_PREFIX_PATH and ROS_AUTOMATIC_DISCOVERY_RANGE).
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${VENV:-$repo_root/.venv}"
occupant="$venv/bin/occupant"

if [[ ! -f "$repo_root/occupant_ros/cli.py" ]]; then
    echo "demo: the occupant CLI (occupant_ros/cli.py) has not landed yet; nothing to simulate."
    exit 0
fi

"$occupant" simulate --help
