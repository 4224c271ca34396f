//! Round trips of the exports: every `.plan`, `.waypoints` and `.kml` file
//! is parsed back (serde / `serde_json::Value` for the plan, a line parser
//! for WPL, the `kml` crate's reader for KML) and compared with the flight
//! it came from to within 1e-12 degrees; the plan is held to
//! QGroundControl's loader rules and its fences to clockwise winding. Also
//! the command line (`export`, `fly --export`, `batch --export`) and the
//! flight stats.
//!
//! The flights come from the built-in sample world; one test flies the real
//! data in `../shared/webserver` (skipped with a note when it is missing,
//! a failure when `CI` is set).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use aqmaps::dayplan::{Leg, Route};
use aqmaps::export::{self, ExportOptions, Format, PlanFile, WaypointSelection, READ_ACCEPTANCE_M};
use aqmaps::geometry::{Point, Polygon};
use aqmaps::plan::Effort;
use aqmaps::run::job::{self, Job, Outcome};
use aqmaps::source::SampleSource;
use aqmaps::stats::Projection;
use aqmaps::world::{NoFlyZone, Reading, Sensor, World, CONFINEMENT};
use chrono::NaiveDate;
use kml::types::{Geometry, Placemark};
use kml::{Kml, KmlReader};
use serde_json::Value;

const TOL: f64 = 1e-12;
const START: &str = "55.944425,-3.188396";

fn date() -> NaiveDate {
    NaiveDate::from_ymd_opt(2020, 1, 1).unwrap()
}

fn start() -> Point {
    Point::new(-3.188396, 55.944425)
}

/// The sample day's flight, planned once.
fn outcome() -> &'static Outcome {
    static O: OnceLock<Outcome> = OnceLock::new();
    O.get_or_init(|| {
        let job = Job {
            date: date(),
            start: start(),
            seed: 5678,
            effort: Effort::Fast,
            bound: Default::default(),
        };
        let o = job::run(&SampleSource::new(), job).expect("the sample day flies");
        assert!(o.complete(), "the sample flight reads everything and returns");
        o
    })
}

fn render(format: Format, options: &ExportOptions) -> Vec<u8> {
    let o = outcome();
    export::render(format, &Route::from_flight(&o.plan.flight), &o.world, date(), options)
        .expect("renders")
}

#[track_caller]
fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= TOL, "{what}: {a} vs {b}");
}

/// QGroundControl's winding test (`QGCMapPolygon`): clockwise on the map
/// when Σ (lon₂ − lon₁)(lat₂ + lat₁) > 0.
fn clockwise_lat_lon(ring: &[[f64; 2]]) -> bool {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            (b[1] - a[1]) * (b[0] + a[0])
        })
        .sum::<f64>()
        > 0.0
}

