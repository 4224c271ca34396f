//! Property tests on generated worlds: random no-fly polygons (convex and
//! concave stars, thin slivers, pairs of boxes with a narrow gap, C-shaped
//! buildings around a courtyard, closed rings of four bars), random sensor
//! layouts (clusters, sensors hugging walls, twins closer than 0.0002,
//! sensors in courtyards, inside buildings and outside the area) and random
//! free starts. Every case is planned, both reports are rendered and checked
//! with `check::check_files`, and:
//!
//! - the flight is legal (no violation, no bad data) and returns;
//! - every sensor is either read or carries exactly one `Warning::Unreachable`;
//! - no sensor that an independent geometric argument proves unreachable is
//!   read (that would mean the checker or the oracle is wrong);
//! - a warning that says "no position within 0.0002 of it can be reached" is
//!   never contradicted by the oracle's own breadth-first flood;
//! - a warning that says "it does not fit" is never contradicted by the
//!   oracle's own nearest-first flight, which is checked by `check_files`
//!   before it counts;
//! - `PlanError::Stuck` only when no move out and straight back is legal.
//!
//! Case counts: `AQMAPS_PROPTEST_CASES` (default 256) Fast cases and an
//! eighth as many Default cases; `AQMAPS_PROPTEST_SEED` picks the
//! generator's seed (default fixed, so CI is repeatable). The long run:
//!
//!     AQMAPS_PROPTEST_CASES=5000 cargo test --test it robust -- --nocapture
//!
//! prints the counts of each outcome at the end.

use std::collections::{HashMap, HashSet, VecDeque};
use std::f64::consts::{PI, TAU};
use std::fmt::Write as _;
use std::sync::atomic::{AtomicUsize, Ordering};

use aqmaps::check::check_files;
use aqmaps::geometry::{point_segment_dist, Point, Polygon};
use aqmaps::plan::graph::{Geodesic, Kind};
use aqmaps::plan::{plan, Effort, PlanConfig, PlanError, Warning};
use aqmaps::world::{NoFlyZone, Reading, Sensor, World, CONFINEMENT, MAX_MOVES};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

const AREA: aqmaps::geometry::Rect = CONFINEMENT;
/// The read range with the planner's own safety margin, so that the oracle
/// never relies on a borderline read.
const READ: f64 = 0.0002 - 1e-10;
const RETURN: f64 = 0.0003 - 1e-10;
const STEP: f64 = 0.0003;

fn at(u: f64, v: f64) -> Point {
    Point::new(AREA.min_x + u * AREA.width(), AREA.min_y + v * AREA.height())
}

fn rotate(c: Point, angle: f64, local: &[(f64, f64)]) -> Vec<Point> {
    let (s, k) = angle.sin_cos();
    local.iter().map(|&(x, y)| Point::new(c.x + x * k - y * s, c.y + x * s + y * k)).collect()
}

fn rect(w: f64, h: f64, dx: f64, dy: f64) -> Vec<(f64, f64)> {
    let (a, b) = (w / 2.0, h / 2.0);
    vec![(dx - a, dy - b), (dx + a, dy - b), (dx + a, dy + b), (dx - a, dy + b)]
}

// ---------------------------------------------------------------------------------------------
// Generated worlds
// ---------------------------------------------------------------------------------------------

/// A building (or a group of them) of a generated world.
#[derive(Clone, Debug)]
enum ZoneSpec {
    /// A star-shaped polygon: vertex `i` at angle `(i + jitter) / k · 2π`,
    /// radius `r · scale` (all scales 1 when convex).
    Star { u: f64, v: f64, r: f64, corners: Vec<(f64, f64)>, convex: bool, rot: f64 },
    /// A long, thin rotated rectangle.
    Sliver { u: f64, v: f64, len: f64, width: f64, angle: f64 },
    /// Two boxes side by side with a gap between them.
    Gap { u: f64, v: f64, w: f64, h: f64, gap: f64, angle: f64 },
    /// A C-shaped building around a courtyard, open through a mouth of
    /// `mouth` times the courtyard's width.
    Courtyard { u: f64, v: f64, w: f64, h: f64, wall: f64, mouth: f64, angle: f64 },
    /// Four overlapping bars enclosing a courtyard completely.
    Ring { u: f64, v: f64, w: f64, h: f64, wall: f64, angle: f64 },
}

/// A courtyard in local coordinates of a rotated frame.
#[derive(Clone, Copy, Debug)]
struct Yard {
    centre: Point,
    angle: f64,
    /// Half sizes of the yard (inside the walls) and of the outer box.
    inner: (f64, f64),
    outer: (f64, f64),
    /// Closed rings only: is the yard sealed?
    sealed: bool,
}

