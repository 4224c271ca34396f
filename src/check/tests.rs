use serde_json::{Map, Value};

use num_rational::BigRational;

use super::exact::{decimal, Dyadic};
use super::flightpath::{is_json_double, is_json_int, is_word};
use super::json::{parse_strict_json, py_eq};
use super::*;
use crate::flight::{Flight, FlightBuilder};
use crate::geometry::Heading;
use crate::geometry::Polygon;
use crate::world::{NoFlyZone, Reading, Sensor, CONFINEMENT, READ_RANGE, RETURN_RANGE};

/// Sensor `a` (band 3), `d` (reading 128, band 4) and `g` (reading NaN:
/// a black cross if `g_battery` < 10, else bad data), and one box zone.
fn world_with(g_battery: f64) -> World {
    let sensor = |name: &str, x: f64, y: f64, battery: f64, reading: &str| Sensor {
        location: name.into(),
        position: Point::new(x, y),
        battery,
        reading: Reading::parse(reading),
    };
    let square = [(-3.1882, 55.9441), (-3.1878, 55.9441), (-3.1878, 55.9445), (-3.1882, 55.9445)];
    let ring: Vec<Point> = square.iter().map(|&(x, y)| Point::new(x, y)).collect();
    let zone = NoFlyZone { name: "Box".into(), polygon: Polygon::new(&ring).unwrap() };
    World::new(
        vec![
            sensor("a.b.c", -3.1890, 55.9446, 50.0, "127.5"),
            sensor("d.e.f", -3.1893, 55.9442, 50.0, "128"),
            sensor("g.h.i", -3.1887, 55.9443, g_battery, "NaN"),
        ],
        vec![zone],
        CONFINEMENT,
    )
    .unwrap()
}

fn world() -> World {
    world_with(5.0)
}

const START: Point = Point::new(-3.1890, 55.9443);

/// Reads a, returns, reads d, returns, reads g, returns.
fn flight(w: &World) -> Flight {
    let mut b = FlightBuilder::new(w, START).unwrap();
    for (heading, read) in
        [(90, Some(0)), (270, None), (180, Some(1)), (0, None), (0, Some(2)), (180, None)]
    {
        b.step(Heading::new(heading).unwrap(), read).unwrap();
    }
    b.finish()
}

/// The two files of [`flight`], as the report writers render them.
fn files() -> (String, String) {
    let w = world();
    let f = flight(&w);
    let mut fp = Vec::new();
    crate::report::write_flightpath(&mut fp, &f, &w).unwrap();
    let mut rd = Vec::new();
    crate::report::write_readings(&mut rd, &f, &w).unwrap();
    (String::from_utf8(fp).unwrap(), String::from_utf8(rd).unwrap())
}

/// One line from `from` with `heading`, ending at the computed end unless
/// `end` is given; returns the line and the end written.
fn line(n: usize, from: Point, heading: i32, end: Option<Point>, read: &str) -> (String, Point) {
    let theta = f64::from(heading).to_radians();
    let end =
        end.unwrap_or(Point::new(from.x + 0.0003 * theta.cos(), from.y + 0.0003 * theta.sin()));
    (format!("{n},{},{},{heading},{},{},{read}\n", from.x, from.y, end.x, end.y), end)
}

/// Checks and compares the set of rule ids of violations and bad data.
#[track_caller]
fn check_with(w: &World, start: Point, fp: &str, readings: Option<&str>, rules: &[&str]) -> Report {
    let report = check_files(fp, readings, w, start);
    let mut got: Vec<&str> =
        report.violations.iter().chain(&report.bad_data).map(|i| i.rule).collect();
    got.sort_unstable();
    got.dedup();
    let mut want = rules.to_vec();
    want.sort_unstable();
    assert_eq!(got, want, "violations: {:#?}\nbad data: {:#?}", report.violations, report.bad_data);
    report
}

#[track_caller]
fn check(fp: &str, readings: Option<&str>, rules: &[&str]) -> Report {
    check_with(&world(), START, fp, readings, rules)
}

fn warnings(report: &Report) -> Vec<&'static str> {
    report.warnings.iter().map(|w| w.rule).collect()
}

