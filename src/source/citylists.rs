//! The lists a user brings for a city world: sensors (a CSV naming
//! `location`, `lat`, `lon`, `battery`, `reading` in any order, `,` or
//! `;` separated, or a Sensor.Community archive CSV, recognised by its
//! header), depots (a `name,lat,lon` CSV or `NAME=LAT,LON`), and the area
//! (`W,S,E,N` or a GeoJSON polygon).
//!
//! A Sensor.Community file becomes one sensor per `sensor_id` (the id is
//! its location name, at the position of its first row), with the mean of
//! its `P2` (PM2.5) values on the world's date as the reading, written as
//! in the day files (two decimals) and capped below 256, `"NaN"` without
//! values, and a battery of 100 (such sensors report none).
//!
//! Every refusal is one line naming the line of the file and the column.
//! Our own small CSV reader (quoted fields allowed): these files are a few
//! thousand lines at most.

use std::collections::HashMap;

use chrono::NaiveDate;

use crate::geometry::Point;
use crate::world::{Depot, Reading, Sensor};

/// Splits one CSV line on `sep`, with `"quoted, fields"` (doubled quotes
/// inside). `None` for an unterminated quote.
fn fields(line: &str, sep: char) -> Option<Vec<String>> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        if quoted {
            if c == '"' {
                if chars.peek() == Some(&'"') {
                    cur.push('"');
                    chars.next();
                } else {
                    quoted = false;
                }
            } else {
                cur.push(c);
            }
        } else if c == '"' && cur.trim().is_empty() {
            cur.clear();
            quoted = true;
        } else if c == sep {
            out.push(cur.trim().to_string());
            cur.clear();
        } else {
            cur.push(c);
        }
    }
    if quoted {
        return None;
    }
    out.push(cur.trim().to_string());
    Some(out)
}

/// The data lines of a CSV text, numbered from 1, without blank lines and
/// `#` comments.
fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
}

/// A name the world file accepts: non-empty, no comma or whitespace, not
/// `null`.
pub fn is_name(s: &str) -> bool {
    !s.is_empty() && s != "null" && !s.chars().any(|c| c == ',' || c.is_whitespace())
}

fn lat_lon(lat: &str, lon: &str, wh: &str) -> Result<Point, String> {
    let la: f64 = lat.parse().map_err(|_| format!("{wh}: bad number: lat {lat:?}"))?;
    let lo: f64 = lon.parse().map_err(|_| format!("{wh}: bad number: lon {lon:?}"))?;
    if !(la.is_finite() && lo.is_finite() && la.abs() <= 90.0 && lo.abs() <= 180.0) {
        return Err(format!("{wh}: bad number: ({lat}, {lon}) is not a latitude and longitude"));
    }
    Ok(Point::new(lo, la))
}

/// A reading as the day files write it: a plain decimal `0 <= x < 256`,
/// `"null"` or `"NaN"`.
fn reading_ok(s: &str) -> bool {
    s == "null"
        || s == "NaN"
        || (!s.is_empty()
            && s.chars().all(|c| c.is_ascii_digit() || c == '.')
            && s.chars().filter(|&c| c == '.').count() <= 1
            && s.chars().any(|c| c.is_ascii_digit())
            && s.parse::<f64>().is_ok_and(|v| v < 256.0))
}

/// What kind of sensor file it was.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorFormat {
    /// `location,lat,lon,battery,reading`.
    Plain,
    /// A Sensor.Community archive CSV.
    SensorCommunity,
}

