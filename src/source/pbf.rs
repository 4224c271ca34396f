//! The OpenStreetMap PBF format, decoded by hand: the file's blocks
//! (a big-endian length, a `BlobHeader`, a `Blob` holding a zlib-compressed
//! or raw `HeaderBlock` or `PrimitiveBlock`) and, inside a data block, its
//! nodes (plain and dense), ways and relations with their tags, in file
//! order. Only the protocol-buffer wire format is needed to read it
//! (varints, zig-zag, length-delimited and packed fields); the schema is
//! the published `fileformat.proto` and `osmformat.proto`, whose field
//! numbers are the constants below.
//!
//! Owned here rather than taken from `osmpbf`: that crate pulls `protobuf`
//! and its code generator into every build (about 4 minutes of compile
//! time on the shared 2-core machine, in both the check and the test
//! build), for the few hundred lines this module is; both read the
//! Helsinki extract in the same time (README, "Your own city").
//!
//! This module decodes only: it does not know buildings or tags' meaning
//! (that is `osm`), and it never panics on bad bytes: every length and
//! index is checked, and a block is refused when it claims more than the
//! format allows (a header over 64 KiB, a blob over 32 MiB).

use std::io::Read;

/// Why a file was refused: one line for the user (the same as `osm::Bad`,
/// which this module does not import: `osm` is built on it).
pub type Bad = String;

/// The format's limits: a `BlobHeader` and an uncompressed blob.
const MAX_HEADER: usize = 64 * 1024;
const MAX_BLOB: usize = 32 * 1024 * 1024;

/// The file's header block: what a reader must support, and the extract's
/// box if it has one (degrees: west, south, east, north).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
    /// `required_features`.
    pub required: Vec<String>,
    /// `bbox`, in degrees: (left, bottom, right, top).
    pub bbox: Option<(f64, f64, f64, f64)>,
}

/// One block of the file.
#[derive(Debug)]
pub enum Block<'a> {
    /// `OSMHeader`.
    Header(Header),
    /// `OSMData`.
    Data(Data<'a>),
    /// A block of another type (readers skip them).
    Other,
}

/// A member's kind in a relation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MemberKind {
    /// A node.
    Node,
    /// A way.
    Way,
    /// A relation.
    Relation,
}

/// A way: its id, tags and node ids.
#[derive(Clone, Debug, PartialEq)]
pub struct Way<'a> {
    /// Its id.
    pub id: i64,
    /// Its tags, as (key, value).
    pub tags: Vec<(&'a str, &'a str)>,
    /// Its nodes' ids, in order.
    pub refs: Vec<i64>,
}

/// A relation: its id, tags and members.
#[derive(Clone, Debug, PartialEq)]
pub struct Relation<'a> {
    /// Its id.
    pub id: i64,
    /// Its tags, as (key, value).
    pub tags: Vec<(&'a str, &'a str)>,
    /// Its members: kind, id and role.
    pub members: Vec<(MemberKind, i64, &'a str)>,
}

/// A decoded `PrimitiveBlock`: the string table and the groups, read
/// element by element on demand.
#[derive(Debug)]
pub struct Data<'a> {
    strings: Vec<&'a str>,
    groups: Vec<&'a [u8]>,
    granularity: i64,
    lat_offset: i64,
    lon_offset: i64,
}

