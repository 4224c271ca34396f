//! The archive file: creating it (a GeoPackage with the archive's tables),
//! opening one and refusing what is not one, adding days in one
//! transaction, and reading days back.
//!
//! **Atomicity.** Every add is one SQLite transaction (`BEGIN IMMEDIATE`,
//! rollback journal): a process killed before `COMMIT` leaves the file as
//! it was (SQLite rolls the hot journal back on the next open). A new
//! archive is built in a temporary file beside its target and hard-linked
//! into place, so a killed first add leaves no archive at all, and two
//! first adds racing for one name cannot overwrite each other: the loser
//! finds the file there and adds into it. Two writers on one file queue on
//! SQLite's lock (a busy timeout), so neither loses a day.
//!
//! **Determinism.** Row ids are derived from the content (day number ×
//! 2^20 + the sensor's rank in the day; sensors by location), so the same
//! days give the same tables whatever the order of adding. Only
//! `gpkg_contents.last_change` carries a clock.

use std::path::{Path, PathBuf};
use std::time::Duration;

use chrono::{Datelike, NaiveDate};
use rusqlite::{params, Connection, OpenFlags, OptionalExtension, Transaction};

use super::gpkg;
use super::record::{DayKind, DayRecord, FlightRow, ReadingRow, Status};
use super::schema;
use crate::error::Error;
use crate::geometry::Point;
use crate::world::Marker;

/// How long a writer waits for another writer's transaction by default.
pub const BUSY_TIMEOUT: Duration = Duration::from_secs(600);

/// What an add did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AddReport {
    /// Days new to the archive.
    pub added: Vec<NaiveDate>,
    /// Days that were there with other content and were replaced whole.
    pub replaced: Vec<NaiveDate>,
    /// Days that were there with the same content (nothing written).
    pub unchanged: Vec<NaiveDate>,
    /// Was the archive file created by this add?
    pub created: bool,
}

impl AddReport {
    /// One line for a person.
    pub fn summary_line(&self, path: &Path) -> String {
        format!(
            "{}: {} day{} added, {} replaced, {} unchanged{}",
            path.display(),
            self.added.len(),
            if self.added.len() == 1 { "" } else { "s" },
            self.replaced.len(),
            self.unchanged.len(),
            if self.created { " (new archive)" } else { "" }
        )
    }
}

/// Options of an add that are not about its inputs.
#[derive(Clone, Debug, Default)]
pub struct AddOptions {
    /// How long to wait for another writer (default [`BUSY_TIMEOUT`]).
    pub busy_timeout: Option<Duration>,
    /// A test hook: hold the transaction open this long after writing the
    /// rows and before committing, announcing it on stderr (so a test can
    /// kill the process mid-transaction, or start a second writer).
    pub hold: Option<Duration>,
}

fn db_error(path: &Path, e: rusqlite::Error) -> Error {
    Error::Write { path: path.display().to_string(), source: std::io::Error::other(e.to_string()) }
}

fn usage(path: &Path, reason: impl std::fmt::Display) -> Error {
    Error::Usage(format!("{}: {reason}", path.display()))
}

/// The `day_start` of a day: its first millisecond, UTC.
pub fn day_start(date: NaiveDate) -> String {
    format!("{date}T00:00:00.000Z")
}

/// The `day_end` of a day: its last millisecond, UTC.
pub fn day_end(date: NaiveDate) -> String {
    format!("{date}T23:59:59.999Z")
}

fn day_number(date: NaiveDate) -> i64 {
    i64::from(date.num_days_from_ce())
}

/// The row id of a reading: the day's number × 2^20 + the rank.
fn reading_fid(date: NaiveDate, rank: usize) -> i64 {
    (day_number(date) << 20) + rank as i64
}

/// The row id of a flight: the day's number × 2^17 + the sortie.
fn flight_fid(date: NaiveDate, sortie: u32) -> i64 {
    (day_number(date) << 17) + i64::from(sortie)
}

/// An open archive.
pub struct Archive {
    conn: Connection,
    path: PathBuf,
}

