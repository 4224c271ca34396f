//! World files (`FLEET.md`): one GeoJSON FeatureCollection whose features
//! say what they are in `properties.kind` (`area`, `no-fly`, `sensor`,
//! `depot`), with the rules' numbers in an optional `"aqmaps"` member.
//!
//! [`parse_world`] validates a world as the referee
//! `validate_fleet.py` does and refuses a bad one with one line naming the
//! feature (its index and `location`/`name`) and the problem;
//! [`world_to_geojson`] writes any [`World`] back as a world file (a campus
//! day becomes a world with one depot at the start). This module knows the
//! format only: it does not plan or write files.

use serde::Deserialize;
use serde_json::value::RawValue;
use serde_json::{json, Map, Value};

use crate::geometry::{Area, Point, Polygon};
use crate::world::{Depot, NoFlyZone, Reading, Rules, Sensor, World, WorldParts};

/// The most bytes a world file may have (a 10,000-sensor city is a few
/// megabytes).
pub const MAX_WORLD_BYTES: u64 = 64 * 1024 * 1024;

/// The feature kinds a world file knows; others are ignored.
const KINDS: [&str; 4] = ["area", "no-fly", "sensor", "depot"];

/// A bad world: one line, naming the feature where there is one.
type Bad = String;

/// Parses and validates the text of a world file.
pub fn parse_world(text: &str) -> Result<World, Bad> {
    let (value, duplicates) = parse_strict(text)?;
    if let Some(key) = duplicates.first() {
        return Err(format!("duplicate key {key:?} in a JSON object"));
    }
    let rules = parse_rules(text, &value)?;
    world_from_value(&value, rules)
}

/// Strict JSON ([`crate::json::parse_strict`]): the value and the keys
/// that appear twice in an object.
fn parse_strict(text: &str) -> Result<(Value, Vec<String>), Bad> {
    let (value, duplicates) = crate::json::parse_strict(text);
    Ok((value.map_err(|e| format!("not valid JSON: {e}"))?, duplicates))
}

/// The `"aqmaps"` member: the rules, with the decimals as written (the
/// referee compares ranges against the exact decimal).
fn parse_rules(text: &str, value: &Value) -> Result<Rules, Bad> {
    #[derive(Deserialize)]
    struct Top<'a> {
        #[serde(borrow, default)]
        aqmaps: Option<&'a RawValue>,
    }
    let options = match value.get("aqmaps") {
        None => return Ok(Rules::campus()),
        Some(Value::Object(o)) => o,
        Some(_) => return Err("the 'aqmaps' member is not an object".into()),
    };
    // The literal text of each member, for the exact decimals.
    let raw: Top = serde_json::from_str(text).map_err(|e| format!("not valid JSON: {e}"))?;
    let literals: std::collections::HashMap<String, &RawValue> = match raw.aqmaps {
        Some(r) => {
            serde_json::from_str(r.get()).map_err(|e| format!("the 'aqmaps' member: {e}"))?
        }
        None => Default::default(),
    };
    let campus = Rules::campus();
    let mut lengths = [campus.move_length(), campus.read_range(), campus.return_range()];
    let mut exact = campus.exact().clone();
    for (k, key) in ["move_length", "read_range", "return_range"].iter().enumerate() {
        let Some(v) = options.get(*key) else { continue };
        let bad = || format!("aqmaps.{key}: bad number {v} (need a number > 0)");
        let x = match v {
            Value::Number(n) => n.as_f64().ok_or_else(bad)?,
            _ => return Err(bad()),
        };
        if !(x.is_finite() && x > 0.0) {
            return Err(bad());
        }
        lengths[k] = x;
        exact[k] = literals.get(*key).map_or_else(|| x.to_string(), |r| r.get().trim().to_string());
    }
    let max_moves = match options.get("max_moves") {
        None => campus.max_moves(),
        Some(v) => match v.as_u64() {
            Some(n) if n >= 1 && v.is_u64() => usize::try_from(n).unwrap_or(usize::MAX),
            _ => return Err(format!("aqmaps.max_moves: bad number {v} (need an integer >= 1)")),
        },
    };
    Rules::with_exact(lengths[0], lengths[1], lengths[2], max_moves, exact)
        .map_err(|e| format!("aqmaps: {e}"))
}

/// A JSON number that is not a boolean, as a double.
fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Number(n) => n.as_f64(),
        _ => None,
    }
}

