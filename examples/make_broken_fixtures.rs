//! Writes `tests/fixtures/broken/`: pairs of output files for the built-in
//! sample world, one valid and the others each breaking one rule of the
//! spec, plus `cases.tsv` (what each case must trigger) and `README.md`.
//!
//! Run `cargo run --example make_broken_fixtures` and commit the output.
//! Every case starts from a legal, complete flight built with
//! [`FlightBuilder`] (a nearest-neighbour tour improved by 2-opt, flown leg
//! by leg with a small A* search over the 36 headings), then changes the
//! move log or the map. Detours are inserted as "out and back": the drone
//! flies a few moves away and retraces them, so the rest of the flight is
//! unchanged. Each case is checked with `aqmaps::check` before it is
//! written; `tests/it/check.rs` then compares that checker with
//! `../shared/tools/validate.py` on every case. No real data is used.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use aqmaps::check::check_files;
use aqmaps::flight::{Flight, FlightBuilder};
use aqmaps::geometry::Heading;
use aqmaps::geometry::{segments_cross_properly, Point};
use aqmaps::report::{flightpath_name, readings_name, write_flightpath, write_readings};
use aqmaps::source::{load_day, SampleSource};
use aqmaps::world::{Marker, Reading, World, MAX_MOVES, MOVE_LENGTH, READ_RANGE, RETURN_RANGE};
use chrono::NaiveDate;
use serde::ser::{Serialize, SerializeMap, Serializer};
use serde_json::{json, Value};

/// The start of most cases: its latitude is a whole number of moves
/// (6 × 0.0003) below the top edge of the confinement area, and the column
/// above it is clear of buildings, so a detour can end exactly on the edge.
const START: Point = Point::new(-3.1884, 55.944433);

/// The top edge of the confinement area, 55.946233.
const TOP_EDGE: f64 = aqmaps::world::CONFINEMENT.max_y;

fn main() {
    let out = std::env::args_os().nth(1).map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/broken"),
        PathBuf::from,
    );
    let source = SampleSource::new();
    let (date, edge_sensor) = pick_day(&source);
    let world = load_day(&source, date).expect("sample days load").world;
    let cases = cases(&source, &world, date, edge_sensor);
    for case in &cases {
        verify(case, &world);
    }
    write(&out, date, &cases);
    println!("wrote {} cases for {date} into {}", cases.len(), out.display());
}

/// The first sample day (from 2021-01-01 on) with a well-powered sensor
/// reading exactly 128 (preferred) or another band edge, and with a
/// low-battery sensor.
fn pick_day(source: &SampleSource) -> (NaiveDate, usize) {
    let days = || {
        let first = NaiveDate::from_ymd_opt(2021, 1, 1).unwrap();
        let rest = NaiveDate::from_ymd_opt(2020, 1, 1).unwrap();
        first.iter_days().take(365).chain(rest.iter_days().take(366))
    };
    for edges in [&[128.0][..], &[32.0, 64.0, 96.0, 160.0, 192.0, 224.0]] {
        for date in days() {
            let world = load_day(source, date).unwrap().world;
            let edge = world.sensors().iter().position(|s| {
                !s.low_battery() && matches!(s.reading, Reading::Value(v) if edges.contains(&v))
            });
            if let Some(i) = edge.filter(|_| world.sensors().iter().any(|s| s.low_battery())) {
                return (date, i);
            }
        }
    }
    panic!("no sample day has a reading on a band edge");
}

// ---------------------------------------------------------------------------------------------
// A legal base flight
// ---------------------------------------------------------------------------------------------

/// A legal flight reading every sensor and returning, from `start`.
fn base_flight(world: &World, start: Point) -> Flight {
    let order = tour(world, start);
    let mut builder = FlightBuilder::new(world, start).expect("the start is free");
    for i in order {
        let target = world.sensors()[i].position;
        let path = leg(world, builder.position(), target, READ_RANGE, &|q| {
            world.rules().in_read_range(q, target)
        })
        .unwrap_or_else(|| panic!("no path to sensor {i}"));
        let last = path.len() - 1;
        for (k, &h) in path.iter().enumerate() {
            builder.step(h, (k == last).then_some(i)).expect("A* only takes legal steps");
        }
    }
    let path = leg(world, builder.position(), start, RETURN_RANGE, &|q| {
        world.rules().in_return_range(q, start)
    })
    .expect("a path home");
    for h in path {
        builder.step(h, None).expect("A* only takes legal steps");
    }
    builder.finish()
}

/// Sensor order: nearest neighbour from the start, then 2-opt on the
/// closed tour (straight-line distances).
fn tour(world: &World, start: Point) -> Vec<usize> {
    let sensors = world.sensors();
    let mut left: Vec<usize> = (0..sensors.len()).collect();
    let mut order = Vec::new();
    let mut at = start;
    while !left.is_empty() {
        let (k, _) = left
            .iter()
            .enumerate()
            .min_by(|a, b| {
                at.dist(sensors[*a.1].position).total_cmp(&at.dist(sensors[*b.1].position))
            })
            .unwrap();
        let i = left.swap_remove(k);
        at = sensors[i].position;
        order.push(i);
    }
    let point = |order: &[usize], k: usize| {
        if k == 0 || k > order.len() {
            start
        } else {
            sensors[order[k - 1]].position
        }
    };
    let mut improved = true;
    while improved {
        improved = false;
        for a in 0..order.len() {
            for b in a + 1..order.len() {
                // Reverse order[a..=b]: edges (a, a+1) and (b+1, b+2) in tour positions.
                let (p, q) = (point(&order, a), point(&order, a + 1));
                let (r, s) = (point(&order, b + 1), point(&order, b + 2));
                if p.dist(r) + q.dist(s) < p.dist(q) + r.dist(s) - 1e-12 {
                    order[a..=b].reverse();
                    improved = true;
                }
            }
        }
    }
    order
}