/// Parses a sensor CSV (either kind). `date` selects the Sensor.Community
/// rows whose timestamp falls on it (all rows without one).
pub fn parse_sensors(
    text: &str,
    date: Option<NaiveDate>,
) -> Result<(Vec<Sensor>, SensorFormat), String> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut it = lines(text);
    let Some((hl, header)) = it.next() else {
        return Err("no header line (need location, lat, lon, battery, reading)".into());
    };
    let sep = if header.contains(';') { ';' } else { ',' };
    let names: Vec<String> = fields(header, sep)
        .ok_or(format!("line {hl}: unterminated quote"))?
        .iter()
        .map(|s| s.to_ascii_lowercase())
        .collect();
    let col = |n: &str| names.iter().position(|c| c == n);
    if col("sensor_id").is_some() && col("p2").is_some() {
        return sensor_community(it, &names, sep, date).map(|s| (s, SensorFormat::SensorCommunity));
    }
    let mut idx = [0usize; 5];
    for (k, n) in ["location", "lat", "lon", "battery", "reading"].iter().enumerate() {
        idx[k] = col(n).ok_or_else(|| format!("line {hl}: no column {n:?} in the header (need location, lat, lon, battery, reading)"))?;
    }
    let mut out = Vec::new();
    let mut first: HashMap<String, usize> = HashMap::new();
    for (ln, line) in it {
        let wh = format!("line {ln}");
        let f = fields(line, sep).ok_or_else(|| format!("{wh}: unterminated quote"))?;
        if f.len() != names.len() {
            return Err(format!("{wh}: {} fields, the header has {}", f.len(), names.len()));
        }
        let location = &f[idx[0]];
        if !is_name(location) {
            return Err(format!(
                "{wh}: location {location:?} must be non-empty, without commas or whitespace"
            ));
        }
        if let Some(l) = first.get(location) {
            return Err(format!("{wh}: sensor {location} is listed twice (first on line {l})"));
        }
        first.insert(location.clone(), ln);
        let position = lat_lon(&f[idx[1]], &f[idx[2]], &wh)?;
        let battery: f64 =
            f[idx[3]].parse().ok().filter(|b: &f64| (0.0..=100.0).contains(b)).ok_or_else(
                || format!("{wh}: bad number: battery {:?} is not a number 0..100", f[idx[3]]),
            )?;
        let reading = &f[idx[4]];
        if !reading_ok(reading) {
            return Err(format!(
                "{wh}: bad number: reading {reading:?} is not 0 <= x < 256, \"null\" or \"NaN\""
            ));
        }
        out.push(Sensor {
            location: location.clone(),
            position,
            battery,
            reading: Reading::parse(reading),
        });
    }
    Ok((out, SensorFormat::Plain))
}

fn sensor_community<'a>(
    rows: impl Iterator<Item = (usize, &'a str)>,
    names: &[String],
    sep: char,
    date: Option<NaiveDate>,
) -> Result<Vec<Sensor>, String> {
    let col = |n: &str| names.iter().position(|c| c == n);
    let need = |n: &str| {
        col(n).ok_or_else(|| format!("line 1: no column {n:?} in the Sensor.Community header"))
    };
    let (id_c, lat_c, lon_c, ts_c, p2_c) =
        (need("sensor_id")?, need("lat")?, need("lon")?, need("timestamp")?, need("p2")?);
    struct Acc {
        position: Point,
        sum: f64,
        n: usize,
    }
    let mut order: Vec<String> = Vec::new();
    let mut acc: HashMap<String, Acc> = HashMap::new();
    let day = date.map(|d| d.format("%Y-%m-%d").to_string());
    for (ln, line) in rows {
        let wh = format!("line {ln}");
        let f = fields(line, sep).ok_or_else(|| format!("{wh}: unterminated quote"))?;
        if f.len() < names.len() {
            return Err(format!("{wh}: {} fields, the header has {}", f.len(), names.len()));
        }
        let id = &f[id_c];
        if !is_name(id) {
            return Err(format!("{wh}: sensor_id {id:?} is not a name"));
        }
        if !acc.contains_key(id) {
            let position = lat_lon(&f[lat_c], &f[lon_c], &wh)?;
            order.push(id.clone());
            acc.insert(id.clone(), Acc { position, sum: 0.0, n: 0 });
        }
        let on_day = day.as_ref().is_none_or(|d| f[ts_c].starts_with(d.as_str()));
        let p2 = f[p2_c].as_str();
        if !on_day
            || p2.is_empty()
            || p2.eq_ignore_ascii_case("nan")
            || p2.eq_ignore_ascii_case("unavailable")
        {
            continue;
        }
        let v: f64 = p2
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| format!("{wh}: bad number: P2 {p2:?}"))?;
        let a = acc.get_mut(id).expect("inserted above");
        a.sum += v;
        a.n += 1;
    }
    Ok(order
        .into_iter()
        .map(|id| {
            let a = &acc[&id];
            let reading = if a.n == 0 {
                "NaN".to_string()
            } else {
                format!("{:.2}", (a.sum / a.n as f64).clamp(0.0, 255.99))
            };
            Sensor {
                location: id,
                position: a.position,
                battery: 100.0,
                reading: Reading::parse(&reading),
            }
        })
        .collect())
}