fn short(v: &Value) -> String {
    let t = v.to_string();
    if t.chars().count() <= 60 {
        t
    } else {
        format!("{}...", t.chars().take(57).collect::<String>())
    }
}

/// `[lng, lat]` (an optional third element is ignored), finite and on the
/// globe.
fn position(v: &Value, wh: &str) -> Result<Point, Bad> {
    let items = v.as_array().filter(|a| (2..=3).contains(&a.len()));
    let nums: Option<Vec<f64>> = items.and_then(|a| a.iter().map(number).collect());
    let Some(nums) = nums else {
        return Err(format!("{wh}: position {} is not [lng, lat]", short(v)));
    };
    let (lng, lat) = (nums[0], nums[1]);
    if !(lng.is_finite() && lat.is_finite()) || lng.abs() > 180.0 || lat.abs() > 90.0 {
        return Err(format!(
            "{wh}: bad numbers in position {} (need finite -180 <= lng <= 180, -90 <= lat <= 90)",
            short(v)
        ));
    }
    Ok(Point::new(lng, lat))
}

/// One ring: at least 4 positions, closed, no repeated consecutive vertex,
/// simple. Returned without the closing repeat.
fn ring(v: &Value, wh: &str) -> Result<Vec<Point>, Bad> {
    let Some(items) = v.as_array().filter(|a| a.len() >= 4) else {
        return Err(format!("{wh}: degenerate polygon: a ring needs at least 4 positions"));
    };
    let points = items.iter().map(|p| position(p, wh)).collect::<Result<Vec<_>, _>>()?;
    if points[0] != points[points.len() - 1] {
        return Err(format!("{wh}: ring is not closed (the last position must repeat the first)"));
    }
    if let Some(k) = points.windows(2).position(|w| w[0] == w[1]) {
        return Err(format!(
            "{wh}: degenerate polygon: vertex {k} is repeated at ({}, {})",
            points[k].x, points[k].y
        ));
    }
    let open = points[..points.len() - 1].to_vec();
    if open.len() < 3 {
        return Err(format!("{wh}: degenerate polygon: fewer than 3 distinct vertices"));
    }
    Polygon::new(&open).map_err(|e| match e {
        crate::geometry::PolygonError::SelfIntersecting => {
            format!("{wh}: self-intersecting (or degenerate) polygon")
        }
        other => format!("{wh}: degenerate polygon: {other}"),
    })?;
    Ok(open)
}

/// The rings of a Polygon's coordinates.
fn rings(v: &Value, wh: &str) -> Result<Vec<Vec<Point>>, Bad> {
    let Some(list) = v.as_array().filter(|l| !l.is_empty()) else {
        return Err(format!("{wh}: polygon coordinates are not a list of rings"));
    };
    list.iter().enumerate().map(|(r, ring_v)| ring(ring_v, &format!("{wh} ring {r}"))).collect()
}

/// A name or location: a non-empty string without commas or whitespace.
fn is_name(s: &str) -> bool {
    !s.is_empty() && !s.chars().any(|c| c == ',' || c.is_whitespace())
}

/// A reading string the referee accepts: `"null"`, `"NaN"`, or a plain
/// decimal (`[+-]?(digits[.digits*] | .digits)([eE][+-]?digits)?`) with a
/// value `0 <= x < 256`.
fn reading_ok(s: &str) -> bool {
    if s == "null" || s == "NaN" {
        return true;
    }
    let b = s.as_bytes();
    let mut i = usize::from(matches!(b.first(), Some(b'+' | b'-')));
    let digits = |i: &mut usize| {
        let s = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i > s
    };
    let int = digits(&mut i);
    let mut frac = false;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        frac = digits(&mut i);
    }
    if !int && !frac {
        return false;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        if !digits(&mut i) {
            return false;
        }
    }
    i == b.len() && s.parse::<f64>().is_ok_and(|v| v.is_finite() && (0.0..256.0).contains(&v))
}

