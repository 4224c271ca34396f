//! The archive end to end on the sample world: add, re-add, replace,
//! order, merge, check, refuse.

use std::path::{Path, PathBuf};

use chrono::NaiveDate;

use super::ingest::{self, flight_record};
use super::record::{DayRecord, Status};
use super::store::{add, AddOptions, Archive};
use super::verify::{check, dump};
use crate::geometry::Point;
use crate::plan::{plan, Effort, PlanConfig};
use crate::source::{load_day, SampleSource};

const START: Point = Point { x: -3.188396, y: 55.944425 };

fn date(d: u32) -> NaiveDate {
    NaiveDate::from_ymd_opt(2020, 2, d).unwrap()
}

/// A sample day flown, as the two files a flight writes.
fn flown(d: NaiveDate) -> (crate::world::World, String, String) {
    let day = load_day(&SampleSource::new(), d).unwrap();
    let p = plan(&day.world, START, &PlanConfig { seed: 1, effort: Effort::Fast }).unwrap();
    let mut fp = Vec::new();
    crate::report::write_flightpath(&mut fp, &p.flight, &day.world).unwrap();
    let mut rd = Vec::new();
    crate::report::write_readings(&mut rd, &p.flight, &day.world).unwrap();
    (day.world, String::from_utf8(fp).unwrap(), String::from_utf8(rd).unwrap())
}

fn record(d: NaiveDate) -> DayRecord {
    let (world, fp, rd) = flown(d);
    flight_record(d, &world, &fp, &rd).unwrap()
}

