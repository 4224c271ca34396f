#!/usr/bin/env bash
# The sharding bar with plain processes (no scheduler), on the 731 real days:
#
#   bash deploy/test-shards.sh
#
# 1. one unsharded `aqmaps batch` run;
# 2. the same batch as 4 shards run one after the other (--jobs 2), then
#    `aqmaps merge`: the merged summary must equal the unsharded one
#    (timings aside) and every flight file be byte-identical;
# 3. shard 1 of 4 again, into a fresh directory, killed (SIGKILL) once half
#    its flights are written, then rerun with --resume: no finished flight
#    may be written again (inode and mtime of every file kept), the rest is
#    planned, and merged with shards 2-4 the summary equals the unsharded
#    one again.
# Prints the figures and exits 0 only if all holds. Environment: AQMAPS
# (default: cargo build --release), DATA (default ../shared/webserver),
# JOBS (default 2). Three 731-day batches: about 5 minutes on two free cores.
set -euo pipefail

repo="$(cd "$(dirname "$0")/.." && pwd)"
DATA="${DATA:-$repo/../shared/webserver}"
JOBS="${JOBS:-2}"
ARGS=(--from 2020-01-01 --to 2021-12-31 --start 55.944425,-3.188396 --data "$DATA")
say() { echo "test-shards: $*"; }
die() { echo "test-shards: FAIL: $*" >&2; exit 1; }
[ -d "$DATA/maps" ] || die "no real data in $DATA"
if [ -z "${AQMAPS:-}" ]; then
    (cd "$repo" && cargo build --release --quiet)
    AQMAPS="$repo/target/release/aqmaps"
fi
T="$(mktemp -d /tmp/aqmaps-shards.XXXXXX)"
trap 'rm -rf "$T"' EXIT
now() { date +%s.%N; }
since() { python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$1" "$(now)"; }

compare() { # unsharded.json merged.json
    python3 - "$1" "$2" <<'PY'
import json, sys
T = {"wall_seconds", "mean_plan_seconds", "median_plan_seconds", "max_plan_seconds", "mean_bound_seconds"}
def load(p):
    v = json.load(open(p))
    for k in T:
        v.pop(k, None)
    for r in v["per_flight"]:
        r.pop("plan_seconds", None)
        r.pop("bound_seconds", None)
    return v
a, b = load(sys.argv[1]), load(sys.argv[2])
if a != b:
    sys.exit("differs in " + ", ".join(k for k in a if a.get(k) != b.get(k)))
print(f"{a['flights']} flights, {a['legal']} legal, {a['complete']} complete, mean {a['mean_moves']:.4f} "
      f"moves, median {a['median_moves']}, p95 {a['p95_moves']}, max {a['max_moves']}, "
      f"mean bound {a['mean_lower_bound']:.4f}, {len(a['failures'])} failures")
PY
}

t=$(now)
"$AQMAPS" batch "${ARGS[@]}" --jobs "$JOBS" --out "$T/single" --json > "$T/single.json"
say "unsharded: $(since "$t") s"

t=$(now)
for k in 1 2 3 4; do
    t_k=$(now)
    "$AQMAPS" batch "${ARGS[@]}" --jobs "$JOBS" --out "$T/sharded" --shard "$k/4" > /dev/null 2> "$T/shard-$k.err"
    say "shard $k/4: $(since "$t_k") s, $(grep -o 'shard [0-9]*/4: [0-9]* flights' "$T/shard-$k.err")"
done
"$AQMAPS" merge "$T/sharded" -o "$T/merged.json" > /dev/null 2> "$T/merge.err"
say "4 shards + merge: $(since "$t") s; $(cat "$T/merge.err")"
say "merged = unsharded: $(compare "$T/single.json" "$T/merged.json" || die "merged summary differs")"
diff -r -q -x 'summary*.json' -x batch-inputs.json "$T/single" "$T/sharded" > /dev/null \
    || die "flight files differ"
say "all $(ls "$T/single" | wc -l) flight files byte-identical"

# Shard 1 killed at half, then resumed.
mkdir -p "$T/killed"
"$AQMAPS" batch "${ARGS[@]}" --jobs "$JOBS" --out "$T/killed" --shard 1/4 > /dev/null 2>&1 &
pid=$!
total=183
while kill -0 "$pid" 2>/dev/null; do
    done_now=$(ls "$T/killed" | grep -c '^readings-' || true)
    [ "$done_now" -ge $(( total / 2 )) ] && break
    sleep 0.05
done
kill -9 "$pid" 2>/dev/null || die "shard 1 finished before it could be killed"
wait "$pid" 2>/dev/null || true
finished=$(ls "$T/killed" | grep -c '^readings-' || true)
temps=$(ls -A "$T/killed" | grep -c '\.tmp$' || true)
say "killed shard 1/4 with $finished of $total flights written ($temps temporary files left)"
[ ! -e "$T/killed/summary-1-of-4.json" ] || die "a killed shard has a summary"
# A finished flight has both reports (the readings file is written second).
kept=$(cd "$T/killed" && for r in readings-*; do d="${r#readings-}"; echo "$r flightpath-${d%.geojson}.txt"; done)
(cd "$T/killed" && stat -c '%n %i %Y %y' $kept | sort) > "$T/before.txt"
t=$(now)
"$AQMAPS" batch "${ARGS[@]}" --jobs "$JOBS" --out "$T/killed" --shard 1/4 --resume > /dev/null 2> "$T/resume.err"
say "resumed run: $(since "$t") s; $(grep '^resumed' "$T/resume.err")"
(cd "$T/killed" && stat -c '%n %i %Y %y' $(cut -d' ' -f1 "$T/before.txt") | sort) > "$T/after.txt"
cmp -s "$T/before.txt" "$T/after.txt" || die "a finished flight was written again: $(diff "$T/before.txt" "$T/after.txt" | head -n 4)"
resumed=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['shard']['resumed'])" "$T/killed/summary-1-of-4.json")
say "no finished flight written again ($(wc -l < "$T/before.txt") files kept); the shard summary counts $resumed resumed"
[ "$resumed" = "$finished" ] || die "$finished flights were finished but $resumed resumed"
[ "$(ls -A "$T/killed" | grep -c '\.tmp$' || true)" = 0 ] || die "temporary files left after the resumed run"
cp "$T"/sharded/summary-[234]-of-4.json "$T/killed/"
"$AQMAPS" merge "$T/killed" -o "$T/merged-killed.json" > /dev/null 2> "$T/merge2.err"
say "merged after the kill = unsharded: $(compare "$T/single.json" "$T/merged-killed.json" || die "differs after the kill")"
for f in "$T"/killed/flightpath-* "$T"/killed/readings-*; do
    cmp -s "$f" "$T/single/$(basename "$f")" || die "$(basename "$f") differs after the kill"
done
say "PASS"