impl Yard {
    fn local(&self, p: Point) -> (f64, f64) {
        let (s, k) = self.angle.sin_cos();
        let (dx, dy) = (p.x - self.centre.x, p.y - self.centre.y);
        (dx * k + dy * s, -dx * s + dy * k)
    }

    fn at(&self, u: f64, v: f64) -> Point {
        let (hx, hy) = self.inner;
        rotate(self.centre, self.angle, &[((2.0 * u - 1.0) * hx, (2.0 * v - 1.0) * hy)])[0]
    }
}

impl ZoneSpec {
    /// The rings of the zone, and its yard if it has one.
    fn build(&self) -> (Vec<Vec<Point>>, Option<Yard>) {
        match *self {
            ZoneSpec::Star { u, v, r, ref corners, convex, rot } => {
                let k = corners.len() as f64;
                let ring = corners
                    .iter()
                    .enumerate()
                    .map(|(i, &(jitter, scale))| {
                        let a = rot + (i as f64 + jitter) / k * TAU;
                        let r = if convex { r } else { r * scale };
                        (r * a.cos(), r * a.sin())
                    })
                    .collect::<Vec<_>>();
                (vec![rotate(at(u, v), 0.0, &ring)], None)
            }
            ZoneSpec::Sliver { u, v, len, width, angle } => {
                (vec![rotate(at(u, v), angle, &rect(len, width, 0.0, 0.0))], None)
            }
            ZoneSpec::Gap { u, v, w, h, gap, angle } => {
                let off = (w + gap) / 2.0;
                let c = at(u, v);
                (
                    vec![
                        rotate(c, angle, &rect(w, h, -off, 0.0)),
                        rotate(c, angle, &rect(w, h, off, 0.0)),
                    ],
                    None,
                )
            }
            ZoneSpec::Courtyard { u, v, w, h, wall, mouth, angle } => {
                let (a, b) = (w / 2.0, h / 2.0);
                let t = wall.min(a * 0.4).min(b * 0.4);
                let m = mouth * (a - t) * 0.999;
                let local = [
                    (-a, -b),
                    (a, -b),
                    (a, b),
                    (m, b),
                    (m, b - t),
                    (a - t, b - t),
                    (a - t, -b + t),
                    (-a + t, -b + t),
                    (-a + t, b - t),
                    (-m, b - t),
                    (-m, b),
                    (-a, b),
                ];
                let c = at(u, v);
                let yard =
                    Yard { centre: c, angle, inner: (a - t, b - t), outer: (a, b), sealed: false };
                (vec![rotate(c, angle, &local)], Some(yard))
            }
            ZoneSpec::Ring { u, v, w, h, wall, angle } => {
                let (a, b) = (w / 2.0, h / 2.0);
                let t = wall.min(a * 0.4).min(b * 0.4);
                let c = at(u, v);
                let bars = vec![
                    rotate(c, angle, &rect(w, t, 0.0, -b + t / 2.0)),
                    rotate(c, angle, &rect(w, t, 0.0, b - t / 2.0)),
                    rotate(c, angle, &rect(t, h, -a + t / 2.0, 0.0)),
                    rotate(c, angle, &rect(t, h, a - t / 2.0, 0.0)),
                ];
                let yard =
                    Yard { centre: c, angle, inner: (a - t, b - t), outer: (a, b), sealed: true };
                (bars, Some(yard))
            }
        }
    }
}

/// Where a sensor (or the start) goes.
#[derive(Clone, Debug)]
enum Place {
    Free {
        u: f64,
        v: f64,
    },
    /// Near one of two cluster centres.
    Cluster {
        which: bool,
        dx: f64,
        dy: f64,
    },
    /// Just outside a zone's edge (`off` from it, along the outward normal).
    Hug {
        zone: usize,
        edge: usize,
        t: f64,
        off: f64,
    },
    /// Within 0.0002 (or at the very position) of an earlier sensor.
    Twin {
        of: usize,
        d: f64,
        angle: f64,
    },
    /// In a courtyard.
    Court {
        zone: usize,
        u: f64,
        v: f64,
    },
    /// At a zone's first vertex centroid (often inside it).
    Inside {
        zone: usize,
    },
    /// Outside the confinement area, `d` beyond an edge.
    Outside {
        side: u8,
        t: f64,
        d: f64,
    },
}

#[derive(Clone, Debug)]
struct SensorSpec {
    place: Place,
    battery: f64,
    reading: f64,
    missing: bool,
}

#[derive(Clone, Debug)]
struct WorldSpec {
    zones: Vec<ZoneSpec>,
    clusters: [(f64, f64); 2],
    sensors: Vec<SensorSpec>,
    start: Place,
    seed: u64,
}

fn unit() -> impl Strategy<Value = f64> {
    0.0..1.0f64
}

