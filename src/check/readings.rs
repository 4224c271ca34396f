//! The readings file: structure, markers and the LineString.

use serde_json::{Map, Value};

use super::flightpath::{fmt_point, max_abs_diff};
use super::json::{is_str, parse_strict_json, position, py_eq};
use super::{Context, FileKind, Issue, Outcome, Report, POSITION_TOL};
use crate::geometry::Point;
use crate::world::{Marker, Sensor};

pub(super) fn check_readings(text: &str, ctx: &Context, outcome: &Outcome, report: &mut Report) {
    let fail = |report: &mut Report, rule: &'static str, message: String| {
        report.violations.push(Issue::new(FileKind::Readings, None, rule, message));
    };
    let (parsed, duplicates) = parse_strict_json(text);
    for key in duplicates {
        fail(report, "readings-json", format!("duplicate key {key:?}"));
    }
    let collection = match parsed {
        Ok(value) => value,
        Err(e) => return fail(report, "readings-json", format!("not valid JSON: {e}")),
    };
    let Some(collection) =
        collection.as_object().filter(|c| is_str(c.get("type"), "FeatureCollection"))
    else {
        return fail(
            report,
            "readings-structure",
            "top level is not a GeoJSON FeatureCollection".into(),
        );
    };
    let Some(features) = collection.get("features").and_then(Value::as_array) else {
        return fail(report, "readings-structure", "'features' is not a list".into());
    };

    let sensors = ctx.world.sensors();
    let mut markers: Vec<Option<(usize, &Map<String, Value>)>> = vec![None; sensors.len()];
    let mut marker_order = Vec::new();
    let mut point_count = 0;
    let mut line_strings = Vec::new();
    for (index, feature) in features.iter().enumerate() {
        let feature = feature.as_object().filter(|f| {
            is_str(f.get("type"), "Feature")
                && f.get("geometry").is_some_and(Value::is_object)
                && f.contains_key("properties")
        });
        let Some(feature) = feature else {
            fail(
                report,
                "readings-structure",
                format!("features[{index}] is not a GeoJSON Feature with geometry and properties"),
            );
            continue;
        };
        let kind = feature["geometry"].get("type");
        if is_str(kind, "Point") {
            point_count += 1;
            let location = feature["properties"].as_object().and_then(|p| p.get("location"));
            match location.and_then(Value::as_str).and_then(|l| ctx.index.get(l)) {
                None => fail(
                    report,
                    "marker-location",
                    format!(
                        "features[{index}]: Point with location {}, which is not one of the \
                         day's sensors",
                        location.map_or_else(|| "(none)".to_string(), Value::to_string)
                    ),
                ),
                Some(&i) => match markers[i] {
                    Some((first, _)) => fail(
                        report,
                        "marker-location",
                        format!(
                            "features[{index}]: second marker for {} (first is \
                             features[{first}])",
                            sensors[i].location
                        ),
                    ),
                    None => {
                        markers[i] = Some((index, feature));
                        marker_order.push(i);
                    }
                },
            }
        } else if is_str(kind, "LineString") {
            line_strings.push((index, feature));
        } else {
            fail(
                report,
                "extra-feature",
                format!(
                    "features[{index}] is a {} feature; only {} Point markers and one \
                     LineString are specified",
                    kind.map_or_else(|| "(untyped)".to_string(), Value::to_string),
                    sensors.len()
                ),
            );
        }
    }

    if point_count != sensors.len() {
        fail(
            report,
            "marker-count",
            format!("{point_count} Point features, expected {}", sensors.len()),
        );
    }
    for (sensor, marker) in sensors.iter().zip(&markers) {
        if marker.is_none() {
            fail(report, "marker-location", format!("no marker for sensor {}", sensor.location));
        }
    }
    for i in marker_order {
        let (index, feature) = markers[i].expect("recorded above");
        let sensor = &sensors[i];
        let place = format!("features[{index}] ({})", sensor.location);
        check_marker(&place, sensor, outcome.visited[i], feature, report);
    }

    if line_strings.len() != 1 {
        fail(
            report,
            "linestring",
            format!("{} LineString features, expected exactly 1", line_strings.len()),
        );
    }
    if let Some(&(index, feature)) = line_strings.first() {
        check_line_string(index, feature, &outcome.positions, report);
    }
}