impl Archive {
    /// Opens an existing archive for reading, refusing (one line, exit 2)
    /// a file that is missing, not a GeoPackage, or of another schema.
    pub fn open_read(path: &Path) -> Result<Archive, Error> {
        let journal = PathBuf::from(format!("{}-journal", path.display()));
        if journal.exists() && path.is_file() {
            // A killed writer's journal: a read-only connection cannot roll
            // it back, so let a writable one do it first (SQLite rolls a
            // journal back only when no live writer holds it).
            if let Ok(c) = Connection::open_with_flags(path, OpenFlags::SQLITE_OPEN_READ_WRITE) {
                let _ =
                    c.query_row("SELECT count(*) FROM sqlite_master", [], |r| r.get::<_, i64>(0));
            }
        }
        Archive::open(path, OpenFlags::SQLITE_OPEN_READ_ONLY)
    }

    fn open(path: &Path, flags: OpenFlags) -> Result<Archive, Error> {
        if !path.is_file() {
            return Err(usage(path, "no such archive file"));
        }
        let conn = Connection::open_with_flags(path, flags | OpenFlags::SQLITE_OPEN_NO_MUTEX)
            .map_err(|e| usage(path, format!("cannot open it: {e}")))?;
        let archive = Archive { conn, path: path.to_path_buf() };
        archive.validate_header()?;
        Ok(archive)
    }

    /// The path it was opened from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The connection, for queries.
    pub fn conn(&self) -> &Connection {
        &self.conn
    }

    /// Refuses a file that is not a GeoPackage 1.3 of the archive's schema.
    fn validate_header(&self) -> Result<(), Error> {
        let path = &self.path;
        let pragma = |name: &str| -> Result<i64, Error> {
            self.conn
                .query_row(&format!("PRAGMA {name}"), [], |r| r.get(0))
                .map_err(|e| usage(path, format!("not a GeoPackage (not an SQLite database: {e})")))
        };
        let app = pragma("application_id")?;
        if app != i64::from(gpkg::APPLICATION_ID) {
            return Err(usage(
                path,
                format!("not a GeoPackage (application_id {app:#x}, expected 0x47504b47 'GPKG')"),
            ));
        }
        let version = pragma("user_version")?;
        if version != i64::from(gpkg::USER_VERSION) {
            return Err(usage(
                path,
                format!(
                    "a GeoPackage of version {version}; aqmaps archives are version 10300 (1.3)"
                ),
            ));
        }
        let schema: Option<String> = self
            .conn
            .query_row("SELECT value FROM archive_metadata WHERE key = 'schema_version'", [], |r| {
                r.get(0)
            })
            .optional()
            .map_err(|_| {
                usage(path, "a GeoPackage but not an aqmaps archive (no archive_metadata table)")
            })?;
        match schema {
            Some(v) if v == schema::SCHEMA_VERSION => Ok(()),
            Some(v) => Err(usage(
                path,
                format!(
                    "an aqmaps archive of schema version {v}; this aqmaps reads version {}",
                    schema::SCHEMA_VERSION
                ),
            )),
            None => Err(usage(path, "a GeoPackage but not an aqmaps archive (no schema_version)")),
        }
    }

    /// Every day of the archive, in date order, read back as records.
    pub fn days(&self) -> Result<Vec<DayRecord>, Error> {
        self.days_between(None, None)
    }