/// The readings file with `edit` applied to the parsed JSON.
fn edit_readings(readings: &str, edit: impl FnOnce(&mut Value)) -> String {
    let mut value: Value = serde_json::from_str(readings).unwrap();
    edit(&mut value);
    serde_json::to_string_pretty(&value).unwrap()
}

fn feature<'a>(value: &'a mut Value, location: &str) -> &'a mut Map<String, Value> {
    value["features"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|f| f["properties"]["location"] == location)
        .unwrap()
        .as_object_mut()
        .unwrap()
}

fn replace_line(fp: &str, n: usize, text: &str) -> String {
    fp.lines()
        .enumerate()
        .map(|(i, l)| if i + 1 == n { format!("{text}\n") } else { format!("{l}\n") })
        .collect()
}

#[test]
fn the_writers_output_is_legal_and_complete() {
    let (fp, rd) = files();
    let report = check(&fp, Some(&rd), &[]);
    assert!(report.legal() && report.complete(), "{report:#?}");
    assert_eq!((report.moves, report.sensors_read, report.sensors_total), (6, 3, 3));
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    assert!(report.final_distance.unwrap() < 1e-15);
    let w = world();
    assert_eq!(crate::run::job::check_flight(&flight(&w), &w), report);
}

#[test]
fn number_and_word_grammar() {
    for good in ["0", "7", "-12", "350"] {
        assert!(is_json_int(good), "{good}");
    }
    for bad in ["", "-", "-0", "01", "+1", "1.0", "1e3", " 1", "1 ", "٣"] {
        assert!(!is_json_int(bad), "{bad}");
    }
    for good in ["0", "-0", "0.5", "-3.1878", "55.9444", "1e-7", "1E+5", "2.5e-3", "-0.0"] {
        assert!(is_json_double(good), "{good}");
    }
    for bad in
        ["", "-", "+1", "01.5", ".5", "1.", "1e", "1e+", "NaN", "Infinity", "1_0", "0x10", "1.5 "]
    {
        assert!(!is_json_double(bad), "{bad}");
    }
    for good in ["null", "a.b.c", "ünï.cödé.wörd"] {
        assert!(is_word(good, false) && is_word(good, true), "{good}");
    }
    for bad in ["", "a b", "a\tb", "a,b", "a\r", "a\u{1f}b", "a\u{3000}b", "a\u{a0}"] {
        assert!(!is_word(bad, false) && !is_word(bad, true), "{bad:?}");
    }
    // Quotes are refused in a flight's move log (validate.py), allowed in a
    // sortie's (validate_fleet.py).
    for quoted in ["\"a\"", "it's"] {
        assert!(!is_word(quoted, false) && is_word(quoted, true), "{quoted:?}");
    }
}

#[test]
fn malformed_lines_are_format_errors_reported_once() {
    let (fp, _) = files();
    let crlf = fp.replace('\n', "\r\n");
    let r = check(&crlf, None, &["format"]);
    assert_eq!(r.violations.len(), 6);
    assert_eq!((r.sensors_read, r.returned, r.final_distance), (0, false, None));
    let second = fp.lines().nth(1).unwrap();
    for bad in [
        second.replacen(',', ", ", 1),
        second.replace("null", "\"null\""),
        format!("+{second}"),
        second.replacen(",-3.", ",-03.", 1),
        format!("{second},extra"),
        second.replacen(",270,", ",270.0,", 1),
        second.replacen(",-3.", ",NaN,-3.", 1),
        "n,lng_before,lat_before,heading,lng_after,lat_after,location".to_string(),
    ] {
        let r = check(&replace_line(&fp, 2, &bad), None, &["format"]);
        assert_eq!(r.violations.len(), 1, "{bad}: {:?}", r.violations);
        assert_eq!(r.violations[0].line, Some(2));
    }
    // Non-finite after parsing.
    let huge = "2,1e999,55.9446,270,-3.189,55.9443,null";
    let r = check(&replace_line(&fp, 2, huge), None, &["format"]);
    assert!(r.violations[0].message.contains("non-finite"), "{:?}", r.violations);
}