fn zone_spec() -> impl Strategy<Value = ZoneSpec> {
    let size = || 1e-4..1.4e-3f64;
    prop_oneof![
        3 => (
            unit(),
            unit(),
            5e-5..6e-4f64,
            prop::collection::vec((0.0..0.8f64, 0.15..1.0f64), 3..12),
            any::<bool>(),
            0.0..TAU
        )
            .prop_map(|(u, v, r, corners, convex, rot)| ZoneSpec::Star {
                u,
                v,
                r,
                corners,
                convex,
                rot
            }),
        2 => (unit(), unit(), 1e-4..1.5e-3f64, 1e-7..3e-5f64, 0.0..PI).prop_map(
            |(u, v, len, width, angle)| ZoneSpec::Sliver { u, v, len, width, angle }
        ),
        2 => (
            unit(),
            unit(),
            1e-4..8e-4f64,
            1e-4..8e-4f64,
            prop_oneof![1e-7..2e-5f64, 2e-5..6e-4f64],
            prop_oneof![Just(0.0), Just(PI / 2.0), 0.0..PI]
        )
            .prop_map(|(u, v, w, h, gap, angle)| ZoneSpec::Gap { u, v, w, h, gap, angle }),
        2 => (unit(), unit(), size(), size(), 2e-5..2e-4f64, 0.02..1.0f64, 0.0..TAU).prop_map(
            |(u, v, w, h, wall, mouth, angle)| ZoneSpec::Courtyard {
                u,
                v,
                w,
                h,
                wall,
                mouth,
                angle
            }
        ),
        1 => (unit(), unit(), size(), size(), 2e-5..2e-4f64, 0.0..TAU)
            .prop_map(|(u, v, w, h, wall, angle)| ZoneSpec::Ring { u, v, w, h, wall, angle }),
    ]
}

fn place(max_sensor: usize) -> impl Strategy<Value = Place> {
    let zone = || 0..8usize;
    prop_oneof![
        4 => (unit(), unit()).prop_map(|(u, v)| Place::Free { u, v }),
        2 => (any::<bool>(), -4e-4..4e-4f64, -4e-4..4e-4f64)
            .prop_map(|(which, dx, dy)| Place::Cluster { which, dx, dy }),
        3 => (zone(), 0..16usize, unit(), prop_oneof![1e-7..1e-5f64, 1e-5..1.5e-4f64])
            .prop_map(|(zone, edge, t, off)| Place::Hug { zone, edge, t, off }),
        2 => (0..max_sensor.max(1), prop_oneof![1 => Just(0.0), 4 => 0.0..2e-4f64], 0.0..TAU)
            .prop_map(|(of, d, angle)| Place::Twin { of, d, angle }),
        2 => (zone(), unit(), unit()).prop_map(|(zone, u, v)| Place::Court { zone, u, v }),
        1 => zone().prop_map(|zone| Place::Inside { zone }),
        1 => (0..4u8, unit(), 0.0..4e-4f64).prop_map(|(side, t, d)| Place::Outside { side, t, d }),
    ]
}

fn sensor_spec(max_sensor: usize) -> impl Strategy<Value = SensorSpec> {
    (place(max_sensor), prop_oneof![0.0..10.0f64, 10.0..=100.0f64], 0.0..255.99f64, any::<bool>())
        .prop_map(|(place, battery, reading, missing)| SensorSpec {
            place,
            battery,
            reading,
            missing,
        })
}

fn world_spec(max_sensors: usize, max_zones: usize) -> impl Strategy<Value = WorldSpec> {
    (
        prop::collection::vec(zone_spec(), 0..=max_zones),
        ((0.1..0.9f64, 0.1..0.9f64), (0.1..0.9f64, 0.1..0.9f64)),
        prop::collection::vec(sensor_spec(max_sensors), 1..=max_sensors),
        prop_oneof![
            3 => (unit(), unit()).prop_map(|(u, v)| Place::Free { u, v }),
            1 => (0..8usize, 0..16usize, unit(), prop_oneof![1e-7..1e-5f64, 1e-5..1e-4f64])
                .prop_map(|(zone, edge, t, off)| Place::Hug { zone, edge, t, off }),
            1 => (0..8usize, unit(), unit()).prop_map(|(zone, u, v)| Place::Court { zone, u, v }),
        ],
        any::<u64>(),
    )
        .prop_map(|(zones, (a, b), sensors, start, seed)| WorldSpec {
            zones,
            clusters: [a, b],
            sensors,
            start,
            seed,
        })
}

/// A generated world, with what the oracle knows about its geometry.
struct Built {
    world: World,
    start: Point,
    yards: Vec<Yard>,
}

