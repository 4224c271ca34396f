#!/usr/bin/env python3
"""Independent check of a world built by `aqmaps world build` from OpenStreetMap data.

It shares no code with aqmaps: its own OSM PBF reader (standard library only: zlib and a
hand-written protobuf decoder), its own OSM XML reader (xml.etree), its own ring assembly, and
plain floating-point geometry in metres (the local equirectangular projection about the centre of
the world's area, with the README's metres-per-degree formulas).

usage: check_city_world.py --world W.geojson --buildings FILE [--buildings FILE...]
                           --margin M [--tolerance T] [--min-height H] [--sample S] [--json]

Checks, for every building footprint it reads (closed `building=*` / `building:part=*` ways
whose nodes are all in the file, and the closed outer rings of `type=multipolygon` relations
tagged `building=*`, inner rings as holes), whose margin reaches into the area:

  1. no edge of any zone comes nearer to the footprint than margin - tolerance, unless the edge
     lies on the area's boundary (exact segment distances, in metres);
  2. a vertex of every outer ring that is strictly inside the area lies in some zone (closed);
  3. every point of a sample of the footprint grown by margin - tolerance that is strictly inside
     the area (points every S metres along every edge, offset both ways, fans at the vertices,
     and a grid over the footprint) lies in some zone;

and that no zone leaves the area (every zone vertex in the closed area, no zone edge crossing
an area edge). Together 1 and 2 prove that each footprint grown by margin - tolerance, within
the area, lies inside the union of the zones (an open connected set that meets no zone
boundary and has a point inside a zone lies inside it); 3 is a second, sampled, look.
Exit 0 when all hold, 1 otherwise.
"""

import argparse
import json
import math
import struct
import sys
import zlib
import xml.etree.ElementTree as ET

# ---------------------------------------------------------------- protobuf


def varint(buf, i):
    shift = 0
    out = 0
    while True:
        b = buf[i]
        i += 1
        out |= (b & 0x7F) << shift
        if b < 0x80:
            return out, i
        shift += 7


def zigzag(n):
    return (n >> 1) ^ -(n & 1)


def int64(n):
    return n - (1 << 64) if n >= (1 << 63) else n


def fields(buf):
    """(field number, wire type, value) of a protobuf message; value is an int or bytes."""
    i = 0
    n = len(buf)
    while i < n:
        key, i = varint(buf, i)
        f, wt = key >> 3, key & 7
        if wt == 0:
            v, i = varint(buf, i)
        elif wt == 2:
            ln, i = varint(buf, i)
            v = buf[i:i + ln]
            i += ln
        elif wt == 1:
            v = buf[i:i + 8]
            i += 8
        elif wt == 5:
            v = buf[i:i + 4]
            i += 4
        else:
            raise ValueError(f"wire type {wt}")
        yield f, wt, v


def packed(buf, signed=False):
    out = []
    i = 0
    while i < len(buf):
        v, i = varint(buf, i)
        out.append(zigzag(v) if signed else v)
    return out


def delta(values):
    out = []
    acc = 0
    for v in values:
        acc += v
        out.append(acc)
    return out