fn world_from_value(value: &Value, rules: Rules) -> Result<World, Bad> {
    if value.get("type").and_then(Value::as_str) != Some("FeatureCollection") {
        return Err("the top level is not a GeoJSON FeatureCollection".into());
    }
    let Some(features) = value.get("features").and_then(Value::as_array) else {
        return Err("'features' is not a list".into());
    };
    let mut area: Option<(usize, Vec<Point>)> = None;
    let mut zones = Vec::new();
    let mut zone_features = Vec::new();
    let mut sensors: Vec<Sensor> = Vec::new();
    let mut sensor_at = std::collections::HashMap::new();
    let mut depots: Vec<(usize, Depot)> = Vec::new();
    for (index, feature) in features.iter().enumerate() {
        let props = feature.get("properties").filter(|p| p.is_object());
        let Some(kind) = props.and_then(|p| p.get("kind")).and_then(Value::as_str) else {
            continue;
        };
        if !KINDS.contains(&kind) {
            continue;
        }
        let props = props.expect("checked above");
        let geometry = feature.get("geometry").filter(|g| g.is_object());
        let gtype = geometry.and_then(|g| g.get("type")).and_then(Value::as_str);
        let coords = geometry.and_then(|g| g.get("coordinates")).unwrap_or(&Value::Null);
        let gname = || gtype.map_or("None".to_string(), |t| format!("'{t}'"));
        match kind {
            "area" => {
                let wh = format!("features[{index}] (area)");
                if let Some((first, _)) = &area {
                    return Err(format!("{wh}: several areas (the first is features[{first}])"));
                }
                if gtype != Some("Polygon") {
                    return Err(format!("{wh}: geometry is {}, not a Polygon", gname()));
                }
                let mut r = rings(coords, &wh)?;
                if r.len() != 1 {
                    return Err(format!(
                        "{wh}: the area must be a Polygon with an outer ring only ({} rings)",
                        r.len()
                    ));
                }
                area = Some((index, r.remove(0)));
            }
            "no-fly" => {
                let label = match props.get("name").and_then(Value::as_str) {
                    Some(n) if !n.is_empty() => n.to_string(),
                    _ => format!("no-fly #{index}"),
                };
                let wh = format!("features[{index}] (no-fly {label:?})");
                let parts: Vec<(String, String, &Value)> = match gtype {
                    Some("Polygon") => vec![(wh.clone(), label.clone(), coords)],
                    Some("MultiPolygon") => {
                        let Some(list) = coords.as_array().filter(|l| !l.is_empty()) else {
                            return Err(format!(
                                "{wh}: MultiPolygon coordinates are not a list of polygons"
                            ));
                        };
                        list.iter()
                            .enumerate()
                            .map(|(k, p)| {
                                (format!("{wh} polygon {k}"), format!("{label} [{k}]"), p)
                            })
                            .collect()
                    }
                    _ => {
                        return Err(format!(
                            "{wh}: geometry is {}, not a Polygon or MultiPolygon",
                            gname()
                        ))
                    }
                };
                for (part_wh, part_label, poly) in parts {
                    let r = rings(poly, &part_wh)?;
                    let polygon = Polygon::with_holes(&r[0], &r[1..])
                        .map_err(|e| format!("{part_wh}: {e}"))?;
                    zones.push(NoFlyZone { name: part_label, polygon });
                    zone_features.push(index);
                }
            }
            "sensor" => {
                let location = props.get("location");
                let shown = location.map_or("None".to_string(), short);
                let wh = format!("features[{index}] (sensor {shown})");
                let Some(location) = location.and_then(Value::as_str).filter(|l| is_name(l)) else {
                    return Err(format!(
                        "{wh}: location must be a non-empty string without commas or whitespace"
                    ));
                };
                if location == "null" {
                    return Err(format!("{wh}: location 'null' cannot be named in a flightpath"));
                }
                if let Some(first) = sensor_at.get(location) {
                    return Err(format!("{wh}: duplicate location (first at features[{first}])"));
                }
                if gtype != Some("Point") {
                    return Err(format!("{wh}: geometry is {}, not a Point", gname()));
                }
                let p = position(coords, &wh)?;
                let battery = props.get("battery").unwrap_or(&Value::Null);
                let b = number(battery).filter(|b| (0.0..=100.0).contains(b));
                let Some(b) = b else {
                    return Err(format!(
                        "{wh}: bad number: battery {} is not a number 0..100",
                        short(battery)
                    ));
                };
                let reading = props.get("reading").unwrap_or(&Value::Null);
                let Some(text) = reading.as_str().filter(|t| reading_ok(t)) else {
                    return Err(format!(
                        "{wh}: bad number: reading {} is not a string holding 0 <= x < 256, \"null\" or \"NaN\"",
                        short(reading)
                    ));
                };
                sensor_at.insert(location.to_string(), index);
                sensors.push(Sensor {
                    location: location.to_string(),
                    position: p,
                    battery: b,
                    reading: Reading::parse(text),
                });
            }
            _ => {
                let name = props.get("name");
                let shown = name.map_or("None".to_string(), short);
                let wh = format!("features[{index}] (depot {shown})");
                let Some(name) = name.and_then(Value::as_str).filter(|n| is_name(n)) else {
                    return Err(format!(
                        "{wh}: name must be a non-empty string without commas or whitespace"
                    ));
                };
                if let Some((first, _)) = depots.iter().find(|(_, d)| d.name == name) {
                    return Err(format!("{wh}: duplicate name (first at features[{first}])"));
                }
                if gtype != Some("Point") {
                    return Err(format!("{wh}: geometry is {}, not a Point", gname()));
                }
                let p = position(coords, &wh)?;
                depots.push((index, Depot { name: name.to_string(), position: p }));
            }
        }
    }
    let Some((_, ring)) = area else {
        return Err("no area (a feature with properties.kind 'area')".into());
    };
    let area = Area::polygon(Polygon::new(&ring).map_err(|e| format!("the area: {e}"))?);
    for (index, d) in &depots {
        let wh = format!("features[{index}] (depot {:?})", d.name);
        if !area.contains_strictly(d.position) {
            return Err(format!("{wh}: not strictly inside the area"));
        }
        if let Some(k) = zones.iter().position(|z| z.polygon.contains_closed(d.position)) {
            return Err(format!(
                "{wh}: inside (or on the boundary of) no-fly zone features[{}] ({:?})",
                zone_features[k], zones[k].name
            ));
        }
    }
    let name = value.get("aqmaps").and_then(|a| a.get("name")).or_else(|| value.get("name"));
    let date = value.get("aqmaps").and_then(|a| a.get("date")).or_else(|| value.get("date"));
    World::build(WorldParts {
        sensors,
        zones,
        area,
        rules,
        depots: depots.into_iter().map(|(_, d)| d).collect(),
        name: name.and_then(Value::as_str).map(str::to_string),
        date: date.and_then(Value::as_str).map(str::to_string),
    })
    .map_err(|e| e.to_string())
}

