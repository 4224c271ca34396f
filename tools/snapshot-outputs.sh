#!/usr/bin/env bash
# Writes a fixed set of outputs of one aqmaps binary into a directory, so
# that two binaries can be compared byte for byte after a refactor:
#
#     bash tools/snapshot-outputs.sh OLD_BINARY /tmp/old
#     bash tools/snapshot-outputs.sh target/release/aqmaps /tmp/new
#     diff -r /tmp/old /tmp/new && echo identical
#
# Needs ../shared (the real days and city-400). Only files are compared,
# never timings: batch summaries are written with --json and their timing
# fields dropped.
set -euo pipefail
bin=$(realpath "$1")
out=$2
here=$(cd "$(dirname "$0")/.." && pwd)
shared=$(realpath "$here/../shared")
rm -rf "$out"
mkdir -p "$out"
cd "$out"
strip_times() {
    python3 -c '
import json, sys
def clean(v):
    if isinstance(v, dict):
        return {k: clean(x) for k, x in v.items()
                if "seconds" not in k and k not in ("wall", "timings")}
    if isinstance(v, list):
        return [clean(x) for x in v]
    return v
print(json.dumps(clean(json.load(sys.stdin)), indent=1, sort_keys=True))'
}
days=2020-01-01,2020-02-02,2020-03-03,2020-04-04,2020-05-05,2020-06-06,2020-07-07,2020-08-08,2020-09-09,2020-10-10,2020-11-11,2020-12-12
start=55.944425,-3.188396
# A 12-day batch with every per-flight output.
"$bin" batch --dates "$days" --start "$start" --data "$shared/webserver" --out batch \
    --render --export plan --json --jobs 2 | strip_times > batch-summary.json
"$bin" batch --dates 2020-01-01,2020-06-06 --start "$start" --data "$shared/webserver" --out batch-kml \
    --export kml --bound pairwise --json --jobs 2 | strip_times > batch-kml-summary.json
# One flight by every single-flight command.
"$bin" fly --date 2020-03-03 --start "$start" --data "$shared/webserver" --out . --export waypoints --render --json \
    | strip_times > fly.json
"$bin" 01 01 2020 55.944425 -3.188396 5678 1 >/dev/null 2>&1 || true
"$bin" render batch/readings-01-01-2020.geojson --data "$shared/webserver" -o map.svg
"$bin" render batch/readings-01-01-2020.geojson --data "$shared/webserver" -o map.png --bound strong
"$bin" view batch/readings-01-01-2020.geojson --data "$shared/webserver" -o view.html
"$bin" export batch/flightpath-01-01-2020.txt --date 2020-01-01 --start "$start" --data "$shared/webserver" \
    --format kml -o flight.kml
"$bin" check --date 2020-01-01 --start "$start" --data "$shared/webserver" \
    batch/flightpath-01-01-2020.txt batch/readings-01-01-2020.geojson --json > check.json
# Worlds.
"$bin" world --date 2020-01-01 --start "$start" --data "$shared/webserver" -o campus.geojson
"$bin" world --generate --sensors 300 --seed 3 -o gen-300.geojson
# A fleet day with every output, and the commands that read it back.
"$bin" fleet --world "$shared/worlds/city-400.geojson" --out city-400 --render --export plan,waypoints,kml \
    --drones 2 --json | strip_times > city-400.json
"$bin" fleet --world campus.geojson --out campus-day --json | strip_times > campus-day.json
"$bin" render --world "$shared/worlds/city-400.geojson" --dir city-400 -o day.svg
"$bin" render --world "$shared/worlds/city-400.geojson" --dir city-400 -o day.png
"$bin" view --world "$shared/worlds/city-400.geojson" --dir city-400 -o day.html
"$bin" crew --world "$shared/worlds/city-400.geojson" --dir city-400 --drones 3 -o crew-3.md
mkdir export-day
"$bin" export --world "$shared/worlds/city-400.geojson" --dir city-400 --format kml -o export-day
"$bin" check --world "$shared/worlds/city-400.geojson" --dir city-400 --json > check-city.json
# A sharded world batch, merged.
printf '%s\n' "$shared/worlds/city-400.geojson" gen-300.geojson > worlds.txt
"$bin" batch --worlds worlds.txt --out worlds --shard 1/2 --json | strip_times > shard-1.json
"$bin" batch --worlds worlds.txt --out worlds --shard 2/2 --json | strip_times > shard-2.json
"$bin" merge worlds --json | strip_times > merged.json
rm -f worlds/summary-*.json worlds/batch-inputs.json
# The world rows name their files by absolute path: name the output
# directory OUT, so that two snapshots in different places compare.
here_abs=$(pwd)
for f in shard-1.json shard-2.json merged.json; do
    sed -i "s#$here_abs#OUT#g" "$f"
done
echo "wrote $(find . -type f | wc -l) files into $out"
