//! The OGC GeoPackage 1.3 container, as far as the archive uses it: the
//! binary geometry encoding of points and line strings (the 8-byte
//! `GP` header with the SRS id, then little-endian WKB), and the core
//! tables every GeoPackage has (`gpkg_spatial_ref_sys` with EPSG:4326 and
//! the two undefined systems, `gpkg_contents`, `gpkg_geometry_columns`,
//! `gpkg_extensions`) plus the metadata extension's two tables.
//!
//! The DDL is the spec's own (Annex C), so that `PRAGMA table_info` reads
//! what validators expect. This module knows nothing about readings; the
//! archive's own tables are in `schema`. It owns the byte layout and its
//! golden tests; it does not register SQL functions (no R-tree index, so
//! no `ST_*` functions are needed by writers).

use crate::geometry::Point;

/// `PRAGMA application_id` of a GeoPackage: the ASCII bytes "GPKG".
pub const APPLICATION_ID: i32 = 0x4750_4B47;
/// `PRAGMA user_version` of a GeoPackage 1.3 file.
pub const USER_VERSION: i32 = 10300;
/// The SRS id of WGS 84 longitude/latitude, used by every geometry here.
pub const SRS_WGS84: i32 = 4326;

/// The length of a point blob without envelope: 8 header bytes and a
/// 21-byte WKB point.
pub const POINT_BLOB_LEN: usize = 29;

/// The WKT of EPSG:4326 as the GeoPackage spec lists it.
pub const WGS84_WKT: &str = "GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",\
6378137,298.257223563,AUTHORITY[\"EPSG\",\"7030\"]],AUTHORITY[\"EPSG\",\"6326\"]],\
PRIMEM[\"Greenwich\",0,AUTHORITY[\"EPSG\",\"8901\"]],UNIT[\"degree\",0.0174532925199433,\
AUTHORITY[\"EPSG\",\"9122\"]],AUTHORITY[\"EPSG\",\"4326\"]]";

/// WKB geometry type codes.
const WKB_POINT: u32 = 1;
const WKB_LINESTRING: u32 = 2;

/// Flags byte: little-endian (bit 0), no envelope (bits 1-3 = 0),
/// not empty, standard (not extended) geometry.
const FLAGS_LE_NO_ENVELOPE: u8 = 0b0000_0001;
/// Flags byte: little-endian with the [min_x, max_x, min_y, max_y]
/// envelope (envelope code 1).
const FLAGS_LE_XY_ENVELOPE: u8 = 0b0000_0011;

fn header(out: &mut Vec<u8>, flags: u8) {
    out.extend_from_slice(b"GP");
    out.push(0); // version 1 is written as 0
    out.push(flags);
    out.extend_from_slice(&SRS_WGS84.to_le_bytes());
}

/// The GeoPackage blob of a point (x = longitude, y = latitude),
/// [`POINT_BLOB_LEN`] bytes: `GP`, version 0, flags 0x01, SRS 4326, then
/// the WKB point (byte order 1, type 1, x, y as little-endian doubles).
pub fn point_blob(p: Point) -> Vec<u8> {
    let mut out = Vec::with_capacity(POINT_BLOB_LEN);
    header(&mut out, FLAGS_LE_NO_ENVELOPE);
    out.push(1);
    out.extend_from_slice(&WKB_POINT.to_le_bytes());
    out.extend_from_slice(&p.x.to_le_bytes());
    out.extend_from_slice(&p.y.to_le_bytes());
    out
}

/// The GeoPackage blob of a line string through `points`, with its
/// envelope in the header (as GDAL writes non-point geometries).
pub fn linestring_blob(points: &[Point]) -> Vec<u8> {
    let mut out = Vec::with_capacity(8 + 32 + 9 + 16 * points.len());
    header(&mut out, FLAGS_LE_XY_ENVELOPE);
    let (mut min_x, mut max_x) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut min_y, mut max_y) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in points {
        min_x = min_x.min(p.x);
        max_x = max_x.max(p.x);
        min_y = min_y.min(p.y);
        max_y = max_y.max(p.y);
    }
    for v in [min_x, max_x, min_y, max_y] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.push(1);
    out.extend_from_slice(&WKB_LINESTRING.to_le_bytes());
    out.extend_from_slice(&(points.len() as u32).to_le_bytes());
    for p in points {
        out.extend_from_slice(&p.x.to_le_bytes());
        out.extend_from_slice(&p.y.to_le_bytes());
    }
    out
}

