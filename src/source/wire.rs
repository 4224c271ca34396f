//! The wire formats of the server's files, as serde types, and their
//! conversion into world types. Nothing outside `source` sees these types.

use serde::Deserialize;

use crate::geometry::{Point, Polygon};
use crate::world::{NoFlyZone, Reading, Sensor};

/// One record of `air-quality-data.json`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Record {
    pub location: String,
    pub battery: f64,
    pub reading: ReadingField,
}

/// The `reading` field: the spec says a string, but a bare number or `null`
/// is accepted too.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum ReadingField {
    Text(String),
    Number(f64),
    Null(()),
}

impl ReadingField {
    /// The reading as written, if it is not what the spec allows: a string
    /// holding a number `0 <= x < 256`, or `"null"` / `"NaN"` (a bare number in
    /// that range and a JSON `null` are accepted too). Anything else (`""`,
    /// `"abc"`, `"-1"`, `"256"`, `"1e3"`, ...) would be a visited sensor the
    /// spec's marker table cannot colour, so the day is refused as invalid
    /// data instead of failing the final check later.
    fn out_of_spec(&self) -> Option<String> {
        let in_range = |v: f64| (0.0..256.0).contains(&v);
        match self {
            ReadingField::Text(t) => match Reading::parse(t) {
                Reading::Value(v) if in_range(v) => None,
                Reading::Missing(m) if m == "null" || m == "NaN" => None,
                _ => Some(format!("{t:?}")),
            },
            ReadingField::Number(v) if in_range(*v) => None,
            ReadingField::Number(v) => Some(format!("{v:?}")),
            ReadingField::Null(()) => None,
        }
    }
}

impl Record {
    pub fn into_sensor(self, position: Point) -> Sensor {
        let reading = match self.reading {
            ReadingField::Text(t) => Reading::parse(&t),
            ReadingField::Number(v) if v.is_finite() => Reading::Value(v),
            ReadingField::Number(v) => Reading::Missing(v.to_string()),
            ReadingField::Null(()) => Reading::Missing("null".into()),
        };
        Sensor { location: self.location, position, battery: self.battery, reading }
    }
}

#[derive(Debug, Deserialize)]
struct Details {
    coordinates: Coordinates,
}

#[derive(Debug, Deserialize)]
struct Coordinates {
    lng: f64,
    lat: f64,
}

fn json_error(e: serde_json::Error) -> String {
    if e.is_eof() {
        format!("truncated JSON ({e})")
    } else if e.is_syntax() {
        format!("invalid JSON ({e})")
    } else {
        format!("unexpected JSON shape ({e})")
    }
}

/// Parses a day's records and checks each one.
pub fn parse_air_quality(bytes: &[u8]) -> Result<Vec<Record>, String> {
    let records: Vec<Record> = serde_json::from_slice(bytes).map_err(json_error)?;
    for (i, r) in records.iter().enumerate() {
        if !super::layout::valid_location(&r.location) {
            return Err(format!("record {i}: {:?} is not a three-word address", r.location));
        }
        if !r.battery.is_finite() || !(0.0..=100.0).contains(&r.battery) {
            return Err(format!(
                "record {i} ({}): battery {} is not a percentage in 0..=100",
                r.location, r.battery
            ));
        }
        if let Some(shown) = r.reading.out_of_spec() {
            return Err(format!(
                "record {i} ({}): reading {shown} is not a number 0 <= x < 256, \"null\" or \"NaN\"",
                r.location
            ));
        }
    }
    Ok(records)
}

/// Parses a What3Words details file into the sensor's position.
pub fn parse_details(bytes: &[u8]) -> Result<Point, String> {
    let d: Details = serde_json::from_slice(bytes).map_err(json_error)?;
    let p = Point::new(d.coordinates.lng, d.coordinates.lat);
    if !p.is_finite() || p.x.abs() > 180.0 || p.y.abs() > 90.0 {
        return Err(format!("coordinates ({}, {}) are not a valid position", p.y, p.x));
    }
    Ok(p)
}

