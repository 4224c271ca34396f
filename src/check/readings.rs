//! Maps (a flight's readings file, or a plan's `readings.geojson`):
//! structure, one marker per sensor with the spec's colours and symbols,
//! and the LineStrings: exactly one for a flight (`validate.py`), one per
//! sortie keyed by `properties.sortie` for a plan (`validate_fleet.py`).

use std::collections::HashMap;

use serde_json::{Map, Value};

use super::context::{Context, FileKind, Issue, Report, POSITION_TOL};
use super::flightpath::{fmt_point, max_abs_diff, Outcome};
use super::json::{is_str, parse_strict_json, position, py_eq};
use crate::geometry::Point;
use crate::world::{Marker, Sensor};

/// The flights a map must draw.
pub(super) enum Tracks<'a> {
    /// One flight: exactly one LineString, through these positions.
    Flight(&'a [Option<Point>]),
    /// A plan: one LineString per sortie (sortie K is `[K - 1]`).
    Sorties(&'a [Track<'a>]),
}

/// One sortie, as its LineString must draw it.
pub(super) struct Track<'a> {
    /// The depot the sortie file flies from, if known.
    pub depot: Option<&'a str>,
    /// The depot then every end point; `None` when the sortie file is
    /// missing (nothing to compare).
    pub positions: Option<&'a [Option<Point>]>,
}

/// Where reports about a map go.
pub(super) struct MapIssues<'a> {
    /// The file the issues are about.
    pub file: FileKind,
    /// Broken rules.
    pub issues: &'a mut Vec<Issue>,
    /// `bad-data`: visited sensors the marker table cannot colour.
    pub bad_data: &'a mut Vec<Issue>,
}

impl MapIssues<'_> {
    fn fail(&mut self, rule: &'static str, message: String) {
        self.issues.push(Issue::new(self.file.clone(), None, rule, message));
    }
}

/// Checks the text of a flight's readings file (`validate.py`: duplicate
/// keys are reported even when the JSON is broken later on).
pub(super) fn check_readings(text: &str, ctx: &Context, outcome: &Outcome, report: &mut Report) {
    let mut out = MapIssues {
        file: FileKind::Readings,
        issues: &mut report.violations,
        bad_data: &mut report.bad_data,
    };
    let (parsed, duplicates) = parse_strict_json(text);
    for key in duplicates {
        out.fail("readings-json", format!("duplicate key {key:?}"));
    }
    let collection = match parsed {
        Ok(value) => value,
        Err(e) => return out.fail("readings-json", format!("not valid JSON: {e}")),
    };
    let visited: Vec<Option<String>> =
        outcome.visited.iter().map(|line| line.map(|l| l.to_string())).collect();
    check_collection(&collection, ctx, &visited, &Tracks::Flight(&outcome.positions), &mut out);
}

