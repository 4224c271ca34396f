//! Adversarial inputs, end to end through the command line (`fly --data
//! DIR` on a copy of the sample world's 2020-01-01 with one thing broken,
//! or `fly --server` against a server written here). Every case has a
//! documented outcome: a clear one-line error with its exit code and no
//! files, or a legal flight (checked) with warnings and exit code 4. The
//! README's table of inputs and outcomes is this file.
//!
//! What fuzzing found is replayed by `fuzz_regressions.rs` (see fuzz/README.md).

use std::io::{Read, Write};
use std::net::TcpListener;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use crate::util::{aqmaps, code, files, stderr};

const DATE: &str = "2020-01-01";
const AQ: &str = "maps/2020/01/01/air-quality-data.json";
const ZONES: &str = aqmaps::source::ZONES_PATH;
/// The sample world's usual start.
const START: &str = "55.944425,-3.188396";

/// A data directory with the sample world's 2020-01-01, to break.
struct Data {
    dir: tempfile::TempDir,
}

impl Data {
    fn sample() -> Data {
        let d = Data { dir: tempfile::tempdir().unwrap() };
        let src = aqmaps::source::SampleSource::new();
        d.write(ZONES, &src.file(ZONES).unwrap());
        d.write(AQ, &src.file(AQ).unwrap());
        for r in d.records() {
            let loc = r["location"].as_str().unwrap();
            let path = aqmaps::source::words_path(loc);
            d.write(&path, &src.file(&path).unwrap());
        }
        d
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    fn write(&self, rel: &str, bytes: &[u8]) {
        let p = self.path().join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, bytes).unwrap();
    }

    fn records(&self) -> Vec<Value> {
        let text = std::fs::read(self.path().join(AQ)).unwrap();
        serde_json::from_slice::<Vec<Value>>(&text).unwrap()
    }

    fn set_records(&self, records: &[Value]) {
        self.write(AQ, &serde_json::to_vec_pretty(records).unwrap());
    }

    /// Edits record 0.
    fn edit_first(&self, edit: impl FnOnce(&mut Value)) -> String {
        let mut r = self.records();
        edit(&mut r[0]);
        self.set_records(&r);
        r[0]["location"].as_str().unwrap().to_string()
    }

    fn details(&self, location: &str, lng: f64, lat: f64) {
        let v = json!({"coordinates": {"lng": lng, "lat": lat}, "words": location});
        self.write(&aqmaps::source::words_path(location), v.to_string().as_bytes());
    }

    fn zones(&self) -> Value {
        serde_json::from_slice(&std::fs::read(self.path().join(ZONES)).unwrap()).unwrap()
    }

    fn add_zone(&self, name: &str, geometry: Value) {
        let mut z = self.zones();
        z["features"].as_array_mut().unwrap().push(json!({
            "type": "Feature", "properties": {"name": name}, "geometry": geometry
        }));
        self.write(ZONES, z.to_string().as_bytes());
    }

    fn set_first_ring(&self, ring: Value) {
        let mut z = self.zones();
        z["features"][0]["geometry"]["coordinates"] = json!([ring]);
        self.write(ZONES, z.to_string().as_bytes());
    }
}

fn polygon(ring: &[(f64, f64)]) -> Value {
    let mut coords: Vec<[f64; 2]> = ring.iter().map(|&(x, y)| [x, y]).collect();
    coords.push(coords[0]);
    json!({"type": "Polygon", "coordinates": [coords]})
}

fn square(cx: f64, cy: f64, half: f64) -> Vec<(f64, f64)> {
    vec![
        (cx - half, cy - half),
        (cx + half, cy - half),
        (cx + half, cy + half),
        (cx - half, cy + half),
    ]
}

/// What a run did.
struct Run {
    out: Output,
    dir: tempfile::TempDir,
    secs: f64,
}

impl Run {
    fn code(&self) -> i32 {
        code(&self.out)
    }

    fn err(&self) -> String {
        stderr(&self.out)
    }

    fn files(&self) -> Vec<String> {
        files(self.dir.path())
    }

    fn readings(&self) -> Value {
        let p = self.dir.path().join("readings-01-01-2020.geojson");
        serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
    }

    fn marker(&self, location: &str) -> Value {
        self.readings()["features"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["properties"]["location"] == location)
            .unwrap_or_else(|| panic!("no marker for {location}"))["properties"]
            .clone()
    }
}

fn fly_with(data: &Data, start: &str, extra: &[&str]) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let t0 = Instant::now();
    let out = aqmaps()
        .args(["fly", "--date", DATE, "--start", start, "--data"])
        .arg(data.path())
        .args(extra)
        .current_dir(dir.path())
        .output()
        .unwrap();
    Run { out, dir, secs: t0.elapsed().as_secs_f64() }
}

