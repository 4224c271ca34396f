//! The two output files, rendered into any `Write`: the move log
//! (`flightpath-DD-MM-YYYY.txt`) and the map (`readings-DD-MM-YYYY.geojson`).
//!
//! Writers take a finished [`Flight`] and its [`World`] and produce bytes;
//! they do not decide file names' directories, open files or check the
//! flight (the caller renders into memory and writes atomically).

use std::io::{self, Write};

use chrono::{Datelike, NaiveDate};
use serde::Serialize;

use crate::flight::Flight;
use crate::world::World;

/// `flightpath-DD-MM-YYYY.txt`.
pub fn flightpath_name(date: NaiveDate) -> String {
    format!("flightpath-{:02}-{:02}-{:04}.txt", date.day(), date.month(), date.year())
}

/// `readings-DD-MM-YYYY.geojson`.
pub fn readings_name(date: NaiveDate) -> String {
    format!("readings-{:02}-{:02}-{:04}.geojson", date.day(), date.month(), date.year())
}

/// Writes the move log: one line per move,
/// `n,lng_before,lat_before,heading,lng_after,lat_after,location`, doubles
/// with shortest round-trip precision, `null` when nothing was read.
pub fn write_flightpath(w: &mut impl Write, flight: &Flight, world: &World) -> io::Result<()> {
    for (i, m) in flight.moves().iter().enumerate() {
        let location = m.read.map_or("null", |s| world.sensors()[s].location.as_str());
        writeln!(
            w,
            "{},{},{},{},{},{},{}",
            i + 1,
            m.from.x,
            m.from.y,
            m.heading.degrees(),
            m.to.x,
            m.to.y,
            location
        )?;
    }
    Ok(())
}

#[derive(Serialize)]
struct Collection {
    #[serde(rename = "type")]
    kind: &'static str,
    features: Vec<Feature>,
}

#[derive(Serialize)]
struct Feature {
    #[serde(rename = "type")]
    kind: &'static str,
    geometry: Geometry,
    properties: Properties,
}

#[derive(Serialize)]
#[serde(tag = "type")]
enum Geometry {
    Point { coordinates: [f64; 2] },
    LineString { coordinates: Vec<[f64; 2]> },
}

#[derive(Serialize)]
struct Properties {
    #[serde(skip_serializing_if = "Option::is_none")]
    location: Option<String>,
    #[serde(rename = "rgb-string", skip_serializing_if = "Option::is_none")]
    rgb_string: Option<&'static str>,
    #[serde(rename = "marker-color", skip_serializing_if = "Option::is_none")]
    marker_color: Option<&'static str>,
    #[serde(rename = "marker-symbol", skip_serializing_if = "Option::is_none")]
    marker_symbol: Option<&'static str>,
}

/// Writes the map: one Point per sensor with its marker, then the flight
/// as one LineString (the start, then the position after every move).
pub fn write_readings(w: &mut impl Write, flight: &Flight, world: &World) -> io::Result<()> {
    let mut features: Vec<Feature> = world
        .sensors()
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let marker = s.marker(flight.was_read(i));
            Feature {
                kind: "Feature",
                geometry: Geometry::Point { coordinates: [s.position.x, s.position.y] },
                properties: Properties {
                    location: Some(s.location.clone()),
                    rgb_string: Some(marker.colour()),
                    marker_color: Some(marker.colour()),
                    marker_symbol: marker.symbol(),
                },
            }
        })
        .collect();
    features.push(Feature {
        kind: "Feature",
        geometry: Geometry::LineString {
            coordinates: flight.positions().iter().map(|p| [p.x, p.y]).collect(),
        },
        properties: Properties {
            location: None,
            rgb_string: None,
            marker_color: None,
            marker_symbol: None,
        },
    });
    serde_json::to_writer_pretty(&mut *w, &Collection { kind: "FeatureCollection", features })?;
    writeln!(w)
}

#[cfg(test)]
mod tests;
