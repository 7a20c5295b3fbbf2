#!/usr/bin/env bash
# One-shot entry point: the agents solve a scene's access-and-visibility task.
#   scripts/solve.sh SCENE [--agents FILE] [--report FILE] [--max-ticks N] [--waypoint X,Y]...
#                    [--startup-timeout S] [--gltf FILE] [--pictures]
#
# Build: the binaries are taken from $MKP_BIN_DIR (set by ctest), else $MKP_BUILD_DIR/bin, else
# build/release/bin under the repository root. Missing binaries: one line, exit 2.
# Run: blackboard_server in lockstep with a unique session, the agent set (default: the build's
# default_set.json, generated from the agents' registrations), the task solve predicate (--solve auto), at most --max-ticks ticks
# (default 20000). The server's summary goes to stdout, its log to server.log beside the report.
# --startup-timeout S: seconds the server waits for the agents to attach (default: the server's,
# 15 s; at most 600). The server builds the scene's collision model once (or maps it from its
# cache) and every agent maps it; each agent still reads the scene's mesh, about 1 s per million
# triangles, so a very large mock-up may need more.
# Outputs: the report (default runs/<scene name>/report.json), trajectory.jsonl and topview.svg in
# the report's directory.
# --gltf FILE: also the scene and the final posture as glTF 2.0 (for Blender, a web viewer, a DMU
# tool), written by the server after the report: FILE.glb binary, FILE.gltf JSON with its buffer
# in the .bin of the same name. Nodes: "parts" (one per obstacle, named as in the scene),
# "manikin" (one per member: pelvis, trunk, neck, head, upper_arm_l, ...), "target",
# "vision_cone" (neither for a reach alone), "reach" (with a reach). Metres; the root turns our z-up world into glTF's y-up (-90 deg about x), so
# Blender's importer shows it z up again. A name without .glb/.gltf or a directory that cannot be
# created or written: one line, exit 2 before the run; an export that fails at the end: exit 3,
# the report kept.
# --pictures: also eye_view.png (what the manikin sees along its line of sight, the parts hiding
# the target in magenta) and side_view.png (the posture from its right, the neck angle alpha
# drawn) beside the report, by scripts/pictures.sh (three.js in headless Chromium, from the glTF:
# --gltf FILE's, else a temporary one). About 2 s more; opt-in because solve.sh runs in loops,
# tests and benchmarks where that would double a 1 s solve (the study draws them by default).
# No Chromium: one line "pictures skipped: why", the exit code unchanged.
# Waypoints: --waypoint X,Y (repeatable) appends intermediate floor targets. They are written into
# a temporary copy of the scene (its relative mesh paths made absolute), so that they are on the
# blackboard before tick 0: adding them with bbctl after start would race with the first ticks.
# Cleanup: on exit, INT or TERM the server is stopped (it stops its agents), the temporary files
# are removed and the session's /dev/shm names are removed if the server could not do it.
# Exit: 0 solved, 1 not solved, 2 bad input (missing scene, bad option, missing build), 3 failure.
set -uo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() { echo "usage: solve.sh SCENE [--agents FILE] [--report FILE] [--max-ticks N] [--waypoint X,Y]... [--startup-timeout S] [--gltf FILE] [--pictures]" >&2; }

scene="" agents="" report="" max_ticks=20000 startup_timeout="" startup_given=0 gltf="" pictures=0
waypoints=()
while (($#)); do
  case "$1" in
    --agents) agents="${2:-}"; shift 2 || { usage; exit 2; } ;;
    --report) report="${2:-}"; shift 2 || { usage; exit 2; } ;;
    --max-ticks) max_ticks="${2:-}"; shift 2 || { usage; exit 2; } ;;
    --waypoint) waypoints+=("${2:-}"); shift 2 || { usage; exit 2; } ;;
    --startup-timeout) startup_timeout="${2:-}" startup_given=1; shift 2 || { usage; exit 2; } ;;
    --gltf) gltf="${2:-}"; shift 2 || { usage; exit 2; } ;;
    --pictures) pictures=1; shift ;;
    # The comment block above is the manual.
    -h|--help) sed -n '2,/^set -uo pipefail/{/^set -uo/d;s/^# \{0,1\}//;p}' "${BASH_SOURCE[0]}"; exit 0 ;;
    -*) echo "solve.sh: unknown option '$1'" >&2; usage; exit 2 ;;
    *) if [[ -n "$scene" ]]; then echo "solve.sh: more than one scene given" >&2; usage; exit 2; fi
       scene="$1"; shift ;;
  esac
