#!/usr/bin/env python3
"""Made-up sensors at seeded random positions inside an OpenStreetMap extract's extent.

usage: random_sensors.py EXTRACT.osm.pbf --count N [--prefix P] [--seed S] [--edge M] > sensors.csv

Positions are uniform over the extract's node extent shrunk by --edge metres, so many fall
inside buildings: build the world with `aqmaps world build --snap METRES` to move them out.
This is the hard case for the fleet planner (sensors in yards, in narrow gaps, against walls),
unlike street_sensors.py, which keeps street nodes clear of every footprint. Batteries and
readings come from street_sensors.made_up_row (5 % low batteries with "null" or "NaN").
"""

import argparse
import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_city_world as C  # noqa: E402  (the same independent reader)
from street_sensors import HEADER, made_up_row  # noqa: E402  (the same made-up batteries)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("extract")
    ap.add_argument("--count", type=int, required=True)
    ap.add_argument("--prefix", default="random")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--edge", type=float, default=30.0)
    a = ap.parse_args()
    nodes, _, _ = C.read_pbf(a.extract)
    xs = [p[0] for p in nodes.values()]
    ys = [p[1] for p in nodes.values()]
    lat0 = math.radians((min(ys) + max(ys)) / 2)
    dlat = a.edge / 111_320.0
    dlon = dlat / math.cos(lat0)
    rng = random.Random(a.seed)
    print(f"# {a.count} made-up sensors at seeded random positions (seed {a.seed}) inside "
          f"{os.path.basename(a.extract)}'s extent")
    print(HEADER)
    for k in range(a.count):
        lon = rng.uniform(min(xs) + dlon, max(xs) - dlon)
        lat = rng.uniform(min(ys) + dlat, max(ys) - dlat)
        print(made_up_row(rng, f"{a.prefix}-{k + 1:03d}", lat, lon))


if __name__ == "__main__":
    main()
