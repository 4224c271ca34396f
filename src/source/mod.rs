//! Where a day's data comes from: the web server, a directory with the same
//! layout, or the built-in sample world, behind one [`DataSource`] trait.
//!
//! A source only fetches bytes by their path in the server layout
//! (`maps/YYYY/MM/DD/air-quality-data.json`, `words/A/B/C/details.json`,
//! `buildings/no-fly-zones.geojson`); [`load_day`] parses them (see `wire`)
//! and validates them into a [`World`]. A fleet world comes from a world
//! file instead ([`load_world_file`], format in `worldfile`). This module
//! does not plan or write anything.

pub mod citybuild;
pub mod citylists;
mod dir;
pub mod ed269;
mod http;
mod layout;
pub mod osm;
mod pbf;
pub mod sample;
pub mod text;
mod wire;
pub mod worldfile;

pub use dir::{read_dir_files, read_text_file, DirFile, DirSource};
pub use http::HttpSource;
pub use layout::{
    maps_path, valid_location, words_path, DataSource, MAX_FILE_BYTES, MAX_SENSORS,
    MAX_ZONE_VERTICES, ZONES_PATH,
};
pub use sample::SampleSource;
pub use text::{parse_date, parse_start, parse_starts_file};
pub use worldfile::{campus_world, parse_world, world_to_geojson, world_to_geojson_with, Extras};

use chrono::NaiveDate;

use crate::error::Error;
use crate::world::{World, SENSORS_PER_DAY};

/// A loaded day and what was noticed while loading it.
#[derive(Debug)]
pub struct Day {
    /// The validated world.
    pub world: World,
    /// Things worth telling the user that do not stop the job (for example
    /// a sensor outside the confinement area, or an unusual record count).
    pub notes: Vec<String>,
}

/// Fetches, parses and validates one day from `source`.
pub fn load_day(source: &dyn DataSource, date: NaiveDate) -> Result<Day, Error> {
    let zones = load_zones(source)?;
    let path = maps_path(date);
    let bytes = source.fetch(&path)?;
    let records = wire::parse_air_quality(&bytes)
        .map_err(|reason| Error::BadData { location: source.locate(&path), reason })?;
    let mut notes = Vec::new();
    if records.is_empty() {
        return Err(Error::BadData {
            location: source.locate(&path),
            reason: "the day lists no sensors".into(),
        });
    }
    if records.len() > MAX_SENSORS {
        return Err(Error::BadData {
            location: source.locate(&path),
            reason: format!(
                "{} sensors listed; at most {MAX_SENSORS} are supported",
                records.len()
            ),
        });
    }
    if records.len() != SENSORS_PER_DAY {
        notes.push(format!(
            "{}: {} sensors listed (a normal day has {SENSORS_PER_DAY})",
            source.locate(&path),
            records.len()
        ));
    }
    let mut sensors = Vec::with_capacity(records.len());
    for record in records {
        let wpath = words_path(&record.location);
        let bytes = source.fetch(&wpath)?;
        let position = wire::parse_details(&bytes)
            .map_err(|reason| Error::BadData { location: source.locate(&wpath), reason })?;
        let sensor = record.into_sensor(position);
        if !crate::world::CONFINEMENT.contains_strictly(sensor.position) {
            notes.push(format!(
                "sensor {} at ({}, {}) is outside the confinement area",
                sensor.location, sensor.position.y, sensor.position.x
            ));
        }
        sensors.push(sensor);
    }
    let world = World::new(sensors, zones, crate::world::CONFINEMENT)
        .map_err(|e| Error::BadData { location: source.locate(&path), reason: e.to_string() })?;
    Ok(Day { world, notes })
}

/// Parses the bytes of a day's `air-quality-data.json` and checks every
/// record (address, battery, reading) as [`load_day`] does; returns the
/// records' addresses. For fuzzing and tests: no What3Words file is needed.
pub fn parse_air_quality_bytes(bytes: &[u8]) -> Result<Vec<String>, String> {
    Ok(wire::parse_air_quality(bytes)?.into_iter().map(|r| r.location).collect())
}

/// Parses the bytes of a What3Words `details.json` into the sensor's
/// position (x = longitude, y = latitude), as [`load_day`] does.
pub fn parse_details_bytes(bytes: &[u8]) -> Result<crate::geometry::Point, String> {
    wire::parse_details(bytes)
}

/// Parses the bytes of `no-fly-zones.geojson` into validated zones, as
/// [`load_zones`] does.
pub fn parse_zones_bytes(bytes: &[u8]) -> Result<Vec<crate::world::NoFlyZone>, String> {
    wire::parse_zones(bytes)
}

/// Fetches and parses the no-fly zones.
pub fn load_zones(source: &dyn DataSource) -> Result<Vec<crate::world::NoFlyZone>, Error> {
    let bytes = source.fetch(ZONES_PATH)?;
    wire::parse_zones(&bytes)
        .map_err(|reason| Error::BadData { location: source.locate(ZONES_PATH), reason })
}

/// Reads and validates a world file (`FLEET.md`). A file that cannot be
/// read, or a bad world, is [`Error::BadWorld`]: one line naming the file,
/// the feature and the problem.
pub fn load_world_file(path: &std::path::Path) -> Result<World, Error> {
    let bad = |reason: String| Error::BadWorld { path: path.display().to_string(), reason };
    let bytes = dir::read_capped_to(path, worldfile::MAX_WORLD_BYTES).map_err(|e| match e {
        Error::Fetch { reason, .. } => bad(format!("cannot read the world file: {reason}")),
        other => other,
    })?;
    let text =
        String::from_utf8(bytes).map_err(|e| bad(format!("not valid JSON: not UTF-8 ({e})")))?;
    worldfile::parse_world(&text).map_err(bad)
}