/// Is `got` the ring `want` up to rotation and direction, within TOL?
fn same_ring(got: &[Point], want: &[Point]) -> bool {
    let n = want.len();
    if got.len() != n {
        return false;
    }
    let eq = |a: Point, b: Point| (a.x - b.x).abs() <= TOL && (a.y - b.y).abs() <= TOL;
    (0..n).any(|shift| {
        (0..n).all(|i| eq(got[i], want[(i + shift) % n]))
            || (0..n).all(|i| eq(got[i], want[(shift + n - i) % n]))
    })
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

/// Checks a `.plan` text by QGroundControl's loader rules and against the
/// route and world: the waypoints in order, home, altitude and fences (the
/// confinement rectangle and every zone).
fn check_plan(text: &[u8], route: &Route, world: &World, selection: WaypointSelection) {
    let a = world.area().bbox();
    let area = [
        Point::new(a.min_x, a.min_y),
        Point::new(a.max_x, a.min_y),
        Point::new(a.max_x, a.max_y),
        Point::new(a.min_x, a.max_y),
    ];
    let zones: Vec<(&str, &[Point])> =
        world.zones().iter().map(|z| (z.name.as_str(), z.polygon.vertices())).collect();
    check_plan_fenced(text, route, &area, &zones, selection);
}

/// [`check_plan`] with the fences given: the inclusion ring `area` and the
/// exclusion rings `zones` (name, ring), in order.
pub fn check_plan_fenced(
    text: &[u8],
    route: &Route,
    area: &[Point],
    zones: &[(&str, &[Point])],
    selection: WaypointSelection,
) {
    let v: Value = serde_json::from_slice(text).expect("the plan is JSON");
    assert_eq!(v["fileType"], "Plan");
    assert_eq!(v["version"], 1);
    assert_eq!(v["groundStation"], "QGroundControl");
    let m = &v["mission"];
    assert_eq!(m["version"], 2);
    assert!(m["firmwareType"] == 12 || m["firmwareType"] == 3, "PX4 or ArduPilot");
    assert_eq!(m["vehicleType"], 2, "multirotor");
    assert!(f(&m["cruiseSpeed"]) > 0.0 && f(&m["hoverSpeed"]) > 0.0);
    let home = m["plannedHomePosition"].as_array().unwrap();
    assert_eq!(home.len(), 3);
    close(f(&home[0]), route.start.y, "home latitude");
    close(f(&home[1]), route.start.x, "home longitude");

    let items = m["items"].as_array().unwrap();
    assert!(!items.is_empty(), "at least one mission item");
    for (i, it) in items.iter().enumerate() {
        for key in ["type", "command", "frame", "params", "autoContinue", "doJumpId"] {
            assert!(it.get(key).is_some(), "item {i} lacks {key}");
        }
        assert_eq!(it["type"], "SimpleItem");
        assert!(it["command"].is_u64());
        assert_eq!(it["frame"], 3, "MAV_FRAME_GLOBAL_RELATIVE_ALT");
        let params = it["params"].as_array().unwrap();
        assert_eq!(params.len(), 7, "item {i}: exactly 7 params");
        assert!(params.iter().all(|p| p.is_number() || p.is_null()));
        assert_eq!(it["autoContinue"], true);
        assert_eq!(it["doJumpId"], i as u64 + 1);
        assert_eq!(it["AltitudeMode"], 1, "altitude relative to home");
        assert!(it["AMSLAltAboveTerrain"].is_null());
        assert!(it["Altitude"].is_number());
    }
    assert_eq!(items[0]["command"], 22, "take-off first");
    assert_eq!(items.last().unwrap()["command"], 20, "return to launch last");
    let wps = &items[1..items.len() - 1];
    let legs = selection.legs(route);
    assert_eq!(wps.len(), legs.len(), "one waypoint per point");
    for (i, (w, leg)) in wps.iter().zip(&legs).enumerate() {
        assert_eq!(w["command"], 16);
        let p = w["params"].as_array().unwrap();
        close(f(&p[4]), leg.to.y, &format!("waypoint {i} latitude"));
        close(f(&p[5]), leg.to.x, &format!("waypoint {i} longitude"));
        assert_eq!(f(&p[6]), f(&w["Altitude"]));
        assert_eq!(f(&p[0]), 0.0, "no hold");
        if leg.read.is_some() {
            assert_eq!(f(&p[1]), READ_ACCEPTANCE_M, "small acceptance radius at reads");
        }
    }

    let fence = &v["geoFence"];
    assert_eq!(fence["version"], 2);
    assert!(fence["circles"].as_array().unwrap().is_empty());
    let polygons = fence["polygons"].as_array().unwrap();
    assert_eq!(polygons.len(), 1 + zones.len());
    let ring = |p: &Value| -> Vec<[f64; 2]> {
        assert_eq!(p["version"], 1);
        p["polygon"].as_array().unwrap().iter().map(|c| [f(&c[0]), f(&c[1])]).collect()
    };
    let as_points = |r: &[[f64; 2]]| r.iter().map(|c| Point::new(c[1], c[0])).collect::<Vec<_>>();
    assert_eq!(polygons[0]["inclusion"], true);
    let r0 = ring(&polygons[0]);
    assert!(clockwise_lat_lon(&r0), "inclusion fence clockwise");
    assert!(same_ring(&as_points(&r0), area), "inclusion fence = confinement area");
    for (p, (name, zone)) in polygons[1..].iter().zip(zones) {
        assert_eq!(p["inclusion"], false);
        let r = ring(p);
        assert!(clockwise_lat_lon(&r), "{name}: exclusion fence clockwise");
        assert!(same_ring(&as_points(&r), zone), "{name}: fence = zone");
    }
    assert_eq!(v["rallyPoints"]["version"], 2);
    assert!(v["rallyPoints"]["points"].as_array().unwrap().is_empty());

    // The typed model reads it back (it refuses unknown fields) and
    // re-serialises to the same JSON.
    let typed: PlanFile = serde_json::from_slice(text).expect("PlanFile reads the plan");
    assert_eq!(serde_json::to_value(&typed).unwrap(), v);
}

#[test]
fn plan_round_trips_and_follows_qgroundcontrol_loader_rules() {
    let o = outcome();
    let route = Route::from_flight(&o.plan.flight);
    let text = render(Format::Plan, &ExportOptions::default());
    check_plan(&text, &route, &o.world, WaypointSelection::Moves);
    // One waypoint per move, at exactly the flight's positions, 20 m up.
    let v: Value = serde_json::from_slice(&text).unwrap();
    let items = v["mission"]["items"].as_array().unwrap();
    let positions = o.plan.flight.positions();
    assert_eq!(items.len(), o.plan.flight.moves().len() + 2);
    for (i, p) in positions[1..].iter().enumerate() {
        let params = items[i + 1]["params"].as_array().unwrap();
        close(f(&params[4]), p.y, "latitude");
        close(f(&params[5]), p.x, "longitude");
        assert_eq!(f(&items[i + 1]["Altitude"]), 20.0);
    }
}

#[test]
fn plan_with_reads_only_has_one_waypoint_per_read() {
    let o = outcome();
    let route = Route::from_flight(&o.plan.flight);
    let opts = ExportOptions {
        waypoints: WaypointSelection::Reads,
        altitude_m: 35.5,
        ..ExportOptions::default()
    };
    let text = render(Format::Plan, &opts);
    check_plan(&text, &route, &o.world, WaypointSelection::Reads);
    let v: Value = serde_json::from_slice(&text).unwrap();
    let items = v["mission"]["items"].as_array().unwrap();
    assert_eq!(items.len(), o.plan.flight.reads() + 2);
    assert!(items[1..items.len() - 1].iter().all(|it| f(&it["Altitude"]) == 35.5));
}

/// One parsed WPL row.
struct WplRow {
    index: usize,
    current: u8,
    frame: u8,
    command: u16,
    params: [f64; 4],
    lat: f64,
    lon: f64,
    alt: f64,
    auto_continue: u8,
}

fn parse_wpl(text: &str) -> Vec<WplRow> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("QGC WPL 110"), "header line");
    lines
        .map(|line| {
            let fields: Vec<&str> = line.split('\t').collect();
            assert_eq!(fields.len(), 12, "12 tab-separated fields: {line:?}");
            let n = |i: usize| fields[i].parse::<f64>().unwrap_or_else(|_| panic!("{line:?}"));
            WplRow {
                index: fields[0].parse().unwrap(),
                current: fields[1].parse().unwrap(),
                frame: fields[2].parse().unwrap(),
                command: fields[3].parse().unwrap(),
                params: [n(4), n(5), n(6), n(7)],
                lat: n(8),
                lon: n(9),
                alt: n(10),
                auto_continue: fields[11].parse().unwrap(),
            }
        })
        .collect()
}