/// The fewest legal moves (A* over the 36 headings, positions merged on a
/// 1e-5 grid) from `from` to a position where `goal` holds; at least one move.
fn leg(
    world: &World,
    from: Point,
    target: Point,
    radius: f64,
    goal: &dyn Fn(Point) -> bool,
) -> Option<Vec<Heading>> {
    let mut nodes: Vec<(Point, usize, Heading)> = vec![(from, usize::MAX, Heading::ALL[0])];
    let mut heap = BinaryHeap::new();
    heap.push(Reverse((0u64, 0u32, 0usize)));
    let mut seen = HashSet::new();
    let mut expansions = 0;
    while let Some(Reverse((_, g, idx))) = heap.pop() {
        expansions += 1;
        if expansions > 200_000 {
            return None;
        }
        let p = nodes[idx].0;
        for h in Heading::ALL {
            let q = world.rules().apply(h, p);
            if !world.move_is_legal(p, q) {
                continue;
            }
            nodes.push((q, idx, h));
            let j = nodes.len() - 1;
            if goal(q) {
                let mut path = Vec::new();
                let mut k = j;
                while k != 0 {
                    path.push(nodes[k].2);
                    k = nodes[k].1;
                }
                path.reverse();
                return Some(path);
            }
            if !seen.insert(((q.x / 1e-5).round() as i64, (q.y / 1e-5).round() as i64)) {
                continue;
            }
            let estimate = (q.dist(target) - radius).max(0.0) / MOVE_LENGTH;
            heap.push(Reverse((((f64::from(g + 1) + estimate) * 1e6) as u64, g + 1, j)));
        }
    }
    None
}

// ---------------------------------------------------------------------------------------------
// Flights as editable lines
// ---------------------------------------------------------------------------------------------

/// One line of the move log, editable (any angle, any end point).
#[derive(Clone, Debug)]
struct Line {
    from: Point,
    angle: i64,
    to: Point,
    read: Option<String>,
}

/// A start and its lines.
#[derive(Clone, Debug)]
struct Fixture {
    start: Point,
    lines: Vec<Line>,
}

/// `from + 0.0003·(cos a, sin a)`, as the spec and the referees compute it.
fn step(from: Point, angle: i64) -> Point {
    let t = (angle as f64).to_radians();
    Point::new(from.x + MOVE_LENGTH * t.cos(), from.y + MOVE_LENGTH * t.sin())
}

impl Fixture {
    fn from_flight(flight: &Flight, world: &World) -> Fixture {
        let lines = flight
            .moves()
            .iter()
            .map(|m| Line {
                from: m.from,
                angle: i64::from(m.heading.degrees()),
                to: m.to,
                read: m.read.map(|i| world.sensors()[i].location.clone()),
            })
            .collect();
        Fixture { start: flight.start(), lines }
    }

    /// Position after `k` lines.
    fn position(&self, k: usize) -> Point {
        if k == 0 {
            self.start
        } else {
            self.lines[k - 1].to
        }
    }

    fn positions(&self) -> Vec<Point> {
        (0..=self.lines.len()).map(|k| self.position(k)).collect()
    }

    fn flightpath(&self) -> String {
        let mut out = String::new();
        for (i, l) in self.lines.iter().enumerate() {
            let read = l.read.as_deref().unwrap_or("null");
            writeln!(
                out,
                "{},{},{},{},{},{},{read}",
                i + 1,
                l.from.x,
                l.from.y,
                l.angle,
                l.to.x,
                l.to.y
            )
            .unwrap();
        }
        out
    }

    /// Which sensors count as visited: a read within range on one of the
    /// first 150 lines.
    fn visited(&self, world: &World) -> Vec<bool> {
        let mut visited = vec![false; world.sensors().len()];
        for l in self.lines.iter().take(MAX_MOVES) {
            if let Some(i) = l.read.as_deref().and_then(|name| world.sensor_index(name)) {
                visited[i] |= l.to.dist(world.sensors()[i].position) < READ_RANGE;
            }
        }
        visited
    }