/// Writes `world` as a world file: the area, the zones (a Polygon each,
/// holes included, except that zones called `X [0]`, `X [1]`, ... in a row,
/// as the parts of a MultiPolygon are named when read, become one
/// MultiPolygon `X` again), the sensors and the depots, with the rules in the
/// `"aqmaps"` member (their decimals as the world holds them). A campus
/// day's rectangle becomes a five-position ring.
pub fn world_to_geojson(world: &World) -> String {
    world_to_geojson_with(world, &Extras::default())
}

/// What a world file may carry beyond the world itself (FLEET.md allows
/// foreign members on the collection and extra properties on features).
#[derive(Clone, Debug, Default)]
pub struct Extras {
    /// Members of the FeatureCollection after `"aqmaps"` (for example
    /// `"attribution"`), in order.
    pub members: Vec<(String, Value)>,
    /// Extra properties of each zone feature, by zone index.
    pub zones: Vec<Map<String, Value>>,
    /// Extra properties of each sensor feature, by sensor index.
    pub sensors: Vec<Map<String, Value>>,
}

/// [`world_to_geojson`] with extra members and properties.
pub fn world_to_geojson_with(world: &World, extras: &Extras) -> String {
    let pt = |p: Point| json!([p.x, p.y]);
    let closed = |ring: &[Point]| {
        let mut v: Vec<Value> = ring.iter().map(|&p| pt(p)).collect();
        if let Some(&first) = ring.first() {
            v.push(pt(first));
        }
        Value::Array(v)
    };
    let mut features = Vec::new();
    let outline = world.area().outline();
    features.push(json!({
        "type": "Feature",
        "properties": {"kind": "area", "name": world.name().unwrap_or("area")},
        "geometry": {"type": "Polygon", "coordinates": [closed(&outline)]},
    }));
    let zones = world.zones();
    let rings = |z: &NoFlyZone| -> Value {
        Value::Array(z.polygon.rings().iter().map(|r| closed(r)).collect())
    };
    let mut k = 0;
    while k < zones.len() {
        // Zones named "X [0]", "X [1]", ... in a row are the parts of one
        // MultiPolygon called "X" (that is how they are read).
        if let Some((label, n)) = multipolygon_parts(&zones[k..]) {
            let polygons: Vec<Value> = zones[k..k + n].iter().map(rings).collect();
            features.push(json!({
                "type": "Feature",
                "properties": {"kind": "no-fly", "name": label},
                "geometry": {"type": "MultiPolygon", "coordinates": polygons},
            }));
            k += n;
        } else {
            let mut props = Map::new();
            props.insert("kind".into(), json!("no-fly"));
            props.insert("name".into(), json!(zones[k].name));
            if let Some(extra) = extras.zones.get(k) {
                props.extend(extra.clone());
            }
            features.push(json!({
                "type": "Feature",
                "properties": props,
                "geometry": {"type": "Polygon", "coordinates": rings(&zones[k])},
            }));
            k += 1;
        }
    }
    for (i, s) in world.sensors().iter().enumerate() {
        let reading = match &s.reading {
            Reading::Value(v) => v.to_string(),
            Reading::Missing(t) => t.clone(),
        };
        let mut props = Map::new();
        props.insert("kind".into(), json!("sensor"));
        props.insert("location".into(), json!(s.location));
        props.insert("battery".into(), json!(s.battery));
        props.insert("reading".into(), json!(reading));
        if let Some(extra) = extras.sensors.get(i) {
            props.extend(extra.clone());
        }
        features.push(json!({
            "type": "Feature",
            "properties": props,
            "geometry": {"type": "Point", "coordinates": pt(s.position)},
        }));
    }
    for d in world.depots() {
        features.push(json!({
            "type": "Feature",
            "properties": {"kind": "depot", "name": d.name},
            "geometry": {"type": "Point", "coordinates": pt(d.position)},
        }));
    }
    let rules = world.rules();
    let exact = rules.exact();
    // The decimals as written are valid JSON numbers; fall back to the
    // double when one is not (rules built in code).
    let num = |text: &str, v: f64| -> Value {
        serde_json::from_str::<serde_json::Number>(text)
            .map(Value::Number)
            .unwrap_or_else(|_| json!(v))
    };
    let mut aqmaps = Map::new();
    aqmaps.insert("move_length".into(), num(&exact[0], rules.move_length()));
    aqmaps.insert("read_range".into(), num(&exact[1], rules.read_range()));
    aqmaps.insert("return_range".into(), num(&exact[2], rules.return_range()));
    aqmaps.insert("max_moves".into(), json!(rules.max_moves()));
    if let Some(n) = world.name() {
        aqmaps.insert("name".into(), json!(n));
    }
    if let Some(d) = world.date() {
        aqmaps.insert("date".into(), json!(d));
    }
    let mut top = Map::new();
    top.insert("type".into(), json!("FeatureCollection"));
    top.insert("aqmaps".into(), Value::Object(aqmaps));
    top.insert("features".into(), Value::Array(features));
    // One feature per line: readable, diffable, and small.
    let mut out = String::from("{\"type\":\"FeatureCollection\",\"aqmaps\":");
    out.push_str(&top["aqmaps"].to_string());
    for (key, value) in &extras.members {
        out.push(',');
        out.push_str(&Value::String(key.clone()).to_string());
        out.push(':');
        out.push_str(&value.to_string());
    }
    out.push_str(",\"features\":[\n");
    let feats = top["features"].as_array().expect("built above");
    for (i, f) in feats.iter().enumerate() {
        out.push_str(&f.to_string());
        out.push_str(if i + 1 < feats.len() { ",\n" } else { "\n" });
    }
    out.push_str("]}\n");
    out
}

/// When the first zone is called `"X [0]"`: the label `X` and how many
/// zones in a row are called `"X [0]"`, `"X [1]"`, ..., the names the parts
/// of a MultiPolygon feature called `X` are given when read.
fn multipolygon_parts(zones: &[NoFlyZone]) -> Option<(&str, usize)> {
    let label = zones.first()?.name.strip_suffix(" [0]").filter(|l| !l.is_empty())?;
    let n =
        zones.iter().enumerate().take_while(|(j, z)| z.name == format!("{label} [{j}]")).count();
    Some((label, n))
}

/// A campus day as a world: its sensors and zones, the confinement
/// rectangle as the area, the campus rules, and one depot called `start`
/// at the start position.
pub fn campus_world(day: &World, start: Point, date: &str) -> Result<World, Bad> {
    World::build(WorldParts {
        sensors: day.sensors().to_vec(),
        zones: day.zones().to_vec(),
        area: day.area().clone(),
        rules: day.rules().clone(),
        depots: vec![Depot { name: "start".into(), position: start }],
        name: Some("campus".into()),
        date: Some(date.to_string()),
    })
    .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests;
