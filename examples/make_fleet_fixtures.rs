//! Writes `tests/fixtures/fleet/`: a small fleet world (`world.geojson`)
//! and plan directories for it, one legal and complete, the others each
//! breaking one rule of `FLEET.md` (or raising one warning), plus
//! `cases.tsv` (what each case must trigger) and `README.md`.
//!
//! Run `cargo run --example make_fleet_fixtures` and commit the output.
//!
//! The world, in move lengths (0.00025°) from (-3.20, 55.93): an L-shaped
//! (concave) area with a notch above x > 30, y > 24; two depots; a box zone
//! with a sensor inside it; a thin-walled courtyard (a zone with a hole)
//! with a sensor inside the hole, read across the wall; a MultiPolygon of
//! two boxes with a gap between them; a triangle; a sensor in the notch
//! (outside the area) and one farther than a sortie can reach; its own
//! rules (moves of 0.00025, reads within 0.00015, return within 0.00025,
//! at most 64 moves). The valid plan flies four sorties, two from each
//! depot, leg by leg with an A* search over the 36 headings through
//! `FlightBuilder`. Every other case changes one thing, mostly with
//! "out and back" detours that retrace their moves exactly, so the rest of
//! the plan is unchanged; its map and summary are rebuilt from its sorties
//! (what counts as read follows the referee), so only the broken rule fires.
//! Each case is checked with `aqmaps::check::check_plan` before it is
//! written; `tests/it/fleet_check.rs` then compares that checker with
//! `../shared/tools/validate_fleet.py` on every case.

use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap, HashSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use aqmaps::check::{check_plan, PlanFiles};
use aqmaps::flight::FlightBuilder;
use aqmaps::geometry::Heading;
use aqmaps::geometry::Point;
use aqmaps::source::parse_world;
use aqmaps::world::World;
use serde_json::{json, Value};

/// The unit of the world's layout: one move.
const U: f64 = 0.00025;
const ORIGIN: (f64, f64) = (-3.20, 55.93);
const MAX_MOVES: usize = 64;
const READ_RANGE: f64 = 0.00015;

/// A position given in moves from the origin.
fn at(x: f64, y: f64) -> Point {
    Point::new(ORIGIN.0 + x * U, ORIGIN.1 + y * U)
}

fn pos(p: Point) -> Value {
    json!([p.x, p.y])
}

/// A closed ring through the given points (in moves).
fn ring(points: &[(f64, f64)]) -> Value {
    let mut v: Vec<Value> = points.iter().map(|&(x, y)| pos(at(x, y))).collect();
    v.push(v[0].clone());
    Value::Array(v)
}

