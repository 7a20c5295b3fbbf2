#!/usr/bin/env bash
# A study on a Slurm cluster: one MPI rank per core, rank 0 coordinates, the others run the jobs.
#   sbatch scripts/slurm/study.sbatch STUDY [OUT_DIR]
# Needs: the repository (with build/release) and OUT_DIR on a file system every node mounts at
# the same path (the study file, its scene and meshes are read by every rank; each job writes
# OUT_DIR/jobs/<target>/<manikin>/ from the node that runs it; rank 0 writes journal.jsonl,
# results.csv, results.json and report.html in OUT_DIR). /dev/shm is per node: session names
# carry the rank and the process id, so they never collide.
# Resume a study that was cut short (time limit, node failure) by submitting it again with
# MKP_RESUME=1: each job missing from the journal runs once.
#SBATCH --job-name=mkp-study
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=2
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=mkp-study-%j.out
set -euo pipefail
study="${1:?usage: sbatch scripts/slurm/study.sbatch STUDY [OUT_DIR]}"
out="${2:-runs/$(basename "$study" .json)}"
root="${SLURM_SUBMIT_DIR:-$(pwd)}"
bin="$root/build/release/bin/mkp_study"
resume=()
[[ "${MKP_RESUME:-0}" == 1 ]] && resume=(--resume)

# A session is 5 processes (server + 4 agents) that take turns in lockstep: about one core each.
# A rank that dies (node failure, OOM) must not end the step: Slurm keeps the other tasks
# (--kill-on-bad-exit=0) and rank 0 requeues the lost job after --lost-after seconds of silence.
# OpenMPI's own runtime must not abort either: with srun the tasks are started by Slurm's PMIx,
# so ask OpenMPI to keep going after a process failure as mpirun --enable-recovery does.
export OMPI_MCA_orte_enable_recovery=1
rcfile="$out.exit_code"
srun --mpi=pmix --kill-on-bad-exit=0 --cpu-bind=none \
  "$bin" --mpi "$study" --out "$out" --lost-after 30 --exit-code-file "$rcfile" "${resume[@]}" || true
# The study's code (0 every job ran, 1 some could not, 2 bad input), not the launcher's.
rc="$(cat "$rcfile" 2>/dev/null || echo 2)"
rm -f "$rcfile"
exit "$rc"

# The same allocation with mpirun instead of srun (OpenMPI starts its daemons through Slurm):
#   mpirun --enable-recovery --bind-to none -np "$SLURM_NTASKS" "$bin" --mpi "$study" --out "$out"