#[test]
fn a_malformed_line_does_not_cascade_and_its_read_does_not_count() {
    let (fp, rd) = files();
    let first = fp.lines().next().unwrap().replace("a.b.c", "a.b.c ");
    let r = check(
        &replace_line(&fp, 1, &first),
        Some(&rd),
        &["format", "marker-color", "marker-symbol"],
    );
    assert_eq!(r.sensors_read, 2);
    assert!(r.violations.iter().all(|i| i.rule != "start" && i.rule != "continuity"));
    assert!(r.returned);
}

#[test]
fn empty_file_is_a_format_error_and_counts_as_returned() {
    let r = check("", None, &["format"]);
    assert_eq!(
        (r.moves, r.returned, r.final_distance, r.violations[0].line),
        (0, true, Some(0.0), None)
    );
    check("\n", None, &["blank-line", "format"]);
}

#[test]
fn blank_lines() {
    let (fp, rd) = files();
    let lines: Vec<&str> = fp.lines().collect();
    let inner = format!("{}\n\n{}\n", lines[..3].join("\n"), lines[3..].join("\n"));
    let r = check(&inner, Some(&rd), &["blank-line"]);
    assert_eq!(r.violations[0].line, Some(4));
    assert_eq!(r.moves, 6);
    check(&format!("{fp}\n"), Some(&rd), &["blank-line"]);
    check(fp.trim_end(), Some(&rd), &[]);
}

#[test]
fn sequence_start_and_continuity() {
    let (fp, rd) = files();
    let renumber = |n: usize, to: &str| {
        let l = fp.lines().nth(n - 1).unwrap();
        replace_line(&fp, n, &format!("{to}{}", &l[l.find(',').unwrap()..]))
    };
    let r = check(&renumber(3, "2"), Some(&rd), &["sequence"]);
    assert_eq!(r.violations.len(), 2, "{:?}", r.violations);
    check(&renumber(1, "0"), Some(&rd), &["sequence"]);
    let r = check(&renumber(4, "12345678901234567890123456789"), Some(&rd), &["sequence"]);
    assert_eq!(r.violations.len(), 2);

    let shifted = |dx: f64| {
        let l = line(
            1,
            Point::new(START.x + dx, START.y),
            90,
            Some(Point::new(-3.1890, 55.9446)),
            "a.b.c",
        )
        .0;
        replace_line(&fp, 1, l.trim_end())
    };
    check(&shifted(1e-13), Some(&rd), &[]);
    check(&shifted(1e-11), None, &["start"]);
    check(&shifted(1e-11), Some(&rd), &["start", "linestring"]);

    let (_, after_1) = line(1, START, 90, None, "a.b.c");
    let second = |dx: f64| {
        let (l, _) = line(2, Point::new(after_1.x + dx, after_1.y), 270, Some(START), "null");
        replace_line(&fp, 2, l.trim_end())
    };
    check(&second(1e-13), Some(&rd), &[]);
    let r = check(&second(-1e-11), Some(&rd), &["continuity"]);
    assert_eq!(r.violations[0].line, Some(2));
}

#[test]
fn angles_and_end_points() {
    let w = world();
    let start = Point::new(-3.1900, 55.9440);
    let one = |heading: i32, end: Option<Point>| line(1, start, heading, end, "null").0;
    for heading in [0, 10, 170, 350] {
        check_with(&w, start, &one(heading, None), None, &[]);
    }
    for heading in [360, 15, -10, 720, 1000000000] {
        check_with(&w, start, &one(heading, None), None, &["angle"]);
    }
    // Same end as heading 0, written as 360.
    let east = line(1, start, 0, None, "null").1;
    check_with(&w, start, &one(360, Some(east)), None, &["angle"]);
    check_with(&w, start, &one(10, Some(east)), None, &["endpoint"]);
    check_with(&w, start, &one(0, Some(Point::new(east.x + 5e-10, east.y - 5e-10))), None, &[]);
    check_with(&w, start, &one(0, Some(Point::new(east.x + 2e-9, east.y))), None, &["endpoint"]);
}

