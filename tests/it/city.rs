//! Worlds built from real city data (issue 23), through the library the
//! `world build` command uses: the counts on the shared OpenStreetMap
//! extracts, the coverage property checked by an independent reader
//! (`tests/tools/check_city_world.py`: its own PBF decoder, its own ring
//! assembly, plain geometry in metres), the ED-269 cases of the shared zone
//! file, Sensor.Community aggregation and snapping, byte-identical output,
//! and (slow suite) fleet days planned on built worlds and refereed.

use std::path::{Path, PathBuf};

use aqmaps::city::{uas::Ignored, CityWorld, Options};
use aqmaps::geometry::Point;
use aqmaps::source::citybuild::{build, load, render, Spec};
use aqmaps::source::osm::read_buildings;
use aqmaps::world::{Reading, Rules};

use crate::util::{shared, slow_tests_enabled};

const HELSINKI_DEPOTS: [&str; 2] = ["rautatientori=60.1712,24.9445", "esplanadi=60.1677,24.9470"];
const KOTKA_DEPOTS: [&str; 2] = ["west=60.5300,26.9433", "east=60.5300,26.9567"];

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/city").join(name)
}

fn helsinki_spec(osm: &Path, date: &str) -> Spec {
    Spec {
        buildings: vec![osm.join("helsinki-centre.osm.pbf")],
        zones: vec![osm.join("helsinki-zones.ed269.json")],
        sensors: vec![osm.join("helsinki-sensors.csv")],
        depots: HELSINKI_DEPOTS.iter().map(|s| s.to_string()).collect(),
        date: Some(date.parse().unwrap()),
        name: Some("Helsinki centre".into()),
        ..Spec::default()
    }
}

fn kotka_spec(osm: &Path) -> Spec {
    Spec {
        buildings: vec![osm.join("kotka-karhula.osm.pbf")],
        sensors: vec![fixture("kotka-sensors.csv")],
        depots: KOTKA_DEPOTS.iter().map(|s| s.to_string()).collect(),
        date: Some("2021-06-15".parse().unwrap()),
        name: Some("Kotka-Karhula".into()),
        ..Spec::default()
    }
}

fn built(spec: &Spec, options: Options) -> (CityWorld, String) {
    let loaded = load(spec, Rules::campus(), options).unwrap_or_else(|e| panic!("{e}"));
    let cw = build(&loaded).unwrap_or_else(|e| panic!("{e}"));
    let text = render(&cw, loaded.osm);
    (cw, text)
}

