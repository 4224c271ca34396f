//! The readings archive: every archived day's readings in one GeoPackage
//! 1.3 file that QGIS, GDAL, pandas/geopandas and R open directly, and the
//! figures and pictures researchers make from it.
//!
//! - `gpkg`: the GeoPackage container (point and line-string blobs, core
//!   tables), owned here with golden-byte tests;
//! - `schema`: the archive's tables (`readings`, `sensors`, `flights`,
//!   `days`, `archive_metadata`), indexes and metadata;
//! - `record`: a day in memory ([`DayRecord`]) and its fingerprint;
//! - `ingest`: what `archive add` takes (a flight's readings file, a
//!   directory of flights, a fleet plan directory, another archive), read
//!   and verified by the referee before anything is written;
//! - `store`: creating, opening and adding to the file, one transaction
//!   per add;
//! - `verify`: `archive check`;
//! - `coverage`, `export`: per-sensor coverage and the CSV/GeoJSON export;
//! - `plot`, `page`: the four pictures (SVG, PNG through `render`) and the
//!   one-page viewer.
//!
//! It deliberately does not plan, print or choose exit codes (that is
//! `cli`'s), and it does not migrate archives of other schema versions: it
//! refuses them.

pub mod coverage;
pub mod export;
pub mod gpkg;
pub mod ingest;
pub mod page;
pub mod plot;
pub mod record;
pub mod schema;
pub mod store;
pub mod verify;

#[cfg(test)]
mod tests;

pub use coverage::{coverage, Coverage};
pub use ingest::{classify, Context, Input};
pub use record::{DayKind, DayRecord, FlightRow, ReadingRow, Status};
pub use store::{add, AddOptions, AddReport, Archive};

/// Adds one written flight (its two files' bytes and its day's world) to
/// the archive at `path`, refereed as `archive add` does: what
/// `batch --archive` calls after writing each flight's reports.
pub fn add_flight(
    path: &std::path::Path,
    date: chrono::NaiveDate,
    world: &crate::world::World,
    flightpath: &[u8],
    readings: &[u8],
) -> Result<AddReport, crate::Error> {
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    let record = ingest::flight_record(date, world, &text(flightpath), &text(readings))
        .map_err(|reason| crate::Error::IllegalFlight(format!("archiving {date}: {reason}")))?;
    add(path, &[record], &AddOptions::default())
}

/// Adds a planned fleet day (its plan directory's files, its world and
/// the world file's bytes) to the archive at `path`: what
/// `fleet --archive` calls after writing the plan directory.
pub fn add_fleet_day(
    path: &std::path::Path,
    date: chrono::NaiveDate,
    world: &crate::world::World,
    plan: &crate::dayplan::DayPlan,
    files: &[(String, Vec<u8>)],
    world_bytes: &[u8],
) -> Result<AddReport, crate::Error> {
    let record = ingest::plan_record(date, world, plan, files, world_bytes)
        .map_err(|reason| crate::Error::IllegalFlight(format!("archiving {date}: {reason}")))?;
    add(path, &[record], &AddOptions::default())
}
