#!/usr/bin/env bash
# Runs a study: every (target x manikin) job of a study file, each a real lockstep session.
#   scripts/study.sh STUDY [--out DIR] [--jobs N] [--resume] [mkp_study options...]
#
# A pool of N concurrent sessions on this machine (default: the number of cores). Output
# (default runs/<study file name>/): results.csv, results.json, report.html, journal.jsonl and
# jobs/<target>/<manikin>/ (scene, report, trajectory, top view). --resume finishes a study that
# was killed at any point; each job missing from the journal runs once.
# For MPI run build/release/bin/mkp_study --mpi under mpirun or srun (README: "Studies").
# Binaries: $MKP_BIN_DIR, else $MKP_BUILD_DIR/bin, else build/release/bin.
# Exit: 0 every job ran (solved or not), 1 some job could not run, 2 bad input.
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

usage() { echo "usage: study.sh STUDY [--out DIR] [--jobs N] [--resume] [mkp_study options]" >&2; }
study="" out="" args=()
while (($#)); do
  case "$1" in
    --out) out="${2:-}"; shift 2 || { usage; exit 2; } ;;
    -h|--help) usage; [[ -x "$MKP_BIN/mkp_study" ]] && "$MKP_BIN/mkp_study" --help; exit 0 ;;
    -*) args+=("$1"); shift ;;
    *) if [[ -n "$study" ]]; then args+=("$1"); else study="$1"; fi; shift ;;
  esac
done
[[ -n "$study" ]] || { usage; exit 2; }
[[ -f "$study" ]] || { echo "study.sh: study file '$study' not found" >&2; exit 2; }
[[ -x "$MKP_BIN/mkp_study" ]] || {
  echo "study.sh: $MKP_BIN/mkp_study is missing: run scripts/setup.sh first (or set MKP_BIN_DIR)" >&2
  exit 2
}
[[ -n "$out" ]] || out="$MKP_ROOT/runs/$(basename "$study" .json)"
exec "$MKP_BIN/mkp_study" "$study" --out "$out" "${args[@]}"
