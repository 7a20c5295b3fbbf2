#!/usr/bin/env bash
# Sets up (packages + sanitizer builds) and runs the whole test suite with ctest under ASan+UBSan,
# then the runtime (with the model segment and its cache), operator, viewer, blackboard and master
# tests under ThreadSanitizer, then a short fuzz run of every fuzz target and a one-minute chaos
# soak.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh" asan
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/tests/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# The suite's servers cache their collision models under the build, not in the user's cache: the
# first session of a scene builds its model, the later ones map it.
export MKP_MODEL_CACHE="${MKP_MODEL_CACHE:-$root/build/model_cache}"
cd "$root"
ctest --preset asan "$@"
"$root/scripts/setup.sh" tsan
export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=0:second_deadlock_stack=1}"
ctest --preset tsan "$@"
# Fuzzing: every libFuzzer target briefly over its committed corpus (preset fuzz: clang with
# ASan+UBSan; the long runs are scripts/fuzz.sh --seconds 600). A crash, leak or hang fails.
# A fixed seed: CI replays the same inputs every time (finding new bugs is the long runs' job).
MKP_FUZZ_SEED="${MKP_FUZZ_SEED:-1}" "$root/scripts/fuzz.sh" --seconds "${MKP_FUZZ_SECONDS:-10}"
# Chaos soak, one minute, on the ASan build (memory errors under chaos show up too). ASan's
# quarantine (256 MB by default) would fill for minutes and read as growth: a small one, and a
# wider RSS tolerance than the Release soak's 10 % for the allocator's own caches. The realtime
# session ticks at 25 Hz, not 100: under ASan an agent's activation takes about 10x its Release time
# (the comfort agent's, four candidate spots, about 12 ms), and a 10 ms period would make such
# posts late and the slot look silent.
ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:quarantine_size_mb=4" \
  MKP_BIN_DIR="$root/build/asan/bin" "$root/scripts/soak.sh" --minutes 1 --seed 12 \
  --rss-tolerance 25 --hz 25 --out "$root/build/asan/soak"
left=$(ls /dev/shm 2>/dev/null | grep '^mkp\.' || true)
if [[ -n "$left" ]]; then
  echo "test.sh: the tests left shared memory behind: $left" >&2
  exit 1
fi