#[test]
fn confinement_is_strict_on_the_doubles() {
    let w = world();
    let start = Point::new(-3.1890, 55.945933);
    let edge = Point::new(-3.1890, 55.946233);
    check_with(&w, start, &line(1, start, 90, Some(edge), "null").0, None, &["confinement"]);
    let below = Point::new(edge.x, f64::from_bits(edge.y.to_bits() - 1));
    check_with(&w, start, &line(1, start, 90, Some(below), "null").0, None, &[]);
    let west = Point::new(-3.192173, 55.9440);
    let edge = Point::new(-3.192473, 55.9440);
    check_with(&w, west, &line(1, west, 180, Some(edge), "null").0, None, &["confinement"]);
}

#[test]
fn touching_a_zone_is_a_violation() {
    let w = world();
    // Up the line x = -3.1882, ending exactly on the box's corner.
    let start = Point::new(-3.1882, 55.9438);
    let corner = Point::new(-3.1882, 55.9441);
    let r =
        check_with(&w, start, &line(1, start, 90, Some(corner), "null").0, None, &["no-fly-zone"]);
    assert!(r.violations[0].message.contains("'Box'"), "{}", r.violations[0]);
    let short = Point::new(corner.x, f64::from_bits(corner.y.to_bits() - 1));
    check_with(&w, start, &line(1, start, 90, Some(short), "null").0, None, &[]);
    // Along the bottom edge, from outside.
    let start = Point::new(-3.1884, 55.9441);
    check_with(
        &w,
        start,
        &line(1, start, 0, Some(Point::new(-3.1881, 55.9441)), "null").0,
        None,
        &["no-fly-zone"],
    );
    // Clipping the bottom-left corner with both ends outside.
    let start = Point::new(-3.1883, 55.9442);
    let r = check_with(&w, start, &line(1, start, 320, None, "null").0, None, &["no-fly-zone"]);
    assert!(r.violations[0].message.contains("meets edge"), "{}", r.violations[0]);
    // Ending inside.
    let start = Point::new(-3.1883, 55.9443);
    check_with(&w, start, &line(1, start, 0, None, "null").0, None, &["no-fly-zone"]);
    // A start in the zone is only a warning, the move out is the violation.
    let inside = Point::new(-3.1880, 55.9443);
    let r = check_with(&w, inside, &line(1, inside, 180, None, "null").0, None, &["no-fly-zone"]);
    assert_eq!(warnings(&r)[0], "start-position");
}

#[test]
fn unknown_sensor_names() {
    let (fp, rd) = files();
    let r =
        check(&fp.replace("a.b.c", "x.y.z"), Some(&rd), &["w3w", "marker-color", "marker-symbol"]);
    assert_eq!(r.sensors_read, 2);
    check(&fp.replace("a.b.c", "x.y.z"), None, &["w3w"]);
}

/// The largest latitude below `s` whose distance to it is at least
/// 0.0002, found with plain doubles: the subtraction of two doubles this
/// close is exact (Sterbenz), and since the double 0.0002 lies above
/// 2/10000 and its predecessor below, "d ≥ 2/10000" is "d ≥ 0.0002".
fn just_outside(s: f64, range: f64) -> f64 {
    let mut y = s - range;
    while s - y < range {
        y = f64::from_bits(y.to_bits() - 1);
    }
    while s - f64::from_bits(y.to_bits() + 1) >= range {
        y = f64::from_bits(y.to_bits() + 1);
    }
    y
}

#[test]
fn read_range_is_exact_and_strict() {
    let w = world();
    let a = w.sensors()[0].position;
    let y = just_outside(a.y, 0.0002);
    let read_at = |y: f64| {
        let end = Point::new(a.x, y);
        let start = Point::new(a.x, y - 0.0003);
        (start, line(1, start, 90, Some(end), "a.b.c").0)
    };
    let (start, fp) = read_at(y);
    let r = check_with(&w, start, &fp, None, &["read-range"]);
    assert_eq!((r.sensors_read, warnings(&r)), (0, vec!["borderline", "borderline"]));
    let (start, fp) = read_at(f64::from_bits(y.to_bits() + 1));
    let r = check_with(&w, start, &fp, None, &[]);
    assert_eq!((r.sensors_read, warnings(&r)), (1, vec!["borderline", "borderline"]));
    // A second read of the same sensor is a warning.
    let (first, end) = line(1, START, 90, None, "a.b.c");
    let (back, _) = line(2, end, 270, Some(START), "null");
    let (again, end) = line(3, START, 90, Some(end), "a.b.c");
    let (home, _) = line(4, end, 270, Some(START), "null");
    let r = check(&format!("{first}{back}{again}{home}"), None, &[]);
    assert_eq!(warnings(&r), ["read-twice"]);
    assert_eq!(r.warnings[0].line, Some(3));
}

