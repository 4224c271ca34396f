#!/usr/bin/env bash
# Regenerates the README's archive pictures from the built-in sample world
# (no real data): two years of sample flights into an archive, its four
# plots, and a screenshot of `archive view`.
# Run from the repository root: bash docs/img/make-archive.sh
# Needs a release build (made here) and, for the page, headless Chromium
# (.ci/install-browser.sh). The batch takes a few minutes.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bin=target/release/aqmaps
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$bin" batch --from 2020-01-01 --to 2021-12-31 --start 55.944425,-3.188396 --sample \
    --effort fast --bound pairwise --out "$tmp/flights" --archive "$tmp/sample.gpkg" >/dev/null
# The sensor with the most valid readings.
busiest=$("$bin" archive coverage "$tmp/sample.gpkg" --json |
    python3 -c 'import json,sys; s=json.load(sys.stdin)["sensors"]; print(max(s, key=lambda x: (x["observed"], x["location"]))["location"])')
for kind in calendar series capture map; do
    where=()
    if [ "$kind" = series ]; then where=(--location "$busiest"); fi
    "$bin" archive plot "$kind" "$tmp/sample.gpkg" "${where[@]}" --out "docs/img/archive-$kind.png" 2>/dev/null
    echo "docs/img/archive-$kind.png"
done

chromium=${AQMAPS_CHROMIUM:-/usr/bin/chromium}
if [ -x "$chromium" ]; then
    "$bin" archive view "$tmp/sample.gpkg" --out "$tmp/view.html"
    "$chromium" --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run \
        --user-data-dir="$tmp/profile" --window-size=1400,1000 --virtual-time-budget=4000 \
        --screenshot="$PWD/docs/img/archive-view.png" "file://$tmp/view.html#day=2020-06-15&sensor=$busiest" \
        2>/dev/null
    echo "docs/img/archive-view.png"
else
    echo "no Chromium at $chromium: docs/img/archive-view.png left as it is" >&2
fi