    /// The days from `from` to `to` (inclusive, either open).
    pub fn days_between(
        &self,
        from: Option<NaiveDate>,
        to: Option<NaiveDate>,
    ) -> Result<Vec<DayRecord>, Error> {
        let path = &self.path;
        let bad = |e: rusqlite::Error| usage(path, format!("cannot read the archive: {e}"));
        let lo = from.map_or("0000-01-01".to_string(), |d| d.to_string());
        let hi = to.map_or("9999-12-31".to_string(), |d| d.to_string());
        let mut days = Vec::new();
        {
            let mut st = self
                .conn
                .prepare(
                    "SELECT day, kind, world, source_sha256, tool_version FROM days \
                     WHERE day BETWEEN ?1 AND ?2 ORDER BY day",
                )
                .map_err(bad)?;
            let rows = st
                .query_map(params![lo, hi], |r| {
                    Ok((
                        r.get::<_, String>(0)?,
                        r.get::<_, String>(1)?,
                        r.get::<_, Option<String>>(2)?,
                        r.get::<_, String>(3)?,
                        r.get::<_, String>(4)?,
                    ))
                })
                .map_err(bad)?;
            for row in rows {
                let (day, kind, world, source_sha256, tool_version) = row.map_err(bad)?;
                let date = parse_day(&day).map_err(|e| usage(path, e))?;
                let kind = DayKind::from_name(&kind)
                    .ok_or_else(|| usage(path, format!("day {day}: unknown kind {kind:?}")))?;
                days.push(DayRecord {
                    date,
                    kind,
                    world,
                    readings: Vec::new(),
                    flights: Vec::new(),
                    source_sha256,
                    tool_version,
                });
            }
        }
        let index: std::collections::HashMap<String, usize> =
            days.iter().enumerate().map(|(i, d)| (d.date.to_string(), i)).collect();
        let mut st = self
            .conn
            .prepare(
                "SELECT day, geom, location, status, reading, reported, battery, marker_color, \
                 marker_symbol, sortie, depot, visit_order, move FROM readings \
                 WHERE day BETWEEN ?1 AND ?2 ORDER BY day, location",
            )
            .map_err(bad)?;
        let mut rows = st.query(params![lo, hi]).map_err(bad)?;
        while let Some(r) = rows.next().map_err(bad)? {
            let day: String = r.get(0).map_err(bad)?;
            let blob: Vec<u8> = r.get(1).map_err(bad)?;
            let location: String = r.get(2).map_err(bad)?;
            let status: String = r.get(3).map_err(bad)?;
            let what = |e: String| usage(path, format!("reading of {location} on {day}: {e}"));
            let position = gpkg::decode_point(&blob).map_err(what)?;
            let status = Status::from_name(&status)
                .ok_or_else(|| what(format!("unknown status {status:?}")))?;
            let row = ReadingRow {
                position,
                status,
                reading: r.get(4).map_err(bad)?,
                reported: r.get(5).map_err(bad)?,
                battery: r.get(6).map_err(bad)?,
                marker_color: r.get(7).map_err(bad)?,
                marker_symbol: r.get(8).map_err(bad)?,
                sortie: r.get(9).map_err(bad)?,
                depot: r.get(10).map_err(bad)?,
                visit_order: r.get(11).map_err(bad)?,
                move_number: r.get(12).map_err(bad)?,
                location,
            };
            let i = *index.get(&day).ok_or_else(|| {
                usage(path, format!("a reading of {day}, a day not in the days table"))
            })?;
            days[i].readings.push(row);
        }
        let mut st = self
            .conn
            .prepare(
                "SELECT day, geom, sortie, depot, metres, sensors_read FROM flights \
                 WHERE day BETWEEN ?1 AND ?2 ORDER BY day, sortie",
            )
            .map_err(bad)?;
        let mut rows = st.query(params![lo, hi]).map_err(bad)?;
        while let Some(r) = rows.next().map_err(bad)? {
            let day: String = r.get(0).map_err(bad)?;
            let blob: Vec<u8> = r.get(1).map_err(bad)?;
            let path_points = gpkg::decode_linestring(&blob)
                .map_err(|e| usage(path, format!("flight of {day}: {e}")))?;
            let row = FlightRow {
                sortie: r.get(2).map_err(bad)?,
                depot: r.get(3).map_err(bad)?,
                metres: r.get(4).map_err(bad)?,
                sensors_read: r.get(5).map_err(bad)?,
                path: path_points,
            };
            let i = *index.get(&day).ok_or_else(|| {
                usage(path, format!("a flight of {day}, a day not in the days table"))
            })?;
            days[i].flights.push(row);
        }
        Ok(days)
    }
}

/// Parses a `day` column value.
pub fn parse_day(text: &str) -> Result<NaiveDate, String> {
    NaiveDate::parse_from_str(text, "%Y-%m-%d").map_err(|_| format!("bad day {text:?}"))
}