/// `NAME=LAT,LON`.
pub fn parse_depot_arg(text: &str) -> Result<Depot, String> {
    let (name, pos) =
        text.split_once('=').ok_or_else(|| format!("--depot {text:?}: expected NAME=LAT,LON"))?;
    let (lat, lon) =
        pos.split_once(',').ok_or_else(|| format!("--depot {text:?}: expected NAME=LAT,LON"))?;
    if !is_name(name.trim()) {
        return Err(format!(
            "--depot {text:?}: the name must be non-empty, without commas or whitespace"
        ));
    }
    let position = lat_lon(lat.trim(), lon.trim(), &format!("--depot {text:?}"))?;
    Ok(Depot { name: name.trim().to_string(), position })
}

/// A depots CSV: `name,lat,lon` per line (a header line naming those
/// columns is allowed, in any order).
pub fn parse_depots(text: &str) -> Result<Vec<Depot>, String> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut out = Vec::new();
    let mut cols = [0usize, 1, 2];
    for (k, (ln, line)) in lines(text).enumerate() {
        let wh = format!("line {ln}");
        let sep = if line.contains(';') { ';' } else { ',' };
        let f = fields(line, sep).ok_or_else(|| format!("{wh}: unterminated quote"))?;
        if k == 0 && f.iter().any(|c| c.eq_ignore_ascii_case("name")) {
            for (j, n) in ["name", "lat", "lon"].iter().enumerate() {
                cols[j] = f.iter().position(|c| c.eq_ignore_ascii_case(n)).ok_or_else(|| {
                    format!("{wh}: no column {n:?} in the header (need name, lat, lon)")
                })?;
            }
            continue;
        }
        if f.len() < 3 {
            return Err(format!("{wh}: expected name,lat,lon"));
        }
        let name = &f[cols[0]];
        if !is_name(name) {
            return Err(format!(
                "{wh}: name {name:?} must be non-empty, without commas or whitespace"
            ));
        }
        out.push(Depot { name: name.clone(), position: lat_lon(&f[cols[1]], &f[cols[2]], &wh)? });
    }
    Ok(out)
}

/// `W,S,E,N` in degrees.
pub fn parse_area_box(text: &str) -> Option<Vec<Point>> {
    let v: Vec<f64> =
        text.split(',').map(|s| s.trim().parse::<f64>()).collect::<Result<_, _>>().ok()?;
    let [w, s, e, n] = v.as_slice() else { return None };
    let ok = [*w, *s, *e, *n].iter().all(|x| x.is_finite())
        && w < e
        && s < n
        && w.abs() <= 180.0
        && e.abs() <= 180.0
        && s.abs() <= 90.0
        && n.abs() <= 90.0;
    ok.then(|| vec![Point::new(*w, *s), Point::new(*e, *s), Point::new(*e, *n), Point::new(*w, *n)])
}