/// Parses the no-fly zones GeoJSON: a FeatureCollection of Polygon (or
/// MultiPolygon) features; only outer rings are used, holes are refused.
pub fn parse_zones(bytes: &[u8]) -> Result<Vec<NoFlyZone>, String> {
    let text = std::str::from_utf8(bytes).map_err(|_| "not UTF-8 text".to_string())?;
    let gj: geojson::GeoJson = text.parse().map_err(|e| format!("invalid GeoJSON ({e})"))?;
    let geojson::GeoJson::FeatureCollection(fc) = gj else {
        return Err("expected a GeoJSON FeatureCollection".into());
    };
    let mut zones = Vec::new();
    let mut vertices = 0usize;
    for (i, feature) in fc.features.iter().enumerate() {
        let name = feature
            .property("name")
            .and_then(|v| v.as_str())
            .map(str::to_string)
            .unwrap_or_else(|| format!("zone {i}"));
        let Some(geometry) = &feature.geometry else {
            return Err(format!("feature {i} ({name}) has no geometry"));
        };
        let polygons = match &geometry.value {
            geojson::Value::Polygon(rings) => vec![rings.clone()],
            geojson::Value::MultiPolygon(polys) => polys.clone(),
            other => {
                return Err(format!(
                    "feature {i} ({name}) is a {}, not a Polygon",
                    other.type_name()
                ))
            }
        };
        for rings in polygons {
            if rings.len() != 1 {
                return Err(format!("feature {i} ({name}): polygons with holes are not supported"));
            }
            let ring = &rings[0];
            // Checked before building the polygon: its validation and the
            // planner's visibility graph grow with the square and the cube
            // of the number of corners.
            vertices += ring.len();
            if vertices > super::layout::MAX_ZONE_VERTICES {
                return Err(format!(
                    "feature {i} ({name}): more than {} polygon vertices in all; at most that \
                     many are supported",
                    super::layout::MAX_ZONE_VERTICES
                ));
            }
            if ring.len() < 4 || ring.first() != ring.last() {
                return Err(format!("feature {i} ({name}): the ring is not closed"));
            }
            let mut points = Vec::with_capacity(ring.len());
            for pos in ring {
                if pos.len() < 2 {
                    return Err(format!(
                        "feature {i} ({name}): a position has fewer than 2 numbers"
                    ));
                }
                // On the globe, like a sensor: far larger numbers overflow
                // the exact predicates (a square of side 2e300 around the
                // area used to be silently ignored).
                let p = Point::new(pos[0], pos[1]);
                if !p.is_finite() || p.x.abs() > 180.0 || p.y.abs() > 90.0 {
                    return Err(format!(
                        "feature {i} ({name}): vertex ({}, {}) is not a valid (longitude, latitude)",
                        p.x, p.y
                    ));
                }
                points.push(p);
            }
            let polygon =
                Polygon::new(&points).map_err(|e| format!("feature {i} ({name}): {e}"))?;
            zones.push(NoFlyZone { name: name.clone(), polygon });
        }
    }
    Ok(zones)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_records_with_string_number_and_null_readings() {
        let json = br#"[{"location":"a.b.c","battery":50,"reading":"12.5"},
            {"location":"d.e.f","battery":5,"reading":"null"},
            {"location":"g.h.i","battery":5,"reading":null},
            {"location":"j.k.l","battery":15,"reading":3}]"#;
        let recs = parse_air_quality(json).unwrap();
        let s: Vec<Sensor> =
            recs.into_iter().map(|r| r.into_sensor(Point::new(0.0, 0.0))).collect();
        assert_eq!(s[0].reading, Reading::Value(12.5));
        assert_eq!(s[1].reading, Reading::Missing("null".into()));
        assert_eq!(s[2].reading, Reading::Missing("null".into()));
        assert_eq!(s[3].reading, Reading::Value(3.0));
    }

    #[test]
    fn bad_records_are_refused_with_a_reason() {
        let e = parse_air_quality(br#"[{"location":"a.b","battery":50,"reading":"1"}]"#);
        assert!(e.unwrap_err().contains("three-word"));
        let e = parse_air_quality(br#"[{"location":"a.b.c","battery":150,"reading":"1"}]"#);
        assert!(e.unwrap_err().contains("battery 150"));
        let e = parse_air_quality(br#"[{"location":"a.b.c","battery":50"#);
        assert!(e.unwrap_err().starts_with("truncated JSON"), "truncated");
        let e = parse_air_quality(br#"{"location":"a.b.c"}"#);
        assert!(e.unwrap_err().starts_with("unexpected JSON shape"));
        let e = parse_air_quality(b"<html>");
        assert!(e.unwrap_err().starts_with("invalid JSON"));
        let e = parse_air_quality(br#"[{"location":"../../x","battery":50,"reading":"1"}]"#);
        assert!(e.is_err());
    }

    #[test]
    fn readings_outside_the_spec_are_refused() {
        let day = |reading: &str| {
            let json = format!(r#"[{{"location":"a.b.c","battery":50,"reading":{reading}}}]"#);
            parse_air_quality(json.as_bytes())
        };
        for ok in [r#""0""#, r#""255.99""#, r#""1e2""#, r#""null""#, r#""NaN""#, "12", "null"] {
            assert!(day(ok).is_ok(), "{ok}");
        }
        for bad in
            [r#""""#, r#""abc""#, r#""-1""#, r#""256""#, r#""1e3""#, r#""nan""#, "-1", "1e300"]
        {
            let e = day(bad).unwrap_err();
            assert!(e.contains("is not a number 0 <= x < 256"), "{bad}: {e}");
        }
        assert!(day("1e999").unwrap_err().starts_with("invalid JSON"));
    }

    #[test]
    fn zone_vertices_must_be_on_the_globe() {
        let zone = |ring: &str| {
            let json = format!(
                r#"{{"type":"FeatureCollection","features":[{{"type":"Feature","properties":{{}},
                "geometry":{{"type":"Polygon","coordinates":[{ring}]}}}}]}}"#
            );
            parse_zones(json.as_bytes())
        };
        let e =
            zone("[[-1e300,-1e300],[1e300,-1e300],[1e300,1e300],[-1e300,1e300],[-1e300,-1e300]]");
        assert!(e.unwrap_err().contains("is not a valid (longitude, latitude)"));
        assert!(zone("[[0,0],[180,0],[180,90],[0,0]]").is_ok());
        assert!(zone("[[0,0],[180.5,0],[180,90],[0,0]]").is_err());
    }

    #[test]
    fn zone_vertices_are_bounded() {
        let ring: Vec<String> = (0..=super::super::MAX_ZONE_VERTICES)
            .map(|k| {
                let a = k as f64 / super::super::MAX_ZONE_VERTICES as f64 * std::f64::consts::TAU;
                format!("[{},{}]", a.cos(), a.sin())
            })
            .chain(std::iter::once("[1,0]".to_string()))
            .collect();
        let json = format!(
            r#"{{"type":"FeatureCollection","features":[{{"type":"Feature","properties":{{}},
            "geometry":{{"type":"Polygon","coordinates":[[{}]]}}}}]}}"#,
            ring.join(",")
        );
        assert!(parse_zones(json.as_bytes()).unwrap_err().contains("polygon vertices"));
    }

    #[test]
    fn details_need_finite_coordinates() {
        let ok = br#"{"coordinates":{"lng":-3.18,"lat":55.94},"words":"a.b.c"}"#;
        assert_eq!(parse_details(ok).unwrap(), Point::new(-3.18, 55.94));
        assert!(parse_details(br#"{"coordinates":{"lng":-3.18}}"#).is_err());
        assert!(parse_details(br#"{"coordinates":{"lng":1e999,"lat":55.94}}"#).is_err());
    }

    #[test]
    fn zones_must_be_closed_polygons() {
        let open = br#"{"type":"FeatureCollection","features":[{"type":"Feature",
            "properties":{"name":"X"},"geometry":{"type":"Polygon",
            "coordinates":[[[0,0],[1,0],[1,1],[0,1]]]}}]}"#;
        assert!(parse_zones(open).unwrap_err().contains("not closed"));
        let flat = br#"{"type":"FeatureCollection","features":[{"type":"Feature",
            "properties":{"name":"X"},"geometry":{"type":"Polygon",
            "coordinates":[[[0,0],[1,1],[2,2],[0,0]]]}}]}"#;
        assert!(parse_zones(flat).unwrap_err().contains("zero area"));
        let good = br#"{"type":"FeatureCollection","features":[{"type":"Feature",
            "properties":{"name":"X"},"geometry":{"type":"Polygon",
            "coordinates":[[[0,0],[1,0],[1,1],[0,0]]]}}]}"#;
        let z = parse_zones(good).unwrap();
        assert_eq!(z[0].name, "X");
        assert_eq!(z[0].polygon.vertices().len(), 3);
    }
}