/// Creates the GeoPackage and archive tables in an empty database.
fn create_schema(tx: &Transaction) -> rusqlite::Result<()> {
    tx.execute_batch(&format!(
        "PRAGMA application_id = {}; PRAGMA user_version = {};",
        gpkg::APPLICATION_ID,
        gpkg::USER_VERSION
    ))?;
    tx.execute_batch(gpkg::CORE_DDL)?;
    tx.execute(gpkg::WGS84_ROW, [gpkg::WGS84_WKT])?;
    tx.execute_batch(schema::DDL)?;
    for &(table, data_type, description) in schema::CONTENTS {
        let srs = (data_type == "features").then_some(gpkg::SRS_WGS84);
        tx.execute(
            "INSERT INTO gpkg_contents (table_name, data_type, identifier, description, srs_id) \
             VALUES (?1, ?2, ?1, ?3, ?4)",
            params![table, data_type, description, srs],
        )?;
    }
    for &(table, column, ty) in schema::GEOMETRY_COLUMNS {
        tx.execute(
            "INSERT INTO gpkg_geometry_columns VALUES (?1, ?2, ?3, ?4, 0, 0)",
            params![table, column, ty, gpkg::SRS_WGS84],
        )?;
    }
    for (i, (key, value)) in schema::metadata().into_iter().enumerate() {
        tx.execute(
            "INSERT INTO archive_metadata (fid, key, value) VALUES (?1, ?2, ?3)",
            params![i as i64 + 1, key, value],
        )?;
    }
    tx.execute(
        "INSERT INTO gpkg_metadata (id, md_scope, md_standard_uri, mime_type, metadata) \
         VALUES (1, 'dataset', 'https://www.rfc-editor.org/rfc/rfc8259', 'application/json', ?1)",
        [schema::metadata_json()],
    )?;
    tx.execute(
        "INSERT INTO gpkg_metadata_reference (reference_scope, table_name, column_name, \
         row_id_value, timestamp, md_file_id, md_parent_id) \
         VALUES ('geopackage', NULL, NULL, NULL, '1970-01-01T00:00:00.000Z', 1, NULL)",
        [],
    )?;
    Ok(())
}

/// Adds `days` to the archive at `path` (creating it if it does not
/// exist) in one transaction. The same day twice in `days` with different
/// content is refused before anything is written.
pub fn add(path: &Path, days: &[DayRecord], opts: &AddOptions) -> Result<AddReport, Error> {
    let mut by_day: std::collections::BTreeMap<NaiveDate, &DayRecord> = Default::default();
    for d in days {
        if let Some(prev) = by_day.insert(d.date, d) {
            if prev.content_sha256() != d.content_sha256() {
                return Err(Error::Usage(format!(
                    "the day {} is given twice with different content",
                    d.date
                )));
            }
        }
    }
    let days: Vec<&DayRecord> = by_day.into_values().collect();
    if path.exists() {
        let mut archive = Archive::open(path, OpenFlags::SQLITE_OPEN_READ_WRITE)?;
        return archive.add_days(&days, opts);
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| Error::Usage(format!("{}: not a file name", path.display())))?
        .to_string_lossy()
        .into_owned();
    // Unique per process and call: adds from several threads may race.
    static SERIAL: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let serial = SERIAL.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    let tmp = dir.join(format!(".{name}.{}-{serial}.tmp", std::process::id()));
    let _ = std::fs::remove_file(&tmp);
    let built = (|| -> Result<AddReport, Error> {
        let conn = Connection::open(&tmp).map_err(|e| db_error(&tmp, e))?;
        let mut archive = Archive { conn, path: tmp.clone() };
        {
            let tx = archive.conn.transaction().map_err(|e| db_error(&tmp, e))?;
            create_schema(&tx).map_err(|e| db_error(&tmp, e))?;
            tx.commit().map_err(|e| db_error(&tmp, e))?;
        }
        let report = archive.add_days(&days, opts)?;
        archive.conn.close().map_err(|(_, e)| db_error(&tmp, e))?;
        Ok(report)
    })();
    let result = built.and_then(|mut report| match std::fs::hard_link(&tmp, path) {
        Ok(()) => {
            report.created = true;
            Ok(report)
        }
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            // Another add created it meanwhile: add into that one.
            let mut archive = Archive::open(path, OpenFlags::SQLITE_OPEN_READ_WRITE)?;
            archive.add_days(&days, opts)
        }
        Err(source) => Err(Error::Write { path: path.display().to_string(), source }),
    });
    let _ = std::fs::remove_file(&tmp);
    result
}

