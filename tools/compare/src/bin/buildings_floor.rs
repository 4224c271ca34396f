//! The shortest path of each route's read order *with* the buildings, in
//! continuous headings and with no move grid: what a perfect drone would
//! need for that order, against what the plan flew. It completes
//! `no_buildings_floor.py` (the same path with every zone removed), so a
//! day's moves split into what the order needs, what the buildings add and
//! what the move rules (10° headings, whole moves, reads at move ends) and
//! the flights add.
//!
//! The path runs from the depot through one point of every read disk in
//! order and ends within the return range. Each disk is sampled (its
//! centre and 3 rings of 48 points, the outer one a hair inside the
//! range; points in a zone or outside the area dropped), and the legs
//! between samples are shortest paths round the zones through their
//! convex corners (a visibility graph, Floyd–Warshall between corners).
//! Sampling makes it an estimate a little above the continuous optimum
//! (by at most the outer ring's sagitta and its hair, 0.3 % of the range,
//! per read);
//! paths may graze corners and pass gaps of any width, so no legal flight
//! of the order is shorter by more than that.
//!
//!     cargo run --release --bin buildings_floor -- [--gap W] WORLD.geojson PLAN_DIR [K]
//!     cargo run --release --bin buildings_floor -- [--gap W] WORLD.geojson ROUTES.json [K]
//!     cargo run --release --bin buildings_floor -- [--gap W] WORLD.geojson --matrix OUT.json
//!
//! K prints route K leg by leg (with a plan directory, against the moves
//! its sortie file flew between reads). `--gap W` closes every gap between
//! two zones narrower than W moves (a segment from a corner of one zone to
//! the nearest point of another's edge, which no path may cross): then an
//! estimate, not a floor, as a move can pass a pinch of any width.
//!
//! `--matrix` writes the relaxed leg costs of the fleet issue's reference
//! on these shortest paths, for `pyvrp_reference.py`: a leg between two
//! sensors `(D − 2r)/L` (D the shortest way between them round the zones,
//! through gaps of any width), from a depot `(D − r)/L`, home
//! `(D − r − R)/L` (R the return range), none below 0, in hundredths of a
//! move. helsinki-120: PyVRP (60 s) routes it in 393.1 relaxed moves and
//! 3 routes (the reference, made on some other shortest ways, is
//! 442 in 4), and `ROUTES.json` then says that their paths need 485.5
//! moves, each over 150.

use aqmaps::geometry::{orient, segments_cross_properly, Orientation, Point};
use aqmaps::world::World;

/// The zones' edges and convex corners, and the corners' all-pairs
/// shortest paths round the zones.
struct Obstacles {
    edges: Vec<(Point, Point)>,
    /// Per zone: its bounding box and its edges' range in `edges`. A flat
    /// scan of them is quicker here than the world's zone index
    /// (`World::zones_near` allocates a list per segment): nine runs on
    /// helsinki-120, Helsinki 300 and a campus day took 207 s through it.
    zones: Vec<([f64; 4], usize, usize)>,
    corners: Vec<Point>,
    dist: Vec<f64>,
    /// `--gap W`: segments across every gap between two zones narrower
    /// than W (from a corner of one to the nearest point of an edge of the
    /// other), which a path may not cross: the gap is closed.
    rungs: Vec<(Point, Point)>,
}

/// The point of segment `p → q` nearest `v`.
fn nearest_on(v: Point, p: Point, q: Point) -> Point {
    let (dx, dy) = (q.x - p.x, q.y - p.y);
    let l2 = dx * dx + dy * dy;
    let t =
        if l2 == 0.0 { 0.0 } else { (((v.x - p.x) * dx + (v.y - p.y) * dy) / l2).clamp(0.0, 1.0) };
    Point { x: p.x + t * dx, y: p.y + t * dy }
}