done
[[ -n "$scene" ]] || { usage; exit 2; }
[[ -f "$scene" ]] || { echo "solve.sh: scene file '$scene' not found" >&2; exit 2; }
[[ "$max_ticks" =~ ^[0-9]+$ ]] || { echo "solve.sh: --max-ticks needs a non-negative integer, got '$max_ticks'" >&2; exit 2; }
if ((startup_given)); then
  # The server takes [0.1, 600] s; anything else is refused here, in one line.
  [[ "$startup_timeout" =~ ^[0-9]+(\.[0-9]*)?$|^\.[0-9]+$ ]] &&
    awk -v s="$startup_timeout" 'BEGIN { exit !(s >= 0.1 && s <= 600) }' ||
    { echo "solve.sh: --startup-timeout needs a number of seconds in [0.1, 600], got '$startup_timeout'" >&2; exit 2; }
fi
for w in "${waypoints[@]}"; do
  [[ "$w" =~ ^-?[0-9]+(\.[0-9]*)?,-?[0-9]+(\.[0-9]*)?$ ]] || { echo "solve.sh: --waypoint needs X,Y in metres, got '$w'" >&2; exit 2; }
done

if [[ -n "${MKP_BIN_DIR:-}" ]]; then bin="$MKP_BIN_DIR"
elif [[ -n "${MKP_BUILD_DIR:-}" ]]; then bin="$MKP_BUILD_DIR/bin"
else bin="$root/build/release/bin"; fi
if [[ ! -x "$bin/blackboard_server" || ! -f "$bin/default_set.json" ]]; then
  echo "solve.sh: no build in $bin: run scripts/setup.sh first (or set MKP_BUILD_DIR / MKP_BIN_DIR)" >&2
  exit 2
fi
[[ -n "$agents" ]] || agents="$bin/default_set.json"
[[ -f "$agents" ]] || { echo "solve.sh: agent-set file '$agents' not found" >&2; exit 2; }

scene_abs="$(cd "$(dirname "$scene")" && pwd)/$(basename "$scene")"
name="$(basename "$scene" .json)"
[[ -n "$report" ]] || report="$root/runs/$name/report.json"
outdir="$(dirname "$report")"
mkdir -p "$outdir" || { echo "solve.sh: cannot create '$outdir'" >&2; exit 2; }
if [[ -n "$gltf" ]]; then
  # Checked here, in one line each, before a solve that would end without its export.
  shopt -s nocasematch
  [[ "$gltf" == *.glb || "$gltf" == *.gltf ]] ||
    { echo "solve.sh: --gltf needs a file name ending in .glb or .gltf, got '$gltf'" >&2; exit 2; }
  shopt -u nocasematch
  gltf_dir="$(dirname "$gltf")"
  mkdir -p "$gltf_dir" 2>/dev/null || { echo "solve.sh: cannot write the glTF file '$gltf': cannot create '$gltf_dir'" >&2; exit 2; }
  [[ -w "$gltf_dir" && ! -d "$gltf" && ( ! -e "$gltf" || -w "$gltf" ) ]] ||
    { echo "solve.sh: cannot write the glTF file '$gltf'" >&2; exit 2; }
fi
trajectory="$outdir/trajectory.jsonl"
topview="$outdir/topview.svg"
log="$outdir/server.log"
session="solve_${name:0:16}_$$_${RANDOM}"
session="${session//[^A-Za-z0-9_.-]/_}"