fn boxed(x0: f64, y0: f64, x1: f64, y1: f64) -> Value {
    ring(&[(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
}

/// (location, (x, y) in moves, battery, reading).
const SENSORS: [(&str, (f64, f64), f64, &str); 13] = [
    ("s.alpha", (5.0, 4.0), 80.0, "20.5"),
    ("s.golf", (3.0, 16.0), 50.0, "NaN"),
    ("s.foxtrot", (12.0, 20.0), 5.0, "77"),
    ("s.echo", (25.0, 10.0), 60.0, "255.5"),
    ("s.india", (28.8, 22.8), 40.0, "100"),
    ("s.bravo", (19.0, 17.0), 50.0, "140"),
    ("s.charlie", (4.0, 42.0), 90.0, "33"),
    ("s.delta", (7.0, 33.7), 70.0, "64"),
    ("s.hotel", (20.0, 44.0), 55.0, "200"),
    ("s.kilo", (16.0, 54.0), 8.0, "null"),
    ("s.inzone", (16.0, 14.0), 75.0, "12"),
    ("s.outside", (45.0, 45.0), 75.0, "12"),
    ("s.far", (56.0, 4.0), 75.0, "12"),
];
/// The sensors no sortie can read, with the referee's proof.
const UNREACHABLE: [&str; 3] = ["s.inzone", "s.outside", "s.far"];
/// (name, position in moves).
const DEPOTS: [(&str, (f64, f64)); 2] = [("west", (8.0, 8.0)), ("north", (8.0, 46.0))];
/// The valid plan: per sortie, its depot and the sensors it reads, in order.
const SORTIES: [(usize, &[&str]); 4] = [
    (0, &["s.alpha", "s.golf", "s.foxtrot"]),
    (0, &["s.echo", "s.india", "s.bravo"]),
    (1, &["s.charlie", "s.delta"]),
    (1, &["s.hotel", "s.kilo"]),
];

fn world_json() -> Value {
    let feature = |props: Value, geometry: Value| json!({"type": "Feature", "properties": props, "geometry": geometry});
    let mut features = vec![
        feature(
            json!({"kind": "area", "name": "fixture town"}),
            json!({"type": "Polygon", "coordinates": [ring(&[
                (0.0, 0.0), (60.0, 0.0), (60.0, 24.0), (30.0, 24.0), (30.0, 60.0), (0.0, 60.0)
            ])]}),
        ),
        feature(
            json!({"kind": "no-fly", "name": "block"}),
            json!({"type": "Polygon", "coordinates": [boxed(14.0, 12.0, 18.0, 16.0)]}),
        ),
        feature(
            json!({"kind": "no-fly", "name": "court"}),
            json!({"type": "Polygon", "coordinates": [
                boxed(2.0, 26.0, 12.0, 34.0),
                // The hole, clockwise: not part of the zone.
                ring(&[(2.2, 26.2), (2.2, 33.8), (11.8, 33.8), (11.8, 26.2)]),
            ]}),
        ),
        feature(
            json!({"kind": "no-fly", "name": "twins"}),
            json!({"type": "MultiPolygon", "coordinates": [
                [boxed(20.0, 4.0, 22.0, 9.0)],
                [boxed(20.0, 11.0, 22.0, 16.0)],
            ]}),
        ),
        feature(
            json!({"kind": "no-fly", "name": "wedge"}),
            json!({"type": "Polygon", "coordinates": [ring(&[(14.0, 40.0), (18.0, 42.0), (14.0, 44.0)])]}),
        ),
        feature(
            json!({"kind": "note", "text": "features of other kinds are ignored"}),
            json!({"type": "Point", "coordinates": pos(at(1.0, 1.0))}),
        ),
    ];
    for (location, (x, y), battery, reading) in SENSORS {
        features.push(feature(
            json!({"kind": "sensor", "location": location, "battery": battery, "reading": reading}),
            json!({"type": "Point", "coordinates": pos(at(x, y))}),
        ));
    }
    for (name, (x, y)) in DEPOTS {
        features.push(feature(
            json!({"kind": "depot", "name": name}),
            json!({"type": "Point", "coordinates": pos(at(x, y))}),
        ));
    }
    json!({
        "type": "FeatureCollection",
        "aqmaps": {
            "name": "fixture town",
            "move_length": 0.00025,
            "read_range": 0.00015,
            "return_range": 0.00025,
            "max_moves": MAX_MOVES,
        },
        "features": features,
    })
}

// ---------------------------------------------------------------------------------------------
// Sorties as editable lines
// ---------------------------------------------------------------------------------------------

/// One line of a sortie file, editable (any angle, any end point).
#[derive(Clone, Debug)]
struct Line {
    from: Point,
    angle: i64,
    to: Point,
    read: Option<String>,
}

#[derive(Clone, Debug)]
struct Sortie {
    depot: usize,
    lines: Vec<Line>,
}

/// A plan as a model: its map and summary are derived from the sorties.
#[derive(Clone, Debug)]
struct Plan {
    sorties: Vec<Sortie>,
    unreachable: Vec<String>,
    lower_bound: Option<usize>,
}

/// `from + L·(cos a, sin a)`, as the referees compute it.
fn step(from: Point, angle: i64) -> Point {
    let t = (angle as f64).to_radians();
    Point::new(from.x + U * t.cos(), from.y + U * t.sin())
}

impl Sortie {
    fn position(&self, world: &World, k: usize) -> Point {
        if k == 0 {
            world.depots()[self.depot].position
        } else {
            self.lines[k - 1].to
        }
    }

    fn text(&self) -> String {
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

    /// Inserts, after line `k`, a detour that flies `headings` and retraces
    /// them exactly; the last outward end may be moved to `last_end`.
    fn out_and_back(&mut self, world: &World, k: usize, headings: &[i64], last_end: Option<Point>) {
        let mut at = vec![self.position(world, k)];
        let mut detour = Vec::new();
        for (n, &h) in headings.iter().enumerate() {
            let from = *at.last().unwrap();
            let last = n + 1 == headings.len();
            let to = if last { last_end.unwrap_or(step(from, h)) } else { step(from, h) };
            detour.push(Line { from, angle: h, to, read: None });
            at.push(to);
        }
        for (n, &h) in headings.iter().enumerate().rev() {
            detour.push(Line { from: at[n + 1], angle: (h + 180) % 360, to: at[n], read: None });
        }
        self.lines.splice(k..k, detour);
    }
}

impl Plan {
    /// Per sensor, (sortie, line) of the read that counts, as the referee
    /// decides: a read within range after a move that left the depot, on
    /// one of the first `MAX_MOVES` lines, first in plan order.
    fn visited(&self, world: &World) -> Vec<Option<(usize, usize)>> {
        let mut visited = vec![None; world.sensors().len()];
        for (s, sortie) in self.sorties.iter().enumerate() {
            let mut moved = false;
            for (n, l) in sortie.lines.iter().enumerate().take(MAX_MOVES) {
                moved |= l.to != l.from;
                let Some(i) = l.read.as_deref().and_then(|name| world.sensor_index(name)) else {
                    continue;
                };
                if moved
                    && visited[i].is_none()
                    && l.to.dist(world.sensors()[i].position) < READ_RANGE
                {
                    visited[i] = Some((s, n));
                }
            }
        }
        visited
    }

    fn readings(&self, world: &World) -> Value {
        let visited = self.visited(world);
        let mut features: Vec<Value> = world
            .sensors()
            .iter()
            .zip(&visited)
            .map(|(s, v)| {
                let marker = s.marker(v.is_some());
                let mut properties = json!({
                    "location": s.location,
                    "rgb-string": marker.colour(),
                    "marker-color": marker.colour(),
                });
                if let Some(symbol) = marker.symbol() {
                    properties["marker-symbol"] = symbol.into();
                }
                json!({"type": "Feature", "properties": properties,
                       "geometry": {"type": "Point", "coordinates": pos(s.position)}})
            })
            .collect();
        for (k, sortie) in self.sorties.iter().enumerate() {
            let line: Vec<Value> =
                (0..=sortie.lines.len()).map(|n| pos(sortie.position(world, n))).collect();
            features.push(json!({
                "type": "Feature",
                "properties": {"sortie": k + 1, "depot": world.depots()[sortie.depot].name},
                "geometry": {"type": "LineString", "coordinates": line},
            }));
        }
        json!({"type": "FeatureCollection", "features": features})
    }

    fn summary(&self, world: &World) -> Value {
        let entries: Vec<Value> = self
            .sorties
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let named: Vec<&str> = s.lines.iter().filter_map(|l| l.read.as_deref()).collect();
                json!({"file": format!("sortie-{}.txt", k + 1),
                       "depot": world.depots()[s.depot].name,
                       "moves": s.lines.len(),
                       "sensors": named})
            })
            .collect();
        json!({
            "sorties": entries,
            "total_moves": self.sorties.iter().map(|s| s.lines.len()).sum::<usize>(),
            "sensors": world.sensors().len(),
            "sensors_read": self.visited(world).iter().flatten().count(),
            "unreachable": self.unreachable,
            "lower_bound": self.lower_bound,
        })
    }

    /// The plan directory's files.
    fn files(&self, world: &World) -> BTreeMap<String, String> {
        let mut files = BTreeMap::new();
        for (k, s) in self.sorties.iter().enumerate() {
            files.insert(format!("sortie-{}.txt", k + 1), s.text());
        }
        files.insert("readings.geojson".into(), map_text(&self.readings(world)));
        files.insert("plan.json".into(), pretty(&self.summary(world)));
        files
    }
}

/// A map as a planner might write it: one feature per line.
fn map_text(v: &Value) -> String {
    let mut top = v.as_object().unwrap().clone();
    let Some(Value::Array(features)) = top.remove("features") else {
        return pretty(v);
    };
    let head = serde_json::to_string(&top).unwrap();
    let lines: Vec<String> = features.iter().map(|f| f.to_string()).collect();
    let comma = if top.is_empty() { "" } else { "," };
    format!("{}{comma}\"features\":[\n{}\n]}}\n", &head[..head.len() - 1], lines.join(",\n"))
}

fn pretty(v: &Value) -> String {
    let mut text = serde_json::to_string_pretty(v).unwrap();
    text.push('\n');
    text
}

// ---------------------------------------------------------------------------------------------
// The valid plan, flown leg by leg
// ---------------------------------------------------------------------------------------------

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
            let estimate = (q.dist(target) - radius).max(0.0) / U;
            heap.push(Reverse((((f64::from(g + 1) + estimate) * 1e6) as u64, g + 1, j)));
        }
    }
    None
}

