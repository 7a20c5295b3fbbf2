#!/usr/bin/env bash
# Sets up (packages + Release build) and runs the main job:
#   scripts/main.sh                 solves scenes/aircraft_trap.json (with its eye and side
#                                   view pictures), then runs the study
#                                   studies/aircraft_trap.json (5 inspection points x the
#                                   default family F5/F50/M50/M95) and prints its summary
#   scripts/main.sh SCENE [solve.sh options]    solves SCENE only
# Exit: the solve's code when it is not 0 (1 not solved, 2 bad input); then the study's (0 every
# job ran, solved or not; 1 some job could not run; 2 bad input).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh" release
if (($#)); then
  scene="$1"
  shift
  exec "$root/scripts/solve.sh" "$scene" "$@"
fi
rc=0
# --pictures: the first session shows what the manikin sees (skipped, in one line, without Chromium).
"$root/scripts/solve.sh" "$root/scenes/aircraft_trap.json" --pictures || rc=$?
((rc == 0)) || exit "$rc"
echo
echo "== study: studies/aircraft_trap.json (every target x the default family)"
start=$SECONDS
study_rc=0
# A fresh run each time: the previous study's results are replaced.
rm -rf "$root/runs/study_aircraft_trap"
"$root/scripts/study.sh" "$root/studies/aircraft_trap.json" \
  --out "$root/runs/study_aircraft_trap" || study_rc=$?
echo "study: $((SECONDS - start)) s; open runs/study_aircraft_trap/report.html"
exit "$study_rc"
