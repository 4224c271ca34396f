#!/usr/bin/env bash
# Regenerates the README's pictures from the built-in sample world (no real
# data): three rendered flights and a screenshot of the offline viewer.
# Run from the repository root: bash docs/img/make.sh
# Needs a release build (made here) and, for the viewer, headless Chromium
# (.ci/install-browser.sh).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bin=target/release/aqmaps
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fly() { # date start name
    mkdir -p "$tmp/$3"
    "$bin" fly --sample --date "$1" --start "$2" --out "$tmp/$3" --render 2>/dev/null || test $? -eq 4
    local d=${1:8:2} m=${1:5:2} y=${1:0:4}
    cp "$tmp/$3/map-$d-$m-$y.png" "docs/img/$3.png"
    echo "docs/img/$3.png"
}
fly 2020-02-17 55.944425,-3.188396 normal-day
fly 2020-02-22 55.944425,-3.188396 low-batteries
fly 2020-06-15 55.9428,-3.1923 corner-start

chromium=${AQMAPS_CHROMIUM:-/usr/bin/chromium}
if [ -x "$chromium" ]; then
    "$bin" view --sample "$tmp/normal-day/readings-17-02-2020.geojson" -o "$tmp/view.html"
    "$chromium" --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run \
        --user-data-dir="$tmp/profile" --window-size=1400,540 --virtual-time-budget=3000 \
        --screenshot="$PWD/docs/img/viewer.png" "file://$tmp/view.html#move=30&sensor=3" \
        2>/dev/null
    echo "docs/img/viewer.png"
else
    echo "no Chromium at $chromium: docs/img/viewer.png left as it is" >&2
fi