    /// The map, in the layout of `aqmaps::report::write_readings`.
    fn readings(&self, world: &World, visited: &[bool]) -> Value {
        let mut features: Vec<Value> = world
            .sensors()
            .iter()
            .zip(visited)
            .map(|(s, &v)| {
                let marker = s.marker(v);
                let mut properties = json!({
                    "location": s.location,
                    "rgb-string": marker.colour(),
                    "marker-color": marker.colour(),
                });
                if let Some(symbol) = marker.symbol() {
                    properties["marker-symbol"] = symbol.into();
                }
                json!({
                    "type": "Feature",
                    "geometry": {"type": "Point", "coordinates": [s.position.x, s.position.y]},
                    "properties": properties,
                })
            })
            .collect();
        let line: Vec<[f64; 2]> = self.positions().iter().map(|p| [p.x, p.y]).collect();
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": line},
            "properties": {},
        }));
        json!({"type": "FeatureCollection", "features": features})
    }

    /// Inserts, after line `k`, a detour that flies `headings` and retraces
    /// them exactly. The last outward end may be moved to `last_end` (within
    /// the 1e-9 end-point tolerance) and may read `read`.
    fn out_and_back(
        &mut self,
        k: usize,
        headings: &[i64],
        last_end: Option<Point>,
        read: Option<&str>,
    ) {
        let mut at = vec![self.position(k)];
        let mut detour = Vec::new();
        for (n, &h) in headings.iter().enumerate() {
            let from = *at.last().unwrap();
            let last = n + 1 == headings.len();
            let to = if last { last_end.unwrap_or(step(from, h)) } else { step(from, h) };
            detour.push(Line {
                from,
                angle: h,
                to,
                read: read.filter(|_| last).map(str::to_string),
            });
            at.push(to);
        }
        for (n, &h) in headings.iter().enumerate().rev() {
            detour.push(Line { from: at[n + 1], angle: (h + 180) % 360, to: at[n], read: None });
        }
        self.lines.splice(k..k, detour);
    }

    /// Inserts after line `k` a closed loop of `count` legal moves (pairs
    /// out and back, plus one triangle when `count` is odd).
    fn pad(&mut self, world: &World, k: usize, count: usize) {
        let p = self.position(k);
        let legal = |path: &[i64]| {
            let mut at = p;
            path.iter().all(|&h| {
                let next = step(at, h);
                let ok = world.move_is_legal(at, next);
                at = next;
                ok
            })
        };
        let mut lines = Vec::new();
        let mut at = p;
        let mut push = |lines: &mut Vec<Line>, h: i64, close: bool| {
            let to = if close { p } else { step(at, h) };
            lines.push(Line { from: at, angle: h, to, read: None });
            at = to;
        };
        if count % 2 == 1 {
            let h = (0..36)
                .map(|i| i * 10)
                .find(|&h| legal(&[h, (h + 120) % 360, (h + 240) % 360]))
                .expect("a loop");
            push(&mut lines, h, false);
            push(&mut lines, (h + 120) % 360, false);
            push(&mut lines, (h + 240) % 360, true);
        }
        let h = (0..36).map(|i| i * 10).find(|&h| legal(&[h])).expect("a legal move");
        for _ in 0..count / 2 {
            push(&mut lines, h, false);
            push(&mut lines, (h + 180) % 360, true);
        }
        self.lines.splice(k..k, lines);
    }
}

/// The first detour (fewest moves, earliest place) of `depth - 1` legal
/// moves followed by a move `from -> to` with `wanted(from, to)`.
fn find_detour(
    world: &World,
    fixture: &Fixture,
    max_depth: usize,
    wanted: &dyn Fn(Point, Point) -> bool,
) -> (usize, Vec<i64>) {
    fn search(
        world: &World,
        p: Point,
        left: usize,
        path: &mut Vec<i64>,
        wanted: &dyn Fn(Point, Point) -> bool,
    ) -> bool {
        for h in (0..36).map(|i| i * 10) {
            let q = step(p, h);
            path.push(h);
            let found = if left == 1 {
                wanted(p, q)
            } else {
                world.move_is_legal(p, q) && search(world, q, left - 1, path, wanted)
            };
            if found {
                return true;
            }
            path.pop();
        }
        false
    }
    for depth in 1..=max_depth {
        for (k, p) in fixture.positions().into_iter().enumerate() {
            let mut path = Vec::new();
            if search(world, p, depth, &mut path, wanted) {
                return (k, path);
            }
        }
    }
    panic!("no detour found within {max_depth} moves");
}

/// The edges of zone `z` that the segment crosses properly.
fn crossed_edges(world: &World, z: usize, from: Point, to: Point) -> Vec<usize> {
    let polygon = &world.zones()[z].polygon;
    polygon
        .edges()
        .enumerate()
        .filter(|(_, (a, b))| segments_cross_properly(from, to, *a, *b))
        .map(|(k, _)| k)
        .collect()
}

/// The move `from -> to` touches exactly one zone, `z`, both ends stay out
/// of every closed zone and the end is inside the area.
fn only_crossing(world: &World, from: Point, to: Point) -> Option<usize> {
    let zones = world.zones();
    let touched: Vec<usize> =
        (0..zones.len()).filter(|&z| zones[z].polygon.touches_segment(from, to)).collect();
    let outside =
        zones.iter().all(|z| !z.polygon.contains_closed(from) && !z.polygon.contains_closed(to));
    (touched.len() == 1 && outside && world.area().contains_strictly(to)).then(|| touched[0])
}

// ---------------------------------------------------------------------------------------------
// The cases
// ---------------------------------------------------------------------------------------------

struct Case {
    name: &'static str,
    description: String,
    start: Point,
    flightpath: String,
    /// `None`: only the flightpath is checked.
    readings: Option<String>,
    /// Rule ids of the violations and bad data it must trigger (none: legal).
    rules: Vec<&'static str>,
    /// Rule ids of the warnings it must trigger.
    warnings: Vec<&'static str>,
    complete: bool,
}