/// Runs the independent checker; panics with its report unless it passes.
fn independent_check(world: &Path, buildings: &Path, margin: f64) -> String {
    let tool = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/tools/check_city_world.py");
    let o = std::process::Command::new("python3")
        .arg(tool)
        .arg("--world")
        .arg(world)
        .arg("--buildings")
        .arg(buildings)
        .arg("--margin")
        .arg(margin.to_string())
        .arg("--tolerance")
        .arg("0.01")
        .arg("--sample")
        .arg("1")
        .output()
        .expect("python3 runs");
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "the independent check failed:\n{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

#[test]
fn the_shared_extracts_give_the_documented_building_counts() {
    let Some(osm) = shared("osm") else { return };
    let h = read_buildings(&osm.join("helsinki-centre.osm.pbf")).unwrap();
    let ways = h.footprints.iter().filter(|f| f.id.starts_with("way/") && !f.part).count();
    let rels = h.footprints.iter().filter(|f| f.id.starts_with("relation/")).count();
    assert_eq!((ways, rels, ways + rels), (385, 61, 446));
    assert!(h.osm);
    // What is not used is counted with a reason: read = used + dropped
    // (building:part ways are counted apart).
    let parts_used = h.footprints.iter().filter(|f| f.part).count();
    assert_eq!(h.read(), 446 + h.dropped.len() - (h.parts - parts_used));
    let k = read_buildings(&osm.join("kotka-karhula.osm.pbf")).unwrap();
    assert_eq!((k.footprints.len(), k.relations), (2171, 0));
}

#[test]
fn a_truncated_or_foreign_file_is_refused_in_one_line() {
    let Some(osm) = shared("osm") else { return };
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(osm.join("helsinki-centre.osm.pbf")).unwrap();
    let cut = dir.path().join("cut.osm.pbf");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let junk = dir.path().join("junk.osm.pbf");
    std::fs::write(&junk, b"PK\x03\x04 this is a zip, not a PBF file at all").unwrap();
    for p in [cut, junk] {
        let e = read_buildings(&p).unwrap_err();
        assert!(!e.contains('\n') && !e.ends_with('.'), "{e}");
    }
}

#[test]
fn helsinki_world_applies_the_ed269_cases_and_covers_the_circles() {
    let Some(osm) = shared("osm") else { return };
    let (cw, text) = built(&helsinki_spec(&osm, "2021-06-15"), Options::default());
    let r = &cw.report;
    let applied: Vec<&str> = r.uas_applied.iter().map(|s| s.split(' ').next().unwrap()).collect();
    assert_eq!(applied, ["HEL-P1", "HEL-R1", "HEL-T1"]);
    let ignored: Vec<(&str, Ignored)> =
        r.uas_ignored.iter().map(|(s, w)| (s.split(' ').next().unwrap(), *w)).collect();
    assert_eq!(ignored, [("HEL-N1", Ignored::NoRestriction), ("HEL-H1", Ignored::Vertical)]);
    // Every point of the applied circles is in a zone (closed).
    let proj = aqmaps::geometry::Projection::for_area(cw.world.area().bbox());
    for (lon, lat, radius) in [(24.9475, 60.1688, 45.0), (24.937, 60.17, 50.0)] {
        for k in 0..256 {
            let a = k as f64 * std::f64::consts::TAU / 256.0;
            let p = Point::new(
                lon + radius * a.cos() / proj.metres_per_deg_lon,
                lat + radius * a.sin() / proj.metres_per_deg_lat,
            );
            assert!(
                cw.world.segment_touches_zone(p, p),
                "({lon}, {lat}) r {radius} at {k}/256 is not covered"
            );
        }
    }
    // Provenance: the ED-269 identifiers and OSM ids are on the zones.
    assert!(text.contains("\"HEL-P1 Esplanadi event\"") && text.contains("\"way/"));
    assert!(text.contains("\"attribution\":\"© OpenStreetMap contributors\""));
    assert_eq!(r.zones, cw.world.zones().len());
    // The market-day zone does not apply the day after.
    let (next, _) = built(&helsinki_spec(&osm, "2021-06-16"), Options::default());
    assert!(next
        .report
        .uas_ignored
        .iter()
        .any(|(s, w)| s.starts_with("HEL-T1") && *w == Ignored::Date));
    assert_eq!(next.report.uas_applied.len(), 2);
}

#[test]
fn the_same_inputs_give_the_same_bytes() {
    let Some(osm) = shared("osm") else { return };
    let (_, a) = built(&helsinki_spec(&osm, "2021-06-15"), Options::default());
    let (_, b) = built(&helsinki_spec(&osm, "2021-06-15"), Options::default());
    assert!(a == b, "two builds differ");
    // And the file is a valid world that reads back to the same world.
    let w = aqmaps::source::parse_world(&a).unwrap();
    assert_eq!(w.zones().len(), aqmaps::source::parse_world(&b).unwrap().zones().len());
}

#[test]
fn sensor_community_readings_and_rounded_positions_with_and_without_snap() {
    let Some(osm) = shared("osm") else { return };
    let spec = Spec {
        buildings: vec![osm.join("helsinki-centre.osm.pbf")],
        sensors: vec![fixture("sensor-community-helsinki.csv")],
        depots: HELSINKI_DEPOTS.iter().map(|s| s.to_string()).collect(),
        date: Some("2021-06-15".parse().unwrap()),
        ..Spec::default()
    };
    let (plain, _) = built(&spec, Options::default());
    let s = plain.world.sensors();
    assert_eq!(s.len(), 16, "one sensor per sensor_id");
    let by = |id: &str| s.iter().find(|x| x.location == id).unwrap();
    // The mean of the day's P2 values (1.50, 2.25, 0.50), not the other day's 88.
    assert_eq!(by("3001").reading, Reading::Value(1.42));
    assert_eq!(by("3036").reading, Reading::Missing("NaN".into()));
    assert!(s.iter().all(|x| x.battery == 100.0));
    // Positions rounded to 0.001° put some sensors inside buildings.
    let inside = plain.report.inside_zone.clone();
    assert!(inside.len() >= 3, "{inside:?}");
    for id in &inside {
        assert!(plain.world.segment_touches_zone(by(id).position, by(id).position));
    }
    // With --snap 30 most move out, by at most 30 m, and say so.
    let (snapped, text) = built(&spec, Options { snap_m: Some(30.0), ..Options::default() });
    assert!(!snapped.report.snapped.is_empty());
    let proj = aqmaps::geometry::Projection::for_area(snapped.world.area().bbox());
    for (id, metres) in &snapped.report.snapped {
        let k = snapped.world.sensor_index(id).unwrap();
        let now = snapped.world.sensors()[k].position;
        let was = snapped.snapped[k].as_ref().unwrap().from;
        assert_eq!(was, by(id).position);
        assert!(snapped.world.position_is_free(now), "{id} is not free after snapping");
        let d = proj.distance_m(was, now);
        assert!(d <= 30.0 && (d - metres).abs() < 0.01, "{id}: {d} m, reported {metres}");
        assert!(inside.contains(id));
    }
    assert_eq!(snapped.report.snapped.len() + snapped.report.inside_zone.len(), inside.len());
    assert!(text.contains("\"snapped_from\"") && text.contains("\"snapped_m\""));
}

#[test]
fn max_zones_closes_gaps_without_uncovering() {
    let Some(osm) = shared("osm") else { return };
    let spec = helsinki_spec(&osm, "2021-06-15");
    // The exact zones (no simplification), which the closing must contain.
    let (free, _) = built(&spec, Options { simplify_m: 0.0, ..Options::default() });
    let (few, text) = built(&spec, Options { max_zones: Some(60), ..Options::default() });
    assert!(
        few.report.zones <= 60 && few.report.zones < free.report.zones,
        "{} zones",
        few.report.zones
    );
    assert!(few.report.closing_m.is_some());
    // Every exact zone lies within the closed world's zones: each of its
    // vertices is in a closed zone.
    for z in free.world.zones() {
        for &p in z.polygon.vertices() {
            assert!(few.world.segment_touches_zone(p, p), "vertex {p:?} uncovered by --max-zones");
        }
    }
    if slow_tests_enabled() {
        let dir = tempfile::tempdir().unwrap();
        let w = dir.path().join("few.geojson");
        std::fs::write(&w, text).unwrap();
        independent_check(&w, &osm.join("helsinki-centre.osm.pbf"), 5.0);
    }
}

#[test]
fn every_footprint_is_covered_by_its_margin_checked_independently() {
    if !slow_tests_enabled() {
        eprintln!("note: set AQMAPS_SLOW_TESTS=1 to run the independent coverage check");
        return;
    }
    let Some(osm) = shared("osm") else { return };
    let dir = tempfile::tempdir().unwrap();
    for (spec, pbf, margin) in [
        (helsinki_spec(&osm, "2021-06-15"), "helsinki-centre.osm.pbf", 5.0),
        (kotka_spec(&osm), "kotka-karhula.osm.pbf", 5.0),
        (
            Spec { zones: vec![], ..helsinki_spec(&osm, "2021-06-15") },
            "helsinki-centre.osm.pbf",
            12.0,
        ),
    ] {
        let (_, text) = built(&spec, Options { margin_m: margin, ..Options::default() });
        let w = dir.path().join("w.geojson");
        std::fs::write(&w, text).unwrap();
        let out = independent_check(&w, &osm.join(pbf), margin);
        assert!(out.contains("problems=0"), "{out}");
    }
}

/// Plans the world file with the binary and referees the plan directory.
fn plan_and_referee(world: &Path, dir: &Path) -> serde_json::Value {
    let out = crate::util::aqmaps()
        .args(["fleet", "--world"])
        .arg(world)
        .arg("--out")
        .arg(dir)
        .output()
        .expect("the binary runs");
    let code = out.status.code().unwrap();
    assert!(code == 0 || code == 4, "fleet exit {code}: {}", String::from_utf8_lossy(&out.stderr));
    let tool = shared("tools/validate_fleet.py").expect("the referee");
    let o = std::process::Command::new("python3")
        .arg(tool)
        .arg("--world")
        .arg(world)
        .arg("--dir")
        .arg(dir)
        .arg("--json")
        .output()
        .expect("python3 runs");
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("referee output: {e}: {}", String::from_utf8_lossy(&o.stderr)))
}