fn fly(world: &World, depot: usize, reads: &[&str]) -> Sortie {
    let start = world.depots()[depot].position;
    let rules = world.rules();
    let mut b = FlightBuilder::new(world, start).expect("depots are free");
    for name in reads {
        let i = world.sensor_index(name).expect("a sensor of the world");
        let target = world.sensors()[i].position;
        let path =
            leg(world, b.position(), target, READ_RANGE, &|q| rules.in_read_range(q, target))
                .unwrap_or_else(|| panic!("no path to {name}"));
        let last = path.len() - 1;
        for (k, &h) in path.iter().enumerate() {
            b.step(h, (k == last).then_some(i)).expect("A* takes legal steps");
        }
    }
    let path =
        leg(world, b.position(), start, rules.return_range(), &|q| rules.in_return_range(q, start))
            .expect("a path home");
    for h in path {
        b.step(h, None).expect("A* takes legal steps");
    }
    let flight = b.finish();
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
    Sortie { depot, lines }
}

/// The first detour (fewest moves, earliest place in the plan) of
/// `depth - 1` legal moves followed by a move `from -> to` with
/// `wanted(from, to)`: (sortie, after line, headings).
fn find_detour(
    world: &World,
    plan: &Plan,
    max_depth: usize,
    wanted: &dyn Fn(Point, Point) -> bool,
) -> (usize, usize, Vec<i64>) {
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
        for (s, sortie) in plan.sorties.iter().enumerate() {
            // Room for the detour within the move limit.
            if sortie.lines.len() + 2 * depth > MAX_MOVES {
                continue;
            }
            for k in 0..=sortie.lines.len() {
                let mut path = Vec::new();
                if search(world, sortie.position(world, k), depth, &mut path, wanted) {
                    return (s, k, path);
                }
            }
        }
    }
    panic!("no detour found within {max_depth} moves");
}