impl Obstacles {
    fn new(world: &World, gap: f64) -> Obstacles {
        let mut edges = Vec::new();
        let mut zones = Vec::new();
        let mut corners = Vec::new();
        for zone in world.zones() {
            let poly = &zone.polygon;
            let first = edges.len();
            edges.extend(poly.edges());
            let (lo, hi) = (poly.bbox_min(), poly.bbox_max());
            zones.push(([lo.x, lo.y, hi.x, hi.y], first, edges.len()));
            for ring in poly.rings() {
                let n = ring.len();
                // A ring may repeat its first point at the end.
                let n = if n > 1 && ring[0] == ring[n - 1] { n - 1 } else { n };
                let outer = aqmaps::geometry::ring_area2(&ring[..n]);
                for i in 0..n {
                    let (a, b, c) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
                    // A corner a shortest path can bend round: convex on the
                    // zone's side (turning the ring's own way).
                    let turn = orient(a, b, c);
                    let convex = match turn {
                        Orientation::CounterClockwise => outer > 0.0,
                        Orientation::Clockwise => outer < 0.0,
                        Orientation::Collinear => false,
                    };
                    if convex == (std::ptr::eq(ring, &poly.rings()[0])) {
                        corners.push(b);
                    }
                }
            }
        }
        // Corners inside another zone or outside the area bend no path.
        corners.retain(|&p| {
            world.area().contains_strictly(p)
                && world.zones().iter().all(|z| !z.polygon.contains_strictly(p))
        });
        let mut rungs = Vec::new();
        if gap > 0.0 {
            for (za, &(ba, la, ha)) in zones.iter().enumerate() {
                for (zb, &(bb, lb, hb)) in zones.iter().enumerate() {
                    let apart = bb[0] > ba[2] + gap
                        || ba[0] > bb[2] + gap
                        || bb[1] > ba[3] + gap
                        || ba[1] > bb[3] + gap;
                    if za == zb || apart {
                        continue;
                    }
                    for &(v, _) in &edges[la..ha] {
                        for &(p, q) in &edges[lb..hb] {
                            let near = nearest_on(v, p, q);
                            let d = v.dist(near);
                            if d > 0.0 && d < gap {
                                rungs.push((v, near));
                            }
                        }
                    }
                }
            }
        }
        let mut obstacles = Obstacles { edges, zones, corners, dist: Vec::new(), rungs };
        let n = obstacles.corners.len();
        let mut dist = vec![f64::INFINITY; n * n];
        for i in 0..n {
            dist[i * n + i] = 0.0;
            for j in i + 1..n {
                let (a, b) = (obstacles.corners[i], obstacles.corners[j]);
                if obstacles.clear(world, a, b) {
                    dist[i * n + j] = a.dist(b);
                    dist[j * n + i] = a.dist(b);
                }
            }
        }
        for k in 0..n {
            for i in 0..n {
                let ik = dist[i * n + k];
                if ik.is_infinite() {
                    continue;
                }
                for j in 0..n {
                    let via = ik + dist[k * n + j];
                    if via < dist[i * n + j] {
                        dist[i * n + j] = via;
                    }
                }
            }
        }
        obstacles.dist = dist;
        obstacles
    }

    /// Whether the segment stays out of every zone's interior (grazing
    /// allowed) and inside the area.
    fn clear(&self, world: &World, a: Point, b: Point) -> bool {
        if !world.area().contains_segment(a, b) {
            return false;
        }
        let (x0, x1) = (a.x.min(b.x), a.x.max(b.x));
        let (y0, y1) = (a.y.min(b.y), a.y.max(b.y));
        let mid = Point { x: (a.x + b.x) / 2.0, y: (a.y + b.y) / 2.0 };
        for (z, &(bb, lo, hi)) in self.zones.iter().enumerate() {
            if bb[2] < x0 || bb[0] > x1 || bb[3] < y0 || bb[1] > y1 {
                continue;
            }
            if self.edges[lo..hi].iter().any(|&(p, q)| segments_cross_properly(a, b, p, q)) {
                return false;
            }
            // A diagonal from corner to corner crosses no edge properly.
            if world.zones()[z].polygon.contains_strictly(mid) {
                return false;
            }
        }
        !self.rungs.iter().any(|&(p, q)| {
            p.x.max(q.x) >= x0
                && p.x.min(q.x) <= x1
                && p.y.max(q.y) >= y0
                && p.y.min(q.y) <= y1
                && segments_cross_properly(a, b, p, q)
        })
    }
}