#[test]
fn a_built_helsinki_world_plans_legal_and_complete() {
    if !slow_tests_enabled() {
        eprintln!("note: set AQMAPS_SLOW_TESTS=1 to plan the built Helsinki world");
        return;
    }
    let Some(osm) = shared("osm") else { return };
    let dir = tempfile::tempdir().unwrap();
    let (_, text) = built(&helsinki_spec(&osm, "2021-06-15"), Options::default());
    let w = dir.path().join("helsinki.geojson");
    std::fs::write(&w, text).unwrap();
    let v = plan_and_referee(&w, &dir.path().join("plan"));
    assert_eq!((v["legal"].as_bool(), v["complete"].as_bool()), (Some(true), Some(true)), "{v}");
}

/// The built Kotka world (150 street sensors, 829 zones, 2 depots) plans
/// legal and complete, within 1.6 times its lower bound (927 moves against
/// 621: 1.49; 1,108 before the beam weighed legs of 14–30 moves alike, when
/// 17 of its 40 sortie flights hovered beside a sensor and failed).
#[test]
fn a_built_kotka_world_plans_legal_and_complete() {
    if !slow_tests_enabled() {
        eprintln!("note: set AQMAPS_SLOW_TESTS=1 to plan the built Kotka world (about 30 s)");
        return;
    }
    let Some(osm) = shared("osm") else { return };
    let dir = tempfile::tempdir().unwrap();
    let (_, text) = built(&kotka_spec(&osm), Options::default());
    let w = dir.path().join("kotka.geojson");
    std::fs::write(&w, text).unwrap();
    let v = plan_and_referee(&w, &dir.path().join("plan"));
    assert_eq!((v["legal"].as_bool(), v["complete"].as_bool()), (Some(true), Some(true)), "{v}");
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("plan/plan.json")).unwrap()).unwrap();
    let (moves, bound) =
        (v["total_moves"].as_f64().unwrap(), plan["lower_bound"].as_f64().unwrap());
    assert!(moves <= 1.6 * bound, "{moves} moves against a lower bound of {bound}");
}