/// Pretty JSON with the keys in the report writer's order (type, features,
/// geometry, coordinates, properties, location, rgb-string, marker-color,
/// marker-symbol, then any others), so a case differs from `valid` only
/// where it is broken.
fn pretty(value: &Value) -> String {
    struct Ordered<'a>(&'a Value);
    impl Serialize for Ordered<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            const ORDER: [&str; 9] = [
                "type",
                "features",
                "geometry",
                "coordinates",
                "properties",
                "location",
                "rgb-string",
                "marker-color",
                "marker-symbol",
            ];
            match self.0 {
                Value::Object(map) => {
                    let mut keys: Vec<&String> = map.keys().collect();
                    let rank = |k: &str| ORDER.iter().position(|o| *o == k).unwrap_or(ORDER.len());
                    keys.sort_by_key(|k| (rank(k), k.as_str()));
                    let mut out = s.serialize_map(Some(keys.len()))?;
                    for k in keys {
                        out.serialize_entry(k, &Ordered(&map[k]))?;
                    }
                    out.end()
                }
                Value::Array(items) => s.collect_seq(items.iter().map(Ordered)),
                other => other.serialize(s),
            }
        }
    }
    let mut text = serde_json::to_string_pretty(&Ordered(value)).unwrap();
    text.push('\n');
    text
}

/// The Point feature of `location`.
fn marker<'a>(readings: &'a mut Value, location: &str) -> &'a mut Value {
    readings["features"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|f| f["properties"]["location"] == location)
        .unwrap()
}

/// Index of the first line at or after the middle with no read and not next
/// to one that reads (so editing it leaves every read alone).
fn quiet_line(f: &Fixture) -> usize {
    let n = f.lines.len();
    (n / 2..n - 1)
        .find(|&i| {
            f.lines[i].read.is_none()
                && f.lines[i - 1].read.is_none()
                && f.lines[i + 1].read.is_none()
        })
        .expect("a line with no read")
}

