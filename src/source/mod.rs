//! Where a day's data comes from: the web server, a directory with the same
//! layout, or the built-in sample world, behind one [`DataSource`] trait.
//!
//! A source only fetches bytes by their path in the server layout
//! (`maps/YYYY/MM/DD/air-quality-data.json`, `words/A/B/C/details.json`,
//! `buildings/no-fly-zones.geojson`); [`load_day`] parses them (see `wire`)
//! and validates them into a [`World`]. A fleet world comes from a world
//! file instead ([`load_world_file`], format in `worldfile`). This module
//! does not plan or write anything.

mod dir;
mod http;
pub mod sample;
mod wire;
pub mod worldfile;

pub use dir::{read_dir_files, read_text_file, DirFile, DirSource};
pub use http::HttpSource;
pub use sample::SampleSource;
pub use worldfile::{campus_world, parse_world, world_to_geojson};

use chrono::{Datelike, NaiveDate};

use crate::error::Error;
use crate::world::{World, SENSORS_PER_DAY};

/// The most bytes any one input file may have; larger files are refused
/// rather than read into memory.
pub const MAX_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// The most sensors a day may list.
pub const MAX_SENSORS: usize = 1000;

/// The most polygon vertices the no-fly zones may have in all (counting
/// each ring's closing vertex). The real file has 36; a thousand keep the
/// planner's visibility graph to a few seconds, where a few thousand would
/// take minutes.
pub const MAX_ZONE_VERTICES: usize = 1000;

/// Something that serves files in the web server's layout.
pub trait DataSource: Sync {
    /// The URL or path a relative path resolves to, for messages.
    fn locate(&self, path: &str) -> String;
    /// The bytes of the file at `path` (relative, `/`-separated).
    fn fetch(&self, path: &str) -> Result<Vec<u8>, Error>;
}

/// The relative path of a day's air-quality file.
pub fn maps_path(date: NaiveDate) -> String {
    format!("maps/{:04}/{:02}/{:02}/air-quality-data.json", date.year(), date.month(), date.day())
}

/// The relative path of a What3Words details file.
pub fn words_path(location: &str) -> String {
    format!("words/{}/details.json", location.replace('.', "/"))
}

/// The relative path of the no-fly zones file.
pub const ZONES_PATH: &str = "buildings/no-fly-zones.geojson";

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

/// Checks that a What3Words address has three non-empty words made of
/// characters that are safe in a path.
pub fn valid_location(location: &str) -> bool {
    let words: Vec<&str> = location.split('.').collect();
    words.len() == 3
        && words.iter().all(|w| {
            !w.is_empty() && w.chars().all(|c| c.is_alphanumeric() || c == '-' || c == '_')
        })
}
