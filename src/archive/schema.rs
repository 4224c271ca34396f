//! The archive's own tables on top of the GeoPackage core (`gpkg`): their
//! DDL, the `PRAGMA table_info` each must give, how they are registered in
//! `gpkg_contents` and `gpkg_geometry_columns`, and the metadata (units,
//! thresholds, licence) stored both as a GeoPackage metadata document and
//! as a plain key/value table.
//!
//! Schema version 1. A file of another version is refused, not migrated.

/// The archive schema this aqmaps writes and reads.
pub const SCHEMA_VERSION: &str = "1";

/// The tables, the GeoPackage data type, identifier and description.
pub const CONTENTS: &[(&str, &str, &str)] = &[
    (
        "readings",
        "features",
        "One row per sensor per day: the reading or why there is none, battery, marker, \
         sortie and visit order; day_start/day_end for time-based viewers",
    ),
    (
        "sensors",
        "features",
        "One row per sensor: first and last day, days expected/visited/valid, percent \
         complete, mean and max reading, longest gap",
    ),
    ("flights", "features", "One row per flight or sortie: its path, moves and metres"),
    (
        "days",
        "attributes",
        "One row per day: sensors expected/read/valid, low batteries, mean and max reading, \
         moves, metres, source hash, tool version",
    ),
    ("archive_metadata", "attributes", "Units, thresholds, licence and schema version"),
];

/// The geometry column of each features table.
pub const GEOMETRY_COLUMNS: &[(&str, &str, &str)] = &[
    ("readings", "geom", "POINT"),
    ("sensors", "geom", "POINT"),
    ("flights", "geom", "LINESTRING"),
];

/// The archive tables and their indexes.
pub const DDL: &str = r#"
CREATE TABLE readings (
  fid INTEGER PRIMARY KEY NOT NULL,
  geom POINT NOT NULL,
  day DATE NOT NULL,
  day_start DATETIME NOT NULL,
  day_end DATETIME NOT NULL,
  location TEXT NOT NULL,
  status TEXT NOT NULL,
  reading DOUBLE,
  reported TEXT,
  battery DOUBLE,
  marker_color TEXT NOT NULL,
  marker_symbol TEXT,
  sortie INTEGER,
  depot TEXT,
  visit_order INTEGER,
  move INTEGER,
  CONSTRAINT readings_day_location UNIQUE (day, location)
);
CREATE INDEX readings_location_day ON readings (location, day);
CREATE TABLE sensors (
  fid INTEGER PRIMARY KEY NOT NULL,
  geom POINT NOT NULL,
  location TEXT NOT NULL UNIQUE,
  first_day DATE NOT NULL,
  last_day DATE NOT NULL,
  days_expected INTEGER NOT NULL,
  days_visited INTEGER NOT NULL,
  days_valid INTEGER NOT NULL,
  days_low_battery INTEGER NOT NULL,
  days_no_reading INTEGER NOT NULL,
  days_not_visited INTEGER NOT NULL,
  percent_complete DOUBLE NOT NULL,
  mean_reading DOUBLE,
  max_reading DOUBLE,
  longest_gap_days INTEGER NOT NULL,
  marker_color TEXT NOT NULL
);
CREATE TABLE flights (
  fid INTEGER PRIMARY KEY NOT NULL,
  geom LINESTRING NOT NULL,
  day DATE NOT NULL,
  day_start DATETIME NOT NULL,
  day_end DATETIME NOT NULL,
  sortie INTEGER NOT NULL,
  depot TEXT,
  moves INTEGER NOT NULL,
  metres DOUBLE NOT NULL,
  sensors_read INTEGER NOT NULL,
  CONSTRAINT flights_day_sortie UNIQUE (day, sortie)
);
CREATE TABLE days (
  fid INTEGER PRIMARY KEY NOT NULL,
  day DATE NOT NULL UNIQUE,
  day_start DATETIME NOT NULL,
  day_end DATETIME NOT NULL,
  kind TEXT NOT NULL,
  world TEXT,
  sensors_expected INTEGER NOT NULL,
  sensors_read INTEGER NOT NULL,
  sensors_valid INTEGER NOT NULL,
  low_batteries INTEGER NOT NULL,
  no_readings INTEGER NOT NULL,
  mean_reading DOUBLE,
  max_reading DOUBLE,
  sorties INTEGER NOT NULL,
  moves INTEGER NOT NULL,
  metres DOUBLE NOT NULL,
  source_sha256 TEXT NOT NULL,
  content_sha256 TEXT NOT NULL,
  tool_version TEXT NOT NULL
);
CREATE TABLE archive_metadata (
  fid INTEGER PRIMARY KEY NOT NULL,
  key TEXT NOT NULL UNIQUE,
  value TEXT NOT NULL
);
"#;

/// `PRAGMA table_info` of the archive tables: (name, type, not null,
/// primary key position); no column has a default.
/// A column: name, type, not null, primary key position.
pub type Column = (&'static str, &'static str, bool, u8);

