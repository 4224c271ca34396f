"""The shortest flight of each route's read order with no buildings at all.

For each sortie of a plan directory (`aqmaps fleet`), or each route of a
routes file (`pyvrp_reference.py --routes`): the shortest path that starts
at the depot, enters every sensor's read disk in the route's order and ends
within the return range of the depot, with continuous headings and no move
grid, in moves (length / move length). No flight of that order can be
shorter, even with every zone removed; buildings only add. It tells how
much of a day's moves the read order itself needs, whatever the cost model.

    python3 tools/compare/no_buildings_floor.py WORLD.geojson PLAN_DIR
    python3 tools/compare/no_buildings_floor.py WORLD.geojson ROUTES.json

The path is found by projected gradient descent on the convex length
(numpy), and `floor` is a certified lower bound from its dual: for unit
vectors u_k along the path's segments, the length is at least
sum_k min over disk k of p_k . (u_(k-1) - u_k), which is
c_k . (u_(k-1) - u_k) - r_k |u_(k-1) - u_k|. Printed: each route's
path length and floor, then the totals. Not part of the product and not
run by CI.
"""

import json
import sys

try:
    import numpy as np
except ImportError:
    sys.exit("no_buildings_floor.py: needs numpy")


def shortest(depot, centres, radii, steps=20000):
    """Path points p_1..p_m (each within its disk; the last is the return
    disk) minimising |d - p_1| + sum |p_k - p_(k+1)|; returns (points,
    length, dual floor)."""
    c = np.array(centres, float)
    full = np.array(radii, float)
    # Reads are strictly within range: the path keeps a hair inside.
    r = full * (1 - 1e-12)
    d = np.array(depot, float)
    p = c.copy()
    step = 0.05 * float(np.mean(radii))
    for it in range(steps):
        pts = np.vstack([d, p])
        seg = pts[1:] - pts[:-1]
        n = np.sqrt((seg**2).sum(1) + 1e-24)
        u = seg / n[:, None]
        g = u.copy()
        g[:-1] -= u[1:]
        p = p - step * g
        v = p - c
        nv = np.sqrt((v**2).sum(1))
        out = nv > r
        p[out] = c[out] + v[out] * (r[out] / nv[out])[:, None]
        if it % 2000 == 1999:
            step *= 0.6
    pts = np.vstack([d, p])
    seg = pts[1:] - pts[:-1]
    n = np.sqrt((seg**2).sum(1))
    length = float(n.sum())
    # The dual floor: length >= sum_k u_k . (p_(k+1) - p_k) for unit u_k,
    # minimised over the disks point by point (p_0 = d is fixed).
    u = seg / np.maximum(n, 1e-300)[:, None]
    floor = float(u[0] @ -d)
    for k in range(len(c)):
        w = u[k] - (u[k + 1] if k + 1 < len(c) else 0.0)
        floor += float(c[k] @ w - full[k] * np.sqrt(w @ w))
    return length, floor


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    world = json.load(open(sys.argv[1]))
    rules = world.get("aqmaps", {})
    move = rules.get("move_length", 3e-4)
    read = rules.get("read_range", 2e-4)
    ret = rules.get("return_range", 3e-4)
    sensors, depots = [], []
    for f in world["features"]:
        kind = f.get("properties", {}).get("kind")
        if kind == "sensor":
            sensors.append((f["properties"]["location"], f["geometry"]["coordinates"]))
        elif kind == "depot":
            depots.append((f["properties"]["name"], f["geometry"]["coordinates"]))
    index = {name: k for k, (name, _) in enumerate(sensors)}
    depot_index = {name: k for k, (name, _) in enumerate(depots)}
    arg = sys.argv[2]
    if arg.endswith(".json"):
        routes = [(r["depot"], r["seq"], None) for r in json.load(open(arg))]
    else:
        plan = json.load(open(f"{arg}/plan.json"))
        routes = [
            (depot_index[s["depot"]], [index[x] for x in s["sensors"]], s["moves"])
            for s in plan["sorties"]
        ]
    total_len = total_floor = flown = 0.0
    for k, (d, seq, moves) in enumerate(routes, 1):
        depot = depots[d][1]
        centres = [sensors[i][1] for i in seq] + [depot]
        radii = [read] * len(seq) + [ret]
        length, floor = shortest(depot, centres, radii)
        total_len += length / move
        total_floor += floor / move
        got = "" if moves is None else f", flown {moves} ({moves / (length / move):.3f} x)"
        print(
            f"route {k} from {depots[d][0]}: {len(seq)} sensors, path {length / move:.1f}"
            f" moves, floor {floor / move:.1f}{got}"
        )
        flown += moves or 0
    line = f"total: path {total_len:.1f} moves, floor {total_floor:.1f}"
    if flown:
        line += f", flown {flown:.0f} ({flown / total_len:.3f} x)"
    print(line)


if __name__ == "__main__":
    main()