fn fly(data: &Data) -> Run {
    fly_with(data, START, &["--effort", "fast"])
}

/// The run failed with `code`, a one-line message containing `message`,
/// and wrote nothing.
#[track_caller]
fn refused(run: &Run, code: i32, message: &str) {
    let err = run.err();
    assert_eq!(run.code(), code, "{err}");
    assert!(err.contains(message), "expected {message:?} in {err:?}");
    assert!(run.files().is_empty(), "files left behind: {:?}", run.files());
    if code != 2 || err.starts_with("aqmaps: error") {
        assert_eq!(err.lines().count(), 1, "one line: {err}");
    }
}

/// The run wrote both reports, and `aqmaps check` finds them legal
/// (exit 0 when complete, 1 only for being incomplete).
#[track_caller]
fn flew(run: &Run, data: &Data, start: &str, code: i32) {
    let err = run.err();
    assert_eq!(run.code(), code, "{err}");
    assert_eq!(run.files(), ["flightpath-01-01-2020.txt", "readings-01-01-2020.geojson"]);
    let (_, v) = check_json(run, data, start);
    assert_eq!(v["valid"], true, "{v}");
    assert_eq!(v["returned"], true, "{v}");
    assert_eq!(v["complete"], code == 0, "{v}");
}

/// `aqmaps check --json` on the reports `run` wrote: exit code and report.
fn check_json(run: &Run, data: &Data, start: &str) -> (i32, Value) {
    let out = aqmaps()
        .args(["check", "--date", DATE, "--start", start, "--json", "--data"])
        .arg(data.path())
        .args(["flightpath-01-01-2020.txt", "readings-01-01-2020.geojson"])
        .current_dir(run.dir.path())
        .output()
        .unwrap();
    (code(&out), serde_json::from_slice(&out.stdout).unwrap())
}

/// `aqmaps batch --json` over the one day of `data`: exit code and summary.
fn batch_json(data: &Data) -> (i32, Value) {
    let out = aqmaps()
        .args(["batch", "--dates", DATE, "--start", START, "--effort", "fast", "--json"])
        .arg("--data")
        .arg(data.path())
        .output()
        .unwrap();
    let summary =
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", stderr(&out)));
    (code(&out), summary)
}

/// The sensor is grey, without a symbol, and named in a warning.
#[track_caller]
fn grey(run: &Run, location: &str) {
    let m = run.marker(location);
    assert_eq!(m["rgb-string"], "#aaaaaa", "{m}");
    assert!(m.get("marker-symbol").is_none(), "{m}");
    let err = run.err();
    assert!(err.contains(&format!("warning: sensor {location} cannot be reached")), "{err}");
}

// ---------------------------------------------------------------------------------------------
// Sensors that cannot be reached
// ---------------------------------------------------------------------------------------------

#[test]
fn a_sensor_deep_inside_a_building_is_grey_with_exit_4() {
    let d = Data::sample();
    // A 0.001-square building in the south-east, with a sensor at its centre.
    let (cx, cy) = (-3.1855, 55.9432);
    d.add_zone("Bunker", polygon(&square(cx, cy, 0.0005)));
    let loc = d.edit_first(|_| {});
    d.details(&loc, cx, cy);
    let run = fly(&d);
    flew(&run, &d, START, 4);
    grey(&run, &loc);
    assert!(run.err().contains("no position within 0.0002 of it can be reached"));
}