#[test]
fn waypoints_file_round_trips_with_home_first() {
    let o = outcome();
    let text = String::from_utf8(render(Format::Waypoints, &ExportOptions::default())).unwrap();
    let rows = parse_wpl(&text);
    let positions = o.plan.flight.positions();
    let moves = o.plan.flight.moves();
    // Home, take-off, one waypoint per move, return to launch.
    assert_eq!(rows.len(), 1 + 1 + moves.len() + 1);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.index, i);
        assert_eq!(r.auto_continue, 1);
        assert_eq!(r.current, u8::from(i == 0));
    }
    let home = &rows[0];
    assert_eq!((home.frame, home.command), (0, 16), "home is absolute");
    close(home.lat, o.job.start.y, "home latitude");
    close(home.lon, o.job.start.x, "home longitude");
    assert_eq!((rows[1].frame, rows[1].command, rows[1].alt), (3, 22, 20.0));
    let last = rows.last().unwrap();
    assert_eq!((last.frame, last.command), (3, 20));
    for (i, (r, m)) in rows[2..rows.len() - 1].iter().zip(moves).enumerate() {
        assert_eq!((r.frame, r.command, r.alt), (3, 16, 20.0), "row {}", i + 2);
        close(r.lat, positions[i + 1].y, "latitude");
        close(r.lon, positions[i + 1].x, "longitude");
        assert_eq!(r.params[0], 0.0);
        if m.read.is_some() {
            assert_eq!(r.params[1], READ_ACCEPTANCE_M);
        }
    }
}