/// 300 seeded random sensors over the Kotka extract, snapped 40 m, four
/// depots (the README's `k300` world): legal, complete and within 1.6
/// times its lower bound (1,480 moves against 949: 1.56; 1,531, 1.61,
/// before its two loners were spliced into another sortie's flight, and
/// 1,615 before a flight whose beams all hovered before one sensor gave up
/// that sensor alone, when the repair cut such routes by their costliest
/// sensors and 8 of 33 sortie flights failed).
#[test]
fn a_random_kotka_world_of_300_sensors_plans_legal_complete_and_near_its_bound() {
    if !slow_tests_enabled() {
        eprintln!("note: set AQMAPS_SLOW_TESTS=1 to plan 300 random Kotka sensors (about 50 s)");
        return;
    }
    let Some(osm) = shared("osm") else { return };
    let dir = tempfile::tempdir().unwrap();
    let pbf = osm.join("kotka-karhula.osm.pbf");
    let tool = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/tools/random_sensors.py");
    let o = std::process::Command::new("python3")
        .arg(tool)
        .arg(&pbf)
        .args(["--count", "300", "--prefix", "r", "--seed", "4"])
        .output()
        .expect("python3 runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = dir.path().join("k300.csv");
    std::fs::write(&csv, &o.stdout).unwrap();
    let depots = [
        "west=60.5300,26.9433",
        "east=60.5300,26.9567",
        "north=60.5360,26.9480",
        "south=60.5250,26.9500",
    ];
    let spec = Spec {
        buildings: vec![pbf],
        sensors: vec![csv],
        depots: depots.iter().map(|s| s.to_string()).collect(),
        ..Spec::default()
    };
    let (_, text) = built(&spec, Options { snap_m: Some(40.0), ..Options::default() });
    let w = dir.path().join("k300.geojson");
    std::fs::write(&w, text).unwrap();
    let v = plan_and_referee(&w, &dir.path().join("plan"));
    assert_eq!((v["legal"].as_bool(), v["complete"].as_bool()), (Some(true), Some(true)), "{v}");
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("plan/plan.json")).unwrap()).unwrap();
    assert_eq!(plan["sensors_read"].as_u64(), Some(300), "every sensor read");
    let (moves, bound) =
        (v["total_moves"].as_f64().unwrap(), plan["lower_bound"].as_f64().unwrap());
    assert!(moves <= 1.6 * bound, "{moves} moves against a lower bound of {bound}");
}