impl Archive {
    fn add_days(&mut self, days: &[&DayRecord], opts: &AddOptions) -> Result<AddReport, Error> {
        let path = self.path.clone();
        let err = |e: rusqlite::Error| {
            if let rusqlite::Error::SqliteFailure(f, _) = &e {
                if f.code == rusqlite::ErrorCode::DatabaseBusy {
                    return Error::Usage(format!(
                        "{}: the archive is locked by another writer (waited {} s)",
                        path.display(),
                        opts.busy_timeout.unwrap_or(BUSY_TIMEOUT).as_secs()
                    ));
                }
            }
            db_error(&path, e)
        };
        self.conn.busy_timeout(opts.busy_timeout.unwrap_or(BUSY_TIMEOUT)).map_err(err)?;
        let tx =
            rusqlite::Transaction::new(&mut self.conn, rusqlite::TransactionBehavior::Immediate)
                .map_err(err)?;
        let mut report = AddReport::default();
        for day in days {
            let hash = day.content_sha256();
            let date = day.date.to_string();
            let existing: Option<String> = tx
                .query_row("SELECT content_sha256 FROM days WHERE day = ?1", [&date], |r| r.get(0))
                .optional()
                .map_err(err)?;
            match existing {
                Some(h) if h == hash => {
                    report.unchanged.push(day.date);
                    continue;
                }
                Some(_) => {
                    for table in ["readings", "flights", "days"] {
                        tx.execute(&format!("DELETE FROM {table} WHERE day = ?1"), [&date])
                            .map_err(err)?;
                    }
                    report.replaced.push(day.date);
                }
                None => report.added.push(day.date),
            }
            insert_day(&tx, day, &hash).map_err(err)?;
        }
        if !report.added.is_empty() || !report.replaced.is_empty() {
            rebuild_sensors(&tx).map_err(err)?;
        }
        if let Some(hold) = opts.hold {
            eprintln!("archive: holding the transaction for {} s (test hook)", hold.as_secs_f64());
            std::thread::sleep(hold);
        }
        tx.commit().map_err(err)?;
        Ok(report)
    }
}

fn insert_day(tx: &Transaction, day: &DayRecord, hash: &str) -> rusqlite::Result<()> {
    let date = day.date.to_string();
    let (start, end) = (day_start(day.date), day_end(day.date));
    {
        let mut st = tx.prepare_cached(
            "INSERT INTO readings (fid, geom, day, day_start, day_end, location, status, reading, \
             reported, battery, marker_color, marker_symbol, sortie, depot, visit_order, move) \
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)",
        )?;
        for (rank, r) in day.readings.iter().enumerate() {
            st.execute(params![
                reading_fid(day.date, rank),
                gpkg::point_blob(r.position),
                date,
                start,
                end,
                r.location,
                r.status.name(),
                r.reading,
                r.reported,
                r.battery,
                r.marker_color,
                r.marker_symbol,
                r.sortie,
                r.depot,
                r.visit_order,
                r.move_number,
            ])?;
        }
    }
    {
        let mut st = tx.prepare_cached(
            "INSERT INTO flights (fid, geom, day, day_start, day_end, sortie, depot, moves, \
             metres, sensors_read) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
        )?;
        for f in &day.flights {
            st.execute(params![
                flight_fid(day.date, f.sortie),
                gpkg::linestring_blob(&f.path),
                date,
                start,
                end,
                f.sortie,
                f.depot,
                f.moves() as i64,
                f.metres,
                f.sensors_read,
            ])?;
        }
    }
    tx.execute(
        "INSERT INTO days (fid, day, day_start, day_end, kind, world, sensors_expected, \
         sensors_read, sensors_valid, low_batteries, no_readings, mean_reading, max_reading, \
         sorties, moves, metres, source_sha256, content_sha256, tool_version) \
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19)",
        params![
            day_number(day.date),
            date,
            start,
            end,
            day.kind.name(),
            day.world,
            day.sensors_expected() as i64,
            day.sensors_read() as i64,
            day.sensors_valid() as i64,
            day.count(Status::LowBattery) as i64,
            (day.count(Status::Null) + day.count(Status::NaN) + day.count(Status::Invalid)) as i64,
            day.mean_reading(),
            day.max_reading(),
            day.flights.len() as i64,
            day.moves() as i64,
            day.metres(),
            day.source_sha256,
            hash,
            day.tool_version,
        ],
    )?;
    Ok(())
}