/// The outer ring of a GeoJSON Polygon (a geometry, a Feature, or a
/// FeatureCollection with one polygon feature).
pub fn parse_area_geojson(text: &str) -> Result<Vec<Point>, String> {
    use serde_json::Value;
    let v: Value = serde_json::from_str(text).map_err(|e| format!("not valid JSON: {e}"))?;
    let g = match v.get("type").and_then(Value::as_str) {
        Some("FeatureCollection") => {
            let polys: Vec<&Value> = v
                .get("features")
                .and_then(Value::as_array)
                .map(|fs| {
                    fs.iter()
                        .filter_map(|f| f.get("geometry"))
                        .filter(|g| g.get("type").and_then(Value::as_str) == Some("Polygon"))
                        .collect()
                })
                .unwrap_or_default();
            match polys.as_slice() {
                [one] => (*one).clone(),
                _ => {
                    return Err(format!(
                        "the FeatureCollection has {} Polygon features; the area needs exactly one",
                        polys.len()
                    ))
                }
            }
        }
        Some("Feature") => v.get("geometry").cloned().unwrap_or(Value::Null),
        _ => v.clone(),
    };
    if g.get("type").and_then(Value::as_str) != Some("Polygon") {
        return Err("the area is not a GeoJSON Polygon".into());
    }
    let ring = g
        .get("coordinates")
        .and_then(Value::as_array)
        .and_then(|r| r.first())
        .and_then(Value::as_array)
        .filter(|r| r.len() >= 4)
        .ok_or("the area's Polygon has no outer ring of 4 positions or more")?;
    let mut pts = Vec::new();
    for p in ring {
        let xy = p
            .as_array()
            .filter(|a| a.len() >= 2)
            .and_then(|a| Some((a[0].as_f64()?, a[1].as_f64()?)));
        match xy {
            Some((x, y))
                if x.is_finite() && y.is_finite() && x.abs() <= 180.0 && y.abs() <= 90.0 =>
            {
                pts.push(Point::new(x, y))
            }
            _ => return Err(format!("the area: position {p} is not [lng, lat]")),
        }
    }
    if pts.first() == pts.last() {
        pts.pop();
    }
    Ok(pts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_csv_any_order_either_separator() {
        let (s, f) =
            parse_sensors("reading;lon;lat;location;battery\n12.5;24.9;60.1;a.b.c;50\n", None)
                .unwrap();
        assert_eq!(f, SensorFormat::Plain);
        assert_eq!(s[0].location, "a.b.c");
        assert_eq!(s[0].position, Point::new(24.9, 60.1));
        let e = parse_sensors("location,lat,lon,battery\nx,1,2,3\n", None).unwrap_err();
        assert!(e.contains("\"reading\""), "{e}");
        let e = parse_sensors("location,lat,lon,battery,reading\nx,1,2,3,4\nx,1,2,3,4\n", None)
            .unwrap_err();
        assert_eq!(e, "line 3: sensor x is listed twice (first on line 2)");
        let e =
            parse_sensors("location,lat,lon,battery,reading\nx,north,2,3,4\n", None).unwrap_err();
        assert_eq!(e, "line 2: bad number: lat \"north\"");
        assert!(parse_sensors("location,lat,lon,battery,reading\nx,1,2,300,4\n", None).is_err());
        assert!(parse_sensors("location,lat,lon,battery,reading\nx,1,2,30,256\n", None).is_err());
    }

    #[test]
    fn sensor_community_means_of_p2_on_the_date() {
        let text =
            "sensor_id;sensor_type;location;lat;lon;timestamp;P1;durP1;ratioP1;P2;durP2;ratioP2\n\
            101;SDS011;5001;60.170;24.940;2021-06-15T00:01:02;10;;;4.0;;\n\
            101;SDS011;5001;60.170;24.940;2021-06-15T00:06:02;10;;;5.5;;\n\
            101;SDS011;5001;60.170;24.940;2021-06-16T00:01:02;10;;;99;;\n\
            102;SDS011;5002;60.171;24.941;2021-06-15T00:01:02;10;;;;;\n\
            103;SDS011;5003;60.172;24.942;2021-06-15T00:01:02;10;;;900;;\n";
        let d = NaiveDate::from_ymd_opt(2021, 6, 15);
        let (s, f) = parse_sensors(text, d).unwrap();
        assert_eq!(f, SensorFormat::SensorCommunity);
        let got: Vec<(&str, String, f64)> = s
            .iter()
            .map(|s| {
                let r = match &s.reading {
                    Reading::Value(v) => format!("{v:.2}"),
                    Reading::Missing(t) => t.clone(),
                };
                (s.location.as_str(), r, s.battery)
            })
            .collect();
        assert_eq!(
            got,
            [
                ("101", "4.75".into(), 100.0),
                ("102", "NaN".into(), 100.0),
                ("103", "255.99".into(), 100.0)
            ]
        );
        assert_eq!(s[0].position, Point::new(24.940, 60.170));
        let bad = text.replace("5.5", "five");
        assert_eq!(parse_sensors(&bad, d).unwrap_err(), "line 3: bad number: P2 \"five\"");
    }

    #[test]
    fn depots_and_areas() {
        assert_eq!(
            parse_depot_arg("rautatientori=60.1712,24.9445").unwrap().position,
            Point::new(24.9445, 60.1712)
        );
        assert!(parse_depot_arg("a b=1,2").is_err());
        assert!(parse_depot_arg("a=1").is_err());
        let d = parse_depots("name,lat,lon\na,60.1,24.9\nb,60.2,24.8\n").unwrap();
        assert_eq!(d.len(), 2);
        assert_eq!(parse_depots("a,60.1,24.9\n").unwrap()[0].name, "a");
        assert!(parse_depots("a,60.1\n").is_err());
        assert_eq!(parse_area_box("24.9,60.1,25.0,60.2").unwrap().len(), 4);
        assert!(parse_area_box("25,60,24,61").is_none());
        let ring =
            parse_area_geojson(r#"{"type":"Polygon","coordinates":[[[0,0],[1,0],[1,1],[0,0]]]}"#)
                .unwrap();
        assert_eq!(ring.len(), 3);
    }
}