fn dump_of(path: &Path) -> String {
    dump(&Archive::open_read(path).unwrap()).unwrap()
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

#[test]
fn a_fresh_archive_checks_and_holds_every_sensor_of_every_day() {
    let dir = tmp();
    let path = dir.path().join("a.gpkg");
    let days: Vec<DayRecord> = (1..=3).map(|d| record(date(d))).collect();
    let rep = add(&path, &days, &AddOptions::default()).unwrap();
    assert!(rep.created);
    assert_eq!(rep.added, vec![date(1), date(2), date(3)]);
    let a = Archive::open_read(&path).unwrap();
    let c = check(&a).unwrap();
    assert!(c.ok(), "{:?}", c.problems);
    assert_eq!((c.days, c.readings, c.flights), (3, 3 * 33, 3));
    let back = a.days().unwrap();
    assert_eq!(back, days, "days read back are the days added");
    // Every sample day has low batteries; their readings are discarded.
    assert!(back.iter().all(|d| d.count(Status::LowBattery) > 0));
    assert!(back
        .iter()
        .flat_map(|d| &d.readings)
        .all(|r| (r.status == Status::Valid) == r.reading.is_some()));
    // No temporary file is left beside it.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["a.gpkg"]);
}

#[test]
fn same_day_twice_changed_day_any_order_and_merged_shards_give_one_dump() {
    let dir = tmp();
    let days: Vec<DayRecord> = (1..=4).map(|d| record(date(d))).collect();
    let fresh = dir.path().join("fresh.gpkg");
    add(&fresh, &days, &AddOptions::default()).unwrap();
    let want = dump_of(&fresh);

    // Re-adding changes nothing.
    let rep = add(&fresh, &days[1..3], &AddOptions::default()).unwrap();
    assert_eq!((rep.added.len(), rep.replaced.len(), rep.unchanged.len()), (0, 0, 2));
    assert_eq!(dump_of(&fresh), want);

    // Any order, one day at a time.
    let shuffled = dir.path().join("shuffled.gpkg");
    for i in [2, 0, 3, 1, 0] {
        add(&shuffled, &days[i..=i], &AddOptions::default()).unwrap();
    }
    assert_eq!(dump_of(&shuffled), want);

    // A changed day replaces that day whole, and changing it back restores
    // the archive exactly.
    let mut changed = days[2].clone();
    changed.readings[0].battery = Some(99.5);
    changed.readings.retain(|r| r.location != days[2].readings[5].location);
    let rep = add(&shuffled, std::slice::from_ref(&changed), &AddOptions::default()).unwrap();
    assert_eq!(rep.replaced, vec![date(3)]);
    let with_change = dump_of(&shuffled);
    assert_ne!(with_change, want);
    let mut expected_days = days.clone();
    expected_days[2] = changed.clone();
    let other = dir.path().join("other.gpkg");
    add(&other, &expected_days, &AddOptions::default()).unwrap();
    assert_eq!(dump_of(&other), with_change, "a replaced day is as if added fresh");
    add(&shuffled, &days[2..3], &AddOptions::default()).unwrap();
    assert_eq!(dump_of(&shuffled), want);

    // Shards merged by adding their archives.
    let (s1, s2) = (dir.path().join("s1.gpkg"), dir.path().join("s2.gpkg"));
    add(&s1, &[days[0].clone(), days[2].clone()], &AddOptions::default()).unwrap();
    add(&s2, &[days[3].clone(), days[1].clone()], &AddOptions::default()).unwrap();
    let merged = dir.path().join("merged.gpkg");
    let inputs = [ingest::classify(&s2).unwrap(), ingest::classify(&s1).unwrap()];
    let loaded = ingest::load(&inputs, &ingest::Context::default()).unwrap();
    add(&merged, &loaded, &AddOptions::default()).unwrap();
    assert_eq!(dump_of(&merged), want);
    assert!(check(&Archive::open_read(&merged).unwrap()).unwrap().ok());
}

#[test]
fn a_day_given_twice_with_different_content_is_refused_before_writing() {
    let dir = tmp();
    let path = dir.path().join("a.gpkg");
    let a = record(date(1));
    let mut b = a.clone();
    b.readings[0].battery = Some(1.0);
    let e = add(&path, &[a, b], &AddOptions::default()).unwrap_err();
    assert!(e.to_string().contains("given twice"), "{e}");
    assert!(!path.exists());
}

#[test]
fn files_that_are_not_archives_are_refused_and_left_alone() {
    let dir = tmp();
    let day = record(date(1));
    let not_sqlite = dir.path().join("x.gpkg");
    std::fs::write(&not_sqlite, b"hello, not a database at all").unwrap();
    let e = add(&not_sqlite, std::slice::from_ref(&day), &AddOptions::default()).unwrap_err();
    assert_eq!(e.exit_code(), crate::ExitCode::Usage);
    assert!(e.to_string().contains("not a GeoPackage"), "{e}");
    assert_eq!(std::fs::read(&not_sqlite).unwrap(), b"hello, not a database at all");

    // A plain SQLite database, and a GeoPackage of another schema version.
    let plain = dir.path().join("plain.sqlite");
    rusqlite::Connection::open(&plain).unwrap().execute_batch("CREATE TABLE t (x)").unwrap();
    let before = std::fs::read(&plain).unwrap();
    let e = add(&plain, std::slice::from_ref(&day), &AddOptions::default()).unwrap_err();
    assert!(e.to_string().contains("application_id"), "{e}");
    assert_eq!(std::fs::read(&plain).unwrap(), before);

    let other = dir.path().join("v2.gpkg");
    add(&other, std::slice::from_ref(&day), &AddOptions::default()).unwrap();
    rusqlite::Connection::open(&other)
        .unwrap()
        .execute("UPDATE archive_metadata SET value = '2' WHERE key = 'schema_version'", [])
        .unwrap();
    let before = std::fs::read(&other).unwrap();
    let e = add(&other, &[record(date(2))], &AddOptions::default()).unwrap_err();
    assert!(e.to_string().contains("schema version 2"), "{e}");
    assert_eq!(std::fs::read(&other).unwrap(), before);
}

#[test]
fn check_finds_a_tampered_row() {
    let dir = tmp();
    let path = dir.path().join("a.gpkg");
    add(&path, &[record(date(1)), record(date(2))], &AddOptions::default()).unwrap();
    let conn = rusqlite::Connection::open(&path).unwrap();
    conn.execute("UPDATE readings SET reading = reading + 1 WHERE status = 'valid' AND rowid = (SELECT min(rowid) FROM readings WHERE status = 'valid')", []).unwrap();
    drop(conn);
    let c = check(&Archive::open_read(&path).unwrap()).unwrap();
    assert!(!c.ok());
    assert!(
        c.problems.iter().any(|p| p.contains("days row") || p.contains("reported")),
        "{:?}",
        c.problems
    );
    // A column of the wrong type is a schema problem.
    let path2 = dir.path().join("b.gpkg");
    add(&path2, &[record(date(1))], &AddOptions::default()).unwrap();
    let conn = rusqlite::Connection::open(&path2).unwrap();
    conn.execute_batch("ALTER TABLE readings ADD COLUMN extra TEXT").unwrap();
    drop(conn);
    let c = check(&Archive::open_read(&path2).unwrap()).unwrap();
    assert!(c.problems.iter().any(|p| p.contains("readings: columns")), "{:?}", c.problems);
}

#[test]
fn the_schema_is_what_table_info_expects() {
    let dir = tmp();
    let path = dir.path().join("a.gpkg");
    add(&path, &[record(date(1))], &AddOptions::default()).unwrap();
    let conn = rusqlite::Connection::open(&path).unwrap();
    let info = |t: &str| -> Vec<(String, String, i64, i64)> {
        conn.prepare(&format!("PRAGMA table_info({t})"))
            .unwrap()
            .query_map([], |r| Ok((r.get(1)?, r.get(2)?, r.get(3)?, r.get(5)?)))
            .unwrap()
            .collect::<Result<_, _>>()
            .unwrap()
    };
    let readings = info("readings");
    let names: Vec<&str> = readings.iter().map(|c| c.0.as_str()).collect();
    assert_eq!(
        names,
        [
            "fid",
            "geom",
            "day",
            "day_start",
            "day_end",
            "location",
            "status",
            "reading",
            "reported",
            "battery",
            "marker_color",
            "marker_symbol",
            "sortie",
            "depot",
            "visit_order",
            "move"
        ]
    );
    assert_eq!(readings[1], ("geom".into(), "POINT".into(), 1, 0));
    assert_eq!(readings[3].1, "DATETIME");
    assert_eq!(info("gpkg_contents")[4], ("last_change".into(), "DATETIME".into(), 1, 0));
    let app: i64 = conn.query_row("PRAGMA application_id", [], |r| r.get(0)).unwrap();
    let ver: i64 = conn.query_row("PRAGMA user_version", [], |r| r.get(0)).unwrap();
    assert_eq!((app, ver), (0x47504B47, 10300));
    let times: (String, String) = conn
        .query_row("SELECT day_start, day_end FROM readings LIMIT 1", [], |r| {
            Ok((r.get(0)?, r.get(1)?))
        })
        .unwrap();
    assert_eq!(times, ("2020-02-01T00:00:00.000Z".into(), "2020-02-01T23:59:59.999Z".into()));
    let blob: Vec<u8> =
        conn.query_row("SELECT geom FROM readings LIMIT 1", [], |r| r.get(0)).unwrap();
    assert_eq!(blob.len(), super::gpkg::POINT_BLOB_LEN);
}

#[test]
fn a_flight_file_that_breaks_a_rule_is_refused() {
    let d = date(1);
    let (world, fp, rd) = flown(d);
    // Move 3 ends somewhere else.
    let mut lines: Vec<String> = fp.lines().map(str::to_string).collect();
    let mut f: Vec<String> = lines[2].split(',').map(str::to_string).collect();
    f[4] = "-3.1".into();
    lines[2] = f.join(",");
    let e = flight_record(d, &world, &(lines.join("\n") + "\n"), &rd).unwrap_err();
    assert!(e.contains("not a legal flight"), "{e}");
    let e = flight_record(d, &world, &fp, "{\"type\": \"FeatureCollection\"}").unwrap_err();
    assert!(e.contains("not a legal flight"), "{e}");
}

/// A flight directory on disk, for the ingest path (`batch --out`'s layout).
fn flight_dir(dir: &Path, days: &[NaiveDate]) -> PathBuf {
    let out = dir.join("flights");
    std::fs::create_dir_all(&out).unwrap();
    for &d in days {
        let (_, fp, rd) = flown(d);
        std::fs::write(out.join(crate::report::flightpath_name(d)), fp).unwrap();
        std::fs::write(out.join(crate::report::readings_name(d)), rd).unwrap();
    }
    out
}

#[test]
fn a_flight_directory_needs_its_data_and_then_loads_every_day() {
    let dir = tmp();
    let out = flight_dir(dir.path(), &[date(5), date(6)]);
    let input = ingest::classify(&out).unwrap();
    assert_eq!(input, ingest::Input::FlightDir(out.clone()));
    let e = ingest::load(std::slice::from_ref(&input), &ingest::Context::default()).err().unwrap();
    assert!(e.to_string().contains("--data DIR, --server URL or --sample"), "{e}");
    let sample = SampleSource::new();
    let ctx = ingest::Context { source: Some(&sample), ..Default::default() };
    let days = ingest::load(std::slice::from_ref(&input), &ctx).unwrap();
    assert_eq!(days, vec![record(date(5)), record(date(6))]);
    // The same directory with a batch's inputs record names its own data.
    std::fs::write(
        out.join("batch-inputs.json"),
        r#"{"starts": ["55.944425,-3.188396"], "source": "sample"}"#,
    )
    .unwrap();
    let again = ingest::load(&[input], &ingest::Context::default()).unwrap();
    assert_eq!(again, days);
    // A readings file without its flightpath is refused.
    std::fs::remove_file(out.join(crate::report::flightpath_name(date(6)))).unwrap();
    let single = ingest::classify(&out.join(crate::report::readings_name(date(6)))).unwrap();
    let e = ingest::load(&[single], &ctx).err().unwrap();
    assert!(e.to_string().contains("flightpath-06-02-2020.txt beside it"), "{e}");
}
