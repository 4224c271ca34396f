#!/usr/bin/env python3
"""Made-up sensors at real street nodes of an OpenStreetMap extract, deterministically.

usage: street_sensors.py EXTRACT.osm.pbf --count N [--prefix P] [--seed S]
                         [--clear M] [--spacing M] [--edge M] > sensors.csv

Takes the nodes of ways tagged `highway=*` in node-id order and keeps, greedily, those at least
--clear metres from every building footprint (closed `building=*` / `building:part=*` ways and
multipolygon outer rings), --spacing metres from every sensor kept so far and --edge metres
inside the extract's node extent, until --count are kept. Batteries and readings come from a
seeded generator (5 % batteries below 10 % with a reading of "null" or "NaN"). Prints
`location,lat,lon,battery,reading` with a comment line giving the credit: the positions are
OpenStreetMap data (© OpenStreetMap contributors, ODbL).
"""

import argparse
import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_city_world as C  # noqa: E402  (the same independent reader)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("extract")
    ap.add_argument("--count", type=int, required=True)
    ap.add_argument("--prefix", default="street")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--clear", type=float, default=10.0)
    ap.add_argument("--spacing", type=float, default=40.0)
    ap.add_argument("--edge", type=float, default=30.0)
    a = ap.parse_args()
    nodes, ways, rels = C.read_pbf(a.extract)
    xs = [p[0] for p in nodes.values()]
    ys = [p[1] for p in nodes.values()]
    ring = [(min(xs), min(ys)), (max(xs), min(ys)), (max(xs), max(ys)), (min(xs), max(ys))]
    proj = C.projection(ring)
    x0, y0 = proj(ring[0])
    x1, y1 = proj(ring[2])
    fps = C.footprints(nodes, ways, rels, None)
    cell = 50.0
    grid = {}
    for _, outers, inners in fps:
        for r in outers + inners:
            rm = [proj(p) for p in r]
            for i in range(len(rm)):
                a_, b_ = rm[i], rm[(i + 1) % len(rm)]
                for gx in range(int(math.floor(min(a_[0], b_[0]) / cell)) - 1, int(math.floor(max(a_[0], b_[0]) / cell)) + 2):
                    for gy in range(int(math.floor(min(a_[1], b_[1]) / cell)) - 1, int(math.floor(max(a_[1], b_[1]) / cell)) + 2):
                        grid.setdefault((gx, gy), []).append((a_, b_, rm))
    street = sorted({n for refs, tags in ways.values() if "highway" in tags for n in refs if n in nodes})
    kept = []
    for n in street:
        p = proj(nodes[n])
        if not (x0 + a.edge < p[0] < x1 - a.edge and y0 + a.edge < p[1] < y1 - a.edge):
            continue
        near = grid.get((int(math.floor(p[0] / cell)), int(math.floor(p[1] / cell))), ())
        if any(C.seg_point(p, a_, b_) < a.clear for a_, b_, _ in near):
            continue
        if any(C.inside([rm], p) for _, _, rm in near):
            continue
        if any(math.hypot(p[0] - q[0], p[1] - q[1]) < a.spacing for _, q in kept):
            continue
        kept.append((n, p))
        if len(kept) == a.count:
            break
    if len(kept) < a.count:
        sys.exit(f"only {len(kept)} street nodes qualify")
    rng = random.Random(a.seed)
    print(f"# {len(kept)} made-up sensors at street nodes of {os.path.basename(a.extract)}; "
          "positions © OpenStreetMap contributors (ODbL)")
    print(HEADER)
    for k, (n, _) in enumerate(kept):
        lon, lat = nodes[n]
        print(made_up_row(rng, f"{a.prefix}-{k + 1:03d}", lat, lon))


HEADER = "location,lat,lon,battery,reading"


def made_up_row(rng, location, lat, lon):
    """One CSV row with a battery and reading drawn from `rng`: 5 % of batteries below 10 %,
    with a reading of "null" or "NaN"; the others 10-100 % with a reading in [0, 255)."""
    if rng.random() < 0.05:
        battery = round(rng.uniform(0, 9.9), 6)
        reading = rng.choice(["null", "NaN"])
    else:
        battery = round(rng.uniform(10, 100), 6)
        reading = f"{rng.uniform(0, 255):.2f}"
    return f"{location},{lat:.7f},{lon:.7f},{battery},{reading}"


if __name__ == "__main__":
    main()