/// A line of sortie `s` at or after the middle that reads nothing and is
/// not next to a line that reads.
fn quiet_line(plan: &Plan, s: usize) -> usize {
    let lines = &plan.sorties[s].lines;
    (lines.len() / 2..lines.len() - 1)
        .find(|&i| {
            lines[i].read.is_none() && lines[i - 1].read.is_none() && lines[i + 1].read.is_none()
        })
        .expect("a quiet line")
}

// ---------------------------------------------------------------------------------------------
// The cases
// ---------------------------------------------------------------------------------------------

struct Case {
    name: &'static str,
    description: String,
    files: BTreeMap<String, String>,
    /// Rule ids of the issues it must trigger (none: legal and complete).
    rules: Vec<&'static str>,
    /// Rule ids of the warnings it must trigger.
    warnings: Vec<&'static str>,
}

impl Case {
    fn legal(&self) -> bool {
        self.rules.iter().all(|&r| r == "incomplete")
    }

    fn complete(&self) -> bool {
        !self.rules.contains(&"incomplete")
    }
}

/// Edits the parsed JSON of one file of `files`.
fn edit_json(files: &mut BTreeMap<String, String>, name: &str, edit: impl FnOnce(&mut Value)) {
    let mut v: Value = serde_json::from_str(&files[name]).unwrap();
    edit(&mut v);
    let text = if name == "readings.geojson" { map_text(&v) } else { pretty(&v) };
    files.insert(name.into(), text);
}

/// The Point feature of `location` in a map.
fn marker<'a>(map: &'a mut Value, location: &str) -> &'a mut Value {
    map["features"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|f| f["properties"]["location"] == location)
        .unwrap()
}