def read_pbf(path):
    """nodes {id: (lon, lat)}, ways {id: (refs, tags)}, relations [(id, members, tags)]."""
    data = open(path, "rb").read()
    nodes, ways, rels = {}, {}, []
    i = 0
    while i < len(data):
        (hlen,) = struct.unpack(">I", data[i:i + 4])
        i += 4
        btype, dsize = None, 0
        for f, _, v in fields(data[i:i + hlen]):
            if f == 1:
                btype = v.decode()
            elif f == 3:
                dsize = v
        i += hlen
        blob = data[i:i + dsize]
        i += dsize
        raw = None
        for f, _, v in fields(blob):
            if f == 1:
                raw = v
            elif f == 3:
                raw = zlib.decompress(v)
        if btype != "OSMData":
            continue
        strings, groups = [], []
        gran, lat_off, lon_off = 100, 0, 0
        for f, _, v in fields(raw):
            if f == 1:
                strings = [s for ff, _, s in fields(v) if ff == 1]
            elif f == 2:
                groups.append(v)
            elif f == 17:
                gran = v
            elif f == 19:
                lat_off = int64(v)
            elif f == 20:
                lon_off = int64(v)
        st = [s.decode("utf-8") for s in strings]

        def deg(off, v):
            return (off + gran * v) * 1e-9

        for g in groups:
            for f, _, v in fields(g):
                if f == 1:  # Node
                    nid = lat = lon = 0
                    for ff, _, vv in fields(v):
                        if ff == 1:
                            nid = zigzag(vv)
                        elif ff == 8:
                            lat = zigzag(vv)
                        elif ff == 9:
                            lon = zigzag(vv)
                    nodes[nid] = (deg(lon_off, lon), deg(lat_off, lat))
                elif f == 2:  # DenseNodes
                    ids = lats = lons = []
                    for ff, _, vv in fields(v):
                        if ff == 1:
                            ids = delta(packed(vv, True))
                        elif ff == 8:
                            lats = delta(packed(vv, True))
                        elif ff == 9:
                            lons = delta(packed(vv, True))
                    for nid, la, lo in zip(ids, lats, lons):
                        nodes[nid] = (deg(lon_off, lo), deg(lat_off, la))
                elif f == 3:  # Way
                    wid, keys, vals, refs = 0, [], [], []
                    for ff, _, vv in fields(v):
                        if ff == 1:
                            wid = int64(vv)
                        elif ff == 2:
                            keys = packed(vv)
                        elif ff == 3:
                            vals = packed(vv)
                        elif ff == 8:
                            refs = delta(packed(vv, True))
                    ways[wid] = (refs, {st[k]: st[x] for k, x in zip(keys, vals)})
                elif f == 4:  # Relation
                    rid, keys, vals, roles, mids, types = 0, [], [], [], [], []
                    for ff, _, vv in fields(v):
                        if ff == 1:
                            rid = int64(vv)
                        elif ff == 2:
                            keys = packed(vv)
                        elif ff == 3:
                            vals = packed(vv)
                        elif ff == 8:
                            roles = packed(vv)
                        elif ff == 9:
                            mids = delta(packed(vv, True))
                        elif ff == 10:
                            types = packed(vv)
                    members = [(t, m, st[r]) for t, m, r in zip(types, mids, roles)]
                    rels.append((rid, members, {st[k]: st[x] for k, x in zip(keys, vals)}))
    return nodes, ways, rels


def read_xml(path):
    nodes, ways, rels = {}, {}, []
    for el in ET.parse(path).getroot():
        if el.tag == "node" and "lat" in el.attrib:
            nodes[int(el.get("id"))] = (float(el.get("lon")), float(el.get("lat")))
        elif el.tag == "way":
            refs = [int(nd.get("ref")) for nd in el if nd.tag == "nd"]
            tags = {t.get("k"): t.get("v") for t in el if t.tag == "tag"}
            ways[int(el.get("id"))] = (refs, tags)
        elif el.tag == "relation":
            types = {"node": 0, "way": 1, "relation": 2}
            members = [(types[m.get("type")], int(m.get("ref")), m.get("role", "")) for m in el if m.tag == "member"]
            tags = {t.get("k"): t.get("v") for t in el if t.tag == "tag"}
            rels.append((int(el.get("id")), members, tags))
    return nodes, ways, rels


def height_of(tags):
    """Metres or None (the tag forms mappers use)."""
    def num(text, unit_ok):
        best = None
        for part in text.split(";"):
            t = part.strip().replace(",", ".")
            f = 1.0
            for suf, fac in (("feet", 0.3048), ("ft", 0.3048), ("'", 0.3048), ("metres", 1), ("meters", 1), ("m", 1)):
                if unit_ok and t.endswith(suf):
                    t, f = t[: -len(suf)].strip(), fac
                    break
            try:
                v = float(t) * f
            except ValueError:
                return None
            if not math.isfinite(v) or v < 0:
                return None
            best = v if best is None else max(best, v)
        return best
    if "height" in tags:
        h = num(tags["height"], True)
        if h is not None:
            return h
    if "building:levels" in tags:
        lv = num(tags["building:levels"], False)
        if lv is not None:
            return 3 * lv
    return None


