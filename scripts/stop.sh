#!/usr/bin/env bash
# Stops a session cleanly: the server writes its report, stops its agents and removes its shared
# memory. A server that does not answer is terminated; a dead one's leftovers are removed.
#   scripts/stop.sh SESSION
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
[[ $# -eq 1 && "$1" != -h && "$1" != --help ]] || { sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
session="$1"
mkp_need_build
pidfile="$MKP_ROOT/runs/$session/server.pid"
pid=""
[[ -f "$pidfile" ]] && pid="$(cat "$pidfile")"
if [[ -z "$pid" ]]; then
  pid="$("$MKP_BIN/bbctl" --session "$session" status --json 2>/dev/null | sed -n 's/.*"server_pid": \([0-9]*\).*/\1/p')"
fi
# Alive and not a zombie (a finished server can linger as one until its parent reaps it).
alive() { [[ -r "/proc/$1/stat" ]] && [[ "$(sed 's/.*) //' "/proc/$1/stat" | cut -c1)" != Z ]]; }
"$MKP_BIN/bbctl" --session "$session" stop >/dev/null 2>&1 || true
if [[ -n "$pid" ]]; then
  for _ in $(seq 1 100); do alive "$pid" || break; sleep 0.1; done
  if alive "$pid"; then kill -TERM "$pid" 2>/dev/null || true; sleep 2; fi
  if alive "$pid"; then kill -KILL "$pid" 2>/dev/null || true; fi
fi
# A server killed hard cannot remove its segments: do it for it (only when no server is alive).
if ! "$MKP_BIN/bbctl" --session "$session" status >/dev/null 2>&1; then
  rm -f "/dev/shm/mkp.$session.state" "/dev/shm/mkp.$session.mbox" "/dev/shm/mkp.$session.model"
fi
rm -f "$pidfile"
echo "session $session stopped"
