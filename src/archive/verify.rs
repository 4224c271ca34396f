//! `archive check`: the file is a GeoPackage 1.3 of the archive's schema,
//! intact, and every row is consistent with the others.
//!
//! What it checks: SQLite's `integrity_check` and `foreign_key_check`; the
//! header (`application_id`, `user_version`, schema version, on opening);
//! every GeoPackage core table and archive table as `PRAGMA table_info`
//! must give it, the three spatial reference systems, the
//! `gpkg_contents` and `gpkg_geometry_columns` registrations and the
//! indexes; every geometry blob decodes; and per day: its row ids, times,
//! status against reading and marker, its summary row against its
//! readings and flights, its fingerprint; the sensors table against a
//! fresh summary of all readings.

use rusqlite::Connection;

use super::gpkg;
use super::record::{DayRecord, Status};
use super::schema;
use super::store::{self, Archive};
use crate::error::Error;
use crate::world::{Marker, Reading, Sensor};

/// What `archive check` found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CheckReport {
    /// Days, readings, flights and sensors rows.
    pub days: usize,
    /// Reading rows.
    pub readings: usize,
    /// Flight rows.
    pub flights: usize,
    /// Sensor rows.
    pub sensors: usize,
    /// Every inconsistency, one line each.
    pub problems: Vec<String>,
}

impl CheckReport {
    /// No problem found.
    pub fn ok(&self) -> bool {
        self.problems.is_empty()
    }

    /// One line for a person.
    pub fn summary_line(&self) -> String {
        format!(
            "{}: {} days, {} readings, {} flights, {} sensors; {}",
            if self.ok() { "ok" } else { "FAILED" },
            self.days,
            self.readings,
            self.flights,
            self.sensors,
            if self.ok() {
                "GeoPackage 1.3, schema and every row consistent".to_string()
            } else {
                format!("{} problems", self.problems.len())
            }
        )
    }
}

type InfoRow = (String, String, bool, Option<String>, u8);

fn table_info(conn: &Connection, table: &str) -> rusqlite::Result<Vec<InfoRow>> {
    let mut st = conn.prepare(&format!("PRAGMA table_info(\"{table}\")"))?;
    let rows = st.query_map([], |r| {
        Ok((
            r.get::<_, String>(1)?,
            r.get::<_, String>(2)?,
            r.get::<_, i64>(3)? != 0,
            r.get::<_, Option<String>>(4)?,
            r.get::<_, i64>(5)? as u8,
        ))
    })?;
    rows.collect()
}