def footprints(nodes, ways, rels, min_height):
    """[(label, outers, inners)], rings as lists of (lon, lat) without the closing repeat."""
    def is_b(tags, key):
        return tags.get(key, "no") != "no"

    def ring(refs):
        if any(r not in nodes for r in refs):
            return None
        pts = [nodes[r] for r in refs]
        if pts[0] == pts[-1]:
            pts = pts[:-1]
        return pts if len(set(pts)) >= 3 else None

    out = []
    for wid, (refs, tags) in ways.items():
        if not (is_b(tags, "building") or is_b(tags, "building:part")):
            continue
        if len(refs) < 4 or refs[0] != refs[-1]:
            continue
        r = ring(refs)
        h = height_of(tags)
        if r and not (min_height is not None and h is not None and h < min_height):
            out.append((f"way/{wid}", [r], []))
    for rid, members, tags in rels:
        if tags.get("type") != "multipolygon" or not is_b(tags, "building"):
            continue
        h = height_of(tags)
        if min_height is not None and h is not None and h < min_height:
            continue

        def rings_of(role_inner):
            lines = [list(ways[m][0]) for t, m, role in members
                     if t == 1 and m in ways and (role == "inner") == role_inner and all(n in nodes for n in ways[m][0])]
            done = []
            while lines:
                cur = lines.pop(0)
                grew = True
                while cur[0] != cur[-1] and grew:
                    grew = False
                    for k, ln in enumerate(lines):
                        if ln[0] == cur[-1]:
                            cur += ln[1:]
                        elif ln[-1] == cur[-1]:
                            cur += ln[::-1][1:]
                        else:
                            continue
                        lines.pop(k)
                        grew = True
                        break
                if cur[0] == cur[-1] and len(cur) >= 4:
                    r = ring(cur)
                    if r:
                        done.append(r)
            return done

        outers = rings_of(False)
        if outers:
            out.append((f"relation/{rid}", outers, rings_of(True)))
    return out

# ---------------------------------------------------------------- geometry


def projection(area_ring):
    xs = [p[0] for p in area_ring]
    ys = [p[1] for p in area_ring]
    phi = math.radians((min(ys) + max(ys)) / 2)
    ky = 111132.954 - 559.822 * math.cos(2 * phi) + 1.175 * math.cos(4 * phi)
    kx = 111412.84 * math.cos(phi) - 93.5 * math.cos(3 * phi)
    x0, y0 = (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2
    return lambda p: ((p[0] - x0) * kx, (p[1] - y0) * ky)


def cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def seg_point(p, a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    l2 = dx * dx + dy * dy
    t = 0 if l2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2))
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)


def seg_seg(a, b, c, d):
    d1, d2, d3, d4 = cross(c, d, a), cross(c, d, b), cross(a, b, c), cross(a, b, d)
    if ((d1 > 0) != (d2 > 0)) and ((d3 > 0) != (d4 > 0)) and d1 and d2 and d3 and d4:
        return 0.0
    return min(seg_point(a, c, d), seg_point(b, c, d), seg_point(c, a, b), seg_point(d, a, b))


def inside(rings, p):
    """Even-odd point in polygon (floating point; for points clear of the boundary)."""
    c = False
    for r in rings:
        n = len(r)
        for i in range(n):
            a, b = r[i], r[(i + 1) % n]
            if (a[1] > p[1]) != (b[1] > p[1]):
                x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
                if p[0] < x:
                    c = not c
    return c


def on_boundary(rings, p, eps):
    return any(seg_point(p, r[i], r[(i + 1) % len(r)]) <= eps for r in rings for i in range(len(r)))


