#!/usr/bin/env python3
"""PyVRP as a routing reference on aqmaps' own move costs.

Reads a cost matrix written by aqmaps' `dump_costs` example (hundredths of
a move: `leg[i][j]`, `out[depot][i]`, `ret[depot][i]`; null or absent where
the model has no way) and routes every sensor some depot serves with PyVRP:
one vehicle type per depot, each route's cost capped at the move limit.
Prints the total, the number of routes and each route's cost and length.

    cd ../.. && cargo run --release --example dump_costs -- WORLD.geojson est.json [relaxed]
    pip install pyvrp        # 0.14 or later (the Location API)
    python3 tools/compare/pyvrp_reference.py est.json [--seconds 60] [--cap 150] [--seed 1] [--routes R.json]

Not part of the product and not run by CI. With the calibrated estimates
it tells whether our router is behind on the very costs it routes on; with
`relaxed` it gives the optimistic reference the fleet issue measures
quality against (see the README's fleet figures).
"""

import argparse
import json
import math
import sys

try:
    import pyvrp
    from pyvrp.stop import MaxRuntime
except ImportError:
    sys.exit("pyvrp_reference.py: needs PyVRP (pip install pyvrp)")

NONE = 10**9  # no way: an edge no route may take


def whole(x):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return NONE
    return int(x)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("matrix")
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--cap", type=float, default=150.0, help="moves per route")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument(
        "--routes",
        help="also write the routes as JSON: [{depot, seq}], sensor and depot"
        " indices in the world file's order (for no_buildings_floor.py)",
    )
    a = ap.parse_args()
    d = json.load(open(a.matrix))
    n, nd = d["n"], d["depots"]
    out = [[whole(x) for x in row] for row in d["out"]]
    ret = [[whole(x) for x in row] for row in d["ret"]]
    leg = [[whole(x) for x in row] for row in d["leg"]]
    served = [i for i in range(n) if any(out[k][i] < NONE and ret[k][i] < NONE for k in range(nd))]

    m = pyvrp.Model()
    depot_loc = [m.add_location(x=0, y=0) for _ in range(nd)]
    depots = [m.add_depot(loc) for loc in depot_loc]
    sensor_loc = {i: m.add_location(x=0, y=0) for i in served}
    for i in served:
        m.add_client(sensor_loc[i])
    for k in range(nd):
        m.add_vehicle_type(
            num_available=len(served),
            start_depot=depots[k],
            end_depot=depots[k],
            max_distance=int(round(a.cap * 100)),
        )
    for k in range(nd):
        for k2 in range(nd):
            m.add_edge(depot_loc[k], depot_loc[k2], 0 if k == k2 else NONE)
        for i in served:
            m.add_edge(depot_loc[k], sensor_loc[i], out[k][i])
            m.add_edge(sensor_loc[i], depot_loc[k], ret[k][i])
    for i in served:
        for j in served:
            m.add_edge(sensor_loc[i], sensor_loc[j], 0 if i == j else leg[i][j])

    res = m.solve(stop=MaxRuntime(a.seconds), seed=a.seed, display=False)
    routes = res.best.routes()
    print(
        f"{a.matrix}: {len(served)} of {n} sensors served, cost {res.cost() / 100:.2f} moves"
        f" in {len(routes)} routes (cap {a.cap:g}), feasible {res.is_feasible()},"
        f" {a.seconds:g} s, seed {a.seed}"
    )
    for r in routes:
        print(f"  {r.distance() / 100:.2f} moves, {len(r)} sensors")
    if a.routes:
        out = [
            {"depot": r.start_depot(), "seq": [served[v.idx] for v in r if v.is_client()]}
            for r in routes
        ]
        with open(a.routes, "w") as f:
            json.dump(out, f)


if __name__ == "__main__":
    main()