/// Checks the archive at `archive`.
pub fn check(archive: &Archive) -> Result<CheckReport, Error> {
    let conn = archive.conn();
    let path = archive.path();
    let bad = |e: rusqlite::Error| {
        Error::Usage(format!("{}: cannot read the archive: {e}", path.display()))
    };
    let mut rep = CheckReport::default();
    let mut p = |s: String| rep.problems.push(s);
    let integrity: Vec<String> = conn
        .prepare("PRAGMA integrity_check")
        .and_then(|mut st| st.query_map([], |r| r.get(0))?.collect())
        .map_err(bad)?;
    if integrity != ["ok"] {
        for line in integrity.iter().take(10) {
            p(format!("integrity_check: {line}"));
        }
    }
    let fk: i64 = conn
        .query_row("SELECT count(*) FROM pragma_foreign_key_check", [], |r| r.get(0))
        .map_err(bad)?;
    if fk != 0 {
        p(format!("foreign_key_check: {fk} rows refer to missing rows"));
    }
    for &(table, cols) in gpkg::CORE_TABLES {
        let got = table_info(conn, table).map_err(bad)?;
        let want: Vec<_> = cols
            .iter()
            .map(|&(n, t, nn, d, pk)| (n.to_string(), t.to_string(), nn, d.map(str::to_string), pk))
            .collect();
        if got != want {
            p(format!("{table}: columns are not those of GeoPackage 1.3"));
        }
    }
    for &(table, cols) in schema::TABLES {
        let got = table_info(conn, table).map_err(bad)?;
        let want: Vec<_> = cols
            .iter()
            .map(|&(n, t, nn, pk)| (n.to_string(), t.to_string(), nn, None, pk))
            .collect();
        if got != want {
            p(format!(
                "{table}: columns are not those of archive schema {}",
                schema::SCHEMA_VERSION
            ));
        }
    }
    let srs: Vec<(i64, String, i64)> = conn
        .prepare(
            "SELECT srs_id, organization, organization_coordsys_id FROM gpkg_spatial_ref_sys \
             WHERE srs_id IN (-1, 0, 4326) ORDER BY srs_id",
        )
        .and_then(|mut st| st.query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))?.collect())
        .map_err(bad)?;
    let want_srs = [
        (-1, "NONE".to_string(), -1),
        (0, "NONE".to_string(), 0),
        (4326, "EPSG".to_string(), 4326),
    ];
    if srs != want_srs {
        p("gpkg_spatial_ref_sys: the systems -1, 0 and EPSG:4326 are not as GeoPackage requires"
            .into());
    }
    for &(table, data_type, _) in schema::CONTENTS {
        let got: Option<(String, Option<i64>)> = conn
            .query_row(
                "SELECT data_type, srs_id FROM gpkg_contents WHERE table_name = ?1",
                [table],
                |r| Ok((r.get(0)?, r.get(1)?)),
            )
            .ok();
        let srs = (data_type == "features").then_some(i64::from(gpkg::SRS_WGS84));
        if got != Some((data_type.to_string(), srs)) {
            p(format!("gpkg_contents: {table} is not registered as {data_type}"));
        }
    }
    for &(table, column, ty) in schema::GEOMETRY_COLUMNS {
        let got: Option<(String, String, i64, i64, i64)> = conn
            .query_row(
                "SELECT column_name, geometry_type_name, srs_id, z, m FROM gpkg_geometry_columns \
                 WHERE table_name = ?1",
                [table],
                |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?)),
            )
            .ok();
        if got != Some((column.to_string(), ty.to_string(), i64::from(gpkg::SRS_WGS84), 0, 0)) {
            p(format!(
                "gpkg_geometry_columns: {table}.{column} is not registered as {ty} in EPSG:4326"
            ));
        }
    }
    for &(index, table, cols) in schema::INDEXES {
        let got: Vec<String> = conn
            .prepare(&format!("PRAGMA index_info(\"{index}\")"))
            .and_then(|mut st| st.query_map([], |r| r.get(2))?.collect())
            .map_err(bad)?;
        let on: Option<String> = conn
            .query_row(
                "SELECT tbl_name FROM sqlite_master WHERE type = 'index' AND name = ?1",
                [index],
                |r| r.get(0),
            )
            .ok();
        if got != cols || on.as_deref() != Some(table) {
            p(format!("index {index} on {table} ({}) is missing", cols.join(", ")));
        }
    }
    if !rep.problems.is_empty() {
        // The rows cannot be read reliably from a file of another shape.
        return Ok(rep);
    }
    let days = match archive.days() {
        Ok(days) => days,
        Err(e) => {
            rep.problems.push(e.to_string());
            return Ok(rep);
        }
    };
    let count = |table: &str| -> Result<usize, Error> {
        conn.query_row(&format!("SELECT count(*) FROM {table}"), [], |r| r.get::<_, i64>(0))
            .map(|n| n as usize)
            .map_err(bad)
    };
    rep.days = days.len();
    rep.readings = count("readings")?;
    rep.flights = count("flights")?;
    rep.sensors = count("sensors")?;
    let summed: usize = days.iter().map(|d| d.readings.len()).sum();
    if summed != rep.readings {
        rep.problems.push(format!("readings: {} rows, {summed} of archived days", rep.readings));
    }
    for day in &days {
        check_day(conn, day, &mut rep.problems).map_err(bad)?;
    }
    let fresh = store::summarise_sensors(store::sensor_rows(conn).map_err(bad)?);
    let mut st = conn
        .prepare(
            "SELECT fid, geom, location, first_day, last_day, days_expected, days_visited, \
             days_valid, days_low_battery, days_no_reading, days_not_visited, percent_complete, \
             mean_reading, max_reading, longest_gap_days, marker_color FROM sensors ORDER BY fid",
        )
        .map_err(bad)?;
    type StoredSensor = (
        i64,
        Vec<u8>,
        String,
        String,
        String,
        [i64; 6],
        f64,
        Option<f64>,
        Option<f64>,
        i64,
        String,
    );
    let stored: Vec<StoredSensor> = st
        .query_map([], |r| {
            Ok((
                r.get(0)?,
                r.get(1)?,
                r.get(2)?,
                r.get(3)?,
                r.get(4)?,
                [r.get(5)?, r.get(6)?, r.get(7)?, r.get(8)?, r.get(9)?, r.get(10)?],
                r.get(11)?,
                r.get(12)?,
                r.get(13)?,
                r.get(14)?,
                r.get(15)?,
            ))
        })
        .and_then(|rows| rows.collect())
        .map_err(bad)?;
    if stored.len() != fresh.len() {
        rep.problems.push(format!(
            "sensors: {} rows, {} sensors in the readings",
            stored.len(),
            fresh.len()
        ));
    }
    for (i, (s, f)) in stored.iter().zip(&fresh).enumerate() {
        let same = s.0 == i as i64 + 1
            && gpkg::decode_point(&s.1).ok() == Some(f.position)
            && s.2 == f.location
            && s.3 == f.first_day.to_string()
            && s.4 == f.last_day.to_string()
            && s.5
                == [
                    f.expected as i64,
                    f.visited as i64,
                    f.valid as i64,
                    f.low_battery as i64,
                    f.no_reading as i64,
                    f.not_visited as i64,
                ]
            && s.6 == f.percent_complete
            && s.7 == f.mean
            && s.8 == f.max
            && s.9 == f.longest_gap
            && s.10 == f.marker_color();
        if !same {
            rep.problems
                .push(format!("sensors: the row of {} does not match its readings", f.location));
        }
    }
    Ok(rep)
}

