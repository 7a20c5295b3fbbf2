#!/usr/bin/env bash
# Builds the libFuzzer targets (preset fuzz: clang, ASan+UBSan) and runs each over its corpus.
#   scripts/fuzz.sh [--seconds N] [--no-build] [--list] [TARGET...]
# Default: every target for 60 s. The committed seeds (fuzz/corpus/TARGET) are read; what a run
# finds is kept in build/fuzz/corpus/TARGET (reused by the next run), a crashing input in
# build/fuzz/artifacts/TARGET/. Prints one row per target (seconds, executions, coverage, corpus)
# and exits 1 when any target crashed, leaked or hung (its report and input are named).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() { sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; }
all=(scene mesh agent_set operator_config operator_replay control viewer_http viewer_ws)
seconds=60 build=1 targets=()
while (($#)); do
  case "$1" in
    --seconds)
      seconds="${2:-}"
      [[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: --seconds needs a whole number >= 1, got '${2:-}'" >&2; exit 2; }
      shift 2;;
    --no-build) build=0; shift;;
    --list) printf '%s\n' "${all[@]}"; exit 0;;
    -h|--help) usage; echo "Targets: ${all[*]}"; exit 0;;
    -*) echo "fuzz.sh: unknown option '$1' (see --help)" >&2; exit 2;;
    *)
      [[ " ${all[*]} " == *" $1 "* ]] || { echo "fuzz.sh: unknown target '$1' (targets: ${all[*]})" >&2; exit 2; }
      targets+=("$1"); shift;;
  esac
done
((${#targets[@]})) || targets=("${all[@]}")

command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ not found (scripts/setup.sh installs clang and libfuzzer-14-dev)" >&2; exit 2; }
bin="$root/build/fuzz/fuzz"
if ((build)); then
  cmake --preset fuzz -S "$root" >/dev/null
  cmake --build --preset fuzz -j "${MKP_JOBS:-$(nproc)}"
fi

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
# Always our suppressions (third-party leaks, each with its reason): the tests' and the fuzzers'.
mkdir -p "$root/build/fuzz"
cat "$root/tests/lsan.supp" "$root/fuzz/lsan.supp" >"$root/build/fuzz/lsan.supp"
export LSAN_OPTIONS="suppressions=$root/build/fuzz/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

failed=()
rows=()
for t in "${targets[@]}"; do
  exe="$bin/fuzz_$t"
  [[ -x "$exe" ]] || { echo "fuzz.sh: $exe is not built (run without --no-build)" >&2; exit 2; }
  seeds="$root/fuzz/corpus/$t"
  [[ -d "$seeds" ]] || { echo "fuzz.sh: no seed corpus $seeds" >&2; exit 2; }
  work="$root/build/fuzz/corpus/$t" art="$root/build/fuzz/artifacts/$t" log="$root/build/fuzz/logs/$t.log"
  mkdir -p "$work" "$art" "$(dirname "$log")"
  echo "fuzz.sh: $t for ${seconds} s (log $log)"
  # -timeout: one input taking 25 s is a hang; -max_len: room for the STEP seed (40 kB).
  rc=0
  # MKP_FUZZ_SEED: a fixed libFuzzer seed (CI), so that a short run replays the same inputs.
  "$exe" "$work" "$seeds" -max_total_time="$seconds" -timeout=25 -rss_limit_mb=2560 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$art/" \
    ${MKP_FUZZ_SEED:+-seed="$MKP_FUZZ_SEED"} >"$log" 2>&1 || rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  status_line=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(grep -o 'cov: [0-9]*' <<<"$status_line" | awk '{print $2}')
  ft=$(grep -o 'ft: [0-9]*' <<<"$status_line" | awk '{print $2}')
  corp=$(grep -o 'corp: [0-9]*/[0-9]*[a-zA-Z]*' <<<"$status_line" | awk '{print $2}')
  result=ok
  if ((rc != 0)); then
    result="FAILED (exit $rc)"
    failed+=("$t")
    echo "fuzz.sh: $t failed; its report:" >&2
    grep -E 'ERROR|SUMMARY|Test unit written|==[0-9]+==|abort|uncaught' "$log" | head -20 >&2 || true
  fi
  rows+=("$(printf '%-16s %8s %10s %7s %7s %12s  %s' "$t" "$seconds" "${execs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$result")")
done

printf '\n%-16s %8s %10s %7s %7s %12s  %s\n' TARGET SECONDS EXECS COV FT CORPUS RESULT
printf '%s\n' "${rows[@]}"
if ((${#failed[@]})); then
  echo "fuzz.sh: crashes in: ${failed[*]} (inputs in build/fuzz/artifacts/; reproduce: build/fuzz/fuzz/fuzz_TARGET FILE)" >&2
  exit 1
fi