impl WorldSpec {
    fn build(&self) -> Option<Built> {
        let mut zones = Vec::new();
        let mut yards = Vec::new();
        for (k, z) in self.zones.iter().enumerate() {
            let (rings, yard) = z.build();
            let before = zones.len();
            for (j, ring) in rings.iter().enumerate() {
                if let Ok(polygon) = Polygon::new(ring) {
                    zones.push(NoFlyZone { name: format!("zone {k}.{j}"), polygon });
                }
            }
            // A ring with a bar missing is not sealed.
            if let Some(mut y) = yard {
                y.sealed &= zones.len() - before == rings.len();
                yards.push(y);
            }
        }
        let placed = |p: &Place, earlier: &[Point]| -> Point {
            match *p {
                Place::Free { u, v } => at(u, v),
                Place::Cluster { which, dx, dy } => {
                    let (u, v) = self.clusters[usize::from(which)];
                    at(u, v).offset(dx, dy)
                }
                Place::Hug { zone, edge, t, off } if !zones.is_empty() => {
                    let poly = &zones[zone % zones.len()].polygon;
                    let n = poly.vertices().len();
                    let (a, b) = poly.edges().nth(edge % n).unwrap();
                    let (dx, dy) = (b.x - a.x, b.y - a.y);
                    let len = dx.hypot(dy);
                    // Outward normal: the right-hand side of a CCW ring.
                    let s = if poly.signed_area2() > 0.0 { 1.0 } else { -1.0 };
                    let (nx, ny) = (s * dy / len, -s * dx / len);
                    Point::new(a.x + t * dx + off * nx, a.y + t * dy + off * ny)
                }
                Place::Twin { of, d, angle } if !earlier.is_empty() => {
                    earlier[of % earlier.len()].offset(d * angle.cos(), d * angle.sin())
                }
                Place::Court { zone, u, v } if !yards.is_empty() => {
                    yards[zone % yards.len()].at(u, v)
                }
                Place::Inside { zone } if !zones.is_empty() => {
                    zones[zone % zones.len()].polygon.vertex_centroid()
                }
                Place::Outside { side, t, d } => match side {
                    0 => Point::new(AREA.min_x - d, at(0.0, t).y),
                    1 => Point::new(AREA.max_x + d, at(0.0, t).y),
                    2 => Point::new(at(t, 0.0).x, AREA.min_y - d),
                    _ => Point::new(at(t, 0.0).x, AREA.max_y + d),
                },
                // Nothing to hug, twin or enter yet: somewhere in the middle.
                _ => at(0.5, 0.5),
            }
        };
        let mut positions = Vec::new();
        let mut sensors = Vec::new();
        for (i, s) in self.sensors.iter().enumerate() {
            let position = placed(&s.place, &positions);
            positions.push(position);
            let reading = if s.battery < 10.0 && s.missing {
                Reading::parse(if s.reading < 128.0 { "null" } else { "NaN" })
            } else {
                Reading::parse(&format!("{:.2}", s.reading))
            };
            sensors.push(Sensor {
                location: format!("s{i}.x.y"),
                position,
                battery: s.battery,
                reading,
            });
        }
        // The start: where the spec says, or the nearest free point of a
        // spiral around it.
        let wanted = placed(&self.start, &positions);
        let world = World::new(sensors, zones, AREA).ok()?;
        let start = (0..600).map(|k| {
            let (r, a) = (k as f64 * 1.5e-5, k as f64 * 2.399_963);
            wanted.offset(r * a.cos(), r * a.sin())
        });
        let start = start.into_iter().find(|&p| world.position_is_free(p))?;
        Some(Built { world, start, yards })
    }
}

// ---------------------------------------------------------------------------------------------
// The oracle
// ---------------------------------------------------------------------------------------------

/// The 36 move vectors, computed here from the spec's formula.
fn steps() -> [(f64, f64); 36] {
    let mut out = [(0.0, 0.0); 36];
    for (i, s) in out.iter_mut().enumerate() {
        let a = (i as f64 * 10.0).to_radians();
        *s = (STEP * a.cos(), STEP * a.sin());
    }
    out
}