/// One sensor's figures over the archive.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorSummary {
    /// Its name.
    pub location: String,
    /// Where it was on its last day.
    pub position: Point,
    /// First day it was listed.
    pub first_day: NaiveDate,
    /// Last day it was listed.
    pub last_day: NaiveDate,
    /// Days it was listed (expected).
    pub expected: usize,
    /// Days a flight read it.
    pub visited: usize,
    /// Days with a valid reading (observed).
    pub valid: usize,
    /// Days read with a low battery.
    pub low_battery: usize,
    /// Days read with `null`, `NaN` or an invalid reading.
    pub no_reading: usize,
    /// Days listed but not read.
    pub not_visited: usize,
    /// 100 × valid / expected.
    pub percent_complete: f64,
    /// Mean of the valid readings.
    pub mean: Option<f64>,
    /// Largest valid reading.
    pub max: Option<f64>,
    /// The longest run of calendar days, from its first to its last listed
    /// day, without a valid reading from it.
    pub longest_gap: i64,
    /// Where that run starts and ends (inclusive), if there is one.
    pub longest_gap_span: Option<(NaiveDate, NaiveDate)>,
}

impl SensorSummary {
    /// The marker colour of its mean reading (grey without one).
    pub fn marker_color(&self) -> &'static str {
        match self.mean {
            Some(m) if (0.0..256.0).contains(&m) => Marker::Band((m / 32.0) as u8).colour(),
            _ => Marker::NotVisited.colour(),
        }
    }
}

/// Per-sensor figures from `(location, day, status, reading, position)`
/// rows sorted by location and day.
pub fn summarise_sensors(rows: impl IntoIterator<Item = SensorRow>) -> Vec<SensorSummary> {
    let mut out: Vec<SensorSummary> = Vec::new();
    let mut valid_days: Vec<NaiveDate> = Vec::new();
    let mut sum = 0.0;
    let finish = |s: &mut SensorSummary, valid_days: &[NaiveDate], sum: f64| {
        s.percent_complete = 100.0 * s.valid as f64 / s.expected as f64;
        s.mean = (s.valid > 0).then(|| sum / s.valid as f64);
        // Gaps: before the first valid day, between two, after the last.
        let mut best: Option<(i64, NaiveDate, NaiveDate)> = None;
        let mut consider = |from: NaiveDate, to: NaiveDate| {
            let len = (to - from).num_days() + 1;
            if len > 0 && best.is_none_or(|b| len > b.0) {
                best = Some((len, from, to));
            }
        };
        let one = chrono::Duration::days(1);
        let mut prev: Option<NaiveDate> = None;
        for &d in valid_days {
            let from = prev.map_or(s.first_day, |p| p + one);
            if d > from {
                consider(from, d - one);
            }
            prev = Some(d);
        }
        let from = prev.map_or(s.first_day, |p| p + one);
        if s.last_day >= from {
            consider(from, s.last_day);
        }
        s.longest_gap = best.map_or(0, |b| b.0);
        s.longest_gap_span = best.map(|b| (b.1, b.2));
    };
    for (location, day, status, reading, position) in rows {
        if out.last().is_none_or(|s| s.location != location) {
            if let Some(last) = out.last_mut() {
                finish(last, &valid_days, sum);
            }
            valid_days.clear();
            sum = 0.0;
            out.push(SensorSummary {
                location,
                position,
                first_day: day,
                last_day: day,
                expected: 0,
                visited: 0,
                valid: 0,
                low_battery: 0,
                no_reading: 0,
                not_visited: 0,
                percent_complete: 0.0,
                mean: None,
                max: None,
                longest_gap: 0,
                longest_gap_span: None,
            });
        }
        let s = out.last_mut().expect("pushed above");
        s.position = position;
        s.last_day = day;
        s.expected += 1;
        match status {
            Status::NotVisited => s.not_visited += 1,
            Status::LowBattery => s.low_battery += 1,
            Status::Null | Status::NaN | Status::Invalid => s.no_reading += 1,
            Status::Valid => {}
        }
        if status != Status::NotVisited {
            s.visited += 1;
        }
        if let (Status::Valid, Some(v)) = (status, reading) {
            s.valid += 1;
            sum += v;
            s.max = Some(s.max.map_or(v, |m: f64| m.max(v)));
            valid_days.push(day);
        }
    }
    if let Some(last) = out.last_mut() {
        finish(last, &valid_days, sum);
    }
    out
}

/// A reading row as [`summarise_sensors`] wants it: location, day,
/// status, reading, position.
pub type SensorRow = (String, NaiveDate, Status, Option<f64>, Point);