/// A cursor over the bytes of a blob.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| format!("truncated at byte {}", self.at))?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self, le: bool) -> Result<u32, String> {
        let b: [u8; 4] = self.take(4)?.try_into().expect("4 bytes");
        Ok(if le { u32::from_le_bytes(b) } else { u32::from_be_bytes(b) })
    }
    fn f64(&mut self, le: bool) -> Result<f64, String> {
        let b: [u8; 8] = self.take(8)?.try_into().expect("8 bytes");
        Ok(if le { f64::from_le_bytes(b) } else { f64::from_be_bytes(b) })
    }
}

/// The header of a blob: its SRS id and where the WKB starts.
fn read_header(r: &mut Reader) -> Result<i32, String> {
    if r.take(2)? != b"GP" {
        return Err("not a GeoPackage geometry (no GP magic)".into());
    }
    let version = r.u8()?;
    if version != 0 {
        return Err(format!("GeoPackage geometry version {version}, expected 0"));
    }
    let flags = r.u8()?;
    if flags & 0b0010_0000 != 0 {
        return Err("an extended GeoPackage geometry".into());
    }
    if flags & 0b0001_0000 != 0 {
        return Err("an empty geometry".into());
    }
    let le = flags & 1 == 1;
    let srs = r.u32(le)? as i32;
    let envelope = match (flags >> 1) & 0b111 {
        0 => 0,
        1 => 4,
        2 | 3 => 6,
        4 => 8,
        code => return Err(format!("invalid envelope code {code}")),
    };
    r.take(envelope * 8)?;
    Ok(srs)
}

/// The WKB byte order and type, checked to be `want`.
fn read_wkb_type(r: &mut Reader, want: u32) -> Result<bool, String> {
    let le = match r.u8()? {
        0 => false,
        1 => true,
        b => return Err(format!("invalid WKB byte order {b}")),
    };
    let ty = r.u32(le)?;
    if ty != want {
        return Err(format!("WKB geometry type {ty}, expected {want}"));
    }
    Ok(le)
}

/// Decodes a point blob (any byte order or envelope), refusing other
/// geometry types, another SRS than 4326 and trailing bytes.
pub fn decode_point(blob: &[u8]) -> Result<Point, String> {
    let mut r = Reader { bytes: blob, at: 0 };
    let srs = read_header(&mut r)?;
    if srs != SRS_WGS84 {
        return Err(format!("SRS id {srs}, expected {SRS_WGS84}"));
    }
    let le = read_wkb_type(&mut r, WKB_POINT)?;
    let p = Point::new(r.f64(le)?, r.f64(le)?);
    if r.at != blob.len() {
        return Err(format!("{} bytes after the point", blob.len() - r.at));
    }
    Ok(p)
}

/// Decodes a line-string blob, as [`decode_point`] does.
pub fn decode_linestring(blob: &[u8]) -> Result<Vec<Point>, String> {
    let mut r = Reader { bytes: blob, at: 0 };
    let srs = read_header(&mut r)?;
    if srs != SRS_WGS84 {
        return Err(format!("SRS id {srs}, expected {SRS_WGS84}"));
    }
    let le = read_wkb_type(&mut r, WKB_LINESTRING)?;
    let n = r.u32(le)? as usize;
    if n.saturating_mul(16) > blob.len() {
        return Err(format!("{n} points do not fit in {} bytes", blob.len()));
    }
    let mut points = Vec::with_capacity(n);
    for _ in 0..n {
        points.push(Point::new(r.f64(le)?, r.f64(le)?));
    }
    if r.at != blob.len() {
        return Err(format!("{} bytes after the line string", blob.len() - r.at));
    }
    Ok(points)
}