/// Is sensor `s` provably unreachable from `start`? By geometry only:
/// every point strictly within 0.0002 of it is outside the area, inside one
/// zone, or on the far side of a sealed ring of bars.
fn surely_unreachable(b: &Built, s: Point) -> bool {
    let r = 0.0002 * (1.0 + 1e-6);
    let dx = (AREA.min_x - s.x).max(s.x - AREA.max_x).max(0.0);
    let dy = (AREA.min_y - s.y).max(s.y - AREA.max_y).max(0.0);
    if dx.hypot(dy) >= r {
        return true;
    }
    let deep_inside = |z: &NoFlyZone| {
        z.polygon.contains_closed(s)
            && z.polygon.edges().all(|(a, c)| point_segment_dist(s, a, c) >= r)
    };
    if b.world.zones().iter().any(deep_inside) {
        return true;
    }
    let margin = 1e-9;
    b.yards.iter().filter(|y| y.sealed).any(|y| {
        let (sx, sy) = y.local(s);
        let (px, py) = y.local(b.start);
        let start_outside = px.abs() > y.outer.0 + margin || py.abs() > y.outer.1 + margin;
        let start_inside = px.abs() < y.inner.0 - margin && py.abs() < y.inner.1 - margin;
        // The whole disk within the outer box (so in the ring or the yard).
        let disk_in_box = sx.abs() + r < y.outer.0 - margin && sy.abs() + r < y.outer.1 - margin;
        // The whole disk away from the yard.
        let gx = (sx.abs() - y.inner.0).max(0.0);
        let gy = (sy.abs() - y.inner.1).max(0.0);
        let disk_off_yard = gx.hypot(gy) > r + margin;
        (start_outside && disk_in_box) || (start_inside && disk_off_yard)
    })
}

/// Breadth-first search over move sequences from `from`, merging positions
/// per `cell` (on a grid shifted by half a cell from the planner's).
/// Returns the headings (in degrees) and positions of a path to
/// the first position after at least one move for which `goal` holds.
fn bfs(
    world: &World,
    from: Point,
    cell: f64,
    max_depth: usize,
    mut goal: impl FnMut(Point) -> bool,
) -> Option<Vec<(u16, Point)>> {
    let steps = steps();
    let key = |p: Point| ((p.x / cell + 0.5).floor() as i64, (p.y / cell + 0.5).floor() as i64);
    let mut nodes: Vec<(Point, usize, u16)> = vec![(from, usize::MAX, 0)];
    let mut seen = HashSet::from([key(from)]);
    let mut queue = VecDeque::from([(0usize, 0usize)]);
    while let Some((idx, depth)) = queue.pop_front() {
        if depth >= max_depth {
            continue;
        }
        let p = nodes[idx].0;
        for (h, &(dx, dy)) in steps.iter().enumerate() {
            let q = Point::new(p.x + dx, p.y + dy);
            if !world.move_is_legal(p, q) {
                continue;
            }
            if goal(q) {
                let mut path = vec![(h as u16 * 10, q)];
                let mut i = idx;
                while nodes[i].1 != usize::MAX {
                    path.push((nodes[i].2, nodes[i].0));
                    i = nodes[i].1;
                }
                path.reverse();
                return Some(path);
            }
            if seen.insert(key(q)) {
                nodes.push((q, idx, h as u16 * 10));
                queue.push_back((nodes.len() - 1, depth + 1));
            }
        }
    }
    None
}

/// The sensors the oracle's flood from the start reaches. Its cell (2e-5)
/// is twice the planner's finest: a sensor it reaches is reachable without
/// a needle's-eye path, and the planner must not call it unreachable.
fn flood_reachable(world: &World, start: Point) -> Vec<bool> {
    let sensors = world.sensors();
    let mut found = vec![false; sensors.len()];
    bfs(world, start, 2e-5, usize::MAX, |q| {
        for (i, s) in sensors.iter().enumerate() {
            if q.dist(s.position) < READ {
                found[i] = true;
            }
        }
        false
    });
    found
}

/// The oracle's own flight: fly to the nearest (by BFS) unread sensor among
/// `wanted`, again and again, then home, within 150 moves. Returns the
/// flightpath text and the sensors it read, once `check_files` has found
/// it legal and returned; `None` if it does not fit.
fn oracle_flight(world: &World, start: Point, wanted: &[usize]) -> Option<(String, Vec<usize>)> {
    let sensors = world.sensors();
    let mut todo: Vec<usize> = wanted.to_vec();
    let mut lines = String::new();
    let mut pos = start;
    let mut n = 0usize;
    let mut read = Vec::new();
    let mut push = |path: &[(u16, Point)], from: Point, last_read: Option<usize>, n: &mut usize| {
        let mut p = from;
        for (k, &(h, q)) in path.iter().enumerate() {
            *n += 1;
            let loc = match last_read {
                Some(s) if k + 1 == path.len() => sensors[s].location.as_str(),
                _ => "null",
            };
            writeln!(lines, "{n},{},{},{h},{},{},{loc}", p.x, p.y, q.x, q.y).unwrap();
            p = q;
        }
    };
    while !todo.is_empty() {
        let path = bfs(world, pos, 1e-5, MAX_MOVES - n, |q| {
            todo.iter().any(|&s| q.dist(sensors[s].position) < READ)
        })?;
        let end = path.last().unwrap().1;
        let k = todo.iter().position(|&s| end.dist(sensors[s].position) < READ).unwrap();
        let s = todo.remove(k);
        push(&path, pos, Some(s), &mut n);
        read.push(s);
        pos = end;
    }
    let home = bfs(world, pos, 1e-5, MAX_MOVES - n, |q| q.dist(start) < RETURN)?;
    push(&home, pos, None, &mut n);
    let report = check_files(&lines, None, world, start);
    assert!(
        report.legal() && report.returned && report.sensors_read == read.len(),
        "the oracle's own flight is refused: {:?}",
        report.violations.first().map(|v| v.to_string())
    );
    Some((lines, read))
}