#[test]
fn returned_is_exact_against_three_ten_thousandths() {
    let w = world();
    // The double 0.0003 lies below 3/10000 and its successor above.
    let y = just_outside(START.y, -0.0003);
    let ends_at = |y: f64| line(1, START, 90, Some(Point::new(START.x, y)), "null").0;
    let r = check_with(&w, START, &ends_at(y), None, &[]);
    assert!(r.returned && warnings(&r) == ["borderline"], "{r:#?}");
    let r = check_with(&w, START, &ends_at(f64::from_bits(y.to_bits() + 1)), None, &[]);
    assert!(!r.returned && warnings(&r) == ["borderline"], "{r:#?}");
}

#[test]
fn reads_after_move_150_do_not_count() {
    let w = world();
    let mut fp = String::new();
    let mut at = START;
    for n in 1..=150 {
        let (l, end) = line(n, at, if n % 2 == 1 { 180 } else { 0 }, None, "null");
        fp.push_str(&l);
        at = end;
    }
    check_with(&w, START, &fp, None, &[]);
    let (l, _) = line(151, at, 90, None, "a.b.c");
    fp.push_str(&l);
    let r = check_with(&w, START, &fp, None, &["too-many-moves"]);
    assert_eq!((r.moves, r.sensors_read, r.violations[0].line), (151, 0, Some(151)));
}

#[test]
fn strict_json() {
    let (fp, rd) = files();
    let dup = rd.replacen(
        "\"location\": \"a.b.c\",",
        "\"location\": \"a.b.c\", \"location\": \"a.b.c\",",
        1,
    );
    assert_ne!(dup, rd);
    let r = check(&fp, Some(&dup), &["readings-json"]);
    assert!(r.violations[0].message.contains("duplicate key \"location\""));
    // The last value of a duplicated key wins, as in Python.
    let dup = rd.replacen(
        "\"location\": \"a.b.c\",",
        "\"location\": \"a.b.c\", \"location\": \"x.y.z\",",
        1,
    );
    check(&fp, Some(&dup), &["readings-json", "marker-location"]);
    for bad in [
        rd.replacen("-3.189", "NaN", 1),
        rd.trim_end().trim_end_matches('}').to_string(),
        format!("{rd} x"),
        format!("\u{feff}{rd}"),
        rd.replacen("]", ",]", 1),
        String::new(),
    ] {
        check(&fp, Some(&bad), &["readings-json"]);
    }
    assert!(parse_strict_json("[1e400]").0.is_err(), "serde_json refuses overflowing numbers");
}

