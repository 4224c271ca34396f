"""Is a narrow passage flyable? A depth-first search over whole moves of
the rules' headings for a legal way from a start box through a passage to
a goal box.

aqmaps' planning rule (`plan::passage::narrow_passage`) refuses passages
narrower than the zig-zag between the two headings nearest their
direction needs, with a fifth to spare; a short passage can need less. This
search tells, for one passage, whether some sequence of legal moves flies
it: start points on a grid over the start box (step `--step`, in moves),
every heading of the rules (10°), moves that touch no zone nor the area's
boundary and stay in the search box, a goal box to end in. A way it prints can be checked by the
referee (write it as a sortie out and back, the return by the reversed
headings). Standard library only; not part of the product, not run by CI.

    python3 tools/compare/thread_passage.py WORLD --start X0,Y0,X1,Y1 --goal X0,Y0,X1,Y1 \\
        [--box X0,Y0,X1,Y1] [--headings 170-360,0-10] [--depth 12] [--step 0.01] [--ways 3]

helsinki-120: the double slit south of the railway square (zones z41/z71,
then z40/z69, 3.1-4.2e-5 wide, about 3 moves each, tilted 6-7° off north
either way), which the planning rule refuses:

    python3 tools/compare/thread_passage.py ../shared/worlds/helsinki-120.geojson \\
        --start 24.9450,60.16985,24.9456,60.17006 --goal 24.9452,60.1665,24.9462,60.1677 \\
        --box 24.9446,60.1672,24.9466,60.1705 --headings 170-360,0-10

finds from (24.945, 60.16985) the headings 0, 300, 280, 280, 270, 280, 280,
270, 270 (seconds; with every heading allowed, 5 minutes for 10 start
points), which `validate_fleet.py` passes as a sortie out and back. Not
finding a way proves nothing: the search merges positions a thousandth of
a move apart (the first visit wins) and stops at the depth.
"""

import argparse
import json
import math
import sys


def orient(a, b, c):
    v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (v > 0) - (v < 0)


def on_segment(a, b, c):
    return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])


def meet(p1, p2, q1, q2):
    """Do the closed segments share a point (touching counts)?"""
    if (max(p1[0], p2[0]) < min(q1[0], q2[0]) or max(q1[0], q2[0]) < min(p1[0], p2[0])
            or max(p1[1], p2[1]) < min(q1[1], q2[1]) or max(q1[1], q2[1]) < min(p1[1], p2[1])):
        return False
    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return True
    return ((d1 == 0 and on_segment(q1, q2, p1)) or (d2 == 0 and on_segment(q1, q2, p2))
            or (d3 == 0 and on_segment(p1, p2, q1)) or (d4 == 0 and on_segment(p1, p2, q2)))


def inside(p, ring):
    c = False
    for a, b in zip(ring, ring[1:]):
        if (a[1] > p[1]) != (b[1] > p[1]):
            if a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) > p[0]:
                c = not c
    return c


def box(text):
    v = [float(x) for x in text.split(",")]
    if len(v) != 4:
        raise argparse.ArgumentTypeError("a box is X0,Y0,X1,Y1")
    return min(v[0], v[2]), min(v[1], v[3]), max(v[0], v[2]), max(v[1], v[3])


def headings(text):
    """'170-360,0-10': the headings (multiples of 10) in those ranges."""
    out = set()
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        lo, hi = int(lo), int(hi or lo)
        out.update(h for h in range(0, 360, 10) if lo <= h <= hi or (hi == 360 and h == 0))
    return sorted(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("world")
    ap.add_argument("--start", type=box, required=True)
    ap.add_argument("--goal", type=box, required=True)
    ap.add_argument("--box", type=box, help="where the moves may go (default: both boxes, grown 3 moves)")
    ap.add_argument("--headings", type=headings, default=list(range(0, 360, 10)),
                    help="only these headings, e.g. 170-360,0-10 (default: all)")
    ap.add_argument("--depth", type=int, default=12)
    ap.add_argument("--step", type=float, default=0.01, help="start grid step, in moves")
    ap.add_argument("--ways", type=int, default=3, help="stop after this many ways")
    a = ap.parse_args()
    world = json.load(open(a.world))
    L = world.get("aqmaps", {}).get("move_length", 3e-4)
    s, g = a.start, a.goal
    b = a.box or (min(s[0], g[0]) - 3 * L, min(s[1], g[1]) - 3 * L,
                  max(s[2], g[2]) + 3 * L, max(s[3], g[3]) + 3 * L)
    rings = []
    area = None
    for f in world["features"]:
        if f.get("properties", {}).get("kind") == "area":
            area = f["geometry"]["coordinates"][0]
        if f.get("properties", {}).get("kind") != "no-fly":
            continue
        geom = f["geometry"]
        for poly in [geom["coordinates"]] if geom["type"] == "Polygon" else geom["coordinates"]:
            for ring in poly:
                if any(b[0] - L <= p[0] <= b[2] + L and b[1] - L <= p[1] <= b[3] + L for p in ring):
                    rings.append(ring)
    edges = [(r[i], r[i + 1]) for r in rings for i in range(len(r) - 1)]
    if area is None:
        sys.exit("thread_passage.py: the world has no area")
    # Touching the area's boundary is leaving it.
    edges += [(area[i], area[i + 1]) for i in range(len(area) - 1)]
    steps = [(h, L * math.cos(math.radians(h)), L * math.sin(math.radians(h))) for h in a.headings]

    def free(p):
        return inside(p, area) and not any(inside(p, r) for r in rings)

    def legal(p, q):
        return free(q) and not any(meet(p, q, e0, e1) for e0, e1 in edges)

    def search(p, depth, way, seen):
        if g[0] < p[0] < g[2] and g[1] < p[1] < g[3]:
            return way
        if depth == 0:
            return None
        for h, dx, dy in steps:
            q = (p[0] + dx, p[1] + dy)
            if not (b[0] < q[0] < b[2] and b[1] < q[1] < b[3]):
                continue
            key = (round(q[0] / (L * 1e-3)), round(q[1] / (L * 1e-3)))
            if key in seen or not legal(p, q):
                continue
            seen.add(key)
            found = search(q, depth - 1, way + [h], seen)
            if found:
                return found
        return None

    grid = a.step * L
    nx = int((s[2] - s[0]) / grid) + 1
    ny = int((s[3] - s[1]) / grid) + 1
    tried = ways = 0
    for j in range(ny):
        for i in range(nx):
            p = (s[0] + i * grid, s[1] + j * grid)
            if not free(p):
                continue
            tried += 1
            way = search(p, a.depth, [], set())
            if way:
                ways += 1
                print(f"from {p[0]!r},{p[1]!r}: headings {', '.join(map(str, way))}")
                if ways >= a.ways:
                    print(f"{ways} ways from {tried} start points")
                    return
    print(f"{ways} ways from {tried} start points (depth {a.depth})")
    sys.exit(0 if ways else 1)


if __name__ == "__main__":
    main()