// ---------------------------------------------------------------------------------------------
// The property
// ---------------------------------------------------------------------------------------------

/// Outcome counters, printed at the end of each run.
#[derive(Default)]
struct Stats {
    cases: AtomicUsize,
    rejected: AtomicUsize,
    sensors: AtomicUsize,
    read: AtomicUsize,
    stuck: AtomicUsize,
    proven_unreachable: AtomicUsize,
    flood_confirmed_unreachable: AtomicUsize,
    does_not_fit: AtomicUsize,
    fallback_checked: AtomicUsize,
}

impl Stats {
    fn add(c: &AtomicUsize, n: usize) {
        c.fetch_add(n, Ordering::Relaxed);
    }

    fn print(&self, what: &str) {
        let g = |c: &AtomicUsize| c.load(Ordering::Relaxed);
        eprintln!(
            "robust {what}: {} cases ({} generated worlds rejected), {} sensors, {} read; \
             {} starts stuck; unread: {} proven unreachable by geometry, {} unreachable by the \
             oracle's flood, {} 'does not fit' (oracle flights tried: {})",
            g(&self.cases),
            g(&self.rejected),
            g(&self.sensors),
            g(&self.read),
            g(&self.stuck),
            g(&self.proven_unreachable),
            g(&self.flood_confirmed_unreachable),
            g(&self.does_not_fit),
            g(&self.fallback_checked),
        );
    }
}

const NOT_REACHABLE: &str = "no position within 0.0002 of it can be reached by legal moves";

fn check_case(spec: &WorldSpec, effort: Effort, stats: &Stats) -> Result<(), TestCaseError> {
    let Some(b) = spec.build() else {
        Stats::add(&stats.rejected, 1);
        return Ok(());
    };
    let (world, start) = (&b.world, b.start);
    Stats::add(&stats.cases, 1);
    let n = world.sensors().len();
    Stats::add(&stats.sensors, n);
    let cfg = PlanConfig { seed: spec.seed, effort };
    let plan = match plan(world, start, &cfg) {
        Ok(plan) => plan,
        Err(PlanError::Stuck) => {
            // Legitimate only if no move out and straight back is legal.
            let steps = steps();
            let out_and_back = (0..36).any(|h| {
                let (dx, dy) = steps[h];
                let q = start.offset(dx, dy);
                let (bx, by) = steps[(h + 18) % 36];
                world.move_is_legal(start, q) && world.move_is_legal(q, q.offset(bx, by))
            });
            prop_assert!(!out_and_back, "Stuck, but a move out and back is legal");
            Stats::add(&stats.stuck, 1);
            return Ok(());
        }
        Err(e) => return Err(TestCaseError::fail(format!("plan failed: {e}"))),
    };
    let flight = &plan.flight;
    let mut fp = Vec::new();
    let mut rd = Vec::new();
    aqmaps::report::write_flightpath(&mut fp, flight, world).unwrap();
    aqmaps::report::write_readings(&mut rd, flight, world).unwrap();
    let report = check_files(
        std::str::from_utf8(&fp).unwrap(),
        Some(std::str::from_utf8(&rd).unwrap()),
        world,
        start,
    );
    prop_assert!(
        report.legal(),
        "illegal flight: {:?}",
        report.violations.iter().chain(&report.bad_data).map(|v| v.to_string()).collect::<Vec<_>>()
    );
    prop_assert!(report.returned, "the flight does not return");
    prop_assert!(flight.moves().len() <= MAX_MOVES);
    prop_assert_eq!(report.sensors_read, flight.reads());
    // The proven lower bound is finite and never above a real flight.
    let bound = plan.lower_bound.unwrap_or(0);
    prop_assert!(
        (1..=flight.moves().len()).contains(&bound),
        "lower bound {bound} for a flight of {} moves",
        flight.moves().len()
    );
    // So is the strong bound (the shared-read-point one where it is larger).
    let read: Vec<usize> = (0..n).filter(|&i| flight.was_read(i)).collect();
    let strong = aqmaps::plan::bound::strongest(world, start, &read);
    prop_assert!(
        bound <= strong && strong <= flight.moves().len(),
        "strong bound {strong} (pairwise {bound}) for a flight of {} moves",
        flight.moves().len()
    );
    Stats::add(&stats.read, flight.reads());

    let mut warned: HashMap<usize, &str> = HashMap::new();
    for w in &plan.warnings {
        let Warning::Unreachable { sensor, reason } = w;
        prop_assert!(
            warned.insert(*sensor, reason.as_str()).is_none(),
            "two warnings for {sensor}"
        );
    }
    let mut flood: Option<Vec<bool>> = None;
    let mut does_not_fit = Vec::new();
    for i in 0..n {
        let s = world.sensors()[i].position;
        let read = flight.was_read(i);
        prop_assert!(read != warned.contains_key(&i), "sensor {i}: read {read}, warned {warned:?}");
        if surely_unreachable(&b, s) {
            prop_assert!(!read, "sensor {i} is provably unreachable but was read");
            Stats::add(&stats.proven_unreachable, 1);
            continue;
        }
        match warned.get(&i) {
            None => {}
            Some(&reason) if reason == NOT_REACHABLE => {
                let f = flood.get_or_insert_with(|| flood_reachable(world, start));
                prop_assert!(
                    !f[i],
                    "sensor {i} is warned unreachable, but the oracle's flood reaches it"
                );
                Stats::add(&stats.flood_confirmed_unreachable, 1);
            }
            Some(_) => does_not_fit.push(i),
        }
    }
    if !does_not_fit.is_empty() {
        Stats::add(&stats.does_not_fit, does_not_fit.len());
        // Could a simple nearest-first flight read all the sensors the
        // oracle's flood reaches, including one that "does not fit"?
        let f = flood.get_or_insert_with(|| flood_reachable(world, start));
        let wanted: Vec<usize> = (0..n).filter(|&i| f[i]).collect();
        if wanted.len() <= 16 && does_not_fit.iter().any(|&i| f[i]) {
            Stats::add(&stats.fallback_checked, 1);
            if let Some((_, oracle_read)) = oracle_flight(world, start, &wanted) {
                let missed: Vec<usize> =
                    does_not_fit.iter().copied().filter(|i| oracle_read.contains(i)).collect();
                prop_assert!(
                    missed.is_empty(),
                    "sensors {missed:?} 'do not fit', but a nearest-first flight reads all {} \
                     sensors the oracle reaches ({oracle_read:?}) and returns",
                    wanted.len()
                );
            }
        }
    }
    Ok(())
}