fn placemarks<'a>(
    k: &'a Kml,
    folder: Option<&str>,
    out: &mut Vec<(Option<String>, &'a Placemark)>,
) {
    match k {
        Kml::KmlDocument(d) => d.elements.iter().for_each(|e| placemarks(e, folder, out)),
        Kml::Document { elements, .. } => elements.iter().for_each(|e| placemarks(e, folder, out)),
        Kml::Folder(fo) => {
            fo.elements.iter().for_each(|e| placemarks(e, fo.name.as_deref(), out));
        }
        Kml::Placemark(p) => out.push((folder.map(str::to_string), p)),
        _ => {}
    }
}

fn style_urls(p: &Placemark) -> Option<String> {
    p.style_url.clone().or_else(|| {
        p.children.iter().find(|c| c.name == "styleUrl").and_then(|c| c.content.clone())
    })
}

fn styles(k: &Kml, out: &mut Vec<kml::types::Style>) {
    match k {
        Kml::KmlDocument(d) => d.elements.iter().for_each(|e| styles(e, out)),
        Kml::Document { elements, .. } => elements.iter().for_each(|e| styles(e, out)),
        Kml::Style(s) => out.push(s.clone()),
        _ => {}
    }
}

#[test]
fn kml_has_a_placemark_per_sensor_plus_the_flight() {
    let o = outcome();
    let text = String::from_utf8(render(Format::Kml, &ExportOptions::default())).unwrap();
    let doc: Kml = KmlReader::<_, f64>::from_string(&text).read().expect("KML parses");
    let mut all = Vec::new();
    placemarks(&doc, None, &mut all);
    let in_folder = |name: &str| -> Vec<&Placemark> {
        all.iter().filter(|(f, _)| f.as_deref() == Some(name)).map(|(_, p)| *p).collect()
    };
    let sensors = in_folder("Sensors");
    let flight = in_folder("Flight");
    let n = o.world.sensors().len();
    // How we count: N sensor Placemarks (folder "Sensors") + 1 flight
    // Placemark (folder "Flight") = N + 1; the zones and the confinement
    // outline are Placemarks of their own folders on top.
    assert_eq!(sensors.len() + flight.len(), n + 1);
    assert_eq!(all.len(), n + 1 + o.world.zones().len() + 1);

    let mut style_list = Vec::new();
    styles(&doc, &mut style_list);
    for (i, (s, p)) in o.world.sensors().iter().zip(&sensors).enumerate() {
        assert_eq!(p.name.as_deref(), Some(s.location.as_str()));
        let Some(Geometry::Point(pt)) = &p.geometry else { panic!("sensor {i} is not a Point") };
        close(pt.coord.x, s.position.x, "sensor longitude");
        close(pt.coord.y, s.position.y, "sensor latitude");
        // The style's icon colour is the marker colour as aabbggrr.
        let rgb = s.marker(o.plan.flight.was_read(i)).colour();
        let url = style_urls(p).expect("a styleUrl");
        let style = style_list
            .iter()
            .find(|st| st.id.as_deref() == url.strip_prefix('#'))
            .unwrap_or_else(|| panic!("no style {url}"));
        let want = format!("ff{}{}{}", &rgb[5..7], &rgb[3..5], &rgb[1..3]);
        assert_eq!(style.icon.as_ref().unwrap().color, want, "{}", s.location);
    }

    let Some(Geometry::LineString(line)) = &flight[0].geometry else { panic!("no LineString") };
    let positions = o.plan.flight.positions();
    assert_eq!(line.coords.len(), positions.len());
    for (c, p) in line.coords.iter().zip(&positions) {
        close(c.x, p.x, "flight longitude");
        close(c.y, p.y, "flight latitude");
        assert_eq!(c.z, Some(20.0));
    }

    let zones = in_folder("No-fly zones");
    assert_eq!(zones.len(), o.world.zones().len());
    for (p, z) in zones.iter().zip(o.world.zones()) {
        assert_eq!(p.name.as_deref(), Some(z.name.as_str()));
        let Some(Geometry::Polygon(poly)) = &p.geometry else { panic!("zone is not a Polygon") };
        let ring: Vec<Point> = poly.outer.coords.iter().map(|c| Point::new(c.x, c.y)).collect();
        assert_eq!(ring.first(), ring.last(), "KML rings are closed");
        assert!(same_ring(&ring[..ring.len() - 1], z.polygon.vertices()), "{}", z.name);
    }
    let area = in_folder("Confinement area");
    assert_eq!(area.len(), 1);
    assert!(matches!(area[0].geometry, Some(Geometry::Polygon(_))));
}