fn check_marker(
    place: &str,
    sensor: &Sensor,
    visited_line: Option<usize>,
    feature: &Map<String, Value>,
    report: &mut Report,
) {
    let fail = |report: &mut Report, rule: &'static str, message: String| {
        report.violations.push(Issue::new(
            FileKind::Readings,
            None,
            rule,
            format!("{place}: {message}"),
        ));
    };
    let coordinates = feature["geometry"].get("coordinates");
    let at = sensor.position;
    match coordinates.and_then(position) {
        None => fail(
            report,
            "marker-coordinates",
            format!(
                "coordinates {} are not a [lng, lat] pair",
                coordinates.map_or_else(|| "(none)".to_string(), Value::to_string)
            ),
        ),
        Some(p) if max_abs_diff(p, at) > POSITION_TOL => {
            let swapped = max_abs_diff(Point::new(p.y, p.x), at) <= POSITION_TOL;
            fail(
                report,
                "marker-coordinates",
                format!(
                    "at [{}, {}], sensor is at [{}, {}]{}",
                    p.x,
                    p.y,
                    at.x,
                    at.y,
                    if swapped { " (looks like [lat, lng])" } else { "" }
                ),
            );
        }
        Some(_) => {}
    }

    let Some(properties) = feature["properties"].as_object() else {
        return fail(report, "marker-color", "properties is not an object".into());
    };
    let rgb = properties.get("rgb-string");
    let colour = properties.get("marker-color");
    let symbol = properties.get("marker-symbol");
    let show = |v: Option<&Value>| v.map_or_else(|| "(none)".to_string(), Value::to_string);
    if rgb.is_none() {
        fail(report, "marker-color", "no rgb-string property".into());
    }
    match (colour, rgb) {
        (None, _) => fail(report, "marker-color", "no marker-color property".into()),
        (Some(c), Some(r)) if !py_eq(c, r) => {
            fail(report, "marker-color", format!("marker-color {c} differs from rgb-string {r}"))
        }
        _ => {}
    }

    let Some(line) = visited_line else {
        let grey = Marker::NotVisited.colour();
        if rgb.is_some() && !is_str(rgb, grey) {
            fail(
                report,
                "marker-color",
                format!("not visited, so rgb-string must be {grey:?}, got {}", show(rgb)),
            );
        }
        if let Some(s) = symbol {
            fail(
                report,
                "marker-symbol",
                format!("not visited, so there must be no marker-symbol, got {s}"),
            );
        }
        return;
    };
    let reading = match &sensor.reading {
        crate::world::Reading::Value(v) => v.to_string(),
        crate::world::Reading::Missing(text) => format!("{text:?}"),
    };
    let status = format!("visited (line {line}), battery {}, reading {reading}", sensor.battery);
    let marker = sensor.marker(true);
    if marker == Marker::NoReading {
        report.bad_data.push(Issue::new(
            FileKind::Readings,
            None,
            "bad-data",
            format!(
                "{place}: {status}: battery >= 10 so a numeric reading 0 <= x < 256 was \
                 expected, but it is not one; the spec's marker table defines no marker for \
                 this, so the written rgb-string {} / marker-symbol {} were not judged",
                show(rgb),
                show(symbol)
            ),
        ));
        return;
    }
    let expected_colour = marker.colour();
    let expected_symbol = marker.symbol().expect("a visited sensor's marker has a symbol");
    if rgb.is_some() && !is_str(rgb, expected_colour) {
        fail(
            report,
            "marker-color",
            format!("{status}: rgb-string must be {expected_colour:?}, got {}", show(rgb)),
        );
    }
    match symbol {
        None => fail(
            report,
            "marker-symbol",
            format!("{status}: marker-symbol {expected_symbol:?} missing"),
        ),
        Some(s) if !is_str(Some(s), expected_symbol) => fail(
            report,
            "marker-symbol",
            format!("{status}: marker-symbol must be {expected_symbol:?}, got {s}"),
        ),
        Some(_) => {}
    }
}

fn check_line_string(
    index: usize,
    feature: &Map<String, Value>,
    positions: &[Option<Point>],
    report: &mut Report,
) {
    let place = format!("features[{index}] (LineString)");
    let mut fail = |message: String| {
        report.violations.push(Issue::new(FileKind::Readings, None, "linestring", message));
    };
    let coordinates = feature["geometry"]
        .get("coordinates")
        .and_then(Value::as_array)
        .and_then(|list| list.iter().map(position).collect::<Option<Vec<Point>>>());
    let Some(coordinates) = coordinates else {
        return fail(format!("{place}: coordinates are not a list of [lng, lat] pairs"));
    };
    if coordinates.len() != positions.len() {
        fail(format!(
            "{place}: {} positions, expected {} (start + one per move)",
            coordinates.len(),
            positions.len()
        ));
    }
    let mismatches: Vec<(usize, f64)> = coordinates
        .iter()
        .zip(positions)
        .enumerate()
        .filter_map(|(k, (&written, expected))| {
            let off = max_abs_diff(written, (*expected)?);
            (off > POSITION_TOL).then_some((k, off))
        })
        .collect();
    if let Some(&(first, _)) = mismatches.first() {
        let worst = mismatches.iter().map(|&(_, off)| off).fold(0.0, f64::max);
        fail(format!(
            "{place}: {} of {} positions differ from the flightpath by more than \
             {POSITION_TOL} (first at index {first}: {} vs {}; largest difference {worst:e})",
            mismatches.len(),
            coordinates.len(),
            fmt_point(coordinates[first]),
            positions[first].map_or_else(String::new, fmt_point),
        ));
    }
}
