#!/usr/bin/env bash
# Runs a study: every (target x manikin) job of a study file, each a real lockstep session.
#   scripts/study.sh STUDY [--out DIR] [--jobs N] [--resume] [mkp_study options...]
#   scripts/study.sh STUDY --mpi N [--out DIR] [--resume] [mkp_study options...]
#
# A pool of N concurrent sessions on this machine (default: the number of cores). Output
# (default runs/<study file name>/): results.csv, results.json, report.html, journal.jsonl and
# jobs/<target>/<manikin>/ (scene, report, trajectory, top view, and posture.glb: the job's scene
# and final posture as glTF 2.0, parts and members as named nodes, z up turned y up; mkp_study
# --no-gltf leaves it out; study/README.md), eye_view.png and side_view.png (what the manikin
# sees, its neck angle: scripts/pictures.sh, one headless Chromium for the study; mkp_study
# --no-pictures leaves them out). --resume finishes a study that was killed at any point; each
# job missing from the journal runs once.
# --mpi N: the same study under OpenMPI on this machine (or on the hosts of $MKP_MPI_HOSTFILE):
# mpirun --enable-recovery --bind-to none -np N mkp_study --mpi (N ranks: rank 0 coordinates,
# N-1 sessions), --allow-run-as-root as root, --oversubscribe when N exceeds the cores. mpirun
# --enable-recovery always exits 0, so the study's exit code comes back through a file.
# On a cluster see scripts/slurm/study.sbatch (README: "On a cluster (MPI)").
# Binaries: $MKP_BIN_DIR, else $MKP_BUILD_DIR/bin, else build/release/bin.
# Exit: 0 every job ran (solved or not), 1 some job could not run, 2 bad input.
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

usage() { echo "usage: study.sh STUDY [--out DIR] [--jobs N | --mpi RANKS] [--resume] [mkp_study options]" >&2; }
study="" out="" ranks="" args=()
while (($#)); do
  case "$1" in
    --out) out="${2:-}"; shift 2 || { usage; exit 2; } ;;
    --mpi) ranks="${2:-}"; shift 2 || { usage; exit 2; } ;;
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
if [[ -z "$ranks" ]]; then
  exec "$MKP_BIN/mkp_study" "$study" --out "$out" "${args[@]}"
fi
[[ "$ranks" =~ ^[1-9][0-9]*$ ]] || { echo "study.sh: --mpi needs a number of ranks >= 1, got '$ranks'" >&2; exit 2; }
command -v mpirun >/dev/null || { echo "study.sh: mpirun is missing (apt-get install openmpi-bin)" >&2; exit 2; }
mpi=(mpirun --enable-recovery --bind-to none -np "$ranks")
[[ $(id -u) -eq 0 ]] && mpi+=(--allow-run-as-root)
((ranks > $(nproc))) && mpi+=(--oversubscribe)
[[ -n "${MKP_MPI_HOSTFILE:-}" ]] && mpi+=(--hostfile "$MKP_MPI_HOSTFILE")
rcfile="$(mktemp /tmp/mkp_study_rc.XXXXXX)"
trap 'rm -f "$rcfile"' EXIT
: >"$rcfile"
"${mpi[@]}" "$MKP_BIN/mkp_study" --mpi "$study" --out "$out" --exit-code-file "$rcfile" "${args[@]}" </dev/null
mpirun_rc=$?
rc="$(cat "$rcfile" 2>/dev/null)"
[[ "$rc" =~ ^[0-9]+$ ]] || { echo "study.sh: the study did not report its exit code (mpirun exit $mpirun_rc)" >&2; exit 2; }
exit "$rc"
