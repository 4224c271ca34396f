//! `archive export`: the readings as a narrow CSV (one reading a row, ISO
//! dates, units in the header; `pandas.read_csv` reads it as it is) or as
//! a GeoJSON FeatureCollection of points, filtered by days and sensors.

use std::io::Write;

use chrono::NaiveDate;
use rusqlite::params;

use super::gpkg;
use super::store::Archive;
use crate::error::Error;

/// The export formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Comma-separated values with a header.
    Csv,
    /// A GeoJSON FeatureCollection.
    GeoJson,
}

/// Which readings to export.
#[derive(Clone, Debug, Default)]
pub struct Filter {
    /// First day (inclusive).
    pub from: Option<NaiveDate>,
    /// Last day (inclusive).
    pub to: Option<NaiveDate>,
    /// Only these sensors (all when empty).
    pub locations: Vec<String>,
}

/// The CSV header: the columns with their units.
pub const CSV_HEADER: &str = "day,day_start,day_end,location,latitude_deg,longitude_deg,status,\
reading_raw,reported,battery_percent,marker_color,marker_symbol,sortie,depot,visit_order,move";

fn csv_field(out: &mut String, s: &str) {
    if s.contains([',', '"', '\n', '\r']) {
        out.push('"');
        out.push_str(&s.replace('"', "\"\""));
        out.push('"');
    } else {
        out.push_str(s);
    }
}

/// Writes the readings `filter` selects, in day and location order;
/// returns how many rows were written.
pub fn export(
    archive: &Archive,
    format: Format,
    filter: &Filter,
    out: &mut dyn Write,
) -> Result<usize, Error> {
    let path = archive.path();
    let bad = |e: rusqlite::Error| {
        Error::Usage(format!("{}: cannot read the archive: {e}", path.display()))
    };
    let io = |e: std::io::Error| Error::Write { path: "the export".into(), source: e };
    for l in &filter.locations {
        let n: i64 = archive
            .conn()
            .query_row("SELECT count(*) FROM readings WHERE location = ?1", [l], |r| r.get(0))
            .map_err(bad)?;
        if n == 0 {
            return Err(Error::Usage(format!(
                "{}: no sensor {l:?} in the archive",
                path.display()
            )));
        }
    }
    let lo = filter.from.map_or("0000-01-01".to_string(), |d| d.to_string());
    let hi = filter.to.map_or("9999-12-31".to_string(), |d| d.to_string());
    let wanted = serde_json::to_string(&filter.locations).expect("strings serialise");
    let mut st = archive
        .conn()
        .prepare(
            "SELECT day, day_start, day_end, location, geom, status, reading, reported, battery, \
             marker_color, marker_symbol, sortie, depot, visit_order, move FROM readings \
             WHERE day BETWEEN ?1 AND ?2 \
             AND (?3 = '[]' OR location IN (SELECT value FROM json_each(?3))) \
             ORDER BY day, location",
        )
        .map_err(bad)?;
    let mut rows = st.query(params![lo, hi, wanted]).map_err(bad)?;
    let mut n = 0;
    let mut buf = String::new();
    match format {
        Format::Csv => {
            out.write_all(CSV_HEADER.as_bytes()).map_err(io)?;
            out.write_all(b"\n").map_err(io)?;
        }
        Format::GeoJson => {
            out.write_all(b"{\"type\":\"FeatureCollection\",\"features\":[").map_err(io)?;
        }
    }
    while let Some(r) = rows.next().map_err(bad)? {
        let text = |i: usize| -> Result<Option<String>, Error> { r.get(i).map_err(bad) };
        let real = |i: usize| -> Result<Option<f64>, Error> { r.get(i).map_err(bad) };
        let int = |i: usize| -> Result<Option<i64>, Error> { r.get(i).map_err(bad) };
        let blob: Vec<u8> = r.get(4).map_err(bad)?;
        let p = gpkg::decode_point(&blob)
            .map_err(|e| Error::Usage(format!("{}: a bad point: {e}", path.display())))?;
        buf.clear();
        match format {
            Format::Csv => {
                let fields: Vec<String> = vec![
                    text(0)?.unwrap_or_default(),
                    text(1)?.unwrap_or_default(),
                    text(2)?.unwrap_or_default(),
                    text(3)?.unwrap_or_default(),
                    format!("{}", p.y),
                    format!("{}", p.x),
                    text(5)?.unwrap_or_default(),
                    real(6)?.map(|v| v.to_string()).unwrap_or_default(),
                    text(7)?.unwrap_or_default(),
                    real(8)?.map(|v| v.to_string()).unwrap_or_default(),
                    text(9)?.unwrap_or_default(),
                    text(10)?.unwrap_or_default(),
                    int(11)?.map(|v| v.to_string()).unwrap_or_default(),
                    text(12)?.unwrap_or_default(),
                    int(13)?.map(|v| v.to_string()).unwrap_or_default(),
                    int(14)?.map(|v| v.to_string()).unwrap_or_default(),
                ];
                for (i, f) in fields.iter().enumerate() {
                    if i > 0 {
                        buf.push(',');
                    }
                    csv_field(&mut buf, f);
                }
                buf.push('\n');
            }
            Format::GeoJson => {
                let feature = serde_json::json!({
                    "type": "Feature",
                    "geometry": {"type": "Point", "coordinates": [p.x, p.y]},
                    "properties": {
                        "day": text(0)?,
                        "day_start": text(1)?,
                        "day_end": text(2)?,
                        "location": text(3)?,
                        "status": text(5)?,
                        "reading": real(6)?,
                        "reported": text(7)?,
                        "battery": real(8)?,
                        "marker-color": text(9)?,
                        "marker-symbol": text(10)?,
                        "sortie": int(11)?,
                        "depot": text(12)?,
                        "visit_order": int(13)?,
                        "move": int(14)?,
                    }
                });
                if n > 0 {
                    buf.push(',');
                }
                buf.push_str(&feature.to_string());
            }
        }
        out.write_all(buf.as_bytes()).map_err(io)?;
        n += 1;
    }
    if format == Format::GeoJson {
        out.write_all(b"]}\n").map_err(io)?;
    }
    Ok(n)
}