#[test]
fn kml_escapes_names() {
    let zone = NoFlyZone {
        name: "Tom & \"Jerry's\" <Hall>".into(),
        polygon: Polygon::new(&[
            Point::new(-3.190, 55.945),
            Point::new(-3.189, 55.945),
            Point::new(-3.189, 55.944),
        ])
        .unwrap(),
    };
    let sensor = Sensor {
        location: "a.b.c".into(),
        position: Point::new(-3.1878, 55.9446),
        battery: 50.0,
        reading: Reading::Missing("<null>&".into()),
    };
    let world = World::new(vec![sensor], vec![zone], CONFINEMENT).unwrap();
    let route = Route {
        start: Point::new(-3.1878, 55.9443),
        legs: vec![Leg { to: Point::new(-3.1878, 55.9446), read: Some(0) }],
    };
    let bytes =
        export::render(Format::Kml, &route, &world, date(), &ExportOptions::default()).unwrap();
    let text = String::from_utf8(bytes).unwrap();
    assert!(text.contains("Tom &amp; &quot;Jerry&apos;s&quot; &lt;Hall&gt;"), "{text}");
    let doc: Kml = KmlReader::<_, f64>::from_string(&text).read().unwrap();
    let mut all = Vec::new();
    placemarks(&doc, None, &mut all);
    assert!(all.iter().any(|(_, p)| p.name.as_deref() == Some("Tom & \"Jerry's\" <Hall>")));
    assert!(all
        .iter()
        .any(|(_, p)| p.description.as_deref().is_some_and(|d| d.contains("<null>&"))));
}