/// The checks of one day's rows.
fn check_day(
    conn: &Connection,
    day: &DayRecord,
    problems: &mut Vec<String>,
) -> rusqlite::Result<()> {
    let d = day.date;
    let mut p = |s: String| problems.push(format!("{d}: {s}"));
    for (rank, r) in day.readings.iter().enumerate() {
        if rank > 0 && day.readings[rank - 1].location >= r.location {
            p(format!("readings are not unique and sorted by location at {}", r.location));
        }
        let visited = r.status != Status::NotVisited;
        if visited != r.battery.is_some()
            || visited != r.reported.is_some()
            || visited != r.sortie.is_some()
        {
            p(format!(
                "{}: battery, reported value and sortie must be given exactly when visited",
                r.location
            ));
        }
        if (r.status == Status::Valid) != r.reading.is_some() {
            p(format!("{}: a reading must be given exactly when the status is valid", r.location));
        }
        // The marker and status the spec's table gives for the sensor.
        if let (Some(battery), Some(reported)) = (r.battery, &r.reported) {
            let reading = Reading::parse(reported);
            let want = Status::of(&reading, battery);
            if want != r.status {
                p(format!(
                    "{}: status {} but the data says {}",
                    r.location,
                    r.status.name(),
                    want.name()
                ));
            }
            if let (Status::Valid, Reading::Value(v)) = (r.status, &reading) {
                if r.reading != Some(*v) {
                    p(format!("{}: reading {:?} but reported {reported}", r.location, r.reading));
                }
            }
            let sensor =
                Sensor { location: r.location.clone(), position: r.position, battery, reading };
            check_marker(&sensor.marker(true), r, &mut p);
        } else {
            check_marker(&Marker::NotVisited, r, &mut p);
        }
    }
    for f in &day.flights {
        let read = day.readings.iter().filter(|r| r.sortie == Some(f.sortie)).count();
        if read != f.sensors_read as usize {
            p(format!(
                "flight {}: {} sensors read, {read} readings name it",
                f.sortie, f.sensors_read
            ));
        }
    }
    let date = d.to_string();
    let fids: Vec<(i64, String, String)> = conn
        .prepare("SELECT fid, day_start, day_end FROM readings WHERE day = ?1 ORDER BY location")?
        .query_map([&date], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))?
        .collect::<rusqlite::Result<_>>()?;
    let base = i64::from(chrono::Datelike::num_days_from_ce(&d)) << 20;
    for (rank, (fid, start, end)) in fids.iter().enumerate() {
        if *fid != base + rank as i64 || *start != store::day_start(d) || *end != store::day_end(d)
        {
            p(format!("reading row {fid}: its id or day times are not those of its day and rank"));
            break;
        }
    }
    #[allow(clippy::type_complexity)]
    let row: (
        (i64, i64, i64, i64, i64, Option<f64>, Option<f64>),
        (i64, i64, f64, String, String, String),
    ) = conn.query_row(
        "SELECT sensors_expected, sensors_read, sensors_valid, low_batteries, no_readings, \
         mean_reading, max_reading, sorties, moves, metres, content_sha256, day_start, day_end \
         FROM days WHERE day = ?1",
        [&date],
        |r| {
            Ok((
                (r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?, r.get(5)?, r.get(6)?),
                (r.get(7)?, r.get(8)?, r.get(9)?, r.get(10)?, r.get(11)?, r.get(12)?),
            ))
        },
    )?;
    let want = (
        (
            day.sensors_expected() as i64,
            day.sensors_read() as i64,
            day.sensors_valid() as i64,
            day.count(Status::LowBattery) as i64,
            (day.count(Status::Null) + day.count(Status::NaN) + day.count(Status::Invalid)) as i64,
            day.mean_reading(),
            day.max_reading(),
        ),
        (
            day.flights.len() as i64,
            day.moves() as i64,
            day.metres(),
            day.content_sha256(),
            store::day_start(d),
            store::day_end(d),
        ),
    );
    if row != want {
        p("the days row does not match the day's readings and flights (or its fingerprint)".into());
    }
    Ok(())
}