/// A building over three sample sensors: one deep inside (grey), two with
/// their centres inside but near a wall, readable from outside. Those used
/// to have no distance in the planning graph, the beam could not finish
/// and the nearest-first fallback flew 98 moves; now the graph measures to
/// a point just outside the nearest wall and the beam flies the day.
#[test]
fn sensors_inside_a_building_near_its_wall_are_read_by_a_short_flight() {
    let d = Data::sample();
    let (cx, cy, half) = (-3.1855, 55.9432, 0.0005);
    d.add_zone("Bunker", polygon(&square(cx, cy, half)));
    let run = fly_with(&d, START, &["--json"]);
    flew(&run, &d, START, 4);
    let inside_read = run.readings()["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["geometry"]["type"] == "Point")
        .filter(|f| {
            let c = &f["geometry"]["coordinates"];
            let (x, y) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
            (x - cx).abs() < half && (y - cy).abs() < half
        })
        .filter(|f| f["properties"].get("marker-symbol").is_some())
        .count();
    assert_eq!(inside_read, 2, "sensors inside the building that were read");
    let v: Value = serde_json::from_slice(&run.out.stdout).unwrap();
    assert_eq!(v["sensors_read"], 32, "{v}");
    let (moves, bound) = (v["moves"].as_u64().unwrap(), v["lower_bound"].as_u64().unwrap());
    // A normal gap is about 11 moves; the fallback's was 34.
    assert!(moves <= bound + 20, "{moves} moves, lower bound {bound}");
}

#[test]
fn a_sensor_outside_the_area_is_noted_and_grey_with_exit_4() {
    let d = Data::sample();
    let loc = d.edit_first(|_| {});
    d.details(&loc, -3.1935, 55.9440);
    let run = fly(&d);
    flew(&run, &d, START, 4);
    grey(&run, &loc);
    assert!(run.err().contains(&format!("note: sensor {loc} at (55.944, -3.1935) is outside")));
}

#[test]
fn a_sensor_just_outside_the_area_is_still_read() {
    // 0.00015 beyond the west edge: read from a position within 0.00005 of it.
    let d = Data::sample();
    let loc = d.edit_first(|_| {});
    d.details(&loc, -3.192473 - 0.00015, 55.9440);
    let run = fly(&d);
    flew(&run, &d, START, 0);
    assert!(run.marker(&loc)["marker-symbol"].is_string());
}

#[test]
fn a_sensor_in_a_sealed_courtyard_is_grey_with_exit_4() {
    // Four overlapping bars around a yard 0.0006 wide; the start is outside.
    let d = Data::sample();
    let (cx, cy) = (-3.1860, 55.9432);
    let bars = [
        (cx, cy - 0.00045, 0.0005, 0.00005),
        (cx, cy + 0.00045, 0.0005, 0.00005),
        (cx - 0.00045, cy, 0.00005, 0.0005),
        (cx + 0.00045, cy, 0.00005, 0.0005),
    ];
    for (i, &(x, y, hw, hh)) in bars.iter().enumerate() {
        let ring = [(x - hw, y - hh), (x + hw, y - hh), (x + hw, y + hh), (x - hw, y + hh)];
        d.add_zone(&format!("Wall {i}"), polygon(&ring));
    }
    let loc = d.edit_first(|_| {});
    d.details(&loc, cx, cy);
    let run = fly(&d);
    flew(&run, &d, START, 4);
    grey(&run, &loc);
}

#[test]
fn a_wall_across_the_area_splits_it_and_the_far_side_is_grey() {
    // A thin band from pole to pole of longitude across the whole area.
    let d = Data::sample();
    d.add_zone(
        "Band",
        polygon(&[(-180.0, 55.9450), (180.0, 55.9450), (180.0, 55.94501), (-180.0, 55.94501)]),
    );
    let run = fly(&d);
    flew(&run, &d, START, 4);
    assert!(run.err().contains("cannot be reached"), "{}", run.err());
}

// ---------------------------------------------------------------------------------------------
// Starts
// ---------------------------------------------------------------------------------------------

#[test]
fn starts_on_the_edge_or_in_a_building_are_refused_with_exit_2() {
    let d = Data::sample();
    for start in ["55.946233,-3.188", "55.942617,-3.188", "55.944,-3.192473", "55.944,-3.184319"] {
        refused(&fly_with(&d, start, &[]), 2, "not strictly inside the confinement area");
    }
    // Inside the sample's Glass Cube, and exactly on its corner.
    refused(&fly_with(&d, "55.9442,-3.1871", &[]), 2, "inside the no-fly zone Glass Cube");
    refused(&fly_with(&d, "55.9444,-3.18735", &[]), 2, "inside the no-fly zone Glass Cube");
    for start in ["NaN,-3.188", "inf,-3.188", "55.944,1e999"] {
        refused(&fly_with(&d, start, &[]), 2, "is not a finite position");
    }
}

#[test]
fn a_start_boxed_in_too_tightly_to_move_is_refused_with_exit_2() {
    let d = Data::sample();
    // Four slabs 0.0001 around the start: no move of 0.0003 is free.
    let (x, y) = (-3.1884, 55.9444);
    let slabs = [
        [(x - 5e-5, y - 5e-5), (x + 5e-5, y - 5e-5), (x + 5e-5, y - 4e-5), (x - 5e-5, y - 4e-5)],
        [(x - 5e-5, y + 4e-5), (x + 5e-5, y + 4e-5), (x + 5e-5, y + 5e-5), (x - 5e-5, y + 5e-5)],
        [(x - 5e-5, y - 5e-5), (x - 4e-5, y - 5e-5), (x - 4e-5, y + 5e-5), (x - 5e-5, y + 5e-5)],
        [(x + 4e-5, y - 5e-5), (x + 5e-5, y - 5e-5), (x + 5e-5, y + 5e-5), (x + 4e-5, y + 5e-5)],
    ];
    for (i, s) in slabs.iter().enumerate() {
        d.add_zone(&format!("Cage {i}"), polygon(s));
    }
    refused(&fly_with(&d, "55.9444,-3.1884", &[]), 2, "no legal flight from this start");
}

// ---------------------------------------------------------------------------------------------
// Sensor counts and duplicates
// ---------------------------------------------------------------------------------------------

/// `n` sensors on a jittered grid over the area (none in the sample's
/// buildings), each with its details file.
fn many_sensors(d: &Data, n: usize) {
    let records: Vec<Value> = (0..n)
        .map(|i| {
            let loc = format!("w{i}.many.sensors");
            let (u, v) = ((i * 37 % 101) as f64 / 101.0, (i * 53 % 89) as f64 / 89.0);
            d.details(&loc, -3.1922 + u * 0.0075, 55.9429 + v * 0.0030);
            json!({"location": loc, "battery": 50, "reading": "100"})
        })
        .collect();
    d.set_records(&records);
}

#[test]
fn zero_sensors_are_refused_and_one_or_34_are_flown() {
    let d = Data::sample();
    d.set_records(&[]);
    refused(&fly(&d), 3, "the day lists no sensors");

    let d = Data::sample();
    let first = d.records()[0].clone();
    d.set_records(std::slice::from_ref(&first));
    let run = fly(&d);
    flew(&run, &d, START, 0);
    assert!(run.err().contains("1 sensors listed (a normal day has 33)"), "{}", run.err());

    let d = Data::sample();
    let mut r = d.records();
    r.push(json!({"location": "extra.extra.extra", "battery": 50, "reading": "10"}));
    d.details("extra.extra.extra", -3.1885, 55.9435);
    d.set_records(&r);
    let run = fly(&d);
    flew(&run, &d, START, 0);
    assert!(run.err().contains("34 sensors listed"), "{}", run.err());
}

#[test]
fn five_hundred_sensors_fly_as_far_as_150_moves_allow_quickly() {
    let d = Data::sample();
    many_sensors(&d, 500);
    for effort in ["fast", "default"] {
        let run = fly_with(&d, START, &["--effort", effort, "--json"]);
        flew(&run, &d, START, 4);
        let v: Value = serde_json::from_slice(&run.out.stdout).unwrap();
        let read = v["sensors_read"].as_u64().unwrap();
        let unreachable = v["unreachable"].as_array().unwrap().len() as u64;
        assert_eq!(read + unreachable, 500, "{v}");
        assert!(read >= 100, "only {read} sensors read");
        assert!(run.err().contains("does not fit in a flight of at most 150 moves"));
        // Time is reported, not asserted (speed is for benchmarks); it was
        // 18 s (default) before the planner skipped the hopeless search.
        eprintln!("500 sensors, {effort}: {read} read in {:.2} s", run.secs);
    }
}

#[test]
fn more_than_1000_sensors_are_refused() {
    let d = Data::sample();
    many_sensors(&d, 1001);
    refused(&fly(&d), 3, "1001 sensors listed; at most 1000 are supported");
}

#[test]
fn duplicate_sensors_are_refused_and_twins_at_one_spot_are_both_read() {
    let d = Data::sample();
    let mut r = d.records();
    r.push(r[3].clone());
    d.set_records(&r);
    let loc = r[3]["location"].as_str().unwrap().to_string();
    refused(&fly(&d), 3, &format!("sensor {loc} is listed twice"));

    // Two names, one position: both are read, on separate moves.
    let d = Data::sample();
    let mut r = d.records();
    r.push(json!({"location": "twin.of.first", "battery": 50, "reading": "10"}));
    d.set_records(&r);
    let first = r[0]["location"].as_str().unwrap();
    let p = aqmaps::source::parse_details_bytes(
        &std::fs::read(d.path().join(aqmaps::source::words_path(first))).unwrap(),
    )
    .unwrap();
    d.details("twin.of.first", p.x, p.y);
    let run = fly(&d);
    flew(&run, &d, START, 0);
}

#[test]
fn a_missing_what3words_file_is_refused_naming_it() {
    let d = Data::sample();
    d.edit_first(|r| r["location"] = json!("no.such.place"));
    refused(&fly(&d), 3, "words/no/such/place/details.json: no such file");
    let d = Data::sample();
    d.edit_first(|r| r["location"] = json!("../../etc"));
    refused(&fly(&d), 3, "is not a three-word address");
}

// ---------------------------------------------------------------------------------------------
// Polygons
// ---------------------------------------------------------------------------------------------

#[test]
fn broken_polygons_are_refused_naming_the_feature() {
    let cases: Vec<(Value, &str)> = vec![
        (
            json!([[-3.189, 55.945], [-3.1885, 55.945], [-3.1885, 55.9455], [-3.189, 55.9455]]),
            "the ring is not closed",
        ),
        (json!([[-3.189, 55.945], [-3.1885, 55.945], [-3.189, 55.945]]), "the ring is not closed"),
        (json!([]), "the ring is not closed"),
        // A bow tie with lobes of different sizes.
        (
            json!([
                [-3.189, 55.945],
                [-3.1885, 55.9456],
                [-3.1885, 55.945],
                [-3.189, 55.9455],
                [-3.189, 55.945]
            ]),
            "boundary intersects itself",
        ),
        // A symmetric bow tie: its signed area is zero, but it is refused
        // first as self-intersecting (polygon.rs tests simplicity first).
        (
            json!([
                [-3.189, 55.945],
                [-3.1885, 55.9455],
                [-3.1885, 55.945],
                [-3.189, 55.9455],
                [-3.189, 55.945]
            ]),
            "boundary intersects itself",
        ),
        (
            json!([[-3.189, 55.945], [-3.1885, 55.945], [-3.188, 55.945], [-3.189, 55.945]]),
            "zero area",
        ),
        (
            json!([[-3.189, 55.945], [-3.189, 55.945], [-3.189, 55.945], [-3.189, 55.945]]),
            "at least 3 distinct vertices",
        ),
        (
            json!([["a", 55.945], [-3.1885, 55.945], [-3.1885, 55.9455], ["a", 55.945]]),
            "invalid GeoJSON",
        ),
        (json!([[-3.189], [-3.1885, 55.945], [-3.1885, 55.9455], [-3.189]]), "invalid GeoJSON"),
    ];
    for (ring, message) in cases {
        let d = Data::sample();
        d.set_first_ring(ring.clone());
        let run = fly(&d);
        refused(&run, 3, message);
        assert!(
            run.err().contains("feature 0 (North Hall)") || message == "invalid GeoJSON",
            "{ring}: {}",
            run.err()
        );
    }
    // A hole, a Point, no geometry, not a FeatureCollection, not UTF-8.
    let d = Data::sample();
    let mut z = d.zones();
    let ring = z["features"][0]["geometry"]["coordinates"][0].clone();
    z["features"][0]["geometry"]["coordinates"] = json!([ring.clone(), ring]);
    d.write(ZONES, z.to_string().as_bytes());
    refused(&fly(&d), 3, "polygons with holes are not supported");
    let d = Data::sample();
    d.add_zone("Spot", json!({"type": "Point", "coordinates": [-3.188, 55.944]}));
    refused(&fly(&d), 3, "is a Point, not a Polygon");
    let d = Data::sample();
    d.add_zone("Nothing", Value::Null);
    refused(&fly(&d), 3, "has no geometry");
    let d = Data::sample();
    d.write(ZONES, d.zones()["features"][0].to_string().as_bytes());
    refused(&fly(&d), 3, "expected a GeoJSON FeatureCollection");
    let d = Data::sample();
    d.write(ZONES, b"\xff\xfe not text");
    refused(&fly(&d), 3, "not UTF-8 text");
}

#[test]
fn too_many_zone_vertices_are_refused_before_any_quadratic_work() {
    // 3000 vertices took more than two minutes to plan; now refused at once.
    let d = Data::sample();
    let ring: Vec<(f64, f64)> = (0..3000)
        .map(|k| {
            let a = k as f64 / 3000.0 * std::f64::consts::TAU;
            (-3.1895 + 1e-4 * a.cos(), 55.9450 + 1e-4 * a.sin())
        })
        .collect();
    d.add_zone("Round tower", polygon(&ring));
    let run = fly(&d);
    refused(&run, 3, "more than 1000 polygon vertices in all");
    assert!(run.secs < 5.0, "{:.1} s", run.secs);
    // An empty zones file is fine: nothing to avoid.
    let d = Data::sample();
    d.write(ZONES, br#"{"type": "FeatureCollection", "features": []}"#);
    flew(&fly(&d), &d, START, 0);
}

#[test]
fn huge_and_tiny_coordinates_in_zones() {
    // Off the globe (and large enough to overflow the exact predicates: a
    // square of side 2e300 around the area used to be silently ignored, and
    // the drone flew through it): refused.
    for ring in [
        vec![(-1e300, -1e300), (1e300, -1e300), (1e300, 1e300), (-1e300, 1e300)],
        vec![(1e300, -1e300), (1.7e308, -1e300), (1.7e308, 1.7e308)],
        vec![(-3.19, 55.94), (-3.18, 55.94), (-3.18, 95.0)],
    ] {
        let d = Data::sample();
        d.add_zone("Huge", polygon(&ring));
        refused(&fly(&d), 3, "is not a valid (longitude, latitude)");
    }
    // As large as the globe allows, covering everything: the start is in it.
    let d = Data::sample();
    d.add_zone("All", polygon(&[(-180.0, -90.0), (180.0, -90.0), (180.0, 90.0), (-180.0, 90.0)]));
    refused(&fly(&d), 2, "inside the no-fly zone All");
    // So small that its area underflows: refused as zero area.
    let d = Data::sample();
    d.add_zone("Dust", polygon(&[(1e-300, 1e-300), (2e-300, 1e-300), (2e-300, 2e-300)]));
    refused(&fly(&d), 3, "zero area");
    // Beyond a double.
    let d = Data::sample();
    let text = String::from_utf8(std::fs::read(d.path().join(ZONES)).unwrap()).unwrap();
    d.write(ZONES, text.replacen("-3.1905", "1e999", 1).as_bytes());
    refused(&fly(&d), 3, "number out of range");
}

// ---------------------------------------------------------------------------------------------
// Numbers, readings and batteries
// ---------------------------------------------------------------------------------------------

#[test]
fn bad_numbers_in_details_are_refused() {
    let cases = [
        (r#"{"coordinates":{"lng":1e999,"lat":55.944}}"#, "number out of range"),
        (r#"{"coordinates":{"lng":-1e300,"lat":55.944}}"#, "are not a valid position"),
        (r#"{"coordinates":{"lng":-3.188,"lat":95}}"#, "are not a valid position"),
        (r#"{"coordinates":{"lng":"-3.188","lat":55.944}}"#, "invalid type: string"),
        (r#"{"coordinates":{"lng":-3.188}}"#, "missing field `lat`"),
        (r#"{"coordinates":{"lng":-3.188,"lat":55.944,"lat":1}}"#, "duplicate field `lat`"),
        (r#"{"coordinates":null}"#, "unexpected JSON shape"),
        ("", "truncated JSON"),
        ("[]", "unexpected JSON shape"),
        ("NaN", "invalid JSON"),
    ];
    for (text, message) in cases {
        let d = Data::sample();
        let loc = d.edit_first(|_| {});
        d.write(&aqmaps::source::words_path(&loc), text.as_bytes());
        let run = fly(&d);
        refused(&run, 3, message);
        assert!(run.err().contains(&aqmaps::source::words_path(&loc)), "{text}: {}", run.err());
    }
}

#[test]
fn batteries_outside_0_to_100_or_not_numbers_are_refused() {
    let cases = [
        (json!(-1), "battery -1 is not a percentage in 0..=100"),
        (json!(100.5), "battery 100.5 is not a percentage"),
        (json!(1e300), "is not a percentage"),
        (json!("50"), "invalid type: string \"50\", expected f64"),
        (Value::Null, "invalid type: null, expected f64"),
    ];
    for (battery, message) in cases {
        let d = Data::sample();
        d.edit_first(|r| r["battery"] = battery.clone());
        refused(&fly(&d), 3, message);
    }
    let d = Data::sample();
    let text = String::from_utf8(std::fs::read(d.path().join(AQ)).unwrap()).unwrap();
    let battery = d.records()[0]["battery"].to_string();
    d.write(AQ, text.replacen(&battery, "1e999", 1).as_bytes());
    refused(&fly(&d), 3, "number out of range");
    // The edges are fine.
    for battery in [0.0, 9.999, 10.0, 100.0] {
        let d = Data::sample();
        d.edit_first(|r| r["battery"] = json!(battery));
        flew(&fly(&d), &d, START, 0);
    }
}

#[test]
fn readings_outside_the_spec_are_refused_with_exit_3() {
    // They used to fail the final check as "bad data" (exit 70, internal
    // error) once the sensor was visited.
    for reading in ["", "abc", "-1", "256", "1e3", " 5", "0x10", "Infinity", "nan"] {
        let d = Data::sample();
        let loc = d.edit_first(|r| {
            r["reading"] = json!(reading);
            r["battery"] = json!(50);
        });
        refused(
            &fly(&d),
            3,
            &format!(
                "({loc}): reading {reading:?} is not a number 0 <= x < 256, \"null\" or \"NaN\""
            ),
        );
    }
    for (reading, shown) in [(json!(-1), "-1.0"), (json!(1e300), "1e300")] {
        let d = Data::sample();
        d.edit_first(|r| r["reading"] = reading.clone());
        refused(&fly(&d), 3, &format!("reading {shown} is not a number"));
    }
    // In range, as a string or a bare number, are fine; so are null and
    // NaN with a low battery.
    for (reading, battery) in [
        (json!("0"), 50),
        (json!("255.99"), 50),
        (json!("1e2"), 50),
        (json!(12.5), 50),
        (json!("null"), 5),
        (json!("NaN"), 5),
        (Value::Null, 5),
    ] {
        let d = Data::sample();
        d.edit_first(|r| {
            r["reading"] = reading.clone();
            r["battery"] = json!(battery);
        });
        flew(&fly(&d), &d, START, 0);
    }
}

/// The spec allows "null" and "NaN" for any battery, but its marker table
/// has no row for a visited sensor with a good battery and no number. The
/// flight is legal: it is written, the sensor is drawn as a black cross
/// and named in a warning, and the exit code is 4; `check` (like the
/// referee) reports it as bad data, not as a broken rule.
#[test]
fn a_good_battery_without_a_reading_is_flown_and_reported_with_exit_4() {
    for (reading, shown) in [(json!("null"), "null"), (json!("NaN"), "NaN"), (Value::Null, "null")]
    {
        let d = Data::sample();
        let loc = d.edit_first(|r| {
            r["reading"] = reading.clone();
            r["battery"] = json!(50);
        });
        let run = fly_with(&d, START, &["--effort", "fast", "--json"]);
        let err = run.err();
        assert_eq!(run.code(), 4, "{err}");
        assert_eq!(run.files(), ["flightpath-01-01-2020.txt", "readings-01-01-2020.geojson"]);
        assert!(
            err.contains(&format!(
                "warning: sensor {loc} was read but gave no usable reading (\"{shown}\", battery 50.0 %)"
            )),
            "{err}"
        );
        let m = run.marker(&loc);
        assert_eq!((&m["rgb-string"], &m["marker-symbol"]), (&json!("#000000"), &json!("cross")));
        let v: Value = serde_json::from_slice(&run.out.stdout).unwrap();
        assert_eq!(v["no_reading"][0]["location"], json!(loc), "{v}");
        assert_eq!(v["sensors_read"], 33, "{v}");
        let (exit, c) = check_json(&run, &d, START);
        assert_eq!(exit, 1, "{c}");
        assert_eq!(c["violations"].as_array().unwrap().len(), 0, "{c}");
        assert_eq!(c["bad_data"].as_array().unwrap().len(), 1, "{c}");
        assert_eq!((&c["returned"], &c["sensors_read"]), (&json!(true), &json!(33)), "{c}");
        // batch counts it as a failure, with the reason.
        let (exit, b) = batch_json(&d);
        assert_eq!(exit, 1, "{b}");
        assert_eq!((&b["legal"], &b["complete"]), (&json!(0), &json!(1)), "{b}");
        let reason = b["failures"][0]["reason"].as_str().unwrap();
        assert!(reason.starts_with(&format!("bad data: sensor {loc}")), "{b}");
    }
}

/// Bad data and unreachable sensors (the bunker covers one sample sensor,
/// and a second is moved to its centre) on one day: batch names both.
#[test]
fn batch_names_every_reason_a_flight_is_not_all_good() {
    let d = Data::sample();
    let bad = d.edit_first(|r| {
        r["reading"] = json!("NaN");
        r["battery"] = json!(50);
    });
    let (cx, cy) = (-3.1855, 55.9432);
    d.add_zone("Bunker", polygon(&square(cx, cy, 0.0005)));
    let hidden = d.records()[1]["location"].as_str().unwrap().to_string();
    d.details(&hidden, cx, cy);
    let (exit, b) = batch_json(&d);
    assert_eq!(exit, 1, "{b}");
    let reason = b["failures"][0]["reason"].as_str().unwrap();
    assert_eq!(
        reason,
        format!(
            "bad data: sensor {bad} was read but gave no reading (\"NaN\"); read 31 of 33 sensors"
        ),
        "{b}"
    );
}

// ---------------------------------------------------------------------------------------------
// Huge files: bounded reading
// ---------------------------------------------------------------------------------------------

const HUGE: u64 = 200 * 1024 * 1024;

/// Runs the binary, sampling its peak resident set (VmHWM) until it exits.
fn run_measured(mut cmd: Command) -> (Output, u64) {
    let child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let status = format!("/proc/{}/status", child.id());
    let (tx, rx) = std::sync::mpsc::channel();
    let sampler = std::thread::spawn(move || {
        let mut peak = 0u64;
        while rx.try_recv().is_err() {
            if let Ok(text) = std::fs::read_to_string(&status) {
                for line in text.lines().filter(|l| l.starts_with("VmHWM:")) {
                    let kb: u64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
                    peak = peak.max(kb);
                }
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        peak
    });
    let out = child.wait_with_output().unwrap();
    tx.send(()).unwrap();
    (out, sampler.join().unwrap())
}

#[test]
fn a_200_mb_file_in_the_data_directory_is_refused_without_reading_it_all() {
    let d = Data::sample();
    // A sparse file: 200 MB long, no disk used.
    let f = std::fs::File::create(d.path().join(AQ)).unwrap();
    f.set_len(HUGE).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut cmd = aqmaps();
    cmd.args(["fly", "--date", DATE, "--start", START, "--data"])
        .arg(d.path())
        .current_dir(dir.path());
    let (out, peak_kb) = run_measured(cmd);
    let run = Run { out, dir, secs: 0.0 };
    refused(&run, 3, "larger than the 16777216-byte limit");
    eprintln!("200 MB data file: peak RSS {peak_kb} kB");
    assert!(peak_kb < 64 * 1024, "peak RSS {peak_kb} kB");
}

/// Serves the sample day, except that the air-quality file is `HUGE` bytes
/// of JSON whitespace, with or without a Content-Length.
fn huge_server(declare_length: bool) -> u16 {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    std::thread::spawn(move || {
        let src = aqmaps::source::SampleSource::new();
        for stream in listener.incoming().take(64) {
            let Ok(mut s) = stream else { continue };
            let src = src.clone();
            std::thread::spawn(move || {
                let mut buf = [0u8; 4096];
                let n = s.read(&mut buf).unwrap_or(0);
                let request = String::from_utf8_lossy(&buf[..n]).into_owned();
                let path = request.split_whitespace().nth(1).unwrap_or("/").trim_start_matches('/');
                if path == AQ {
                    let length = if declare_length {
                        format!("Content-Length: {HUGE}\r\n")
                    } else {
                        String::new()
                    };
                    let head = format!("HTTP/1.1 200 OK\r\n{length}Connection: close\r\n\r\n");
                    if s.write_all(head.as_bytes()).is_err() {
                        return;
                    }
                    let chunk = vec![b' '; 1 << 16];
                    for _ in 0..HUGE / (1 << 16) {
                        if s.write_all(&chunk).is_err() {
                            return; // the client hung up: good
                        }
                    }
                } else if let Some(body) = src.file(path) {
                    let head = format!(
                        "HTTP/1.1 200 OK\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                        body.len()
                    );
                    let _ = s.write_all(head.as_bytes()).and_then(|()| s.write_all(&body));
                } else {
                    let _ = s.write_all(b"HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\n\r\n");
                }
            });
        }
    });
    port
}

#[test]
fn a_200_mb_body_over_http_is_refused_without_reading_it_all() {
    for declare_length in [true, false] {
        let port = huge_server(declare_length);
        let dir = tempfile::tempdir().unwrap();
        let t0 = Instant::now();
        let mut cmd = aqmaps();
        cmd.args(["fly", "--date", DATE, "--start", START, "--server"])
            .arg(format!("http://127.0.0.1:{port}"))
            .current_dir(dir.path());
        let (out, peak_kb) = run_measured(cmd);
        let run = Run { out, dir, secs: t0.elapsed().as_secs_f64() };
        refused(&run, 3, "larger than the 16777216-byte limit");
        assert!(run.err().contains(&format!("http://127.0.0.1:{port}/{AQ}")), "{}", run.err());
        eprintln!(
            "200 MB over HTTP (Content-Length {declare_length}): peak RSS {peak_kb} kB, {:.2} s",
            run.secs
        );
        assert!(peak_kb < 64 * 1024, "peak RSS {peak_kb} kB");
        assert!(run.secs < 20.0, "{:.1} s", run.secs);
    }
}

#[test]
fn checking_a_200_mb_flightpath_is_refused_without_reading_it_all() {
    // It used to be read whole: 620 MB of memory and 87 s for a 200 MB line
    // of NULs. Now refused at the same 16 MiB cap as the day's data.
    let dir = tempfile::tempdir().unwrap();
    let fp = dir.path().join("flightpath-01-01-2020.txt");
    std::fs::File::create(&fp).unwrap().set_len(HUGE).unwrap();
    let mut cmd = aqmaps();
    cmd.args(["check", "--date", DATE, "--start", START]).arg(&fp);
    let (out, peak_kb) = run_measured(cmd);
    let err = stderr(&out);
    assert_eq!(code(&out), 3, "{err}");
    assert!(err.contains("flightpath-01-01-2020.txt") && err.contains("16777216-byte limit"));
    assert_eq!(err.lines().count(), 1, "{err}");
    eprintln!("check of a 200 MB flightpath: peak RSS {peak_kb} kB");
    assert!(peak_kb < 64 * 1024, "peak RSS {peak_kb} kB");
    // A long line within the cap is a format violation quoted by excerpt.
    std::fs::write(&fp, vec![b'x'; 4 << 20]).unwrap();
    let out = aqmaps().args(["check", "--date", DATE, "--start", START]).arg(&fp).output().unwrap();
    assert_eq!(code(&out), 1);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("[format]") && text.contains("(4194304 bytes)"), "{}", &text[..300]);
    assert!(out.stdout.len() < 2000, "{} bytes of report", out.stdout.len());
}