/// Reads every reading row as [`summarise_sensors`] wants them.
pub fn sensor_rows(conn: &Connection) -> rusqlite::Result<Vec<SensorRow>> {
    let mut st = conn.prepare(
        "SELECT location, day, status, reading, geom FROM readings ORDER BY location, day",
    )?;
    let rows = st.query_map([], |r| {
        let bad = |i: usize, e: String| {
            rusqlite::Error::FromSqlConversionFailure(i, rusqlite::types::Type::Text, e.into())
        };
        let day: String = r.get(1)?;
        let status: String = r.get(2)?;
        let blob: Vec<u8> = r.get(4)?;
        Ok((
            r.get::<_, String>(0)?,
            parse_day(&day).map_err(|e| bad(1, e))?,
            Status::from_name(&status)
                .ok_or_else(|| bad(2, format!("unknown status {status:?}")))?,
            r.get::<_, Option<f64>>(3)?,
            gpkg::decode_point(&blob).map_err(|e| bad(4, e))?,
        ))
    })?;
    rows.collect()
}

/// Recomputes the sensors table and the tables' extents in
/// `gpkg_contents` from the readings and flights.
fn rebuild_sensors(tx: &Transaction) -> rusqlite::Result<()> {
    let rows = sensor_rows(tx)?;
    // Every reading sits where its sensor was on some day: extend by all.
    let mut readings_ext = Extent::default();
    for (_, _, _, _, p) in &rows {
        readings_ext.add(*p);
    }
    let sensors = summarise_sensors(rows);
    tx.execute("DELETE FROM sensors", [])?;
    let mut ext = Extent::default();
    {
        let mut st = tx.prepare_cached(
            "INSERT INTO sensors (fid, geom, location, first_day, last_day, days_expected, \
             days_visited, days_valid, days_low_battery, days_no_reading, days_not_visited, \
             percent_complete, mean_reading, max_reading, longest_gap_days, marker_color) \
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)",
        )?;
        for (i, s) in sensors.iter().enumerate() {
            ext.add(s.position);
            st.execute(params![
                i as i64 + 1,
                gpkg::point_blob(s.position),
                s.location,
                s.first_day.to_string(),
                s.last_day.to_string(),
                s.expected as i64,
                s.visited as i64,
                s.valid as i64,
                s.low_battery as i64,
                s.no_reading as i64,
                s.not_visited as i64,
                s.percent_complete,
                s.mean,
                s.max,
                s.longest_gap,
                s.marker_color(),
            ])?;
        }
    }
    let mut flights_ext = Extent::default();
    {
        let mut st = tx.prepare("SELECT geom FROM flights")?;
        let mut rows = st.query([])?;
        while let Some(r) = rows.next()? {
            let blob: Vec<u8> = r.get(0)?;
            for p in gpkg::decode_linestring(&blob).unwrap_or_default() {
                flights_ext.add(p);
            }
        }
    }
    for (table, e) in [("sensors", ext), ("readings", readings_ext), ("flights", flights_ext)] {
        tx.execute(
            "UPDATE gpkg_contents SET min_x = ?2, min_y = ?3, max_x = ?4, max_y = ?5, \
             last_change = strftime('%Y-%m-%dT%H:%M:%fZ','now') WHERE table_name = ?1",
            params![
                table,
                e.get().map(|b| b.0),
                e.get().map(|b| b.1),
                e.get().map(|b| b.2),
                e.get().map(|b| b.3)
            ],
        )?;
    }
    tx.execute(
        "UPDATE gpkg_contents SET last_change = strftime('%Y-%m-%dT%H:%M:%fZ','now') \
         WHERE table_name = 'days'",
        [],
    )?;
    Ok(())
}

/// A bounding box being grown.
#[derive(Clone, Copy, Debug, Default)]
struct Extent(Option<(f64, f64, f64, f64)>);

impl Extent {
    fn add(&mut self, p: Point) {
        self.0 = Some(match self.0 {
            None => (p.x, p.y, p.x, p.y),
            Some((a, b, c, d)) => (a.min(p.x), b.min(p.y), c.max(p.x), d.max(p.y)),
        });
    }
    fn get(&self) -> Option<(f64, f64, f64, f64)> {
        self.0
    }
}