fn check_marker(want: &Marker, r: &super::record::ReadingRow, p: &mut impl FnMut(String)) {
    if r.marker_color != want.colour() || r.marker_symbol.as_deref() != want.symbol() {
        p(format!(
            "{}: marker {} {:?}, the spec's table gives {} {:?}",
            r.location,
            r.marker_color,
            r.marker_symbol,
            want.colour(),
            want.symbol()
        ));
    }
}

/// A text dump of every archive table and of the GeoPackage registrations
/// (all but `gpkg_contents.last_change`, the one clock), rows by id: two
/// archives with equal dumps hold the same data.
pub fn dump(archive: &Archive) -> Result<String, Error> {
    let conn = archive.conn();
    let path = archive.path();
    let bad = |e: rusqlite::Error| {
        Error::Usage(format!("{}: cannot read the archive: {e}", path.display()))
    };
    let mut out = String::new();
    let queries = [
        "SELECT * FROM gpkg_spatial_ref_sys ORDER BY srs_id",
        "SELECT table_name, data_type, identifier, description, min_x, min_y, max_x, max_y, srs_id \
         FROM gpkg_contents ORDER BY table_name",
        "SELECT * FROM gpkg_geometry_columns ORDER BY table_name",
        "SELECT * FROM gpkg_extensions ORDER BY table_name",
        "SELECT * FROM gpkg_metadata ORDER BY id",
        "SELECT * FROM gpkg_metadata_reference ORDER BY md_file_id",
        "SELECT * FROM archive_metadata ORDER BY fid",
        "SELECT * FROM days ORDER BY fid",
        "SELECT * FROM readings ORDER BY fid",
        "SELECT * FROM flights ORDER BY fid",
        "SELECT * FROM sensors ORDER BY fid",
    ];
    for q in queries {
        out.push_str(q);
        out.push('\n');
        let mut st = conn.prepare(q).map_err(bad)?;
        let cols = st.column_count();
        let mut rows = st.query([]).map_err(bad)?;
        while let Some(r) = rows.next().map_err(bad)? {
            let mut line = Vec::with_capacity(cols);
            for i in 0..cols {
                use rusqlite::types::ValueRef;
                line.push(match r.get_ref(i).map_err(bad)? {
                    ValueRef::Null => "NULL".to_string(),
                    ValueRef::Integer(v) => v.to_string(),
                    ValueRef::Real(v) => format!("{v:?}"),
                    ValueRef::Text(t) => format!("{:?}", String::from_utf8_lossy(t)),
                    ValueRef::Blob(b) => format!("x'{}'", super::record::hex(b)),
                });
            }
            out.push_str(&line.join("|"));
            out.push('\n');
        }
    }
    Ok(out)
}
