#!/usr/bin/env bash
# Runs clang-tidy (the repository's .clang-tidy) over our C++ sources, with the release build's
# compile commands. Prints the findings; exit 1 when there are any, 2 on bad setup.
#   scripts/tidy.sh [FILE...]      (default: every tracked .cpp outside tests/ and bench/)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
db="$root/build/release"
command -v clang-tidy >/dev/null || { echo "tidy.sh: clang-tidy is not installed (apt-get install clang-tidy)" >&2; exit 2; }
if [[ ! -f "$db/compile_commands.json" ]]; then
  cmake --preset release -S "$root" >/dev/null || { echo "tidy.sh: cannot configure $db" >&2; exit 2; }
fi
cd "$root"
if (($#)); then files=("$@"); else mapfile -t files < <(git ls-files '*.cpp' | grep -v -E '^(tests|bench)/'); fi
# fuzz/ is built by the fuzz preset only (clang, MKP_FUZZ=ON): its files take that build's
# compile commands.
main_files=() fuzz_files=()
for f in "${files[@]}"; do
  if [[ "$f" == fuzz/* ]]; then fuzz_files+=("$f"); else main_files+=("$f"); fi
done
fuzz_db="$root/build/fuzz"
if ((${#fuzz_files[@]})) && [[ ! -f "$fuzz_db/compile_commands.json" ]]; then
  cmake --preset fuzz -S "$root" >/dev/null || { echo "tidy.sh: cannot configure $fuzz_db" >&2; exit 2; }
fi
out=$(mktemp)
trap 'rm -f "$out"' EXIT
# tidyWith DB FILE...: clang-tidy over the files with that build's compile commands, into $out.
tidyWith() {
  local with="$1"
  shift
  (($#)) || return 0
  printf '%s\n' "$@" | xargs -P "${MKP_JOBS:-$(nproc)}" -n 4 clang-tidy -p "$with" --quiet 2>/dev/null >>"$out" || true
}
tidyWith "$db" "${main_files[@]}"
tidyWith "$fuzz_db" "${fuzz_files[@]}"
if grep -q -E 'warning:|error:' "$out"; then
  cat "$out"
  echo "tidy.sh: $(grep -c -E 'warning:|error:' "$out") findings" >&2
  exit 1
fi
echo "tidy.sh: no findings in ${#files[@]} files"
