#!/usr/bin/env bash
# Regenerates examples/viewer_screenshot.png, the browser viewer's picture in examples/README.md:
# the flagship (dac_lwr_phantom, 26 s) writes its replay page, and headless Chromium renders it
# at frame K (default 400: t = 12.0 s, the tool on the moving phantom, the constraint engaged).
#
#   examples/plots/viewer_screenshot.sh [K] [OUT.png]
#
# Needs the build (build/release/bin/dac_lwr_phantom, or $DAC_BIN) and /usr/bin/chromium.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
frame="${1:-400}"
png="${2:-$root/examples/viewer_screenshot.png}"
bin="${DAC_BIN:-$root/build/release/bin}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$bin/dac_lwr_phantom" --duration 26 --no-plots --out "$work/run" > "$work/run.log"
/usr/bin/chromium --headless=new --use-angle=swiftshader --enable-unsafe-swiftshader --no-sandbox \
  --no-first-run --disable-background-networking --disable-component-update --disable-sync \
  --disable-quic --hide-scrollbars --user-data-dir="$work/profile" --window-size=1280,800 \
  --virtual-time-budget=5000 --screenshot="$png" \
  "file://$work/run/lwr_phantom.html?frame=$frame" > "$work/chromium.log" 2>&1
echo "viewer_screenshot.sh: wrote $png"