fn cases() -> u32 {
    std::env::var("AQMAPS_PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)
}

fn runner(cases: u32, salt: u8) -> TestRunner {
    let seed: u64 =
        std::env::var("AQMAPS_PROPTEST_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(7);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    bytes[8] = salt;
    let config =
        Config { cases, failure_persistence: None, max_shrink_iters: 400, ..Config::default() };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &bytes))
}

fn run(effort: Effort, cases: u32, salt: u8, max_sensors: usize, what: &str) {
    let stats = Stats::default();
    let result = runner(cases, salt)
        .run(&world_spec(max_sensors, 6), |spec| check_case(&spec, effort, &stats));
    stats.print(what);
    if let Err(e) = result {
        panic!("{what}: {e}");
    }
}

#[test]
fn generated_worlds_fast_effort() {
    run(Effort::Fast, cases(), 1, 12, "fast");
}

#[test]
fn generated_worlds_default_effort() {
    run(Effort::Default, cases().div_ceil(8), 2, 10, "default");
}

/// Found by this suite: a sensor 0.000197 beyond the west edge, readable
/// only from a sliver 3e-6 wide; the fallback's merged flood (cells of
/// 4e-5) called it unreachable. Fixed by exact tails in `fallback`.
#[test]
fn regression_sensor_just_beyond_the_edge() {
    let spec = WorldSpec {
        zones: vec![],
        clusters: [(0.1, 0.1), (0.1, 0.1)],
        sensors: vec![SensorSpec {
            place: Place::Outside { side: 0, t: 0.39951696441391243, d: 0.00019685932960096275 },
            battery: 0.0,
            reading: 0.0,
            missing: false,
        }],
        start: Place::Free { u: 0.5307441180456379, v: 0.0 },
        seed: 0,
    };
    for effort in [Effort::Fast, Effort::Default] {
        check_case(&spec, effort, &Stats::default()).unwrap();
        assert_sensor_0_read(&spec, effort);
    }
}

