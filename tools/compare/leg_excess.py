#!/usr/bin/env python3
"""How far a planned fleet day flies over the relaxed leg costs, leg by leg.

For every sortie of a plan directory, the moves flown between consecutive
reads (and out from the depot, and back) against the relaxed cost of the
same leg in a matrix from aqmaps' `dump_costs` example (hundredths of a
move); the excess summed by kind of leg. Shows whether a day's gap to a
relaxed reference is in the flights (large excess per leg) or in the
routes (small excess, large relaxed total along the flown orders).

    cd ../.. && cargo run --release --example dump_costs -- WORLD.geojson rel.json relaxed
    aqmaps fleet --world WORLD.geojson --out DAY
    python3 tools/compare/leg_excess.py WORLD.geojson rel.json DAY

Not part of the product and not run by CI. Standard library only.
"""

import collections
import json
import sys


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: leg_excess.py WORLD.geojson COSTS.json PLAN_DIR")
    world = json.load(open(sys.argv[1]))
    costs = json.load(open(sys.argv[2]))
    plan_dir = sys.argv[3]
    plan = json.load(open(plan_dir + "/plan.json"))
    names, depots = [], []
    for f in world["features"]:
        p = f["properties"]
        if p.get("kind") == "sensor":
            names.append(p.get("location") or p.get("name"))
        elif p.get("kind") == "depot":
            depots.append(p.get("name"))
    index = {n: i for i, n in enumerate(names)}
    excess, count = collections.Counter(), collections.Counter()
    flown_total, relaxed_total = 0, 0.0
    for s in plan["sorties"]:
        d = depots.index(s["depot"])
        rows = [l.split(",") for l in open(plan_dir + "/" + s["file"]).read().splitlines() if l]
        reads = [(int(r[0]), r[6]) for r in rows if r[6] != "null"]
        prev, prev_move, relaxed = None, 0, 0.0
        for move, name in reads:
            i = index[name]
            r = (costs["out"][d][i] if prev is None else costs["leg"][prev][i]) / 100
            kind = "out" if prev is None else ("1" if r <= 1 else ("2-3" if r <= 3 else "4+"))
            excess[kind] += move - prev_move - r
            count[kind] += 1
            relaxed += r
            prev, prev_move = i, move
        r = costs["ret"][d][prev] / 100
        excess["back"] += len(rows) - prev_move - r
        count["back"] += 1
        relaxed += r
        flown_total += len(rows)
        relaxed_total += relaxed
        print(f"{s['file']}: {len(rows)} moves, {len(reads)} reads, relaxed {relaxed:g}")
    print(f"total: {flown_total} moves, relaxed along the flown orders {relaxed_total:g}")
    print("| leg (relaxed moves) | legs | excess moves | per leg |")
    print("|---|---|---|---|")
    for kind in ["out", "1", "2-3", "4+", "back"]:
        if count[kind]:
            print(f"| {kind} | {count[kind]} | {excess[kind]:.1f} | {excess[kind] / count[kind]:.2f} |")


if __name__ == "__main__":
    main()