/// See above.
pub const TABLES: &[(&str, &[Column])] = &[
    (
        "readings",
        &[
            ("fid", "INTEGER", true, 1),
            ("geom", "POINT", true, 0),
            ("day", "DATE", true, 0),
            ("day_start", "DATETIME", true, 0),
            ("day_end", "DATETIME", true, 0),
            ("location", "TEXT", true, 0),
            ("status", "TEXT", true, 0),
            ("reading", "DOUBLE", false, 0),
            ("reported", "TEXT", false, 0),
            ("battery", "DOUBLE", false, 0),
            ("marker_color", "TEXT", true, 0),
            ("marker_symbol", "TEXT", false, 0),
            ("sortie", "INTEGER", false, 0),
            ("depot", "TEXT", false, 0),
            ("visit_order", "INTEGER", false, 0),
            ("move", "INTEGER", false, 0),
        ],
    ),
    (
        "sensors",
        &[
            ("fid", "INTEGER", true, 1),
            ("geom", "POINT", true, 0),
            ("location", "TEXT", true, 0),
            ("first_day", "DATE", true, 0),
            ("last_day", "DATE", true, 0),
            ("days_expected", "INTEGER", true, 0),
            ("days_visited", "INTEGER", true, 0),
            ("days_valid", "INTEGER", true, 0),
            ("days_low_battery", "INTEGER", true, 0),
            ("days_no_reading", "INTEGER", true, 0),
            ("days_not_visited", "INTEGER", true, 0),
            ("percent_complete", "DOUBLE", true, 0),
            ("mean_reading", "DOUBLE", false, 0),
            ("max_reading", "DOUBLE", false, 0),
            ("longest_gap_days", "INTEGER", true, 0),
            ("marker_color", "TEXT", true, 0),
        ],
    ),
    (
        "flights",
        &[
            ("fid", "INTEGER", true, 1),
            ("geom", "LINESTRING", true, 0),
            ("day", "DATE", true, 0),
            ("day_start", "DATETIME", true, 0),
            ("day_end", "DATETIME", true, 0),
            ("sortie", "INTEGER", true, 0),
            ("depot", "TEXT", false, 0),
            ("moves", "INTEGER", true, 0),
            ("metres", "DOUBLE", true, 0),
            ("sensors_read", "INTEGER", true, 0),
        ],
    ),
    (
        "days",
        &[
            ("fid", "INTEGER", true, 1),
            ("day", "DATE", true, 0),
            ("day_start", "DATETIME", true, 0),
            ("day_end", "DATETIME", true, 0),
            ("kind", "TEXT", true, 0),
            ("world", "TEXT", false, 0),
            ("sensors_expected", "INTEGER", true, 0),
            ("sensors_read", "INTEGER", true, 0),
            ("sensors_valid", "INTEGER", true, 0),
            ("low_batteries", "INTEGER", true, 0),
            ("no_readings", "INTEGER", true, 0),
            ("mean_reading", "DOUBLE", false, 0),
            ("max_reading", "DOUBLE", false, 0),
            ("sorties", "INTEGER", true, 0),
            ("moves", "INTEGER", true, 0),
            ("metres", "DOUBLE", true, 0),
            ("source_sha256", "TEXT", true, 0),
            ("content_sha256", "TEXT", true, 0),
            ("tool_version", "TEXT", true, 0),
        ],
    ),
    (
        "archive_metadata",
        &[("fid", "INTEGER", true, 1), ("key", "TEXT", true, 0), ("value", "TEXT", true, 0)],
    ),
];

/// The indexes for per-sensor and per-day queries: (index, table,
/// columns).
pub const INDEXES: &[(&str, &str, &[&str])] = &[
    ("readings_location_day", "readings", &["location", "day"]),
    ("sqlite_autoindex_readings_1", "readings", &["day", "location"]),
    ("sqlite_autoindex_flights_1", "flights", &["day", "sortie"]),
    ("sqlite_autoindex_days_1", "days", &["day"]),
    ("sqlite_autoindex_sensors_1", "sensors", &["location"]),
];

/// The metadata: key, value. The same pairs make the GeoPackage metadata
/// document (JSON).
pub fn metadata() -> Vec<(&'static str, String)> {
    vec![
        ("schema", "aqmaps readings archive".into()),
        ("schema_version", SCHEMA_VERSION.into()),
        ("crs", "EPSG:4326 (WGS 84 longitude, latitude in degrees)".into()),
        (
            "reading_unit",
            "the sensors' raw value, a number 0 <= x < 256 (the data source states no \
             physical unit; SPEC.md)"
                .into(),
        ),
        ("battery_unit", "percent of charge, 0 to 100".into()),
        (
            "flight_length_unit",
            "metres, local equirectangular projection at the area's latitude".into(),
        ),
        ("low_battery_threshold_percent", "10 (below it a reading is discarded)".into()),
        (
            "marker_bands",
            "[0,32) #00ff00 lighthouse; [32,64) #40ff00 lighthouse; [64,96) #80ff00 lighthouse; \
             [96,128) #c0ff00 lighthouse; [128,160) #ffc000 danger; [160,192) #ff8000 danger; \
             [192,224) #ff4000 danger; [224,256) #ff0000 danger; low battery #000000 cross; \
             not visited #aaaaaa"
                .into(),
        ),
        (
            "status_values",
            "valid; null and nan (the sensor sent \"null\"/\"NaN\" with a good battery); \
             invalid (another text or a value outside 0..256); low-battery (battery below \
             10 %, reading discarded, kept as text in 'reported'); not-visited (listed for \
             the day, read by no flight)"
                .into(),
        ),
        (
            "day_times",
            "day_start is the day's first millisecond and day_end its last, UTC, so a \
             time-based viewer shows each row on exactly its own day"
                .into(),
        ),
        (
            "licence",
            "the readings are the data of the team that runs the sensors and keep the terms \
             of their source; aqmaps adds none (the aqmaps software is MIT-licensed)"
                .into(),
        ),
        ("created_by", format!("aqmaps {}", env!("CARGO_PKG_VERSION"))),
    ]
}

/// The metadata as the JSON document stored in `gpkg_metadata`.
pub fn metadata_json() -> String {
    let map: serde_json::Map<String, serde_json::Value> = metadata()
        .into_iter()
        .map(|(k, v)| (k.to_string(), serde_json::Value::String(v)))
        .collect();
    serde_json::to_string_pretty(&serde_json::Value::Object(map)).expect("metadata serialises")
}