/// Samples of a read disk that a drone may stand on.
fn samples(world: &World, c: Point, r: f64) -> Vec<Point> {
    let mut out = vec![c];
    for ring in [0.999, 0.7, 0.4] {
        for k in 0..48 {
            let t = k as f64 * std::f64::consts::TAU / 48.0;
            out.push(Point { x: c.x + r * ring * t.cos(), y: c.y + r * ring * t.sin() });
        }
    }
    out.retain(|&p| world.position_is_free(p));
    out
}

/// The shortest path from the depot through the disks in order: its
/// length at the end of each leg.
fn shortest(world: &World, obs: &Obstacles, depot: Point, disks: &[(Point, f64)]) -> Vec<f64> {
    let n = obs.corners.len();
    let mut layer = vec![depot];
    let mut cost = vec![0.0];
    // Per layer: each point's cost and its predecessor in the layer before.
    let mut costs: Vec<Vec<f64>> = Vec::new();
    let mut preds: Vec<Vec<usize>> = Vec::new();
    for &(c, r) in disks {
        let next = samples(world, c, r);
        // h(a): the cheapest way to corner a straight from this layer.
        let mut h = vec![(f64::INFINITY, 0); n];
        for (i, (p, &f)) in layer.iter().zip(&cost).enumerate() {
            for (a, &ca) in obs.corners.iter().enumerate() {
                let d = f + p.dist(ca);
                if d < h[a].0 && obs.clear(world, *p, ca) {
                    h[a] = (d, i);
                }
            }
        }
        // g(b): through the corner graph to corner b.
        let mut g = h.clone();
        for (&(ha, from), row) in h.iter().zip(obs.dist.chunks(n)) {
            if ha.is_infinite() {
                continue;
            }
            for (gb, &ab) in g.iter_mut().zip(row) {
                if ha + ab < gb.0 {
                    *gb = (ha + ab, from);
                }
            }
        }
        let mut next_cost = vec![f64::INFINITY; next.len()];
        let mut pred = vec![0; next.len()];
        for ((q, best), from) in next.iter().zip(next_cost.iter_mut()).zip(pred.iter_mut()) {
            for (i, (p, &f)) in layer.iter().zip(&cost).enumerate() {
                let d = f + p.dist(*q);
                if d < *best && obs.clear(world, *p, *q) {
                    (*best, *from) = (d, i);
                }
            }
            for (b, &cb) in obs.corners.iter().enumerate() {
                let d = g[b].0 + cb.dist(*q);
                if d < *best && obs.clear(world, cb, *q) {
                    (*best, *from) = (d, g[b].1);
                }
            }
        }
        layer = next;
        cost = next_cost.clone();
        costs.push(next_cost);
        preds.push(pred);
    }
    // Back from the cheapest end, the cost at each layer's chosen point.
    let mut at = (0..cost.len()).fold(0, |b, i| if cost[i] < cost[b] { i } else { b });
    let mut out = vec![0.0; costs.len()];
    for k in (0..costs.len()).rev() {
        out[k] = costs[k][at];
        at = preds[k][at];
    }
    out
}

/// The moves of a sortie file between reads: one figure per read, then
/// the way home.
fn flown_legs(path: &str) -> Vec<usize> {
    let text = std::fs::read_to_string(path).expect("a sortie file");
    let mut legs = Vec::new();
    let mut since = 0;
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        since += 1;
        if !line.trim_end().ends_with(",null") {
            legs.push(since);
            since = 0;
        }
    }
    legs.push(since);
    legs
}