/// Found by this suite: the start in a sealed yard 0.000134 wide, a sensor
/// just outside its wall but readable from inside; the merged flood missed
/// the few positions in the yard that read it. Fixed by the finer second
/// flood in `fallback`.
#[test]
fn regression_start_in_a_narrow_sealed_yard() {
    let spec = WorldSpec {
        zones: vec![
            ZoneSpec::Star {
                u: 0.0,
                v: 0.0,
                r: 5e-5,
                corners: vec![(0.0, 0.15); 3],
                convex: false,
                rot: 0.0,
            },
            ZoneSpec::Ring {
                u: 0.8833706784410202,
                v: 0.887304855644434,
                w: 0.00017390599854302712,
                h: 0.001003836921544493,
                wall: 2e-5,
                angle: 0.0,
            },
        ],
        clusters: [(0.1, 0.1), (0.1, 0.1)],
        sensors: vec![
            SensorSpec {
                place: Place::Hug { zone: 1, edge: 0, t: 0.0, off: 1e-7 },
                battery: 0.0,
                reading: 0.0,
                missing: false,
            },
            SensorSpec {
                place: Place::Free { u: 0.0, v: 0.0 },
                battery: 0.0,
                reading: 0.0,
                missing: false,
            },
        ],
        start: Place::Court { zone: 0, u: 0.5764144836527136, v: 0.2484442947627078 },
        seed: 0,
    };
    for effort in [Effort::Fast, Effort::Default] {
        check_case(&spec, effort, &Stats::default()).unwrap();
        assert_sensor_0_read(&spec, effort);
    }
}

fn assert_sensor_0_read(spec: &WorldSpec, effort: Effort) {
    let b = spec.build().unwrap();
    let plan = plan(&b.world, b.start, &PlanConfig { seed: spec.seed, effort }).unwrap();
    assert!(plan.flight.was_read(0), "{effort:?}: {:?}", plan.warnings);
}

/// A sensor at a free place, battery and reading 0.
fn free(u: f64, v: f64) -> SensorSpec {
    SensorSpec { place: Place::Free { u, v }, battery: 0.0, reading: 0.0, missing: false }
}

/// Found by the long run: a sensor 0.00019995 beyond the east edge (its
/// reading region is 5e-8 wide). The planner finds it reachable but cannot
/// fit it and says so; the oracle cannot reach it at all, so this is not a
/// planner failure (the property used to demand the oracle's sensors only).
#[test]
fn regression_needle_sensor_beyond_the_east_edge() {
    let spec = WorldSpec {
        zones: vec![ZoneSpec::Gap {
            u: 0.2756624987268712,
            v: 0.3736009292147153,
            w: 0.000574464385500481,
            h: 0.00025334740757945804,
            gap: 1e-7,
            angle: std::f64::consts::FRAC_PI_2,
        }],
        clusters: [(0.7426748953945016, 0.1), (0.1, 0.1)],
        sensors: vec![
            free(0.0, 0.5929142981545484),
            free(0.7809569175346084, 0.0),
            SensorSpec {
                place: Place::Outside {
                    side: 1,
                    t: 0.17564452021215907,
                    d: 0.00019995118121341265,
                },
                ..free(0.0, 0.0)
            },
            free(0.0, 0.0),
        ],
        start: Place::Free { u: 0.08345306769054872, v: 0.2665212735791296 },
        seed: 0,
    };
    for effort in [Effort::Fast, Effort::Default] {
        check_case(&spec, effort, &Stats::default()).unwrap();
    }
}

/// Found by the long run: a ring of four overlapping bars, rotated, with
/// the start and the sensor on either side of it. The bars' shared corners
/// differ by rounding, and the lower bound's graph used to find no way
/// round (an infinite leg, then an overflow in the brute-force tour). The
/// flight must be legal and complete and the bound finite and below it.
#[test]
fn regression_bound_overflow_when_the_bound_graph_is_disconnected() {
    let spec = WorldSpec {
        zones: vec![ZoneSpec::Ring {
            u: 0.30746878348464374,
            v: 0.3575118283136959,
            w: 0.0005409345189431806,
            h: 0.0001,
            wall: 2e-5,
            angle: 4.3443868066949864,
        }],
        clusters: [(0.1, 0.1), (0.1, 0.1)],
        sensors: vec![free(0.0, 0.5522378131098837)],
        start: Place::Free { u: 0.5125378731562589, v: 0.22530954453960111 },
        seed: 0,
    };
    let b = spec.build().unwrap();
    let targets = [b.world.sensors()[0].position, b.start];
    let geo = Geodesic::new(Kind::Bound, &b.world, &targets);
    let (round, straight) = (geo.between(0, 1), targets[0].dist(targets[1]));
    assert!(round.is_finite() && round > straight, "round {round}, straight {straight}");
    for effort in [Effort::Fast, Effort::Default] {
        let planned = plan(&b.world, b.start, &PlanConfig { seed: 0, effort }).unwrap();
        assert!(planned.flight.was_read(0), "{effort:?}: {:?}", planned.warnings);
        let moves = planned.flight.moves().len();
        let bound = planned.lower_bound.expect("a bound");
        assert!((1..=moves).contains(&bound), "{effort:?}: bound {bound} for {moves} moves");
        check_case(&spec, effort, &Stats::default()).unwrap();
    }
}