/// The core tables of a GeoPackage and the metadata extension's, with
/// the three required spatial reference systems, as the spec's DDL.
pub const CORE_DDL: &str = r#"
CREATE TABLE gpkg_spatial_ref_sys (
  srs_name TEXT NOT NULL,
  srs_id INTEGER NOT NULL PRIMARY KEY,
  organization TEXT NOT NULL,
  organization_coordsys_id INTEGER NOT NULL,
  definition TEXT NOT NULL,
  description TEXT
);
CREATE TABLE gpkg_contents (
  table_name TEXT NOT NULL PRIMARY KEY,
  data_type TEXT NOT NULL,
  identifier TEXT UNIQUE,
  description TEXT DEFAULT '',
  last_change DATETIME NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  min_x DOUBLE,
  min_y DOUBLE,
  max_x DOUBLE,
  max_y DOUBLE,
  srs_id INTEGER,
  CONSTRAINT fk_gc_r_srs_id FOREIGN KEY (srs_id) REFERENCES gpkg_spatial_ref_sys(srs_id)
);
CREATE TABLE gpkg_geometry_columns (
  table_name TEXT NOT NULL,
  column_name TEXT NOT NULL,
  geometry_type_name TEXT NOT NULL,
  srs_id INTEGER NOT NULL,
  z TINYINT NOT NULL,
  m TINYINT NOT NULL,
  CONSTRAINT pk_geom_cols PRIMARY KEY (table_name, column_name),
  CONSTRAINT uk_gc_table_name UNIQUE (table_name),
  CONSTRAINT fk_gc_tn FOREIGN KEY (table_name) REFERENCES gpkg_contents(table_name),
  CONSTRAINT fk_gc_srs FOREIGN KEY (srs_id) REFERENCES gpkg_spatial_ref_sys (srs_id)
);
CREATE TABLE gpkg_extensions (
  table_name TEXT,
  column_name TEXT,
  extension_name TEXT NOT NULL,
  definition TEXT NOT NULL,
  scope TEXT NOT NULL,
  CONSTRAINT ge_tce UNIQUE (table_name, column_name, extension_name)
);
CREATE TABLE gpkg_metadata (
  id INTEGER CONSTRAINT m_pk PRIMARY KEY ASC NOT NULL,
  md_scope TEXT NOT NULL DEFAULT 'dataset',
  md_standard_uri TEXT NOT NULL,
  mime_type TEXT NOT NULL DEFAULT 'text/xml',
  metadata TEXT NOT NULL DEFAULT ''
);
CREATE TABLE gpkg_metadata_reference (
  reference_scope TEXT NOT NULL,
  table_name TEXT,
  column_name TEXT,
  row_id_value INTEGER,
  timestamp DATETIME NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  md_file_id INTEGER NOT NULL,
  md_parent_id INTEGER,
  CONSTRAINT crmr_mfi_fk FOREIGN KEY (md_file_id) REFERENCES gpkg_metadata(id),
  CONSTRAINT crmr_mpi_fk FOREIGN KEY (md_parent_id) REFERENCES gpkg_metadata(id)
);
INSERT INTO gpkg_spatial_ref_sys VALUES
  ('Undefined cartesian SRS', -1, 'NONE', -1, 'undefined',
   'undefined cartesian coordinate reference system'),
  ('Undefined geographic SRS', 0, 'NONE', 0, 'undefined',
   'undefined geographic coordinate reference system');
INSERT INTO gpkg_extensions VALUES
  ('gpkg_metadata', NULL, 'gpkg_metadata',
   'http://www.geopackage.org/spec/#extension_metadata', 'read-write'),
  ('gpkg_metadata_reference', NULL, 'gpkg_metadata',
   'http://www.geopackage.org/spec/#extension_metadata', 'read-write');
"#;

/// The row of EPSG:4326 in `gpkg_spatial_ref_sys` (inserted with a bound
/// parameter for the WKT).
pub const WGS84_ROW: &str = "INSERT INTO gpkg_spatial_ref_sys VALUES \
('WGS 84 geodetic', 4326, 'EPSG', 4326, ?1, \
'longitude/latitude coordinates in decimal degrees on the WGS 84 spheroid')";