/// The shortest way between every two of `points` round the zones.
fn all_pairs(world: &World, obs: &Obstacles, points: &[Point]) -> Vec<Vec<f64>> {
    let n = obs.corners.len();
    // Per point: the shortest way to every corner.
    let to_corners: Vec<Vec<f64>> = points
        .iter()
        .map(|&p| {
            let mut d = vec![f64::INFINITY; n];
            for (a, &ca) in obs.corners.iter().enumerate() {
                if obs.clear(world, p, ca) {
                    let pa = p.dist(ca);
                    for (db, &ab) in d.iter_mut().zip(&obs.dist[a * n..(a + 1) * n]) {
                        if pa + ab < *db {
                            *db = pa + ab;
                        }
                    }
                }
            }
            d
        })
        .collect();
    let seen: Vec<Vec<usize>> = points
        .iter()
        .map(|&q| (0..n).filter(|&b| obs.clear(world, obs.corners[b], q)).collect())
        .collect();
    points
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            points
                .iter()
                .enumerate()
                .map(|(j, &q)| {
                    if i == j {
                        0.0
                    } else if obs.clear(world, p, q) {
                        p.dist(q)
                    } else {
                        seen[j]
                            .iter()
                            .map(|&b| to_corners[i][b] + obs.corners[b].dist(q))
                            .fold(f64::INFINITY, f64::min)
                    }
                })
                .collect()
        })
        .collect()
}

/// The relaxed reference costs, as `dump_costs` writes them.
fn write_matrix(world: &World, obs: &Obstacles, out: &str) {
    let rules = world.rules();
    let (r, ret, mv) = (rules.read_range(), rules.return_range(), rules.move_length());
    let ns = world.sensors().len();
    // A sensor inside a zone is stood for by its free read spot nearest
    // the centre, e from it; its legs are then relaxed by r + e, as its
    // read disk lies within r + e of that spot.
    let mut slack = vec![0.0; ns];
    let mut points: Vec<Point> = world
        .sensors()
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let c = s.position;
            let spot = samples(world, c, r)
                .into_iter()
                .min_by(|a, b| a.dist(c).total_cmp(&b.dist(c)))
                .unwrap_or(c);
            slack[i] = spot.dist(c);
            spot
        })
        .collect();
    points.extend(world.depots().iter().map(|d| d.position));
    let d = all_pairs(world, obs, &points);
    let cost = |x: f64| -> serde_json::Value {
        if x.is_finite() {
            serde_json::json!((x.max(0.0) / mv * 100.0).round())
        } else {
            serde_json::Value::Null
        }
    };
    let leg: Vec<Vec<serde_json::Value>> = (0..ns)
        .map(|i| {
            (0..ns)
                .map(|j| cost(if i == j { 0.0 } else { d[i][j] - 2.0 * r - slack[i] - slack[j] }))
                .collect()
        })
        .collect();
    let out_: Vec<Vec<serde_json::Value>> = (0..world.depots().len())
        .map(|k| (0..ns).map(|i| cost(d[ns + k][i] - r - slack[i])).collect())
        .collect();
    let ret_: Vec<Vec<serde_json::Value>> = (0..world.depots().len())
        .map(|k| (0..ns).map(|i| cost(d[i][ns + k] - r - slack[i] - ret)).collect())
        .collect();
    let json = serde_json::json!({"n": ns, "depots": world.depots().len(), "leg": leg, "out": out_, "ret": ret_});
    std::fs::write(out, json.to_string()).expect("write the matrix");
}

