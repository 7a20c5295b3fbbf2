#!/usr/bin/env bash
# Installs the Debian packages the project needs (idempotent) and builds one preset.
#   scripts/setup.sh [release|asan|tsan|debug]      (default: release; tsan builds only the targets
#                                                    of the ThreadSanitizer test preset)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
preset="${1:-release}"
case "$preset" in release|asan|tsan|debug) ;; *) echo "setup.sh: unknown preset '$preset' (release, asan, tsan, debug)" >&2; exit 2;; esac

mapfile -t wanted < <(grep -v '^\s*#' "$root/scripts/packages.txt" | sed 's/\s.*//' | grep -v '^$' | sort -u)
missing=()
sudo_cmd=()
[[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
for p in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup.sh: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" </dev/null
fi

# Front-end packages (the viewer's three.js, playwright-core for its browser test) come from npm.
# Debian's nodejs has no npm; a machine with another Node.js build brings its own npm.
if [[ -f "$root/viewer/package.json" ]] && ! command -v npm >/dev/null; then
  echo "setup.sh: installing npm"
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq npm </dev/null ||
    echo "setup.sh: npm could not be installed; the viewer page and its browser test will not work" >&2
fi
if [[ -f "$root/viewer/package.json" ]] && command -v npm >/dev/null; then
  # npm ci again whenever the lock file is newer than what node_modules was installed from.
  if [[ ! -f "$root/viewer/node_modules/.package-lock.json" ||
        "$root/viewer/package-lock.json" -nt "$root/viewer/node_modules/.package-lock.json" ]]; then
    (cd "$root/viewer" && npm ci --no-audit --no-fund --loglevel=error </dev/null)
  fi
fi

jobs="${MKP_JOBS:-$(nproc)}"
cmake --preset "$preset" -S "$root" >/dev/null
cmake --build --preset "$preset" -j "$jobs"