/// The GeoPackage tables and the `PRAGMA table_info` rows (name, type,
/// not null, default, primary key position) their DDL gives, for
/// `archive check`.
/// One row of `PRAGMA table_info`: name, type, not null, default, primary
/// key position.
pub type ColumnInfo = (&'static str, &'static str, bool, Option<&'static str>, u8);

/// See [`CORE_TABLES`].
pub const CORE_TABLES: &[(&str, &[ColumnInfo])] = &[
    (
        "gpkg_spatial_ref_sys",
        &[
            ("srs_name", "TEXT", true, None, 0),
            ("srs_id", "INTEGER", true, None, 1),
            ("organization", "TEXT", true, None, 0),
            ("organization_coordsys_id", "INTEGER", true, None, 0),
            ("definition", "TEXT", true, None, 0),
            ("description", "TEXT", false, None, 0),
        ],
    ),
    (
        "gpkg_contents",
        &[
            ("table_name", "TEXT", true, None, 1),
            ("data_type", "TEXT", true, None, 0),
            ("identifier", "TEXT", false, None, 0),
            ("description", "TEXT", false, Some("''"), 0),
            ("last_change", "DATETIME", true, Some("strftime('%Y-%m-%dT%H:%M:%fZ','now')"), 0),
            ("min_x", "DOUBLE", false, None, 0),
            ("min_y", "DOUBLE", false, None, 0),
            ("max_x", "DOUBLE", false, None, 0),
            ("max_y", "DOUBLE", false, None, 0),
            ("srs_id", "INTEGER", false, None, 0),
        ],
    ),
    (
        "gpkg_geometry_columns",
        &[
            ("table_name", "TEXT", true, None, 1),
            ("column_name", "TEXT", true, None, 2),
            ("geometry_type_name", "TEXT", true, None, 0),
            ("srs_id", "INTEGER", true, None, 0),
            ("z", "TINYINT", true, None, 0),
            ("m", "TINYINT", true, None, 0),
        ],
    ),
    (
        "gpkg_extensions",
        &[
            ("table_name", "TEXT", false, None, 0),
            ("column_name", "TEXT", false, None, 0),
            ("extension_name", "TEXT", true, None, 0),
            ("definition", "TEXT", true, None, 0),
            ("scope", "TEXT", true, None, 0),
        ],
    ),
    (
        "gpkg_metadata",
        &[
            ("id", "INTEGER", true, None, 1),
            ("md_scope", "TEXT", true, Some("'dataset'"), 0),
            ("md_standard_uri", "TEXT", true, None, 0),
            ("mime_type", "TEXT", true, Some("'text/xml'"), 0),
            ("metadata", "TEXT", true, Some("''"), 0),
        ],
    ),
    (
        "gpkg_metadata_reference",
        &[
            ("reference_scope", "TEXT", true, None, 0),
            ("table_name", "TEXT", false, None, 0),
            ("column_name", "TEXT", false, None, 0),
            ("row_id_value", "INTEGER", false, None, 0),
            ("timestamp", "DATETIME", true, Some("strftime('%Y-%m-%dT%H:%M:%fZ','now')"), 0),
            ("md_file_id", "INTEGER", true, None, 0),
            ("md_parent_id", "INTEGER", false, None, 0),
        ],
    ),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// The bytes of the point (-3.188396, 55.944425), written out from the
    /// spec: header, WKB byte order and type, x, y (the doubles' bytes as
    /// Python's `struct.pack('<d', x)` gives them).
    #[test]
    fn point_blob_golden_bytes() {
        let blob = point_blob(Point::new(-3.188396, 55.944425));
        let mut want = vec![0x47, 0x50, 0x00, 0x01, 0xE6, 0x10, 0x00, 0x00, 0x01, 1, 0, 0, 0];
        want.extend_from_slice(&[0xE6, 0x93, 0x15, 0xC3, 0xD5, 0x81, 0x09, 0xC0]); // -3.188396
        want.extend_from_slice(&[0x2D, 0x43, 0x1C, 0xEB, 0xE2, 0xF8, 0x4B, 0x40]); // 55.944425
        assert_eq!(blob, want);
        assert_eq!(blob.len(), POINT_BLOB_LEN);
        assert_eq!(decode_point(&blob).unwrap(), Point::new(-3.188396, 55.944425));
    }

    #[test]
    fn big_endian_and_enveloped_points_decode() {
        // A big-endian point with an xy envelope, as another writer may
        // produce it.
        let mut blob = vec![b'G', b'P', 0, 0b0000_0010];
        blob.extend_from_slice(&4326u32.to_be_bytes());
        for v in [1.5f64, 1.5, -2.0, -2.0] {
            blob.extend_from_slice(&v.to_be_bytes());
        }
        blob.push(0);
        blob.extend_from_slice(&1u32.to_be_bytes());
        blob.extend_from_slice(&1.5f64.to_be_bytes());
        blob.extend_from_slice(&(-2.0f64).to_be_bytes());
        assert_eq!(decode_point(&blob).unwrap(), Point::new(1.5, -2.0));
    }

    #[test]
    fn bad_blobs_are_refused() {
        let good = point_blob(Point::new(1.0, 2.0));
        assert!(decode_point(&good[..28]).unwrap_err().contains("truncated"));
        let mut srs = good.clone();
        srs[4] = 0;
        assert!(decode_point(&srs).unwrap_err().contains("SRS id"));
        let mut magic = good.clone();
        magic[0] = b'X';
        assert!(decode_point(&magic).is_err());
        let mut longer = good.clone();
        longer.push(0);
        assert!(decode_point(&longer).unwrap_err().contains("after the point"));
        assert!(decode_linestring(&good).unwrap_err().contains("type 1"));
    }

    #[test]
    fn linestring_round_trips_with_its_envelope() {
        let pts = [Point::new(1.0, 5.0), Point::new(-2.0, 3.0), Point::new(0.5, 7.0)];
        let blob = linestring_blob(&pts);
        assert_eq!(blob.len(), 8 + 32 + 9 + 48);
        assert_eq!(blob[3], 0x03);
        let env: Vec<f64> = (0..4)
            .map(|i| f64::from_le_bytes(blob[8 + 8 * i..16 + 8 * i].try_into().unwrap()))
            .collect();
        assert_eq!(env, [-2.0, 1.0, 3.0, 7.0]);
        assert_eq!(decode_linestring(&blob).unwrap(), pts);
    }
}
