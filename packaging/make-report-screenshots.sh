#!/usr/bin/env bash
# Regenerates the clinician report's screenshots (resources/screenshots/
# report-page-1.png, -2.png): a 60 s simulated gait session at 1.0 m/s,
# its report as `metrack export --report` writes it, each page rasterized by
# poppler's pdftoppm at 80 dpi. Usage, from the repository root:
#   bash packaging/make-report-screenshots.sh [BUILD_DIR]   (default: build)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
metrack="$build/app/metrack"
[ -x "$metrack" ] || { echo "make-report-screenshots: no $metrack (build it first)" >&2; exit 1; }
command -v pdftoppm >/dev/null || { echo "make-report-screenshots: pdftoppm missing (poppler-utils)" >&2; exit 1; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# Progress goes to a log, shown only when the recording fails.
"$metrack" record --device sim --fast --scenario gait --speed 1.0 --seed 1 --duration 60 \
  --subject P01 --task "treadmill walk" --operator "A. Operator" --out "$work/walk.h5" \
  >"$work/record.log" 2>&1 || { cat "$work/record.log" >&2; exit 1; }
"$metrack" export --session "$work/walk.h5" --report "$work/report.pdf"
out="$root/resources/screenshots"
mkdir -p "$out"
rm -f "$out"/report-page-*.png
pdftoppm -png -r 80 "$work/report.pdf" "$out/report-page"
ls "$out"/report-page-*.png
