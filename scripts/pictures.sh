#!/usr/bin/env bash
# Draws eye_view.png and side_view.png beside a report.json, from the job's glTF, with the
# viewer's three.js in headless Chromium (scripts/render_views.mjs; one browser for all the
# directories given).
#   scripts/pictures.sh REPORT_DIR... [--glb FILE] [--title TEXT] [--size WxH] [--quiet]
#   scripts/pictures.sh --stdin [--size WxH] [--quiet]     directories one a line on stdin, each
#                                                         drawn as it arrives (mkp_study's mode)
# REPORT_DIR holds report.json and posture.glb: a study job (runs/<study>/jobs/<target>/<manikin>)
# or a solve's output directory (scripts/solve.sh --pictures does this for you; --glb names the
# glTF when it is not REPORT_DIR/posture.glb).
#   eye_view.png   what the manikin sees along its line of sight: the target, the vision cone's
#                  footprint, and the parts that hide the target in magenta
#   side_view.png  the posture from the manikin's right with the neck angle alpha drawn
# Needs node, Chromium ($MKP_CHROMIUM, else /usr/bin/chromium) and viewer/node_modules (three,
# playwright-core: scripts/setup.sh runs npm ci). When one is missing: one line "pictures skipped:
# WHY" and exit 77, so that a caller can go on without pictures.
# Exit: 0 every picture drawn; 1 some could not be (one line each); 2 bad input; 77 skipped.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
case "${1:-}" in
  -h|--help) sed -n '2,/^set -uo pipefail/{/^set -uo/d;s/^# \{0,1\}//;p}' "${BASH_SOURCE[0]}"; exit 0 ;;
  "") echo "usage: pictures.sh REPORT_DIR... [--glb FILE] [--title TEXT] [--size WxH] [--quiet] | --stdin" >&2; exit 2 ;;
esac
skip() { echo "pictures skipped: $*"; exit 77; }
command -v node >/dev/null || skip "node is not installed (apt-get install nodejs)"
chromium="${MKP_CHROMIUM:-/usr/bin/chromium}"
[[ -x "$chromium" ]] || skip "$chromium is missing (apt-get install chromium)"
modules="$root/viewer/node_modules"
for p in three/build/three.module.js playwright-core/package.json; do
  [[ -f "$modules/$p" ]] || skip "$modules/${p%%/*} is missing (scripts/setup.sh runs npm ci in viewer/)"
done
exec node "$root/scripts/render_views.mjs" --chromium "$chromium" --modules "$modules" "$@"
