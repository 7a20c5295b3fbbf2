#!/usr/bin/env bash
# Runs the benchmarks on a Release build, prints their tables and writes the figures as JSON.
#   scripts/bench.sh [--json FILE] [--smoke] [--no-setup]
# JSON keys: ipc (bench_ipc), geometry (bench_geometry: query_us and segment_mb by triangle
# count), system (bench_system), tasks (bench_tasks) — each when its benchmark is built — and
# study (mkp_study on the aircraft trap: jobs/s with 1 and 2 workers, per-job overhead vs solve)
# and scale (bench_scale: server and agents ready, memory, contact ticks/s and a solve on one
# tank of 0.1 to 10 M triangles; minutes and about 10 GB at 10 M, smoke: 0.1 M only).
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
if [[ -x "$MKP_BIN/mkp_study" ]]; then
  echo "== study (mkp_study: real sessions on the aircraft trap, --jobs 1 and 2)"
  python3 - "$MKP_BIN/mkp_study" "$MKP_ROOT/scenes/aircraft_trap.json" "$tmp" "$out" "${smoke[@]}" <<'PY'
import json, os, subprocess, sys, time
study_bin, scene, tmp, out = sys.argv[1:5]
smoke = "--smoke" in sys.argv[5:]
# Two targets of studies/aircraft_trap.json (one every manikin solves, one only the tallest)
# for the default family: 8 jobs (smoke: 2).
targets = [{"name": "avionics_connector", "xyz": [0.0, 0.0, 2.15]},
           {"name": "pipe_clamp", "xyz": [0.42, 0.05, 2.08]}]
study = {"name": "bench", "scene": scene, "targets": targets[:1] if smoke else targets,
         "max_ticks": 4000}
if smoke:
    study["manikins"] = [{"name": "F5", "stature": 1.525}, {"name": "M95", "stature": 1.87}]
path = os.path.join(tmp, "bench_study.json")
json.dump(study, open(path, "w"))
res = {}
for workers in (1, 2):
    d = os.path.join(tmp, f"study{workers}")
    t0 = time.monotonic()
    subprocess.run([study_bin, path, "--out", d, "--jobs", str(workers), "--quiet",
                    "--session-prefix", "bench"], check=True, stdout=subprocess.DEVNULL)
    wall = time.monotonic() - t0
    jobs = json.load(open(os.path.join(d, "results.json")))["jobs"]
    job_s = [j["wall_s"] for j in jobs]
    solve_s = [j["report"]["wall_s"] for j in jobs]
    ticks = sum(j["report"]["ticks"] for j in jobs)
    res[workers] = {"jobs": len(jobs), "wall_s": wall, "jobs_per_s": len(jobs) / wall,
                    "job_s": sum(job_s) / len(jobs), "solve_s": sum(solve_s) / len(jobs),
                    "ticks_per_s": ticks / sum(solve_s)}
one, two = res[1], res[2]
overhead = one["job_s"] - one["solve_s"]
doc = json.load(open(out))
doc["study"] = {
    "jobs": one["jobs"], "jobs_per_s_1": one["jobs_per_s"], "jobs_per_s_2": two["jobs_per_s"],
    "speedup_2": two["jobs_per_s"] / one["jobs_per_s"], "job_s": one["job_s"],
    "solve_s": one["solve_s"], "overhead_s": overhead,
    "overhead_fraction": overhead / one["job_s"], "solve_ticks_per_s": one["ticks_per_s"],
    "note": "1 worker: job_s = whole job (server start, scene load and BVH, agents attach, solve, "
            "stop, report, top view); solve_s = the tick loop (report wall_s); overhead = the rest"}
json.dump(doc, open(out, "w"), indent=2)
s = doc["study"]
print(f"{s['jobs']} jobs: {s['jobs_per_s_1']:.2f} jobs/s with 1 worker, {s['jobs_per_s_2']:.2f} with 2 "
      f"(x{s['speedup_2']:.2f}); per job {s['job_s']:.2f} s = solve {s['solve_s']:.2f} s + overhead "
      f"{s['overhead_s']:.2f} s ({100 * s['overhead_fraction']:.0f} %); solve {s['solve_ticks_per_s']:.0f} ticks/s")
PY
fi
if [[ -x "$MKP_BIN/bench_scale" ]]; then
  echo "== scale (one tank of 0.1 to 10 M triangles: server ready cold and warm, agents ready, memory, contact, a solve)"
  "$MKP_BIN/bench_scale" "${smoke[@]}" --json "$out"
fi
if [[ -x "$MKP_BIN/bench_step" ]]; then
  echo "== STEP loading (deflections against triangles and time; cold and warm cache)"
  "$MKP_BIN/bench_step" "${smoke[@]}"
fi
if [[ -n "$json" ]]; then
  cp "$out" "$json"
  echo "figures written to $json"
fi
