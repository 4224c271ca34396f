//! The output files, rendered into any `Write`: for a single flight the
//! move log (`flightpath-DD-MM-YYYY.txt`) and the map
//! (`readings-DD-MM-YYYY.geojson`); for a fleet plan directory one move log
//! per sortie (`sortie-K.txt`, the same format), the day's map
//! (`readings.geojson`) and the summary (`plan.json`).
//!
//! Writers take a finished [`Flight`] and its [`World`] and produce bytes;
//! they do not decide file names' directories, open files or check the
//! flight (the caller renders into memory and writes atomically).

use std::io::{self, Write};

use chrono::{Datelike, NaiveDate};
use serde::Serialize;

use crate::fleet::FleetPlan;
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

#[derive(Serialize, Default)]
struct Properties {
    #[serde(skip_serializing_if = "Option::is_none")]
    location: Option<String>,
    #[serde(rename = "rgb-string", skip_serializing_if = "Option::is_none")]
    rgb_string: Option<&'static str>,
    #[serde(rename = "marker-color", skip_serializing_if = "Option::is_none")]
    marker_color: Option<&'static str>,
    #[serde(rename = "marker-symbol", skip_serializing_if = "Option::is_none")]
    marker_symbol: Option<&'static str>,
    /// A fleet sortie's number (LineStrings of a plan directory only).
    #[serde(skip_serializing_if = "Option::is_none")]
    sortie: Option<usize>,
    /// A fleet sortie's depot name.
    #[serde(skip_serializing_if = "Option::is_none")]
    depot: Option<String>,
}

/// One Point per sensor with its marker, `visited` deciding grey or not.
fn markers(world: &World, visited: impl Fn(usize) -> bool) -> Vec<Feature> {
    world
        .sensors()
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let marker = s.marker(visited(i));
            Feature {
                kind: "Feature",
                geometry: Geometry::Point { coordinates: [s.position.x, s.position.y] },
                properties: Properties {
                    location: Some(s.location.clone()),
                    rgb_string: Some(marker.colour()),
                    marker_color: Some(marker.colour()),
                    marker_symbol: marker.symbol(),
                    ..Properties::default()
                },
            }
        })
        .collect()
}

/// Writes the map: one Point per sensor with its marker, then the flight
/// as one LineString (the start, then the position after every move).
pub fn write_readings(w: &mut impl Write, flight: &Flight, world: &World) -> io::Result<()> {
    let mut features = markers(world, |i| flight.was_read(i));
    features.push(Feature {
        kind: "Feature",
        geometry: Geometry::LineString {
            coordinates: flight.positions().iter().map(|p| [p.x, p.y]).collect(),
        },
        properties: Properties::default(),
    });
    serde_json::to_writer_pretty(&mut *w, &Collection { kind: "FeatureCollection", features })?;
    writeln!(w)
}

/// The file name of sortie `k` (1-based) in a plan directory.
pub fn sortie_name(k: usize) -> String {
    format!("sortie-{k}.txt")
}

/// Writes a plan directory's map (`readings.geojson`): one Point per sensor
/// of the world with its marker (visited = read by some sortie), then one
/// LineString per sortie, the depot followed by the position after every
/// move, with properties `{"sortie": K, "depot": NAME}`.
pub fn write_fleet_readings(w: &mut impl Write, plan: &FleetPlan, world: &World) -> io::Result<()> {
    let mut read = vec![false; world.sensors().len()];
    for s in &plan.sorties {
        for m in s.flight.moves() {
            if let Some(i) = m.read {
                read[i] = true;
            }
        }
    }
    let mut features = markers(world, |i| read[i]);
    for (k, s) in plan.sorties.iter().enumerate() {
        features.push(Feature {
            kind: "Feature",
            geometry: Geometry::LineString {
                coordinates: s.flight.positions().iter().map(|p| [p.x, p.y]).collect(),
            },
            properties: Properties {
                sortie: Some(k + 1),
                depot: Some(world.depots()[s.depot].name.clone()),
                ..Properties::default()
            },
        });
    }
    serde_json::to_writer_pretty(&mut *w, &Collection { kind: "FeatureCollection", features })?;
    writeln!(w)
}

#[derive(Serialize)]
struct PlanJson<'a> {
    sorties: Vec<SortieJson<'a>>,
    total_moves: usize,
    sensors: usize,
    sensors_read: usize,
    unreachable: Vec<&'a str>,
    lower_bound: Option<usize>,
}

#[derive(Serialize)]
struct SortieJson<'a> {
    file: String,
    depot: &'a str,
    moves: usize,
    sensors: Vec<&'a str>,
}

/// Writes `plan.json`, the summary of a plan directory (`FLEET.md`).
pub fn write_plan_json(w: &mut impl Write, plan: &FleetPlan, world: &World) -> io::Result<()> {
    let sensors = world.sensors();
    let sorties: Vec<SortieJson> = plan
        .sorties
        .iter()
        .enumerate()
        .map(|(k, s)| SortieJson {
            file: sortie_name(k + 1),
            depot: &world.depots()[s.depot].name,
            moves: s.flight.moves().len(),
            sensors: s
                .flight
                .moves()
                .iter()
                .filter_map(|m| m.read.map(|i| sensors[i].location.as_str()))
                .collect(),
        })
        .collect();
    let sensors_read = (0..sensors.len()).filter(|&i| plan.was_read(i)).count();
    let doc = PlanJson {
        sorties,
        total_moves: plan.total_moves(),
        sensors: sensors.len(),
        sensors_read,
        unreachable: plan.unreachable.iter().map(|(i, _)| sensors[*i].location.as_str()).collect(),
        lower_bound: plan.lower_bound,
    };
    serde_json::to_writer_pretty(&mut *w, &doc)?;
    writeln!(w)
}

#[cfg(test)]
mod tests;