/// A route to measure: its depot's index, its sensors' indices in read
/// order, and, from a plan directory, the moves flown and the sortie file.
type Measured = (usize, Vec<usize>, Option<(u64, String)>);

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    // `--gap W`: gaps between zones narrower than W moves closed.
    let mut gap_moves = 0.0;
    if let Some(k) = args.iter().position(|a| a == "--gap") {
        gap_moves = args.get(k + 1).and_then(|w| w.parse().ok()).expect("--gap W (moves)");
        args.drain(k..k + 2);
    }
    let (Some(world_path), Some(arg)) = (args.first(), args.get(1)) else {
        eprintln!(
            "usage: buildings_floor [--gap W] WORLD.geojson (PLAN_DIR | ROUTES.json) [K]\n       \
             buildings_floor [--gap W] WORLD.geojson --matrix OUT.json"
        );
        std::process::exit(2);
    };
    let world = aqmaps::source::load_world_file(std::path::Path::new(world_path)).expect("a world");
    if arg == "--matrix" {
        let obs = Obstacles::new(&world, gap_moves * world.rules().move_length());
        write_matrix(&world, &obs, args.get(2).expect("--matrix OUT.json"));
        return;
    }
    let rules = world.rules();
    let (read, ret, mv) = (rules.read_range(), rules.return_range(), rules.move_length());
    let routes: Vec<Measured> = if arg.ends_with(".json") {
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(arg).expect("a routes file"))
                .expect("routes JSON");
        json.as_array()
            .expect("a list of routes")
            .iter()
            .map(|r| {
                let seq = r["seq"].as_array().expect("seq");
                let seq = seq.iter().map(|x| x.as_u64().expect("index") as usize).collect();
                (r["depot"].as_u64().expect("depot") as usize, seq, None)
            })
            .collect()
    } else {
        let text = std::fs::read_to_string(format!("{arg}/plan.json")).expect("plan.json");
        let plan: serde_json::Value = serde_json::from_str(&text).expect("plan JSON");
        let find_sensor = |name: &str| world.sensor_index(name).expect("a sensor");
        let find_depot =
            |name: &str| world.depots().iter().position(|d| d.name == name).expect("a depot");
        plan["sorties"]
            .as_array()
            .expect("sorties")
            .iter()
            .map(|s| {
                let seq = s["sensors"].as_array().expect("sensors");
                let seq = seq.iter().map(|x| find_sensor(x.as_str().expect("name"))).collect();
                let flown = s["moves"].as_u64().zip(s["file"].as_str().map(String::from));
                (find_depot(s["depot"].as_str().expect("depot")), seq, flown)
            })
            .collect()
    };
    let legs_of: Option<usize> = args.get(2).and_then(|s| s.parse().ok());
    let t = std::time::Instant::now();
    let obs = Obstacles::new(&world, gap_moves * mv);
    eprintln!(
        "{} rungs, {} corners, {} edges, {:.1} s",
        obs.rungs.len(),
        obs.corners.len(),
        obs.edges.len(),
        t.elapsed().as_secs_f64()
    );
    let (mut total, mut flown_total) = (0.0, 0u64);
    for (k, (d, seq, flown)) in routes.iter().enumerate() {
        let depot = world.depots()[*d].position;
        let mut disks: Vec<(Point, f64)> =
            seq.iter().map(|&i| (world.sensors()[i].position, read)).collect();
        disks.push((depot, ret));
        let ends = shortest(&world, &obs, depot, &disks);
        let moves = ends.last().copied().unwrap_or(0.0) / mv;
        if legs_of == Some(k + 1) {
            let flown = flown.as_ref().map(|(_, file)| flown_legs(&format!("{arg}/{file}")));
            let mut before = 0.0;
            for (i, end) in ends.iter().enumerate() {
                let name = seq.get(i).map_or("(home)", |&s| &world.sensors()[s].location);
                let need = (end - before) / mv;
                before = *end;
                let got = match &flown {
                    Some(legs) => {
                        let got = legs.get(i).copied().unwrap_or(0);
                        format!(", flown {got:>3} ({:+.1})", got as f64 - need)
                    }
                    None => String::new(),
                };
                println!("  leg {:>2} to {name:<8} needs {need:5.1}{got}", i + 1);
            }
        }
        total += moves;
        let got = match flown {
            Some((f, _)) => {
                flown_total += f;
                format!(", flown {f} ({:.3} x)", *f as f64 / moves)
            }
            None => String::new(),
        };
        println!(
            "route {} from {}: {} sensors, path with buildings {moves:.1} moves{got}",
            k + 1,
            world.depots()[*d].name,
            seq.len()
        );
    }
    let got = if flown_total > 0 {
        format!(", flown {flown_total} ({:.3} x)", flown_total as f64 / total)
    } else {
        String::new()
    };
    println!("total: path with buildings {total:.1} moves{got}");
}