#[test]
fn stats_use_the_local_projection() {
    let o = outcome();
    let s = o.stats(4.0);
    // Independent sum over the moves with the two scale factors.
    let phi = ((CONFINEMENT.min_y + CONFINEMENT.max_y) / 2.0).to_radians();
    let m_lat = 111_132.954 - 559.822 * (2.0 * phi).cos() + 1.175 * (4.0 * phi).cos();
    let m_lon = 111_412.84 * phi.cos() - 93.5 * (3.0 * phi).cos();
    let want: f64 = o
        .plan
        .flight
        .moves()
        .iter()
        .map(|m| ((m.to.x - m.from.x) * m_lon).hypot((m.to.y - m.from.y) * m_lat))
        .sum();
    assert!((s.metres - want).abs() < 1e-6, "{} vs {want}", s.metres);
    assert!((s.seconds - want / 4.0).abs() < 1e-6);
    assert_eq!(s.reads, o.plan.flight.reads());
    assert_eq!(s.battery_replacements, o.battery_list());
    // Every move is 0.0003°, between 18.74 m (east-west) and 33.41 m.
    let moves = o.plan.flight.moves().len() as f64;
    assert!(s.metres > 18.7 * moves && s.metres < 33.5 * moves);
    assert_eq!(Projection::for_area(CONFINEMENT).metres_per_deg_lat, m_lat);
}

// ---- the command line ----

fn aqmaps(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aqmaps"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

#[track_caller]
fn ok(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(0), "{err}");
    err
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn fly_export_and_the_export_command_write_the_same_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let err =
        ok(&aqmaps(d, &["fly", "--date", "2020-01-01", "--start", START, "--export", "plan"]));
    assert!(err.contains("flight: ") && err.contains(" m, about "), "stats line: {err}");
    assert!(err.contains("mission-01-01-2020.plan"), "{err}");
    assert_eq!(
        names(d),
        ["flightpath-01-01-2020.txt", "mission-01-01-2020.plan", "readings-01-01-2020.geojson"]
    );
    let fly_plan = std::fs::read(d.join("mission-01-01-2020.plan")).unwrap();

    // Re-export the written flightpath: the same plan, byte for byte.
    let sub = d.join("again");
    std::fs::create_dir(&sub).unwrap();
    let fp = d.join("flightpath-01-01-2020.txt");
    let fp = fp.to_str().unwrap();
    let common = ["export", fp, "--date", "2020-01-01", "--start", START];
    ok(&aqmaps(&sub, &[&common[..], &["--format", "plan"]].concat()));
    assert_eq!(std::fs::read(sub.join("mission-01-01-2020.plan")).unwrap(), fly_plan);

    // The other formats, with -o and to stdout.
    std::fs::create_dir(sub.join("out")).unwrap();
    ok(&aqmaps(&sub, &[&common[..], &["--format", "kml", "-o", "out/x.kml"]].concat()));
    assert!(sub.join("out/x.kml").is_file());
    let out = aqmaps(&sub, &[&common[..], &["--format", "waypoints", "-o", "-"]].concat());
    ok(&out);
    let rows = parse_wpl(std::str::from_utf8(&out.stdout).unwrap());
    let moves =
        std::fs::read_to_string(d.join("flightpath-01-01-2020.txt")).unwrap().lines().count();
    assert_eq!(rows.len(), moves + 3);
    ok(&aqmaps(&sub, &[&common[..], &["--format", "kml", "--altitude", "30"]].concat()));
    let kml = std::fs::read_to_string(sub.join("flight-01-01-2020.kml")).unwrap();
    assert!(kml.contains(",30\n"), "altitude 30 m in the LineString");
}

