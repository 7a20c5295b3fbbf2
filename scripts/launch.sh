#!/usr/bin/env bash
# Starts a session in the background: the blackboard server and an agent set.
#   scripts/launch.sh --scene FILE [--agents SET.json] [--session NAME] [--lockstep] [--hz N]
#                     [--solve auto|none|still:K] [-- more blackboard_server options]
# Defaults: the build's default_set.json, realtime at 100 Hz with --solve none (interactive: runs until
# stopped, also once solved); --lockstep defaults to --solve auto (ends when solved).
# Files go to runs/<session>/ (server.log, report.json, trajectory.jsonl, server.pid).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
usage() { sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; }
scene="" agents="$MKP_BIN/default_set.json" session="s$$" mode=realtime hz=100 solve="" extra=()
while (($#)); do
  case "$1" in
    --scene) scene="${2:?--scene needs a file}"; shift 2;;
    --agents) agents="${2:?--agents needs a file}"; shift 2;;
    --session) session="${2:?--session needs a name}"; shift 2;;
    --lockstep) mode=lockstep; shift;;
    --hz) hz="${2:?--hz needs a number}"; shift 2;;
    --solve) solve="${2:?--solve needs auto, none or still:K}"; shift 2;;
    -h|--help) usage; exit 0;;
    --) shift; extra=("$@"); break;;
    *) echo "launch.sh: unknown option '$1' (see --help)" >&2; exit 2;;
  esac
done
[[ -n "$scene" ]] || { echo "launch.sh: --scene FILE is required" >&2; exit 2; }
[[ -f "$scene" ]] || { echo "launch.sh: scene file '$scene' not found" >&2; exit 2; }
[[ -f "$agents" ]] || { echo "launch.sh: agent-set file '$agents' not found" >&2; exit 2; }
mkp_need_build
out="$MKP_ROOT/runs/$session"
mkdir -p "$out"
args=(--scene "$scene" --session "$session" --agents "$agents" --mode "$mode" --report "$out/report.json"
      --trajectory "$out/trajectory.jsonl")
[[ "$mode" == realtime ]] && args+=(--hz "$hz" --max-ticks 0)
# Realtime is interactive: it runs until stopped, even once solved (the viewer keeps a session).
[[ -z "$solve" ]] && { [[ "$mode" == realtime ]] && solve=none || solve=auto; }
args+=(--solve "$solve")
nohup "$MKP_BIN/blackboard_server" "${args[@]}" "${extra[@]}" >"$out/server.log" 2>&1 </dev/null &
pid=$!
echo "$pid" >"$out/server.pid"
for _ in $(seq 1 200); do
  if "$MKP_BIN/bbctl" --session "$session" status >/dev/null 2>&1; then
    echo "session $session running (server pid $pid, log $out/server.log)"
    echo "  control: $MKP_BIN/bbctl --session $session agents | pause A | resume A | rate A N | swap A BIN | stop"
    echo "  stop:    scripts/stop.sh $session"
    exit 0
  fi
  if ! kill -0 "$pid" 2>/dev/null; then
    echo "launch.sh: the server exited; its log:" >&2
    cat "$out/server.log" >&2
    exit 2
  fi
  sleep 0.1
done
echo "launch.sh: the server did not come up within 20 s (log: $out/server.log)" >&2
kill "$pid" 2>/dev/null || true
exit 3
