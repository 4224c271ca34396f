//! The web server's layout and the limits on what is read from it: the
//! [`DataSource`] trait every source implements, the relative paths of a
//! day's files, the size caps, and what a valid What3Words address is.

use chrono::{Datelike, NaiveDate};

use crate::error::Error;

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

/// Checks that a What3Words address has three non-empty words made of
/// characters that are safe in a path.
pub fn valid_location(location: &str) -> bool {
    let words: Vec<&str> = location.split('.').collect();
    words.len() == 3
        && words.iter().all(|w| {
            !w.is_empty() && w.chars().all(|c| c.is_alphanumeric() || c == '-' || c == '_')
        })
}