/// Reads every block of `bytes` (a whole PBF file) in order and hands it
/// to `visit`; the first error, the file's or `visit`'s, ends the reading.
pub fn for_each_block(
    bytes: &[u8],
    mut visit: impl FnMut(Block<'_>) -> Result<(), Bad>,
) -> Result<(), Bad> {
    let mut at = 0;
    let mut buf = Vec::new();
    let mut k = 0;
    while at < bytes.len() {
        k += 1;
        let truncated = || format!("not a valid OSM PBF file: block {k} is cut short");
        let len: [u8; 4] =
            bytes.get(at..at + 4).ok_or_else(truncated)?.try_into().unwrap_or([0; 4]);
        let len = u32::from_be_bytes(len) as usize;
        if len == 0 || len > MAX_HEADER {
            return Err(format!(
                "not a valid OSM PBF file: block {k} has a header of {len} bytes (at most {MAX_HEADER})"
            ));
        }
        at += 4;
        let header = bytes.get(at..at + len).ok_or_else(truncated)?;
        at += len;
        let (kind, size) =
            blob_header(header).map_err(|e| format!("not a valid OSM PBF file: block {k}: {e}"))?;
        if size > MAX_BLOB {
            return Err(format!(
                "not a valid OSM PBF file: block {k} is {size} bytes (at most {MAX_BLOB})"
            ));
        }
        let blob = bytes.get(at..at + size).ok_or_else(truncated)?;
        at += size;
        let data = unpack(blob, &mut buf)
            .map_err(|e| format!("not a valid OSM PBF file: block {k}: {e}"))?;
        let block = match kind {
            "OSMHeader" => Block::Header(
                header_block(data)
                    .map_err(|e| format!("not a valid OSM PBF file: header block: {e}"))?,
            ),
            "OSMData" => Block::Data(
                Data::new(data).map_err(|e| format!("not a valid OSM PBF file: block {k}: {e}"))?,
            ),
            _ => Block::Other,
        };
        visit(block)?;
    }
    Ok(())
}

/// A `BlobHeader`: the block's type and the size of its blob.
fn blob_header(b: &[u8]) -> Result<(&str, usize), String> {
    let (mut kind, mut size) = (None, None);
    let mut f = Fields::new(b);
    while let Some((n, v)) = f.next()? {
        match n {
            1 => kind = Some(text(v.bytes()?)?),
            3 => size = Some(v.int()? as usize),
            _ => {}
        }
    }
    Ok((kind.ok_or("its header has no type")?, size.ok_or("its header has no size")?))
}

/// The uncompressed contents of a `Blob` (in `buf` when inflated).
fn unpack<'b>(blob: &'b [u8], buf: &'b mut Vec<u8>) -> Result<&'b [u8], String> {
    let (mut raw, mut zlib, mut raw_size) = (None, None, None);
    let mut f = Fields::new(blob);
    while let Some((n, v)) = f.next()? {
        match n {
            1 => raw = Some(v.bytes()?),
            2 => raw_size = Some(v.int()? as usize),
            3 => zlib = Some(v.bytes()?),
            4 => return Err("LZMA-compressed blocks are not supported".into()),
            5 => return Err("bzip2-compressed blocks are not supported".into()),
            6 => return Err("LZ4-compressed blocks are not supported".into()),
            7 => return Err("Zstandard-compressed blocks are not supported".into()),
            _ => {}
        }
    }
    if let Some(raw) = raw {
        return Ok(raw);
    }
    let zlib = zlib.ok_or("its blob holds no data")?;
    let size = raw_size.ok_or("its compressed blob has no raw size")?;
    if size > MAX_BLOB {
        return Err(format!("it claims {size} bytes uncompressed (at most {MAX_BLOB})"));
    }
    buf.clear();
    buf.reserve(size);
    flate2::read::ZlibDecoder::new(zlib)
        .take(size as u64 + 1)
        .read_to_end(buf)
        .map_err(|e| format!("its zlib data does not inflate: {e}"))?;
    if buf.len() != size {
        return Err(format!("it inflates to {} bytes, not the {size} it claims", buf.len()));
    }
    Ok(buf)
}

/// A `HeaderBlock`.
fn header_block(b: &[u8]) -> Result<Header, String> {
    let mut h = Header::default();
    let mut f = Fields::new(b);
    while let Some((n, v)) = f.next()? {
        match n {
            1 => {
                let mut bb = [0i64; 4]; // left, right, top, bottom (nanodegrees)
                let mut g = Fields::new(v.bytes()?);
                while let Some((n, v)) = g.next()? {
                    if (1..=4).contains(&n) {
                        bb[n as usize - 1] = zigzag(v.int()?);
                    }
                }
                let deg = |x: i64| x as f64 * 1e-9;
                h.bbox = Some((deg(bb[0]), deg(bb[3]), deg(bb[1]), deg(bb[2])));
            }
            4 => h.required.push(text(v.bytes()?)?.to_string()),
            _ => {}
        }
    }
    Ok(h)
}

impl<'a> Data<'a> {
    fn new(b: &'a [u8]) -> Result<Data<'a>, String> {
        let mut d = Data {
            strings: Vec::new(),
            groups: Vec::new(),
            granularity: 100,
            lat_offset: 0,
            lon_offset: 0,
        };
        let mut f = Fields::new(b);
        while let Some((n, v)) = f.next()? {
            match n {
                1 => {
                    let mut s = Fields::new(v.bytes()?);
                    while let Some((n, v)) = s.next()? {
                        if n == 1 {
                            d.strings.push(text(v.bytes()?)?);
                        }
                    }
                }
                2 => d.groups.push(v.bytes()?),
                17 => d.granularity = v.int()? as i64,
                19 => d.lat_offset = v.int()? as i64,
                20 => d.lon_offset = v.int()? as i64,
                _ => {}
            }
        }
        if d.granularity <= 0 {
            return Err(format!("a granularity of {}", d.granularity));
        }
        Ok(d)
    }

    fn string(&self, k: u64) -> Result<&'a str, String> {
        usize::try_from(k).ok().and_then(|k| self.strings.get(k).copied()).ok_or_else(|| {
            format!("string {k} is not in the block's table of {}", self.strings.len())
        })
    }

    fn tags(&self, keys: &[u64], vals: &[u64]) -> Result<Vec<(&'a str, &'a str)>, String> {
        if keys.len() != vals.len() {
            return Err(format!("{} tag keys for {} values", keys.len(), vals.len()));
        }
        keys.iter().zip(vals).map(|(&k, &v)| Ok((self.string(k)?, self.string(v)?))).collect()
    }

    /// Degrees ×10⁷ (OSM's own unit) of a coordinate in the block's units.
    fn decimicro(&self, offset: i64, x: i64) -> Result<i32, String> {
        let nano = x.checked_mul(self.granularity).and_then(|v| v.checked_add(offset));
        nano.and_then(|v| i32::try_from(v / 100).ok())
            .ok_or_else(|| "a coordinate out of range".into())
    }

    /// Every node of the block, plain and dense: `(id, lat, lon)` with
    /// latitude and longitude in degrees ×10⁷.
    pub fn nodes(&self, mut visit: impl FnMut(i64, i32, i32)) -> Result<(), Bad> {
        self.each_group(|n, v| {
            match n {
                1 => {
                    let (mut id, mut lat, mut lon) = (0, 0, 0);
                    let mut f = Fields::new(v.bytes()?);
                    while let Some((n, v)) = f.next()? {
                        match n {
                            1 => id = zigzag(v.int()?),
                            8 => lat = zigzag(v.int()?),
                            9 => lon = zigzag(v.int()?),
                            _ => {}
                        }
                    }
                    visit(
                        id,
                        self.decimicro(self.lat_offset, lat)?,
                        self.decimicro(self.lon_offset, lon)?,
                    );
                }
                2 => {
                    let (mut ids, mut lats, mut lons) = (Vec::new(), Vec::new(), Vec::new());
                    let mut f = Fields::new(v.bytes()?);
                    while let Some((n, v)) = f.next()? {
                        match n {
                            1 => v.packed(&mut ids)?,
                            8 => v.packed(&mut lats)?,
                            9 => v.packed(&mut lons)?,
                            _ => {}
                        }
                    }
                    if ids.len() != lats.len() || ids.len() != lons.len() {
                        return Err(format!(
                            "dense nodes with {} ids, {} latitudes and {} longitudes",
                            ids.len(),
                            lats.len(),
                            lons.len()
                        ));
                    }
                    let (mut id, mut lat, mut lon) = (0i64, 0i64, 0i64);
                    for ((&di, &dlat), &dlon) in ids.iter().zip(&lats).zip(&lons) {
                        id = id.wrapping_add(zigzag(di));
                        lat = lat.wrapping_add(zigzag(dlat));
                        lon = lon.wrapping_add(zigzag(dlon));
                        visit(
                            id,
                            self.decimicro(self.lat_offset, lat)?,
                            self.decimicro(self.lon_offset, lon)?,
                        );
                    }
                }
                _ => {}
            }
            Ok(())
        })
    }

    /// Every way of the block.
    pub fn ways(&self, mut visit: impl FnMut(Way<'a>)) -> Result<(), Bad> {
        self.each_group(|n, v| {
            if n != 3 {
                return Ok(());
            }
            let (mut id, mut keys, mut vals, mut refs) = (0, Vec::new(), Vec::new(), Vec::new());
            let mut f = Fields::new(v.bytes()?);
            while let Some((n, v)) = f.next()? {
                match n {
                    1 => id = v.int()? as i64,
                    2 => v.packed(&mut keys)?,
                    3 => v.packed(&mut vals)?,
                    8 => v.packed(&mut refs)?,
                    _ => {}
                }
            }
            let mut at = 0i64;
            let refs = refs
                .into_iter()
                .map(|d| {
                    at = at.wrapping_add(zigzag(d));
                    at
                })
                .collect();
            visit(Way { id, tags: self.tags(&keys, &vals)?, refs });
            Ok(())
        })
    }

    /// Every relation of the block.
    pub fn relations(&self, mut visit: impl FnMut(Relation<'a>)) -> Result<(), Bad> {
        self.each_group(|n, v| {
            if n != 4 {
                return Ok(());
            }
            let mut id = 0;
            let (mut keys, mut vals, mut roles, mut ids, mut kinds) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
            let mut f = Fields::new(v.bytes()?);
            while let Some((n, v)) = f.next()? {
                match n {
                    1 => id = v.int()? as i64,
                    2 => v.packed(&mut keys)?,
                    3 => v.packed(&mut vals)?,
                    8 => v.packed(&mut roles)?,
                    9 => v.packed(&mut ids)?,
                    10 => v.packed(&mut kinds)?,
                    _ => {}
                }
            }
            if roles.len() != ids.len() || kinds.len() != ids.len() {
                return Err(format!(
                    "relation {id} has {} member ids, {} roles and {} types",
                    ids.len(),
                    roles.len(),
                    kinds.len()
                ));
            }
            let mut at = 0i64;
            let mut members = Vec::with_capacity(ids.len());
            for ((&d, &kind), &role) in ids.iter().zip(&kinds).zip(&roles) {
                at = at.wrapping_add(zigzag(d));
                let kind = match kind {
                    0 => MemberKind::Node,
                    1 => MemberKind::Way,
                    2 => MemberKind::Relation,
                    t => return Err(format!("relation {id} has a member of type {t}")),
                };
                // Roles are int32 string indices (a negative one is refused).
                members.push((kind, at, self.string(role)?));
            }
            visit(Relation { id, tags: self.tags(&keys, &vals)?, members });
            Ok(())
        })
    }

    /// Calls `visit(field, value)` for every field of every group, with
    /// the block's errors labelled.
    fn each_group(
        &self,
        mut visit: impl FnMut(u32, Value<'a>) -> Result<(), String>,
    ) -> Result<(), Bad> {
        let mut run = || -> Result<(), String> {
            for g in &self.groups {
                let mut f = Fields::new(g);
                while let Some((n, v)) = f.next()? {
                    visit(n, v)?;
                }
            }
            Ok(())
        };
        run().map_err(|e| format!("not a valid OSM PBF file: {e}"))
    }
}

/// A UTF-8 string field.
fn text(b: &[u8]) -> Result<&str, String> {
    std::str::from_utf8(b).map_err(|_| "a string that is not UTF-8".to_string())
}

/// Zig-zag decoding of a `sint64`.
fn zigzag(n: u64) -> i64 {
    ((n >> 1) as i64) ^ -((n & 1) as i64)
}

/// One field's value, by wire type.
#[derive(Clone, Copy, Debug)]
enum Value<'a> {
    Int(u64),
    Bytes(&'a [u8]),
    Fixed,
}

impl<'a> Value<'a> {
    fn int(self) -> Result<u64, String> {
        match self {
            Value::Int(v) => Ok(v),
            _ => Err("a number field of the wrong wire type".into()),
        }
    }

    fn bytes(self) -> Result<&'a [u8], String> {
        match self {
            Value::Bytes(b) => Ok(b),
            _ => Err("a length-delimited field of the wrong wire type".into()),
        }
    }

    /// Appends a repeated number field's values: packed, or one unpacked.
    fn packed(self, out: &mut Vec<u64>) -> Result<(), String> {
        match self {
            Value::Int(v) => out.push(v),
            Value::Bytes(b) => {
                let mut at = 0;
                while at < b.len() {
                    out.push(varint(b, &mut at)?);
                }
            }
            Value::Fixed => return Err("a packed field of the wrong wire type".into()),
        }
        Ok(())
    }
}

/// A varint at `*at`, which moves past it.
fn varint(b: &[u8], at: &mut usize) -> Result<u64, String> {
    let mut v = 0u64;
    for shift in (0..70).step_by(7) {
        let byte = *b.get(*at).ok_or("a number cut short")?;
        *at += 1;
        if shift == 63 && byte > 1 {
            return Err("a number of more than 64 bits".into());
        }
        v |= u64::from(byte & 0x7f) << shift;
        if byte & 0x80 == 0 {
            return Ok(v);
        }
    }
    Err("a number of more than ten bytes".into())
}

/// The fields of one protocol-buffer message, in order.
struct Fields<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Fields<'a> {
    fn new(b: &'a [u8]) -> Fields<'a> {
        Fields { b, at: 0 }
    }

    fn next(&mut self) -> Result<Option<(u32, Value<'a>)>, String> {
        if self.at >= self.b.len() {
            return Ok(None);
        }
        let key = varint(self.b, &mut self.at)?;
        let field = u32::try_from(key >> 3).map_err(|_| "a field number out of range")?;
        let value = match key & 7 {
            0 => Value::Int(varint(self.b, &mut self.at)?),
            1 | 5 => {
                let n = if key & 7 == 1 { 8 } else { 4 };
                self.skip(n)?;
                Value::Fixed
            }
            2 => {
                let n = usize::try_from(varint(self.b, &mut self.at)?)
                    .map_err(|_| "a length out of range")?;
                let start = self.at;
                self.skip(n)?;
                Value::Bytes(&self.b[start..self.at])
            }
            t => return Err(format!("a field of wire type {t}")),
        };
        Ok(Some((field, value)))
    }

    fn skip(&mut self, n: usize) -> Result<(), String> {
        match self.at.checked_add(n) {
            Some(end) if end <= self.b.len() => {
                self.at = end;
                Ok(())
            }
            _ => Err("a field cut short".into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A protocol-buffer writer, for files made in the tests.
    #[derive(Default)]
    struct Pb(Vec<u8>);

    impl Pb {
        fn varint(&mut self, mut v: u64) -> &mut Pb {
            loop {
                let b = (v & 0x7f) as u8;
                v >>= 7;
                if v == 0 {
                    self.0.push(b);
                    return self;
                }
                self.0.push(b | 0x80);
            }
        }
        fn int(&mut self, field: u32, v: u64) -> &mut Pb {
            self.varint(u64::from(field) << 3).varint(v)
        }
        fn sint(&mut self, field: u32, v: i64) -> &mut Pb {
            self.int(field, ((v << 1) ^ (v >> 63)) as u64)
        }
        fn bytes(&mut self, field: u32, b: &[u8]) -> &mut Pb {
            self.varint((u64::from(field) << 3) | 2).varint(b.len() as u64);
            self.0.extend_from_slice(b);
            self
        }
        fn packed(&mut self, field: u32, vs: &[u64]) -> &mut Pb {
            let mut p = Pb::default();
            for &v in vs {
                p.varint(v);
            }
            self.bytes(field, &p.0)
        }
    }

    fn zz(v: i64) -> u64 {
        ((v << 1) ^ (v >> 63)) as u64
    }

    /// A block of the file: header length, `BlobHeader`, `Blob`.
    fn block(kind: &str, data: &[u8], compress: bool) -> Vec<u8> {
        let mut blob = Pb::default();
        if compress {
            use std::io::Write;
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
            z.write_all(data).unwrap();
            blob.int(2, data.len() as u64).bytes(3, &z.finish().unwrap());
        } else {
            blob.bytes(1, data);
        }
        let mut header = Pb::default();
        header.bytes(1, kind.as_bytes()).int(3, blob.0.len() as u64);
        let mut out = (header.0.len() as u32).to_be_bytes().to_vec();
        out.extend_from_slice(&header.0);
        out.extend_from_slice(&blob.0);
        out
    }

    /// A small file: a header with a box, one data block with two dense
    /// nodes, a plain node, a way and a relation.
    fn file() -> Vec<u8> {
        blocks().concat()
    }

    /// The blocks of [`file`], each as its bytes.
    fn blocks() -> Vec<Vec<u8>> {
        let mut bbox = Pb::default();
        bbox.sint(1, 24_930_000_000)
            .sint(2, 24_960_000_000)
            .sint(3, 60_180_000_000)
            .sint(4, 60_160_000_000);
        let mut header = Pb::default();
        header.bytes(1, &bbox.0).bytes(4, b"OsmSchema-V0.6").bytes(4, b"DenseNodes");

        let mut strings = Pb::default();
        for s in ["", "building", "yes", "type", "multipolygon", "outer"] {
            strings.bytes(1, s.as_bytes());
        }
        let mut dense = Pb::default();
        // ids 10, 12; lat 60.17, 60.1701 and lon 24.94, 24.9402 at granularity 100.
        dense
            .packed(1, &[zz(10), zz(2)])
            .packed(8, &[zz(601_700_000), zz(1_000)])
            .packed(9, &[zz(249_400_000), zz(2_000)]);
        let mut node = Pb::default();
        node.sint(1, -5).sint(8, -10).sint(9, 20);
        let mut way = Pb::default();
        way.int(1, 77).packed(2, &[1]).packed(3, &[2]).packed(8, &[zz(10), zz(2), zz(-2)]);
        let mut rel = Pb::default();
        rel.int(1, 9)
            .packed(2, &[1, 3])
            .packed(3, &[2, 4])
            .packed(8, &[5])
            .packed(9, &[zz(77)])
            .packed(10, &[1]);
        let mut g1 = Pb::default();
        g1.bytes(2, &dense.0).bytes(1, &node.0);
        let mut g2 = Pb::default();
        g2.bytes(3, &way.0);
        let mut g3 = Pb::default();
        g3.bytes(4, &rel.0);
        let mut data = Pb::default();
        data.bytes(1, &strings.0).bytes(2, &g1.0).bytes(2, &g2.0).bytes(2, &g3.0);

        vec![
            block("OSMHeader", &header.0, false),
            block("OSMData", &data.0, true),
            block("Other", b"whatever", false),
        ]
    }

    /// Everything `file` holds, as text lines.
    fn dump(bytes: &[u8]) -> Result<Vec<String>, Bad> {
        let mut out = Vec::new();
        for_each_block(bytes, |b| {
            match b {
                Block::Header(h) => out.push(format!("header {:?} {:?}", h.required, h.bbox)),
                Block::Data(d) => {
                    d.nodes(|id, lat, lon| out.push(format!("node {id} {lat} {lon}")))?;
                    d.ways(|w| out.push(format!("way {} {:?} {:?}", w.id, w.tags, w.refs)))?;
                    d.relations(|r| {
                        out.push(format!("relation {} {:?} {:?}", r.id, r.tags, r.members))
                    })?;
                }
                Block::Other => out.push("other".into()),
            }
            Ok(())
        })?;
        Ok(out)
    }

    #[test]
    fn a_small_file_decodes_to_what_it_holds() {
        let got = dump(&file()).unwrap();
        assert_eq!(
            got,
            [
                "header [\"OsmSchema-V0.6\", \"DenseNodes\"] Some((24.930000000000003, 60.160000000000004, 24.96, 60.18000000000001))",
                "node 10 601700000 249400000",
                "node 12 601701000 249402000",
                "node -5 -10 20",
                "way 77 [(\"building\", \"yes\")] [10, 12, 10]",
                "relation 9 [(\"building\", \"yes\"), (\"type\", \"multipolygon\")] [(Way, 77, \"outer\")]",
                "other",
            ]
        );
    }

    #[test]
    fn every_cut_and_every_flipped_byte_is_an_error_or_a_reading_never_a_panic() {
        let good = file();
        // A file cut between two blocks is a shorter file (the format has
        // no index to tell); cut anywhere else, it is refused.
        let ends: Vec<usize> = blocks()
            .iter()
            .scan(0, |at, b| {
                *at += b.len();
                Some(*at)
            })
            .collect();
        for n in 1..good.len() {
            let e = dump(&good[..n]);
            if ends.contains(&n) {
                assert!(e.is_ok(), "cut after a block: {e:?}");
                continue;
            }
            let e = e.expect_err("a cut file is refused");
            assert!(e.starts_with("not a valid OSM PBF file") && !e.contains('\n'), "{e}");
        }
        for n in 0..good.len() {
            for bit in [0x01, 0x80] {
                let mut bad = good.clone();
                bad[n] ^= bit;
                if let Err(e) = dump(&bad) {
                    assert!(!e.contains('\n'), "{e}");
                }
            }
        }
    }

    #[test]
    fn varints_beyond_64_bits_are_refused() {
        let mut at = 0;
        assert_eq!(
            varint(&[0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x01], &mut at),
            Ok(u64::MAX)
        );
        let mut at = 0;
        assert!(
            varint(&[0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x02], &mut at).is_err()
        );
        let mut at = 0;
        assert!(varint(&[0x80; 11], &mut at).is_err());
        assert_eq!(zigzag(1), -1);
        assert_eq!(zigzag(4), 2);
    }
}