#[test]
fn export_refuses_an_illegal_flightpath_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(&aqmaps(d, &["fly", "--date", "2020-01-01", "--start", START]));
    let text = std::fs::read_to_string(d.join("flightpath-01-01-2020.txt")).unwrap();
    // Swap the heading of the first move: its end point no longer matches.
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut f: Vec<&str> = lines[0].split(',').collect();
    let heading = if f[3] == "0" { "180" } else { "0" };
    f[3] = heading;
    lines[0] = f.join(",");
    let bad = d.join("bad.txt");
    std::fs::write(&bad, lines.join("\n") + "\n").unwrap();
    let sub = d.join("sub");
    std::fs::create_dir(&sub).unwrap();
    let out = aqmaps(
        &sub,
        &[
            "export",
            bad.to_str().unwrap(),
            "--date",
            "2020-01-01",
            "--start",
            START,
            "--format",
            "plan",
        ],
    );
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a legal flight"));
    assert!(names(&sub).is_empty());
    // And a bad option is a usage error.
    let out = aqmaps(
        d,
        &[
            "export",
            "x",
            "--date",
            "2020-01-01",
            "--start",
            START,
            "--format",
            "plan",
            "--altitude",
            "-1",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn batch_json_has_stats_and_writes_exports() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = aqmaps(
        d,
        &[
            "batch",
            "--from",
            "2020-01-01",
            "--to",
            "2020-01-02",
            "--start",
            START,
            "--effort",
            "fast",
            "--out",
            ".",
            "--export",
            "waypoints",
            "--json",
        ],
    );
    ok(&out);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let flights = v["per_flight"].as_array().unwrap();
    assert_eq!(flights.len(), 2);
    for fl in flights {
        let metres = f(&fl["metres"]);
        let moves = fl["moves"].as_u64().unwrap() as f64;
        assert!(metres > 18.7 * moves && metres < 33.5 * moves, "{fl}");
        assert!((f(&fl["duration_seconds"]) - metres / 5.0).abs() < 1e-9);
    }
    let mean = (f(&flights[0]["metres"]) + f(&flights[1]["metres"])) / 2.0;
    assert!((f(&v["mean_metres"]) - mean).abs() < 1e-9);
    assert!(v["mean_duration_seconds"].is_number());
    let files = names(d);
    for n in ["mission-01-01-2020.waypoints", "mission-02-01-2020.waypoints"] {
        assert!(files.contains(&n.to_string()), "{files:?}");
    }
}

#[test]
fn fly_json_has_stats() {
    let dir = tempfile::tempdir().unwrap();
    let out = aqmaps(
        dir.path(),
        &["fly", "--date", "2020-01-01", "--start", START, "--json", "--speed", "2.5"],
    );
    ok(&out);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = &v["stats"];
    assert_eq!(f(&s["speed_m_s"]), 2.5);
    assert!((f(&s["duration_seconds"]) - f(&s["metres"]) / 2.5).abs() < 1e-9);
    assert_eq!(s["reads"], 33);
    assert_eq!(
        s["battery_replacements"].as_array().unwrap().len(),
        v["low_battery"].as_array().unwrap().len()
    );
}

/// `../shared/webserver`, or `None` (skip) outside CI.
fn webserver() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/webserver");
    if p.is_dir() {
        return Some(p);
    }
    assert!(std::env::var_os("CI").is_none(), "{} is missing under CI", p.display());
    eprintln!("note: {} not found; skipping the real-data export test", p.display());
    None
}

#[test]
fn real_data_plan_is_exactly_the_flight_with_the_real_fences() {
    let Some(web) = webserver() else { return };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let web = web.to_str().unwrap();
    let args = ["fly", "--date", "2020-01-01", "--start", START, "--data", web, "--export", "plan"];
    ok(&aqmaps(d, &args));
    let src = aqmaps::source::DirSource::new(Path::new(web)).unwrap();
    let world = aqmaps::source::load_day(&src, date()).unwrap().world;
    let text = std::fs::read_to_string(d.join("flightpath-01-01-2020.txt")).unwrap();
    let route = Route::parse_flightpath(&text, &world, start()).unwrap();
    let plan = std::fs::read(d.join("mission-01-01-2020.plan")).unwrap();
    check_plan(&plan, &route, &world, WaypointSelection::Moves);
    assert_eq!(world.zones().len(), 4, "the four real buildings");
}
