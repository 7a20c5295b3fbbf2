#!/usr/bin/env bash
# Runs the benchmarks on a Release build, prints their tables and writes the figures as JSON.
#   scripts/bench.sh [--json FILE] [--smoke] [--no-setup]
# JSON keys: ipc (bench_ipc), geometry (bench_geometry: query_us and segment_mb by triangle
# count), system (bench_system), tasks (bench_tasks) — each when its benchmark is built.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
json="" smoke=() setup=1
while (($#)); do
  case "$1" in
    --json) json="${2:?--json needs a file}"; shift 2;;
    --smoke) smoke=(--smoke); shift;;
    --no-setup) setup=0; shift;;
    -h|--help) sed -n '2,5p' "$0" | sed 's/^# \{0,1\}//'; exit 0;;
    *) echo "bench.sh: unknown option '$1' (see --help)" >&2; exit 2;;
  esac
done
if ((setup)) && [[ -z "${MKP_BIN_DIR:-}" ]]; then "$MKP_ROOT/scripts/setup.sh" release; fi
mkp_need_build
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
out="$tmp/bench.json"
echo '{}' >"$out"

echo "== machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo), $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1)"
if [[ -x "$MKP_BIN/bench_ipc" ]]; then
  echo "== IPC"
  "$MKP_BIN/bench_ipc" "${smoke[@]}" --json "$out"
fi
if [[ -x "$MKP_BIN/bench_geometry" ]]; then
  echo "== geometry (collision line + gradient, one 256-triangle member)"
  "$MKP_BIN/bench_geometry" "${smoke[@]}" --benchmark_out="$tmp/geometry.json" --benchmark_out_format=json
  python3 - "$tmp/geometry.json" "$out" <<'PY'
import json, sys
rows = json.load(open(sys.argv[1]))["benchmarks"]
query, build = {}, {}
for r in rows:
    n = str(int(r.get("env_tris", 0)))
    if r["name"].startswith("LineGradient/") and r["name"].endswith("/contact"):
        query[n] = r["real_time"]  # microseconds
    elif r["name"].startswith("Build/"):
        build[n] = r.get("MB_per_Mtri", 0.0)
doc = json.load(open(sys.argv[2]))
doc["geometry"] = {"query_us": query, "segment_mb": build,
                   "note": "query_us: length + gradient in contact; segment_mb: BVH memory per million triangles"}
json.dump(doc, open(sys.argv[2], "w"), indent=2)
PY
fi
for part in system tasks; do
  if [[ -x "$MKP_BIN/bench_$part" ]]; then
    echo "== $part"
    "$MKP_BIN/bench_$part" "${smoke[@]}" --json "$out"
  fi
done
if [[ -x "$MKP_BIN/bench_step" ]]; then
  echo "== STEP loading (deflections against triangles and time; cold and warm cache)"
  "$MKP_BIN/bench_step" "${smoke[@]}"
fi
if [[ -n "$json" ]]; then
  cp "$out" "$json"
  echo "figures written to $json"
fi
