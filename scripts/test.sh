#!/usr/bin/env bash
# Sets up (packages + sanitizer builds) and runs the whole test suite with ctest under ASan+UBSan,
# then the runtime, operator, viewer, blackboard and master tests under ThreadSanitizer.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh" asan
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/tests/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
cd "$root"
ctest --preset asan "$@"
"$root/scripts/setup.sh" tsan
export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=0:second_deadlock_stack=1}"
ctest --preset tsan "$@"
left=$(ls /dev/shm 2>/dev/null | grep '^mkp\.' || true)
if [[ -n "$left" ]]; then
  echo "test.sh: the tests left shared memory behind: $left" >&2
  exit 1
fi