fn cases(world: &World) -> Vec<Case> {
    let sorties: Vec<Sortie> = SORTIES.iter().map(|&(d, reads)| fly(world, d, reads)).collect();
    for (k, s) in sorties.iter().enumerate() {
        println!("sortie {}: {} moves from {}", k + 1, s.lines.len(), world.depots()[s.depot].name);
        assert!(s.lines.len() + 8 <= MAX_MOVES, "sortie {} leaves no room for detours", k + 1);
    }
    let base = Plan {
        sorties,
        unreachable: UNREACHABLE.iter().map(|s| s.to_string()).collect(),
        lower_bound: None,
    };
    let good = base.files(world);
    let mut cases = Vec::new();
    let mut add = |name: &'static str,
                   description: &str,
                   files: BTreeMap<String, String>,
                   rules: &[&'static str],
                   warnings: &[&'static str]| {
        cases.push(Case {
            name,
            description: description.to_string(),
            files,
            rules: rules.to_vec(),
            warnings: warnings.to_vec(),
        });
    };
    let bad_data = "bad-data";

    add(
        "valid",
        "four sorties, two from each depot, reading every reachable sensor; the three \
         unreachable ones listed (s.golf has a good battery and no reading: bad data)",
        good.clone(),
        &[],
        &[bad_data],
    );

    // A fifth sortie of three moves ending one move (the return range) from
    // its depot, on the right side of the strict limit.
    let mut plan = base.clone();
    let depot = world.depots()[1].position;
    let h = (0..36)
        .map(|i| i * 10)
        .find(|&h| {
            let a = step(depot, h);
            let b = step(a, h);
            let c = step(b, (h + 180) % 360);
            strictly_within_return(c, depot)
                && world.move_is_legal(depot, a)
                && world.move_is_legal(a, b)
        })
        .expect("a heading that lands just inside");
    let mut s = Sortie { depot: 1, lines: Vec::new() };
    let mut p = depot;
    for angle in [h, h, (h + 180) % 360] {
        let q = step(p, angle);
        s.lines.push(Line { from: p, angle, to: q, read: None });
        p = q;
    }
    plan.sorties.push(s);
    let with_fifth = plan.files(world);
    add(
        "borderline",
        "a fifth sortie ends one move (= the return range) from its depot, just inside: legal, \
         with a borderline warning",
        plan.files(world),
        &[],
        &[bad_data, "borderline"],
    );

    // -- files
    let mut files = good.clone();
    edit_json(&mut files, "plan.json", |v| {
        let entries = v["sorties"].as_array_mut().unwrap();
        entries.push(json!({"file": "sortie-5.txt", "depot": "north", "moves": 2, "sensors": []}));
    });
    edit_json(&mut files, "readings.geojson", |v| {
        v["features"].as_array_mut().unwrap().push(json!({
            "type": "Feature", "properties": {"sortie": 5, "depot": "north"},
            "geometry": {"type": "LineString", "coordinates": [pos(depot), pos(depot)]}}));
    });
    add(
        "missing-sortie",
        "plan.json and the map list a fifth sortie, but sortie-5.txt is missing",
        files,
        &["missing-file"],
        &[bad_data],
    );
    let mut files = good.clone();
    files.remove("readings.geojson");
    add("missing-readings", "no readings.geojson", files, &["missing-file"], &[]);
    let mut files = good.clone();
    files.remove("plan.json");
    add(
        "missing-plan",
        "no plan.json: the sorties are those found, and no sensor is listed unreachable",
        files,
        &["missing-file", "incomplete"],
        &[bad_data],
    );
    let mut files = good.clone();
    let copy = files["sortie-1.txt"].clone();
    for name in ["sortie-0.txt", "sortie-01.txt", "sortie-7.txt", "sortie-x.txt"] {
        files.insert(name.into(), copy.clone());
    }
    add(
        "stray-file",
        "copies of sortie-1.txt as sortie-0.txt, sortie-01.txt, sortie-7.txt and sortie-x.txt",
        files,
        &["stray-file"],
        &[bad_data],
    );

    // -- the line grammar
    let k = quiet_line(&base, 1);
    let mut files = good.clone();
    let edit_line =
        |files: &mut BTreeMap<String, String>, name: &str, k: usize, f: &dyn Fn(&str) -> String| {
            let text: String = files[name]
                .lines()
                .enumerate()
                .map(|(i, l)| if i == k { f(l) + "\n" } else { format!("{l}\n") })
                .collect();
            files.insert(name.into(), text);
        };
    edit_line(&mut files, "sortie-2.txt", k, &|l| l.replacen(',', ", ", 1));
    add(
        "format",
        &format!("line {} of sortie-2.txt has a space after its first comma", k + 1),
        files,
        &["format"],
        &[bad_data],
    );
    let mut files = good.clone();
    edit_line(&mut files, "sortie-2.txt", k, &|l| format!("\n{l}"));
    add(
        "blank-line",
        &format!("a blank line before line {} of sortie-2.txt", k + 1),
        files,
        &["blank-line"],
        &[bad_data],
    );
    let mut files = with_fifth.clone();
    files.insert("sortie-5.txt".into(), files["sortie-5.txt"].replace('\n', "\r\n"));
    add(
        "crlf",
        "borderline's fifth sortie (which reads nothing) has CRLF line ends: every line of it is \
         malformed",
        files,
        &["format"],
        &[bad_data],
    );
    let mut files = good.clone();
    edit_line(&mut files, "sortie-2.txt", k, &|l| {
        let (n, rest) = l.split_once(',').unwrap();
        format!("{},{rest}", n.parse::<usize>().unwrap() + 10)
    });
    add(
        "sequence",
        &format!("line {} of sortie-2.txt is numbered 10 too high", k + 1),
        files,
        &["sequence"],
        &[bad_data],
    );

    // -- where lines start
    let mut plan = base.clone();
    let line = &mut plan.sorties[1].lines[k];
    line.from = Point::new(line.from.x + 5e-10, line.from.y);
    add(
        "continuity",
        &format!(
            "line {} of sortie-2.txt starts 5e-10 east of where line {} ended (within the \
             end-point tolerance, beyond the 1e-12 of continuity)",
            k + 1,
            k
        ),
        plan.files(world),
        &["continuity"],
        &[bad_data],
    );
    let mut plan = base.clone();
    let first = &mut plan.sorties[0].lines[0];
    first.from = Point::new(f64::from_bits(first.from.x.to_bits() + 1), first.from.y);
    add(
        "start",
        "the first move of sortie-1.txt starts one ulp east of its depot",
        plan.files(world),
        &["start"],
        &[bad_data],
    );

    // -- direction and length
    let free = |p: Point, angle: i64| world.move_is_legal(p, step(p, angle));
    let (s, k) = (0..base.sorties.len())
        .flat_map(|s| (0..base.sorties[s].lines.len()).map(move |k| (s, k)))
        .find(|&(s, k)| free(base.sorties[s].position(world, k), 15))
        .expect("room for a 15° move");
    let mut plan = base.clone();
    plan.sorties[s].out_and_back(world, k, &[15], None);
    add(
        "angle",
        &format!(
            "{} of sortie-{}.txt, a move at 15° and back at 195° (lengths right)",
            after(k),
            s + 1
        ),
        plan.files(world),
        &["angle"],
        &[bad_data],
    );
    let mut plan = base.clone();
    let p = base.sorties[s].position(world, k);
    let h = (0..36).map(|i| i * 10).find(|&h| free(p, h)).unwrap();
    let off = step(p, h).offset(3e-9, 0.0);
    plan.sorties[s].out_and_back(world, k, &[h], Some(off));
    add(
        "endpoint",
        &format!(
            "{} of sortie-{}.txt, a move ending 3e-9 east of where it should, and back",
            after(k),
            s + 1
        ),
        plan.files(world),
        &["endpoint"],
        &[bad_data],
    );
    let mut plan = base.clone();
    let sortie = &mut plan.sorties[2];
    let end = sortie.lines.len();
    let h = (0..36).map(|i| i * 10).find(|&h| free(sortie.position(world, end), h)).unwrap();
    while sortie.lines.len() <= MAX_MOVES {
        sortie.out_and_back(world, sortie.lines.len(), &[h], None);
    }
    add(
        "too-many-moves",
        &format!(
            "sortie-3.txt ends with out-and-back pairs to {} moves (at most {MAX_MOVES})",
            plan.sorties[2].lines.len()
        ),
        plan.files(world),
        &["too-many-moves"],
        &[bad_data],
    );

    // -- where the drone may be
    // Both ends inside, the segment not: only near the notch's corner.
    let (s, k, path) = find_detour(world, &base, 3, &|from, to| {
        world.area().contains_strictly(from)
            && world.area().contains_strictly(to)
            && !world.area().contains_move(from, to)
            && !world.segment_touches_zone(from, to)
    });
    let mut plan = base.clone();
    plan.sorties[s].out_and_back(world, k, &path, None);
    add(
        "confinement",
        &format!(
            "{} of sortie-{}.txt, a detour whose last move (and its retrace) cuts \
             the notch's corner with both ends inside the area",
            after(k),
            s + 1
        ),
        plan.files(world),
        &["confinement"],
        &[bad_data],
    );
    let twin = world.zones().iter().position(|z| z.name == "twins [1]").expect("the second twin");
    let (s, k, path) = find_detour(world, &base, 3, &|from, to| {
        let touched: Vec<usize> = (0..world.zones().len())
            .filter(|&z| world.zones()[z].polygon.touches_segment(from, to))
            .collect();
        touched == [twin]
            && !world.zones()[twin].polygon.contains_closed(to)
            && world.area().contains_move(from, to)
    });
    let mut plan = base.clone();
    plan.sorties[s].out_and_back(world, k, &path, None);
    add(
        "no-fly-zone",
        &format!(
            "{} of sortie-{}.txt, a detour whose last move (and its retrace) cuts \
             through one part of the MultiPolygon 'twins'",
            after(k),
            s + 1
        ),
        plan.files(world),
        &["no-fly-zone"],
        &[bad_data],
    );

    // -- reads
    let k = quiet_line(&base, 1);
    let mut plan = base.clone();
    plan.sorties[1].lines[k].read = Some("no.such.sensor".into());
    add(
        "w3w",
        &format!("line {} of sortie-2.txt names a sensor the world does not have", k + 1),
        plan.files(world),
        &["w3w"],
        &[bad_data],
    );
    let mut plan = base.clone();
    plan.sorties[1].lines[k].read = Some("it's.a.sensor".into());
    add(
        "quoted-location",
        &format!(
            "line {} of sortie-2.txt names \"it's.a.sensor\": a quote is allowed in a sortie \
             file's grammar (not in a single flight's), but it is no sensor",
            k + 1
        ),
        plan.files(world),
        &["w3w"],
        &[bad_data],
    );
    let mut plan = base.clone();
    plan.sorties[1].lines[k].read = Some("s.alpha".into());
    add(
        "read-range",
        &format!(
            "line {} of sortie-2.txt reads s.alpha (read in sortie-1.txt) far out of range",
            k + 1
        ),
        plan.files(world),
        &["read-range"],
        &[bad_data],
    );
    let mut plan = base.clone();
    let depot_position = world.depots()[1].position;
    plan.sorties[2].lines.insert(
        0,
        Line { from: depot_position, angle: 0, to: depot_position, read: Some("s.alpha".into()) },
    );
    add(
        "read-before-move",
        "sortie-3.txt begins with a line that stays at the depot (so its end point is wrong) \
         and reads s.alpha there",
        plan.files(world),
        &["endpoint", "read-before-move"],
        &[bad_data],
    );
    let mut plan = base.clone();
    let copy = plan.sorties[0].clone();
    plan.sorties.push(copy);
    add(
        "read-twice",
        "sortie-5.txt flies sortie-1.txt again: every read in it is a second read",
        plan.files(world),
        &["read-twice"],
        &[bad_data],
    );
    let mut plan = base.clone();
    let sortie = &mut plan.sorties[3];
    let home = world.depots()[sortie.depot].position;
    while sortie.lines.last().unwrap().to.dist(home) < 2.0 * world.rules().return_range() {
        sortie.lines.pop();
    }
    add(
        "return",
        "sortie-4.txt stops short of its depot (its last moves dropped)",
        plan.files(world),
        &["return"],
        &[bad_data],
    );

    // -- the map
    let mut files = good.clone();
    let text = files["readings.geojson"].replacen(
        "\"marker-color\":\"#00ff00\",",
        "\"marker-color\":\"#00ff00\",\"marker-color\":\"#00ff00\",",
        1,
    );
    assert_ne!(text, files["readings.geojson"]);
    files.insert("readings.geojson".into(), text);
    add(
        "readings-json",
        "a marker has its marker-color key twice",
        files,
        &["readings-json"],
        &[bad_data],
    );
    let mut files = good.clone();
    edit_json(&mut files, "readings.geojson", |v| v["type"] = "GeometryCollection".into());
    add(
        "readings-structure",
        "the map is not a FeatureCollection",
        files,
        &["readings-structure"],
        &[],
    );
    let mut files = good.clone();
    edit_json(&mut files, "readings.geojson", |v| {
        v["features"].as_array_mut().unwrap().push(json!({
            "type": "Feature", "properties": {"name": "block"},
            "geometry": {"type": "Polygon", "coordinates": [boxed(14.0, 12.0, 18.0, 16.0)]}}));
    });
    add("extra-feature", "the map also draws a zone", files, &["extra-feature"], &[bad_data]);
    let mut files = good.clone();
    edit_json(&mut files, "readings.geojson", |v| {
        let copy = marker(v, "s.echo").clone();
        v["features"].as_array_mut().unwrap().push(copy);
    });
    add(
        "marker-count",
        "s.echo has two markers (so there is one Point too many)",
        files,
        &["marker-count", "marker-location"],
        &[bad_data],
    );
    let mut files = good.clone();
    edit_json(&mut files, "readings.geojson", |v| {
        marker(v, "s.echo")["properties"]["location"] = "s.nowhere".into();
    });
    add(
        "marker-location",
        "s.echo's marker names s.nowhere instead (so s.echo has none)",
        files,
        &["marker-location"],
        &[bad_data],
    );
    let mut files = good.clone();
    edit_json(&mut files, "readings.geojson", |v| {
        let c = &mut marker(v, "s.bravo")["geometry"]["coordinates"];
        *c = json!([c[1].clone(), c[0].clone()]);
    });
    add(
        "marker-coordinates",
        "s.bravo's marker is at [lat, lng]",
        files,
        &["marker-coordinates"],
        &[bad_data],
    );
    let mut files = good.clone();
    edit_json(&mut files, "readings.geojson", |v| {
        let p = &mut marker(v, "s.india")["properties"];
        p["rgb-string"] = "#80ff00".into();
        p["marker-color"] = "#80ff00".into();
    });
    add(
        "marker-color",
        "s.india (reading 100) is drawn light green (64..96) instead of lime",
        files,
        &["marker-color"],
        &[bad_data],
    );
    let mut files = good.clone();
    edit_json(&mut files, "readings.geojson", |v| {
        marker(v, "s.hotel")["properties"]["marker-symbol"] = "lighthouse".into();
    });
    add(
        "marker-symbol",
        "s.hotel (reading 200) has a lighthouse instead of danger",
        files,
        &["marker-symbol"],
        &[bad_data],
    );
    let mut files = good.clone();
    edit_json(&mut files, "readings.geojson", |v| {
        let line = v["features"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .find(|f| f["properties"]["sortie"] == 2)
            .unwrap();
        let c = &mut line["geometry"]["coordinates"][5][0];
        *c = (c.as_f64().unwrap() + 1e-9).into();
    });
    add(
        "linestring",
        "the LineString of sortie 2 is 1e-9 off at its sixth position",
        files,
        &["linestring"],
        &[bad_data],
    );
    let mut files = good.clone();
    edit_json(&mut files, "readings.geojson", |v| {
        let line = v["features"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .find(|f| f["properties"]["sortie"] == 3)
            .unwrap();
        line["properties"]["depot"] = "west".into();
    });
    add(
        "linestring-depot",
        "the LineString of sortie 3 says it flies from west (it flies from north)",
        files,
        &["linestring"],
        &[bad_data],
    );

    // -- the summary and completeness
    let mut files = good.clone();
    edit_json(&mut files, "plan.json", |v| {
        v["total_moves"] = (v["total_moves"].as_u64().unwrap() + 1).into();
    });
    add("plan-json", "plan.json's total_moves is one too many", files, &["plan-json"], &[bad_data]);
    let mut plan = base.clone();
    let total: usize = plan.sorties.iter().map(|s| s.lines.len()).sum();
    plan.lower_bound = Some(total + 1);
    add(
        "lower-bound",
        "plan.json claims a lower bound above the moves of this legal, complete plan",
        plan.files(world),
        &["plan-json"],
        &[bad_data],
    );
    let mut plan = base.clone();
    let line = plan.sorties[3].lines.iter_mut().find(|l| l.read.as_deref() == Some("s.hotel"));
    line.unwrap().read = None;
    add(
        "incomplete",
        "s.hotel is not read (its read dropped), nor listed unreachable",
        plan.files(world),
        &["incomplete"],
        &[bad_data],
    );
    plan.unreachable.push("s.hotel".into());
    add(
        "unproven-unreachable",
        "s.hotel is not read and listed unreachable, but nothing proves it cannot be read",
        plan.files(world),
        &["incomplete"],
        &[bad_data],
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

/// `|c - depot| < 0.00025` (the return range), exactly on the doubles.
fn strictly_within_return(c: Point, depot: Point) -> bool {
    use num_rational::BigRational;
    let exact = |x: f64| BigRational::from_float(x).expect("finite");
    let (dx, dy) = (exact(c.x) - exact(depot.x), exact(c.y) - exact(depot.y));
    let limit = BigRational::new(1.into(), 16_000_000.into());
    &dx * &dx + &dy * &dy < limit
}

/// Checks a case with `aqmaps::check::check_plan` before it is written.
fn verify(case: &Case, world: &World) {
    let mut files = PlanFiles::new();
    for (name, text) in &case.files {
        files.insert(name.clone(), text.clone());
    }
    let report = check_plan(&files, world);
    let set = |list: &[aqmaps::check::Issue]| {
        let mut v: Vec<&str> = list.iter().map(|i| i.rule).collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let mut want = case.rules.clone();
    want.sort_unstable();
    let mut want_warnings = case.warnings.clone();
    want_warnings.sort_unstable();
    assert_eq!(
        (set(&report.issues), set(&report.warnings)),
        (want, want_warnings),
        "case {}:\n{}",
        case.name,
        report
            .issues
            .iter()
            .chain(&report.warnings)
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert_eq!(
        (report.legal(), report.complete()),
        (case.legal(), case.complete()),
        "{}",
        case.name
    );
}

fn write(out: &Path, world_text: &str, cases: &[Case]) {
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
    std::fs::write(out.join("world.geojson"), world_text).unwrap();
    let mut tsv = String::from("# case\trules\twarnings\tlegal\tcomplete\n");
    let mut table = String::new();
    let list = |rules: &[&str]| if rules.is_empty() { "-".to_string() } else { rules.join(",") };
    let yes = |b: bool| if b { "yes" } else { "no" };
    for case in cases {
        let dir = out.join(case.name);
        std::fs::create_dir_all(&dir).unwrap();
        for (name, text) in &case.files {
            std::fs::write(dir.join(name), text).unwrap();
        }
        writeln!(
            tsv,
            "{}\t{}\t{}\t{}\t{}",
            case.name,
            list(&case.rules),
            list(&case.warnings),
            yes(case.legal()),
            yes(case.complete())
        )
        .unwrap();
        let rules = if case.rules.is_empty() { "none".to_string() } else { case.rules.join(", ") };
        writeln!(
            table,
            "| `{}` | {rules} | {} | {} |",
            case.name,
            if case.warnings.is_empty() { "none".to_string() } else { case.warnings.join(", ") },
            case.description
        )
        .unwrap();
    }
    std::fs::write(out.join("cases.tsv"), tsv).unwrap();
    let readme = format!(
        "# Fleet plan fixtures\n\n\
         Generated by `cargo run --example make_fleet_fixtures` (examples/make_fleet_fixtures.rs); \
         do not edit by hand, regenerate and commit.\n\n\
         `world.geojson` is a small fleet world (its layout is described at the top of the \
         generator): a concave area, zones including one with a hole and a MultiPolygon, {n} \
         sensors of which three are provably unreachable (inside a zone, outside the area, too \
         far from both depots), two depots and its own rules. Every other directory is a plan \
         directory for that world (`sortie-K.txt`, `readings.geojson`, `plan.json`). `valid` is \
         legal and complete; every other case changes one thing.\n\n\
         `cases.tsv` lists, per case, the rule ids of the issues that must fire, the warnings, \
         and whether the plan is legal and complete. `tests/it/fleet_check.rs` asserts that \
         `aqmaps::check::check_plan` fires exactly those and agrees with \
         `../shared/tools/validate_fleet.py` on every case (legal, complete, the counts, and each \
         issue's file, line and rule id), and that `aqmaps check --world --dir` exits \
         accordingly.\n\n\
         | case | rules broken | warnings | what is changed |\n|---|---|---|---|\n{table}",
        n = SENSORS.len()
    );
    std::fs::write(out.join("README.md"), readme).unwrap();
}

fn main() {
    let out = std::env::args_os().nth(1).map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/fleet"),
        PathBuf::from,
    );
    let world_text = map_text(&world_json());
    let world = parse_world(&world_text).unwrap_or_else(|e| panic!("the fixture world: {e}"));
    let cases = cases(&world);
    for case in &cases {
        verify(case, &world);
    }
    write(&out, &world_text, &cases);
    println!("wrote {} cases into {}", cases.len(), out.display());
}