/// Checks a parsed map. `visited[i]` says where sensor `i` was read (a
/// line number, or `sortie-K.txt:LINE`), if it was.
pub(super) fn check_collection(
    collection: &Value,
    ctx: &Context,
    visited: &[Option<String>],
    tracks: &Tracks,
    out: &mut MapIssues,
) {
    let flight = matches!(tracks, Tracks::Flight(_));
    let Some(collection) =
        collection.as_object().filter(|c| is_str(c.get("type"), "FeatureCollection"))
    else {
        return out
            .fail("readings-structure", "top level is not a GeoJSON FeatureCollection".into());
    };
    let Some(features) = collection.get("features").and_then(Value::as_array) else {
        return out.fail("readings-structure", "'features' is not a list".into());
    };

    let sensors = ctx.world.sensors();
    let mut markers: Vec<Option<(usize, &Map<String, Value>)>> = vec![None; sensors.len()];
    let mut marker_order = Vec::new();
    let mut point_count = 0;
    let mut line_strings = Vec::new();
    let mut by_sortie: HashMap<usize, (usize, &Map<String, Value>)> = HashMap::new();
    for (index, feature) in features.iter().enumerate() {
        let feature = feature.as_object().filter(|f| {
            is_str(f.get("type"), "Feature")
                && f.get("geometry").is_some_and(Value::is_object)
                && f.contains_key("properties")
        });
        let Some(feature) = feature else {
            out.fail(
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
                None => out.fail(
                    "marker-location",
                    format!(
                        "features[{index}]: Point with location {}, which is not {}",
                        location.map_or_else(|| "(none)".to_string(), Value::to_string),
                        if flight { "one of the day's sensors" } else { "a sensor of the world" }
                    ),
                ),
                Some(&i) => match markers[i] {
                    Some((first, _)) => out.fail(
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
            match tracks {
                Tracks::Flight(_) => line_strings.push((index, feature)),
                Tracks::Sorties(sorties) => {
                    sortie_line_string(index, feature, sorties.len(), &mut by_sortie, out)
                }
            }
        } else {
            let kind = kind.map_or_else(|| "(untyped)".to_string(), Value::to_string);
            out.fail(
                "extra-feature",
                if flight {
                    format!(
                        "features[{index}] is a {kind} feature; only {} Point markers and one \
                         LineString are specified",
                        sensors.len()
                    )
                } else {
                    format!(
                        "features[{index}] is a {kind} feature; only one Point per sensor and \
                         one LineString per sortie are specified"
                    )
                },
            );
        }
    }

    if point_count != sensors.len() {
        out.fail(
            "marker-count",
            if flight {
                format!("{point_count} Point features, expected {}", sensors.len())
            } else {
                format!(
                    "{point_count} Point features, expected {} (one per sensor of the world)",
                    sensors.len()
                )
            },
        );
    }
    for (sensor, marker) in sensors.iter().zip(&markers) {
        if marker.is_none() {
            out.fail("marker-location", format!("no marker for sensor {}", sensor.location));
        }
    }
    for i in marker_order {
        let (index, feature) = markers[i].expect("recorded above");
        let sensor = &sensors[i];
        let place = format!("features[{index}] ({})", sensor.location);
        check_marker(&place, sensor, visited[i].as_deref(), feature, out);
    }

    match tracks {
        Tracks::Flight(positions) => {
            if line_strings.len() != 1 {
                out.fail(
                    "linestring",
                    format!("{} LineString features, expected exactly 1", line_strings.len()),
                );
            }
            if let Some(&(index, feature)) = line_strings.first() {
                check_line_string(index, feature, positions, out);
            }
        }
        Tracks::Sorties(sorties) => {
            for (k, track) in sorties.iter().enumerate() {
                let number = k + 1;
                let Some(&(index, feature)) = by_sortie.get(&number) else {
                    out.fail(
                        "linestring",
                        format!("no LineString with properties.sortie = {number}"),
                    );
                    continue;
                };
                let depot = feature["properties"].get("depot");
                if let Some(name) = track.depot.filter(|name| !is_str(depot, name)) {
                    out.fail(
                        "linestring",
                        format!(
                            "features[{index}] (LineString of sortie {number}): depot {}, but \
                             sortie-{number}.txt flies from {name:?}",
                            depot.map_or_else(|| "(none)".to_string(), Value::to_string)
                        ),
                    );
                }
                if let Some(positions) = track.positions {
                    check_line_string(index, feature, positions, out);
                }
            }
        }
    }
}

/// A plan's LineString: `properties.sortie` must be an integer naming a
/// sortie of the plan, each sortie drawn once.
fn sortie_line_string<'v>(
    index: usize,
    feature: &'v Map<String, Value>,
    sorties: usize,
    by_sortie: &mut HashMap<usize, (usize, &'v Map<String, Value>)>,
    out: &mut MapIssues,
) {
    let number = feature["properties"].as_object().and_then(|p| p.get("sortie"));
    // An integer, as Python's int (not a float such as 1.0, not a boolean).
    let Some(number) = number.filter(|n| n.is_i64() || n.is_u64()) else {
        return out.fail(
            "linestring",
            format!("features[{index}]: LineString without an integer 'sortie' property"),
        );
    };
    let within =
        number.as_u64().and_then(|n| usize::try_from(n).ok()).filter(|n| (1..=sorties).contains(n));
    let Some(number) = within else {
        return out.fail(
            "linestring",
            format!(
                "features[{index}]: LineString for sortie {number}, but the plan has {sorties} \
                 sorties"
            ),
        );
    };
    if let Some((first, _)) = by_sortie.get(&number) {
        return out.fail(
            "linestring",
            format!(
                "features[{index}]: second LineString for sortie {number} (first is \
                 features[{first}])"
            ),
        );
    }
    by_sortie.insert(number, (index, feature));
}

fn check_marker(
    place: &str,
    sensor: &Sensor,
    visited_line: Option<&str>,
    feature: &Map<String, Value>,
    report: &mut MapIssues,
) {
    let fail = |report: &mut MapIssues, rule: &'static str, message: String| {
        report.fail(rule, format!("{place}: {message}"));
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
            report.file.clone(),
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
    report: &mut MapIssues,
) {
    let place = format!("features[{index}] (LineString)");
    let mut fail = |message: String| report.fail("linestring", message);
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