tmp="$(mktemp -d /tmp/mkp_solve.XXXXXX)"
server_pid=""
cleanup() {
  local rc=$?
  trap - INT TERM EXIT
  if [[ -n "$server_pid" ]] && kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid" 2>/dev/null
    for _ in $(seq 1 100); do kill -0 "$server_pid" 2>/dev/null || break; sleep 0.05; done
    kill -KILL "$server_pid" 2>/dev/null
    wait "$server_pid" 2>/dev/null
  fi
  rm -f "/dev/shm/mkp.$session.state" "/dev/shm/mkp.$session.mbox" "/dev/shm/mkp.$session.model"
  rm -rf "$tmp"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

run_scene="$scene_abs"
if ((${#waypoints[@]})); then
  command -v python3 >/dev/null || { echo "solve.sh: --waypoint needs python3 to write the scene copy" >&2; exit 2; }
  run_scene="$tmp/$name.json"
  python3 - "$scene_abs" "$run_scene" "${waypoints[@]}" <<'EOF' || { echo "solve.sh: cannot read the scene '$scene' as JSON" >&2; exit 2; }
import json, os, sys
src, dst, wps = sys.argv[1], sys.argv[2], sys.argv[3:]
with open(src) as f:
    scene = json.load(f)
base = os.path.dirname(src)
for ob in scene.get("obstacles", []):
    if isinstance(ob, dict) and isinstance(ob.get("mesh"), str) and not os.path.isabs(ob["mesh"]):
        ob["mesh"] = os.path.normpath(os.path.join(base, ob["mesh"]))
scene["waypoints"] = list(scene.get("waypoints", [])) + [[float(v) for v in w.split(",")] for w in wps]
with open(dst, "w") as f:
    json.dump(scene, f, indent=1)
EOF
fi

extra=()
((startup_given)) && extra+=(--startup-timeout "$startup_timeout")
# The pictures are drawn from a glTF: the one asked for, else one in the temporary directory.
glb="$gltf"
((pictures)) && [[ -z "$glb" ]] && glb="$tmp/posture.glb"
[[ -n "$glb" ]] && extra+=(--gltf "$glb")
"$bin/blackboard_server" --scene "$run_scene" --session "$session" --agents "$agents" --mode lockstep \
  --max-ticks "$max_ticks" --report "$report" --trajectory "$trajectory" --solve auto "${extra[@]}" 2>"$log" &
server_pid=$!
wait "$server_pid"
rc=$?
server_pid=""
case "$rc" in
  0|1) ;;
  2) echo "solve.sh: the server rejected the input:" >&2; tail -n 5 "$log" >&2 ;;
  *) echo "solve.sh: the server failed (exit $rc), see $log" >&2; tail -n 5 "$log" >&2 ;;
esac

if ((rc <= 1)) && [[ -x "$bin/mkp_topview" ]]; then
  "$bin/mkp_topview" --scene "$run_scene" --trajectory "$trajectory" --out "$topview" >/dev/null 2>>"$log" \
    || echo "solve.sh: could not draw $topview (see $log)" >&2
fi
eye="$outdir/eye_view.png" side="$outdir/side_view.png"
if ((rc <= 1 && pictures)); then
  rm -f "$eye" "$side"  # never a previous run's pictures beside this report
  "$root/scripts/pictures.sh" "$outdir" --glb "$glb" --title "$name" --quiet >"$tmp/pictures.out" 2>&1
  case $? in
    0) ;;
    77) echo "solve.sh: $(grep -m1 '^pictures skipped' "$tmp/pictures.out")" >&2 ;;
    *) echo "solve.sh: could not draw the pictures: $(grep -v '^pictures:' "$tmp/pictures.out" | head -n 1)" >&2 ;;
  esac
fi
if ((rc <= 1)); then
  echo "report: $report"
  echo "trajectory: $trajectory"
  [[ -f "$topview" ]] && echo "top view: $topview"
  [[ -n "$gltf" ]] && echo "glTF: $gltf"
  [[ -f "$eye" && -f "$side" ]] && echo "eye view: $eye" && echo "side view: $side"
fi
exit "$rc"