class Zones:
    """Zone polygons in metres, each with its edges in horizontal strips, and a grid of boxes."""

    STRIP = 5.0

    def __init__(self, polys, cell=50.0):
        self.polys = polys
        self.cell = cell
        self.grid = {}
        self.boxes = []
        self.strips = []
        for k, rings in enumerate(polys):
            xs = [p[0] for r in rings for p in r]
            ys = [p[1] for r in rings for p in r]
            box = (min(xs), min(ys), max(xs), max(ys))
            self.boxes.append(box)
            strips = {}
            for r in rings:
                n = len(r)
                for i in range(n):
                    a, b = r[i], r[(i + 1) % n]
                    for sy in range(int(math.floor(min(a[1], b[1]) / self.STRIP)), int(math.floor(max(a[1], b[1]) / self.STRIP)) + 1):
                        strips.setdefault(sy, []).append((a, b))
            self.strips.append(strips)
            for gx in range(int(math.floor(box[0] / cell)), int(math.floor(box[2] / cell)) + 1):
                for gy in range(int(math.floor(box[1] / cell)), int(math.floor(box[3] / cell)) + 1):
                    self.grid.setdefault((gx, gy), []).append(k)

    def near(self, box):
        seen = set()
        for gx in range(int(math.floor(box[0] / self.cell)), int(math.floor(box[2] / self.cell)) + 1):
            for gy in range(int(math.floor(box[1] / self.cell)), int(math.floor(box[3] / self.cell)) + 1):
                for k in self.grid.get((gx, gy), ()):
                    if k not in seen:
                        seen.add(k)
                        yield k

    def in_zone(self, k, p):
        edges = self.strips[k].get(int(math.floor(p[1] / self.STRIP)), ())
        c = False
        for a, b in edges:
            if seg_point(p, a, b) <= 1e-6:
                return True
            if (a[1] > p[1]) != (b[1] > p[1]):
                x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
                if p[0] < x:
                    c = not c
        return c

    def covers(self, p):
        for k in self.near((p[0], p[1], p[0], p[1])):
            b = self.boxes[k]
            if b[0] <= p[0] <= b[2] and b[1] <= p[1] <= b[3] and self.in_zone(k, p):
                return True
        return False


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--world", required=True)
    ap.add_argument("--buildings", action="append", required=True)
    ap.add_argument("--margin", type=float, required=True)
    ap.add_argument("--tolerance", type=float, default=0.01)
    ap.add_argument("--min-height", type=float)
    ap.add_argument("--sample", type=float, default=1.0)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()

    world = json.load(open(a.world))
    area = None
    zones_deg = []
    for f in world["features"]:
        kind = (f.get("properties") or {}).get("kind")
        g = f.get("geometry") or {}
        if kind == "area":
            area = [tuple(p) for p in g["coordinates"][0][:-1]]
        elif kind == "no-fly":
            polys = [g["coordinates"]] if g["type"] == "Polygon" else g["coordinates"]
            for poly in polys:
                zones_deg.append([[tuple(p) for p in r[:-1]] for r in poly])
    proj = projection(area)
    area_m = [proj(p) for p in area]
    zones_m = [[[proj(p) for p in r] for r in z] for z in zones_deg]
    zones = Zones(zones_m)
    problems = []

    # No zone leaves the area (exact on the file's doubles for vertices; edges vs area edges).
    from fractions import Fraction as Fr

    def fcross(o, a_, b_):
        return (Fr(a_[0]) - Fr(o[0])) * (Fr(b_[1]) - Fr(o[1])) - (Fr(a_[1]) - Fr(o[1])) * (Fr(b_[0]) - Fr(o[0]))

    def in_closed_exact(ring, p):
        n = len(ring)
        for i in range(n):
            a_, b_ = ring[i], ring[(i + 1) % n]
            if fcross(a_, b_, p) == 0 and min(a_[0], b_[0]) <= p[0] <= max(a_[0], b_[0]) and min(a_[1], b_[1]) <= p[1] <= max(a_[1], b_[1]):
                return True
        return inside([ring], p)

    for k, z in enumerate(zones_deg):
        for r in z:
            for p in r:
                if not in_closed_exact(area, p):
                    problems.append(f"zone {k}: vertex {p} is outside the area")
                    break
            n, m = len(r), len(area)
            for i in range(n):
                a_, b_ = r[i], r[(i + 1) % n]
                for j in range(m):
                    c_, d_ = area[j], area[(j + 1) % m]
                    s = [fcross(c_, d_, a_), fcross(c_, d_, b_), fcross(a_, b_, c_), fcross(a_, b_, d_)]
                    if s[0] * s[1] < 0 and s[2] * s[3] < 0:
                        problems.append(f"zone {k}: edge {a_}-{b_} crosses the area boundary")

    nodes, ways, rels = {}, {}, []
    for path in a.buildings:
        with open(path, "rb") as fh:
            head = fh.read(64).lstrip()
        n_, w_, r_ = read_xml(path) if head.startswith(b"<") else read_pbf(path)
        nodes.update(n_)
        ways.update(w_)
        rels.extend(r_)
    fps = footprints(nodes, ways, rels, a.min_height)

    need = a.margin - a.tolerance
    ax0, ay0 = min(p[0] for p in area_m), min(p[1] for p in area_m)
    ax1, ay1 = max(p[0] for p in area_m), max(p[1] for p in area_m)

    def in_area(p):
        return inside([area_m], p) and not on_boundary([area_m], p, 1e-6)

    def on_area_edge(a_, b_):
        return on_boundary([area_m], a_, 1e-4) and on_boundary([area_m], b_, 1e-4) and on_boundary(
            [area_m], ((a_[0] + b_[0]) / 2, (a_[1] + b_[1]) / 2), 1e-4)

    checked = 0
    samples = 0
    nearest = math.inf
    for label, outers, inners in fps:
        rings = [[proj(p) for p in r] for r in outers + inners]
        xs = [p[0] for r in rings for p in r]
        ys = [p[1] for r in rings for p in r]
        box = (min(xs) - a.margin, min(ys) - a.margin, max(xs) + a.margin, max(ys) + a.margin)
        if box[2] <= ax0 or box[0] >= ax1 or box[3] <= ay0 or box[1] >= ay1:
            continue
        checked += 1
        fedges = [(r[i], r[(i + 1) % len(r)]) for r in rings for i in range(len(r))]
        # 1. zone edges keep margin - tolerance from the footprint.
        for k in zones.near(box):
            for zr in zones_m[k]:
                n = len(zr)
                for i in range(n):
                    a_, b_ = zr[i], zr[(i + 1) % n]
                    if max(a_[0], b_[0]) < box[0] or min(a_[0], b_[0]) > box[2] or max(a_[1], b_[1]) < box[1] or min(a_[1], b_[1]) > box[3]:
                        continue
                    if on_area_edge(a_, b_):
                        continue
                    d = min(seg_seg(a_, b_, c_, d_) for c_, d_ in fedges)
                    mid = ((a_[0] + b_[0]) / 2, (a_[1] + b_[1]) / 2)
                    if inside(rings, mid):
                        d = 0.0
                    nearest = min(nearest, d)
                    if d < need:
                        problems.append(f"{label}: zone {k} edge {i} is {d:.3f} m from it (< {need} m)")
        # 2. a seed of every outer ring inside the area is in a zone.
        for r in outers:
            rm = [proj(p) for p in r]
            seed = next((p for p in rm if in_area(p)), None)
            if seed is not None and not zones.covers(seed):
                problems.append(f"{label}: vertex {seed} is in no zone")
        # 3. the sample.
        pts = []
        for c_, d_ in fedges:
            L = math.hypot(d_[0] - c_[0], d_[1] - c_[1])
            if L == 0:
                continue
            nx, ny = (d_[1] - c_[1]) / L, -(d_[0] - c_[0]) / L
            steps = max(1, int(L / a.sample))
            for s in range(steps + 1):
                t = s / steps
                q = (c_[0] + t * (d_[0] - c_[0]), c_[1] + t * (d_[1] - c_[1]))
                pts += [q, (q[0] + need * nx, q[1] + need * ny), (q[0] - need * nx, q[1] - need * ny)]
            for j in range(12):
                th = j * math.pi / 6
                pts.append((c_[0] + need * math.cos(th), c_[1] + need * math.sin(th)))
        gx = box[0]
        while gx <= box[2]:
            gy = box[1]
            while gy <= box[3]:
                if inside(rings, (gx, gy)):
                    pts.append((gx, gy))
                gy += 3 * a.sample
            gx += 3 * a.sample
        for q in pts:
            if in_area(q):
                samples += 1
                if not zones.covers(q):
                    problems.append(f"{label}: sample point {q} (metres) is in no zone")
                    break
    summary = {
        "footprints": len(fps),
        "checked": checked,
        "samples": samples,
        "zones": len(zones_deg),
        "nearest_zone_edge_m": round(nearest, 4) if nearest < math.inf else None,
        "problems": len(problems),
    }
    if a.json:
        summary["details"] = problems[:50]
        print(json.dumps(summary))
    else:
        for p in problems[:50]:
            print(p)
        print("SUMMARY " + " ".join(f"{k}={v}" for k, v in summary.items()))
    sys.exit(0 if not problems else 1)


if __name__ == "__main__":
    main()