fn cases(source: &SampleSource, world: &World, date: NaiveDate, edge_sensor: usize) -> Vec<Case> {
    let flight = base_flight(world, START);
    let base = Fixture::from_flight(&flight, world);
    let all = vec![true; world.sensors().len()];
    let good = pretty(&base.readings(world, &all));
    // Our renderer must say what the real writer says.
    let mut real_fp = Vec::new();
    write_flightpath(&mut real_fp, &flight, world).unwrap();
    let mut real_rd = Vec::new();
    write_readings(&mut real_rd, &flight, world).unwrap();
    let real_fp = String::from_utf8(real_fp).unwrap();
    let real_rd = String::from_utf8(real_rd).unwrap();
    assert_eq!(real_fp, base.flightpath());
    assert_eq!(real_rd, good);
    println!("base flight: {} moves from {START:?} on {date}", base.lines.len());

    let mut cases = Vec::new();
    let mut add = |name: &'static str,
                   description: String,
                   fixture: &Fixture,
                   flightpath: Option<String>,
                   readings: Option<String>,
                   rules: &[&'static str],
                   warnings: &[&'static str],
                   complete: bool| {
        cases.push(Case {
            name,
            description,
            start: fixture.start,
            flightpath: flightpath.unwrap_or_else(|| fixture.flightpath()),
            readings,
            rules: rules.to_vec(),
            warnings: warnings.to_vec(),
            complete,
        });
    };
    // A fixture's own map, with every legal read counted.
    let map = |f: &Fixture| pretty(&f.readings(world, &f.visited(world)));

    add(
        "valid",
        "the base flight, as the report writers render it: legal and complete".into(),
        &base,
        Some(real_fp.clone()),
        Some(real_rd.clone()),
        &[],
        &[],
        true,
    );

    // -- geometry of the moves
    let (k, path) = find_detour(world, &base, 3, &|from, to| {
        only_crossing(world, from, to).is_some_and(|z| {
            let edges = crossed_edges(world, z, from, to);
            let n = world.zones()[z].polygon.vertices().len();
            edges.len() == 2 && (edges[1] - edges[0] == 1 || edges[1] - edges[0] == n - 1)
        })
    });
    let mut f = base.clone();
    f.out_and_back(k, &path, None, None);
    add(
        "clipped-corner",
        format!(
            "{}, a detour whose last move (and its retrace) cuts across a building corner, both \
             ends outside",
            after(k)
        ),
        &f,
        None,
        Some(map(&f)),
        &["no-fly-zone"],
        &[],
        true,
    );

    let (k, path) = find_detour(world, &base, 3, &|from, to| {
        only_crossing(world, from, to).is_some_and(|z| {
            let edges = crossed_edges(world, z, from, to);
            let n = world.zones()[z].polygon.vertices().len();
            edges.len() >= 2
                && edges.windows(2).all(|w| w[1] - w[0] > 1)
                && edges[edges.len() - 1] - edges[0] != n - 1
        })
    });
    let mut f = base.clone();
    f.out_and_back(k, &path, None, None);
    add(
        "through-zone",
        format!(
            "{}, a detour whose last move passes right through a building (two non-adjacent \
             walls), both ends outside",
            after(k)
        ),
        &f,
        None,
        Some(map(&f)),
        &["no-fly-zone"],
        &[],
        true,
    );

    let (k, path) = find_detour(world, &base, 3, &|from, to| {
        let zones = world.zones();
        let inside: Vec<usize> = (0..zones.len())
            .filter(|&z| {
                zones[z].polygon.contains_interior(to) && !zones[z].polygon.on_boundary(to)
            })
            .collect();
        inside.len() == 1
            && zones.iter().filter(|z| z.polygon.touches_segment(from, to)).count() == 1
            && world.area().contains_strictly(to)
    });
    let mut f = base.clone();
    f.out_and_back(k, &path, None, None);
    add(
        "ends-in-zone",
        format!("{}, a detour whose last move ends inside a building", after(k)),
        &f,
        None,
        Some(map(&f)),
        &["no-fly-zone"],
        &[],
        true,
    );

    let (k, path) = find_detour(world, &base, 4, &|from, to| {
        let area = world.area().bbox();
        let outside = !(area.min_x + 1e-6 < to.x
            && to.x < area.max_x - 1e-6
            && area.min_y + 1e-6 < to.y
            && to.y < area.max_y - 1e-6);
        outside && world.zones().iter().all(|z| !z.polygon.touches_segment(from, to))
    });
    let mut f = base.clone();
    f.out_and_back(k, &path, None, None);
    add(
        "leaves-confinement",
        format!("{}, a detour whose last move ends outside the confinement area", after(k)),
        &f,
        None,
        Some(map(&f)),
        &["confinement"],
        &[],
        true,
    );

    let up = ((TOP_EDGE - START.y) / MOVE_LENGTH).round() as usize;
    let mut f = base.clone();
    f.out_and_back(0, &vec![90; up], Some(Point::new(START.x, TOP_EDGE)), None);
    assert_eq!(f.lines[up - 1].to.y, 55.946233);
    add(
        "ends-on-edge",
        format!(
            "first {up} moves north, the last ending exactly on the edge latitude 55.946233 \
             (outside: the area is open), then back"
        ),
        &f,
        None,
        Some(map(&f)),
        &["confinement"],
        &[],
        true,
    );

    // -- headings and lengths
    let mut f = base.clone();
    let east = f
        .lines
        .iter()
        .position(|l| l.angle == 0 && l.read.is_some())
        .or_else(|| f.lines.iter().position(|l| l.angle == 0));
    let description = match east {
        Some(i) => {
            f.lines[i].angle = 360;
            format!("line {} has heading 0 written as 360 (same end point)", i + 1)
        }
        None => {
            let k = (0..f.lines.len())
                .find(|&k| world.move_is_legal(f.position(k), step(f.position(k), 0)))
                .unwrap();
            f.out_and_back(k, &[0], None, None);
            f.lines[k].angle = 360;
            format!("{}, a move east written with heading 360, and back", after(k))
        }
    };
    add("heading-360", description, &f, None, Some(map(&f)), &["angle"], &[], true);

    let mut f = base.clone();
    let k = (0..f.lines.len())
        .find(|&k| world.move_is_legal(f.position(k), step(f.position(k), 15)))
        .unwrap();
    f.out_and_back(k, &[15], None, None);
    add(
        "heading-15",
        format!(
            "{}, a move with heading 15 and its end point, then back with heading 195",
            after(k)
        ),
        &f,
        None,
        Some(map(&f)),
        &["angle"],
        &[],
        true,
    );

    let mut f = base.clone();
    let i = (1..f.lines.len() - 1)
        .find(|&i| {
            f.lines[i].read.as_deref().is_some_and(|name| {
                let s = world.sensors()[world.sensor_index(name).unwrap()].position;
                f.lines[i].to.dist(s) < READ_RANGE - 1e-7
            })
        })
        .unwrap();
    let l = &f.lines[i];
    let longer = Point::new(
        l.from.x + (l.to.x - l.from.x) * (0.00030001 / 0.0003),
        l.from.y + (l.to.y - l.from.y) * (0.00030001 / 0.0003),
    );
    f.lines[i].to = longer;
    f.lines[i + 1].from = longer;
    add(
        "wrong-move-length",
        format!(
            "line {} (which reads a sensor) is 0.00030001 long, and line {} starts where it ends",
            i + 1,
            i + 2
        ),
        &f,
        None,
        Some(map(&f)),
        &["endpoint"],
        &[],
        true,
    );

    // -- the sequence of lines
    let mut moved = base.clone();
    moved.start.y += 1e-9;
    add(
        "wrong-start",
        "the valid files, checked against a start 1e-9 north of where line 1 starts".into(),
        &moved,
        Some(base.flightpath()),
        Some(good.clone()),
        &["start"],
        &[],
        true,
    );

    let mut f = base.clone();
    let i = (1..f.lines.len()).find(|&i| f.lines[i].read.is_some()).unwrap();
    f.lines[i].from.x += 1e-11;
    add(
        "discontinuity",
        format!(
            "line {} (which reads a sensor: the read still counts) starts 1e-11 east of where \
             line {i} ended",
            i + 1
        ),
        &f,
        None,
        Some(map(&f)),
        &["continuity"],
        &[],
        true,
    );

    let q = quiet_line(&base);
    let mut f = base.clone();
    f.lines.remove(q);
    let numbered: String = base
        .flightpath()
        .lines()
        .enumerate()
        .filter(|&(i, _)| i != q)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    add(
        "missing-line",
        format!("line {} is missing (the others keep their numbers)", q + 1),
        &f,
        Some(numbered),
        Some(map(&f)),
        &["sequence", "continuity"],
        &[],
        true,
    );

    let text = base.flightpath();
    let duplicated: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == q {
                format!("{}{}\n", q, &l[l.find(',').unwrap()..])
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    add(
        "duplicate-line-number",
        format!("line {} is numbered {q}, like the line before", q + 1),
        &base,
        Some(duplicated),
        Some(good.clone()),
        &["sequence"],
        &[],
        true,
    );

    let mut f = base.clone();
    f.pad(world, base.lines.len(), MAX_MOVES + 1 - base.lines.len());
    add(
        "too-many-moves",
        format!(
            "{} legal moves out and back appended after the return: 151 moves",
            MAX_MOVES + 1 - base.lines.len()
        ),
        &f,
        None,
        Some(map(&f)),
        &["too-many-moves"],
        &[],
        true,
    );

    let mut f = base.clone();
    f.pad(world, base.lines.len(), MAX_MOVES - base.lines.len());
    add(
        "valid-150-moves",
        "legal moves appended after the return up to exactly 150 moves: legal".into(),
        &f,
        None,
        Some(map(&f)),
        &[],
        &[],
        true,
    );

    let last_read = base.lines.iter().rposition(|l| l.read.is_some()).unwrap() + 1;
    let mut f = base.clone();
    let extra = MAX_MOVES + 1 - last_read;
    f.pad(world, 0, extra);
    add(
        "reads-beyond-150",
        format!(
            "{extra} moves inserted at the start push the last read to line 151, where reads no \
             longer count; the map shows that sensor unvisited"
        ),
        &f,
        None,
        Some(map(&f)),
        &["too-many-moves"],
        &[],
        false,
    );

    let mut f = base.clone();
    let end = f.position(f.lines.len());
    let h = (0..36)
        .map(|i| i * 10)
        .filter(|&h| world.move_is_legal(end, step(end, h)))
        .max_by(|&a, &b| step(end, a).dist(START).total_cmp(&step(end, b).dist(START)))
        .unwrap();
    f.lines.push(Line { from: end, angle: h, to: step(end, h), read: None });
    assert!(f.position(f.lines.len()).dist(START) > RETURN_RANGE + 1e-6);
    add(
        "not-returned",
        "one more legal move after the return ends too far from the start: legal but incomplete"
            .into(),
        &f,
        None,
        Some(map(&f)),
        &[],
        &[],
        false,
    );

    // -- sensor names and reads
    let q2 = quiet_line(&base);
    let stranger = source
        .pool()
        .iter()
        .find(|s| world.sensor_index(&s.location).is_none())
        .unwrap()
        .location
        .clone();
    let mut f = base.clone();
    f.lines[q2].read = Some(stranger.clone());
    add(
        "unknown-w3w",
        format!("line {} reads {stranger}, a sample sensor that is not on this day's list", q2 + 1),
        &f,
        None,
        Some(good.clone()),
        &["w3w"],
        &[],
        true,
    );

    let mut f = base.clone();
    let at = f.lines[q2].to;
    let far = world
        .sensors()
        .iter()
        .max_by(|a, b| a.position.dist(at).total_cmp(&b.position.dist(at)))
        .unwrap()
        .location
        .clone();
    f.lines[q2].read = Some(far.clone());
    add(
        "read-out-of-range",
        format!("line {} reads {far}, the sensor farthest from it", q2 + 1),
        &f,
        None,
        Some(good.clone()),
        &["read-range"],
        &[],
        true,
    );

    // Reads on the circle of radius 0.0002: from a start 0.0005 south of a
    // sensor, fly one move north to the double latitude just outside (or
    // just inside) the circle. Subtracting two doubles this close is exact,
    // and the double 0.0002 lies above 2/10000 while its predecessor lies
    // below, so "distance ≥ 2/10000" is "s.y - y ≥ 0.0002" in doubles.
    let (sensor, circle_start, y) = world
        .sensors()
        .iter()
        .find_map(|s| {
            let p = s.position;
            let mut y = p.y - READ_RANGE;
            while p.y - y < READ_RANGE {
                y = f64::from_bits(y.to_bits() - 1);
            }
            while p.y - f64::from_bits(y.to_bits() + 1) >= READ_RANGE {
                y = f64::from_bits(y.to_bits() + 1);
            }
            let start = Point::new(p.x, y - MOVE_LENGTH);
            let free =
                world.position_is_free(start) && world.move_is_legal(start, Point::new(p.x, y));
            free.then_some((s, start, y))
        })
        .unwrap();
    let circle = Fixture::from_flight(&base_flight(world, circle_start), world);
    for (name, y, rules, warnings, what) in [
        (
            "read-at-range",
            y,
            &["read-range"][..],
            &["borderline"][..],
            "the largest double latitude whose exact distance to it is still >= 0.0002: out of \
             range",
        ),
        (
            "read-just-inside",
            f64::from_bits(y.to_bits() + 1),
            &[][..],
            &["borderline", "read-twice"][..],
            "one double further north, just inside 0.0002: a legal read (read again later)",
        ),
    ] {
        let mut f = circle.clone();
        f.out_and_back(0, &[90], Some(Point::new(sensor.position.x, y)), Some(&sensor.location));
        add(
            name,
            format!("own start 0.0005 south of {}; move 1 reads it from {what}", sensor.location),
            &f,
            None,
            Some(map(&f)),
            rules,
            warnings,
            true,
        );
    }

    // -- the map
    let edge = &world.sensors()[edge_sensor];
    let Marker::Band(band) = edge.marker(true) else { unreachable!("a band edge reading") };
    let below = Marker::Band(band - 1).colour();
    let mut rd = base.readings(world, &all);
    let p = &mut marker(&mut rd, &edge.location)["properties"];
    p["rgb-string"] = below.into();
    p["marker-color"] = below.into();
    let Reading::Value(value) = edge.reading else { unreachable!() };
    add(
        "wrong-colour-band-edge",
        format!(
            "{} reads exactly {value} but is coloured {below}, the band below (symbol kept)",
            edge.location
        ),
        &base,
        None,
        Some(pretty(&rd)),
        &["marker-color"],
        &[],
        true,
    );

    let mut f = base.clone();
    let i = f
        .lines
        .iter()
        .position(|l| {
            l.read
                .as_deref()
                .is_some_and(|n| !world.sensors()[world.sensor_index(n).unwrap()].low_battery())
        })
        .unwrap();
    let skipped = f.lines[i].read.take().unwrap();
    let mut rd = f.readings(world, &f.visited(world));
    marker(&mut rd, &skipped)["properties"]["marker-symbol"] = "lighthouse".into();
    add(
        "symbol-on-unvisited",
        format!(
            "line {} no longer reads {skipped}; its marker is grey but has a marker-symbol",
            i + 1
        ),
        &f,
        None,
        Some(pretty(&rd)),
        &["marker-symbol"],
        &[],
        false,
    );

    let low = world.sensors().iter().find(|s| s.low_battery()).unwrap();
    let mut rd = base.readings(world, &all);
    let p = &mut marker(&mut rd, &low.location)["properties"];
    p["rgb-string"] = "#aaaaaa".into();
    p["marker-color"] = "#aaaaaa".into();
    p.as_object_mut().unwrap().remove("marker-symbol");
    add(
        "low-battery-not-cross",
        format!(
            "{} (battery {}) was visited but is drawn grey without a symbol instead of a black \
             cross",
            low.location, low.battery
        ),
        &base,
        None,
        Some(pretty(&rd)),
        &["marker-color", "marker-symbol"],
        &[],
        true,
    );

    let first = &world.sensors()[0];
    let mut rd = base.readings(world, &all);
    rd["features"].as_array_mut().unwrap().remove(0);
    add(
        "missing-marker",
        format!("no Point for {}", first.location),
        &base,
        None,
        Some(pretty(&rd)),
        &["marker-count", "marker-location"],
        &[],
        true,
    );

    let mut rd = base.readings(world, &all);
    let (x, y) = (START.x, START.y);
    rd["features"].as_array_mut().unwrap().push(json!({
        "type": "Feature",
        "geometry": {
            "type": "Polygon",
            "coordinates": [[[x, y], [x + 1e-4, y], [x, y + 1e-4], [x, y]]],
        },
        "properties": {"fill": "#ff0000"},
    }));
    add(
        "extra-feature",
        "a Polygon feature besides the markers and the LineString".into(),
        &base,
        None,
        Some(pretty(&rd)),
        &["extra-feature"],
        &[],
        true,
    );

    let mut rd = base.readings(world, &all);
    marker(&mut rd, &first.location)["geometry"]["coordinates"] =
        json!([first.position.y, first.position.x]);
    add(
        "swapped-point",
        format!("the Point of {} is [lat, lng]", first.location),
        &base,
        None,
        Some(pretty(&rd)),
        &["marker-coordinates"],
        &[],
        true,
    );

    let mut rd = base.readings(world, &all);
    let k = base.lines.len() / 2;
    let features = rd["features"].as_array_mut().unwrap();
    let p = &mut features.last_mut().unwrap()["geometry"]["coordinates"][k][0];
    *p = (p.as_f64().unwrap() + 1e-9).into();
    add(
        "linestring-differs",
        format!("LineString position {k} is 1e-9 east of the flightpath's"),
        &base,
        None,
        Some(pretty(&rd)),
        &["linestring"],
        &[],
        true,
    );

    let location = format!("\"location\": \"{}\",", first.location);
    let line = good.lines().find(|l| l.trim_start().starts_with(&location)).unwrap();
    let dup = good.replacen(line, &format!("{line}\n{line}"), 1);
    add(
        "duplicate-json-key",
        format!("the properties of {} name \"location\" twice (same value)", first.location),
        &base,
        None,
        Some(dup),
        &["readings-json"],
        &[],
        true,
    );

    add(
        "truncated-json",
        "the readings file is cut off halfway".into(),
        &base,
        None,
        Some(good[..good.len() / 2].to_string()),
        &["readings-json"],
        &[],
        true,
    );

    let mut rd = base.readings(world, &all);
    rd["type"] = "featurecollection".into();
    add(
        "not-feature-collection",
        "the top-level type is \"featurecollection\" (wrong case)".into(),
        &base,
        None,
        Some(pretty(&rd)),
        &["readings-structure"],
        &[],
        true,
    );

    // -- the text of the move log
    let text = base.flightpath();
    add(
        "crlf",
        "CRLF line ends: every line is a format error, so nothing is read and the (otherwise \
         valid) map's markers are all wrong"
            .into(),
        &base,
        Some(text.replace('\n', "\r\n")),
        Some(good.clone()),
        &["format", "marker-color", "marker-symbol"],
        &[],
        false,
    );
    let edit_line = |i: usize, edit: &dyn Fn(&str) -> String| -> String {
        text.lines()
            .enumerate()
            .map(|(n, l)| if n == i { format!("{}\n", edit(l)) } else { format!("{l}\n") })
            .collect()
    };
    add(
        "space-in-line",
        format!("line {} has a space after its first comma", q + 1),
        &base,
        Some(edit_line(q, &|l| l.replacen(',', ", ", 1))),
        Some(good.clone()),
        &["format"],
        &[],
        true,
    );
    add(
        "quoted-location",
        format!("line {} writes its location as \"null\" in quotes", q + 1),
        &base,
        Some(edit_line(q, &|l| l.replace(",null", ",\"null\""))),
        Some(good.clone()),
        &["format"],
        &[],
        true,
    );
    let lines: Vec<&str> = text.lines().collect();
    let blank = format!("{}\n\n{}\n", lines[..q].join("\n"), lines[q..].join("\n"));
    add(
        "blank-line",
        format!("an empty line before line {}", q + 1),
        &base,
        Some(blank),
        Some(good.clone()),
        &["blank-line"],
        &[],
        true,
    );
    add(
        "header-line",
        "a header line before move 1: a format error, and the LineString no longer lines up with \
         the file's lines"
            .into(),
        &base,
        Some(format!("n,lng_before,lat_before,heading,lng_after,lat_after,location\n{text}")),
        Some(good.clone()),
        &["format", "linestring"],
        &[],
        true,
    );
    let empty = Fixture { start: START, lines: Vec::new() };
    add(
        "empty-flightpath",
        "an empty move log (and a map of an empty flight): a format error".into(),
        &empty,
        Some(String::new()),
        Some(map(&empty)),
        &["format"],
        &[],
        false,
    );
    add(
        "flightpath-only",
        "the valid move log with no readings file (only the flightpath rules are checked)".into(),
        &base,
        Some(real_fp),
        None,
        &[],
        &[],
        true,
    );
    cases
}

/// Where a detour inserted after `k` lines is, in words.
fn after(k: usize) -> String {
    if k == 0 {
        "at the start".into()
    } else {
        format!("after line {k}")
    }
}

/// Checks a case with `aqmaps::check` before it is written.
fn verify(case: &Case, world: &World) {
    let report = check_files(&case.flightpath, case.readings.as_deref(), world, case.start);
    let mut rules: Vec<&str> =
        report.violations.iter().chain(&report.bad_data).map(|i| i.rule).collect();
    rules.sort_unstable();
    rules.dedup();
    let mut want = case.rules.clone();
    want.sort_unstable();
    let mut warnings: Vec<&str> = report.warnings.iter().map(|i| i.rule).collect();
    warnings.sort_unstable();
    warnings.dedup();
    let mut want_warnings = case.warnings.clone();
    want_warnings.sort_unstable();
    assert_eq!((rules, warnings), (want, want_warnings), "case {}: {report:#?}", case.name);
    assert_eq!(report.complete(), case.complete, "case {}: {report:#?}", case.name);
}

fn write(out: &Path, date: NaiveDate, cases: &[Case]) {
    if out.exists() {
        assert!(
            out.join("cases.tsv").exists(),
            "{} does not look like a fixture directory",
            out.display()
        );
        std::fs::remove_dir_all(out).unwrap();
    }
    std::fs::create_dir_all(out).unwrap();
    // Keep the bytes exactly (the crlf case).
    std::fs::write(out.join(".gitattributes"), "* -text\n").unwrap();
    let mut tsv =
        String::from("# case\tdate\tstart_lat\tstart_lng\treadings\trules\twarnings\tcomplete\n");
    let mut table = String::new();
    let list = |rules: &[&str]| if rules.is_empty() { "-".to_string() } else { rules.join(",") };
    for case in cases {
        let dir = out.join(case.name);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(flightpath_name(date)), &case.flightpath).unwrap();
        if let Some(readings) = &case.readings {
            std::fs::write(dir.join(readings_name(date)), readings).unwrap();
        }
        let yes = |b: bool| if b { "yes" } else { "no" };
        writeln!(
            tsv,
            "{}\t{date}\t{}\t{}\t{}\t{}\t{}\t{}",
            case.name,
            case.start.y,
            case.start.x,
            yes(case.readings.is_some()),
            list(&case.rules),
            list(&case.warnings),
            yes(case.complete)
        )
        .unwrap();
        let rules =
            if case.rules.is_empty() { "none (legal)".to_string() } else { case.rules.join(", ") };
        let start = if case.start == START {
            String::new()
        } else {
            format!(" Start {}, {}.", case.start.y, case.start.x)
        };
        writeln!(
            table,
            "| `{}` | {rules} | {} | {}.{start} |",
            case.name,
            yes(case.complete),
            case.description
        )
        .unwrap();
    }
    std::fs::write(out.join("cases.tsv"), tsv).unwrap();
    let readme = format!(
        "# Broken output files\n\n\
         Generated by `cargo run --example make_broken_fixtures` \
         (examples/make_broken_fixtures.rs); do not edit by hand, regenerate and commit.\n\n\
         Every case is a directory with `{fp}` and (except `flightpath-only`) `{rd}` for the \
         **built-in sample world** on **{date}** (the first sample day with a sensor reading \
         exactly on a band edge), started at **lat {lat}, lng {lng}** unless the table says \
         otherwise. No real data is used. The base flight is legal and complete ({moves} moves): \
         a nearest-neighbour tour improved by 2-opt, flown with A* over the 36 headings through \
         `FlightBuilder`. Each other case changes one thing; \"detours\" fly a few moves away and \
         retrace them exactly, so the rest of the flight is unchanged.\n\n\
         `cases.tsv` lists, per case, the date, start, whether a readings file is given, the rule \
         ids that must fire (violations and bad data), the warnings that must fire and whether \
         the flight is complete (all sensors read and returned). `tests/it/check.rs` asserts that \
         `aqmaps::check` fires exactly those and agrees with `../shared/tools/validate.py` on \
         every case.\n\n\
         | case | rules broken | complete | what is wrong |\n|---|---|---|---|\n{table}",
        fp = flightpath_name(date),
        rd = readings_name(date),
        date = date.format("%Y-%m-%d (%d/%m/%Y)"),
        lat = START.y,
        lng = START.x,
        moves = cases[0].flightpath.lines().count(),
    );
    std::fs::write(out.join("README.md"), readme).unwrap();
}
