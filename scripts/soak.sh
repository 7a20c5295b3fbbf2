#!/usr/bin/env bash
# Chaos soak: a realtime and a lockstep session under random kills, stops, restarts, swaps,
# valid and hostile control values, vanishing viewer clients and one server kill with --resume,
# with invariants checked all along (see scripts/soak.py for the list and their tolerances).
#   scripts/soak.sh --minutes N [--seed S] [--scene FILE] [--out DIR] [--verbose]
#                   [--rss-tolerance PCT] [--exit-limit S] [--pace-us US] [--hz HZ]
# Uses the release build (build/release/bin; MKP_BIN_DIR or MKP_BUILD_DIR choose another).
# Bounded: ends after N minutes (plus the stop); kills everything it started and removes what is
# left in /dev/shm on every path, Ctrl-C included. Prints a summary table; exit 1 names the
# violated invariants, 2 for bad usage or a soak that could not start.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
usage() { sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; }
minutes="" scene="$MKP_ROOT/scenes/aircraft_trap.json" out="" pass=()
while (($#)); do
  case "$1" in
    --minutes) minutes="${2:-}"; shift 2 || { echo "soak.sh: --minutes needs a number" >&2; exit 2; };;
    --seed) pass+=(--seed "${2:?--seed needs a number}"); shift 2;;
    --scene) scene="${2:?--scene needs a file}"; shift 2;;
    --out) out="${2:?--out needs a folder}"; shift 2;;
    --rss-tolerance|--exit-limit|--pace-us|--hz) pass+=("$1" "${2:?$1 needs a value}"); shift 2;;
    --verbose) pass+=(--verbose); shift;;
    -h|--help) usage; exit 0;;
    *) echo "soak.sh: unknown option '$1' (see --help)" >&2; exit 2;;
  esac
done
[[ "$minutes" =~ ^[0-9]+([.][0-9]+)?$ ]] && [[ "$minutes" != 0 && ! "$minutes" =~ ^0+([.]0+)?$ ]] ||
  { echo "soak.sh: --minutes N is required (a positive number, got '${minutes}')" >&2; exit 2; }
[[ -f "$scene" ]] || { echo "soak.sh: scene file '$scene' not found" >&2; exit 2; }
mkp_need_build
command -v python3 >/dev/null || { echo "soak.sh: python3 not found" >&2; exit 2; }
[[ -n "$out" ]] || out="$MKP_ROOT/runs/soak-$(date -u +%Y%m%dT%H%M%S)-$$"
exec python3 "$MKP_ROOT/scripts/soak.py" --minutes "$minutes" --bin "$MKP_BIN" --scene "$scene" \
  --out "$out" "${pass[@]}"