#[test]
fn readings_structure_and_features() {
    let (fp, rd) = files();
    check(&fp, Some("[]"), &["readings-structure"]);
    check(&fp, Some(r#"{"type": "FeatureCollection"}"#), &["readings-structure"]);
    let r = check(
        &fp,
        Some(r#"{"type": "FeatureCollection", "features": []}"#),
        &["marker-count", "marker-location", "linestring"],
    );
    assert_eq!(r.violations.len(), 5);
    let extra = edit_readings(&rd, |v| {
        v["features"].as_array_mut().unwrap().push(serde_json::json!({
            "type": "Feature", "properties": {},
            "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]]]}
        }));
    });
    check(&fp, Some(&extra), &["extra-feature"]);
    let no_properties = edit_readings(&rd, |v| {
        feature(v, "a.b.c");
        let features = v["features"].as_array_mut().unwrap();
        features[0].as_object_mut().unwrap().remove("properties");
    });
    check(&fp, Some(&no_properties), &["readings-structure", "marker-count", "marker-location"]);
    let second_line = edit_readings(&rd, |v| {
        let features = v["features"].as_array_mut().unwrap();
        let last = features.last().unwrap().clone();
        features.push(last);
    });
    check(&fp, Some(&second_line), &["linestring"]);
}

#[test]
fn marker_count_location_and_coordinates() {
    let (fp, rd) = files();
    let missing = edit_readings(&rd, |v| {
        v["features"].as_array_mut().unwrap().retain(|f| f["properties"]["location"] != "d.e.f");
    });
    check(&fp, Some(&missing), &["marker-count", "marker-location"]);
    let twice = edit_readings(&rd, |v| {
        let copy = Value::Object(feature(v, "a.b.c").clone());
        v["features"].as_array_mut().unwrap().push(copy);
    });
    check(&fp, Some(&twice), &["marker-count", "marker-location"]);
    let swapped = edit_readings(&rd, |v| {
        let f = feature(v, "a.b.c");
        f["geometry"]["coordinates"] = serde_json::json!([55.9446, -3.1890]);
    });
    let r = check(&fp, Some(&swapped), &["marker-coordinates"]);
    assert!(r.violations[0].message.contains("looks like [lat, lng]"), "{}", r.violations[0]);
    for bad in [
        serde_json::json!([-3.1890, 55.9446, 0.0]),
        serde_json::json!([true, 55.9446]),
        serde_json::json!("x"),
    ] {
        let edited = edit_readings(&rd, |v| feature(v, "a.b.c")["geometry"]["coordinates"] = bad);
        check(&fp, Some(&edited), &["marker-coordinates"]);
    }
    let nudged = edit_readings(&rd, |v| {
        feature(v, "a.b.c")["geometry"]["coordinates"] =
            serde_json::json!([-3.1890 + 5e-13, 55.9446]);
    });
    check(&fp, Some(&nudged), &[]);
}

#[test]
fn marker_colours_and_symbols() {
    let (fp, rd) = files();
    let set = |location: &'static str, key: &'static str, value: Value| {
        edit_readings(&rd, |v| {
            feature(v, location).get_mut("properties").unwrap()[key] = value;
        })
    };
    // d.e.f reads exactly 128: gold and danger, not lime.
    let lime = edit_readings(&rd, |v| {
        let p = feature(v, "d.e.f").get_mut("properties").unwrap();
        p["rgb-string"] = "#c0ff00".into();
        p["marker-color"] = "#c0ff00".into();
    });
    check(&fp, Some(&lime), &["marker-color"]);
    check(&fp, Some(&set("d.e.f", "marker-color", "#c0ff00".into())), &["marker-color"]);
    check(&fp, Some(&set("d.e.f", "marker-symbol", "lighthouse".into())), &["marker-symbol"]);
    check(&fp, Some(&set("a.b.c", "rgb-string", "#C0FF00".into())), &["marker-color"]);
    check(&fp, Some(&set("g.h.i", "marker-symbol", "danger".into())), &["marker-symbol"]);
    let no_symbol = edit_readings(&rd, |v| {
        feature(v, "a.b.c")
            .get_mut("properties")
            .unwrap()
            .as_object_mut()
            .unwrap()
            .remove("marker-symbol");
    });
    check(&fp, Some(&no_symbol), &["marker-symbol"]);
    check(&fp, Some(&set("a.b.c", "extra", "ok".into())), &[]);

    // Not visiting a: it must be grey with no symbol.
    let skip_a = fp.replacen("a.b.c", "null", 1);
    let r = check(&skip_a, Some(&rd), &["marker-color", "marker-symbol"]);
    assert!(!r.legal() && !r.complete());
    let grey = edit_readings(&rd, |v| {
        let p = feature(v, "a.b.c").get_mut("properties").unwrap();
        p["rgb-string"] = "#aaaaaa".into();
        p["marker-color"] = "#aaaaaa".into();
        p.as_object_mut().unwrap().remove("marker-symbol");
    });
    let r = check(&skip_a, Some(&grey), &[]);
    assert!(r.legal() && !r.complete());
    let grey_null_symbol = edit_readings(&grey, |v| {
        feature(v, "a.b.c").get_mut("properties").unwrap()["marker-symbol"] = Value::Null;
    });
    check(&skip_a, Some(&grey_null_symbol), &["marker-symbol"]);
}

#[test]
fn visited_sensor_without_a_reading_is_bad_data() {
    let w = world_with(50.0);
    let (fp, rd) = files();
    let r = check_with(&w, START, &fp, Some(&rd), &["bad-data"]);
    assert!(r.violations.is_empty() && !r.legal() && r.complete());
    assert_eq!(r.bad_data.len(), 1);
    // Its colour is not judged, but rgb-string and marker-color must agree.
    let odd = edit_readings(&rd, |v| {
        feature(v, "g.h.i").get_mut("properties").unwrap()["marker-color"] = "#123456".into();
    });
    check_with(&w, START, &fp, Some(&odd), &["bad-data", "marker-color"]);
}

#[test]
fn python_equality_of_json_values() {
    let v = |s: &str| serde_json::from_str::<Value>(s).unwrap();
    for (a, b) in [
        ("1", "1.0"),
        ("true", "1"),
        ("false", "0.0"),
        ("[1, \"x\"]", "[1.0, \"x\"]"),
        ("{\"a\": 1}", "{\"a\": true}"),
        ("null", "null"),
        ("-0.0", "0"),
    ] {
        assert!(py_eq(&v(a), &v(b)), "{a} == {b}");
    }
    for (a, b) in [
        ("1", "\"1\""),
        ("null", "false"),
        ("[1]", "[1, 1]"),
        ("1.5", "1"),
        ("{}", "[]"),
        ("18446744073709551615", "18446744073709551616"),
    ] {
        assert!(!py_eq(&v(a), &v(b)), "{a} != {b}");
    }
}

#[test]
fn line_string_must_follow_the_flightpath() {
    let (fp, rd) = files();
    let edit = |k: usize, dx: f64| {
        edit_readings(&rd, |v| {
            let line = v["features"].as_array_mut().unwrap().last_mut().unwrap();
            let p = &mut line["geometry"]["coordinates"][k];
            p[0] = (p[0].as_f64().unwrap() + dx).into();
        })
    };
    check(&fp, Some(&edit(3, 5e-13)), &[]);
    check(&fp, Some(&edit(3, 1e-9)), &["linestring"]);
    check(&fp, Some(&edit(0, 1e-9)), &["linestring"]);
    let short = edit_readings(&rd, |v| {
        let line = v["features"].as_array_mut().unwrap().last_mut().unwrap();
        line["geometry"]["coordinates"].as_array_mut().unwrap().pop();
    });
    check(&fp, Some(&short), &["linestring"]);
    // Positions of unreadable lines are not compared.
    let bad_line = replace_line(&fp, 2, "garbage");
    check(&bad_line, Some(&edit(2, 1e-9)), &["format"]);
}

#[test]
fn arbitrary_edits_never_panic() {
    let (fp, rd) = files();
    let w = world();
    let alphabet: Vec<char> = "0123456789-.,eE+ \n\r\"{}[]:null#aé\u{1f}".chars().collect();
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as usize
    };
    for _ in 0..300 {
        let mut texts = [fp.chars().collect::<Vec<char>>(), rd.chars().collect::<Vec<char>>()];
        for text in &mut texts {
            for _ in 0..1 + next(4) {
                let at = next(text.len());
                match next(3) {
                    0 => text[at] = alphabet[next(alphabet.len())],
                    1 => text.insert(at, alphabet[next(alphabet.len())]),
                    _ => drop(text.remove(at)),
                }
            }
        }
        let [fp, rd] = texts.map(|t| t.into_iter().collect::<String>());
        let report = check_files(&fp, Some(&rd), &w, START);
        assert!(report.to_json().is_object());
    }
}

#[test]
fn dyadic_arithmetic_rounds_like_ieee() {
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut checked = 0;
    while checked < 20_000 {
        let (a, b) = (f64::from_bits(next()), f64::from_bits(next()));
        // Also pairs of nearby magnitudes, where cancellation happens.
        let b = if checked % 2 == 0 { b } else { a * (1.0 + (next() % 1000) as f64 * 1e-6) };
        if !(a.is_finite() && b.is_finite()) {
            continue;
        }
        let (da, db) = (Dyadic::from_f64(a), Dyadic::from_f64(b));
        assert_eq!(da.to_f64().to_bits(), a.to_bits(), "{a:e}");
        assert_eq!(da.add(&db).to_f64(), a + b, "{a:e} + {b:e}");
        assert_eq!(da.sub(&db).to_f64(), a - b, "{a:e} - {b:e}");
        assert_eq!(da.mul(&db).to_f64(), a * b, "{a:e} * {b:e}");
        checked += 1;
    }
    for x in [0.0, -0.0, 5e-324, -5e-324, f64::MIN_POSITIVE, f64::MAX, 0.1] {
        assert_eq!(Dyadic::from_f64(x).to_f64(), x);
    }
    assert_eq!(Dyadic::from_f64(5e-324).mul(&Dyadic::from_f64(0.5)).to_f64(), 0.0);
    assert_eq!(Dyadic::from_f64(f64::MAX).add(&Dyadic::from_f64(f64::MAX)).to_f64(), f64::INFINITY);
}

#[test]
fn exact_thresholds_match_the_spec_constants() {
    assert_eq!(READ_RANGE, 2.0 / 10000.0);
    assert_eq!(RETURN_RANGE, 3.0 / 10000.0);
    let w = world();
    let ctx = Context::new(&w);
    let (read2, return2) = (ctx.read_range2.clone(), ctx.return_range2.clone());
    assert_eq!(read2, BigRational::new(4.into(), 100_000_000.into()));
    assert_eq!(return2, BigRational::new(9.into(), 100_000_000.into()));
    // 0.0002 as a double is above 2/10000, its predecessor below.
    let d = |x: f64| Dyadic::from_f64(x).mul(&Dyadic::from_f64(x));
    assert!(!d(0.0002).lt(&read2));
    assert!(d(f64::from_bits(0.0002f64.to_bits() - 1)).lt(&read2));
    assert!(d(0.0003).lt(&return2));
    assert!(!d(f64::from_bits(0.0003f64.to_bits() + 1)).lt(&return2));
}

#[test]
fn decimals_are_read_exactly() {
    let r = |n: i64, d: i64| BigRational::new(n.into(), d.into());
    for (text, want) in [
        ("0.0002", r(1, 5000)),
        ("2e-4", r(1, 5000)),
        ("2E-4", r(1, 5000)),
        ("0.00020", r(1, 5000)),
        ("20e-5", r(1, 5000)),
        ("1", r(1, 1)),
        ("1.5e1", r(15, 1)),
        ("-0.5", r(-1, 2)),
        ("3.0", r(3, 1)),
    ] {
        assert_eq!(decimal(text), Some(want), "{text}");
    }
    for bad in ["", "-", ".5", "1.", "1e", "0x1", "1e999999999999", "abc", "1,5"] {
        assert_eq!(decimal(bad), None, "{bad}");
    }
}

#[test]
fn issues_display_and_json() {
    let (fp, rd) = files();
    let r = check(&fp.replacen(",90,", ",95,", 1), Some(&rd), &["angle", "endpoint"]);
    assert!(
        r.violations[0].to_string().starts_with("flightpath:1 [angle] angle 95"),
        "{}",
        r.violations[0]
    );
    let r = check(&fp, Some("[]"), &["readings-structure"]);
    assert_eq!(
        r.violations[0].to_string(),
        "readings [readings-structure] top level is not a GeoJSON FeatureCollection"
    );
    let json = r.to_json();
    let keys: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
    let mut want = [
        "bad_data",
        "complete",
        "final_distance",
        "moves",
        "readings_checked",
        "returned",
        "sensors_read",
        "valid",
        "violations",
        "warnings",
    ];
    want.sort_unstable();
    let mut keys = keys;
    keys.sort_unstable();
    assert_eq!(keys, want);
    assert_eq!(
        json["violations"][0],
        serde_json::json!({
            "file": "readings",
            "line": null,
            "rule": "readings-structure",
            "message": "top level is not a GeoJSON FeatureCollection",
        })
    );
    assert_eq!(json["valid"], false);
    assert_eq!(json["readings_checked"], true);
}
