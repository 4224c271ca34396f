//! Building footprints from OpenStreetMap data (PBF or XML) and from
//! GeoJSON (Polygon / MultiPolygon features, as QGIS or Overpass export
//! them), as plain records: rings in degrees, the height if tagged, and
//! where each came from.
//!
//! From OSM: closed ways tagged `building=*` (or `building:part=*`) and
//! `type=multipolygon` relations tagged `building=*`, whose rings are
//! assembled from member ways joined end to end (either direction),
//! `inner` members as holes. What cannot be used is counted with the
//! reason: an unclosed way, nodes missing (at the extract's edge), a
//! degenerate ring (fewer than three distinct positions, or no area), a
//! relation whose outer members do not close. `building=no` is not a
//! building.
//!
//! This module reads and assembles only: it does not project, grow, merge
//! or clip anything (that is `city`), and it decides nothing about heights
//! beyond reading the tags ([`parse_height`]).

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::Path;

use crate::city::Footprint;
use crate::geometry::{Point, Rect};

/// Why a building element was not used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Dropped {
    /// A way tagged as a building whose ends do not meet.
    UnclosedWay,
    /// Some of its nodes (or member ways) are not in the file: the element
    /// crosses the extract's edge.
    MissingNodes,
    /// A ring with fewer than three distinct positions or no area.
    DegenerateRing,
    /// A multipolygon whose outer members do not join into closed rings.
    UnclosedRelation,
}

impl Dropped {
    /// The reason as the summary prints it.
    pub fn label(self) -> &'static str {
        match self {
            Dropped::UnclosedWay => "unclosed way",
            Dropped::MissingNodes => "missing nodes at the extract's edge",
            Dropped::DegenerateRing => "degenerate ring",
            Dropped::UnclosedRelation => "multipolygon rings do not close",
        }
    }

    /// A short key for JSON.
    pub fn key(self) -> &'static str {
        match self {
            Dropped::UnclosedWay => "unclosed_way",
            Dropped::MissingNodes => "missing_nodes",
            Dropped::DegenerateRing => "degenerate_ring",
            Dropped::UnclosedRelation => "unclosed_relation",
        }
    }
}

/// What one buildings file gave.
#[derive(Clone, Debug, Default)]
pub struct Buildings {
    /// The usable footprints, in file order (ways, then relations).
    pub footprints: Vec<Footprint>,
    /// Building ways found (closed or not; parts not included).
    pub ways: usize,
    /// Building multipolygon relations found.
    pub relations: usize,
    /// `building:part` ways found.
    pub parts: usize,
    /// GeoJSON features with a polygon geometry.
    pub features: usize,
    /// Elements found but not usable, with the reason, in file order.
    pub dropped: Vec<(String, Dropped)>,
    /// The data's extent: the PBF header's or XML `<bounds>` box, else the
    /// box around every node (or every GeoJSON position).
    pub extent: Option<Rect>,
    /// True when the file is OpenStreetMap data (the credit is needed).
    pub osm: bool,
}

impl Buildings {
    /// Building areas found (ways, relations and GeoJSON features; parts
    /// not included).
    pub fn read(&self) -> usize {
        self.ways + self.relations + self.features
    }

    /// How many were dropped for each reason.
    pub fn dropped_counts(&self) -> BTreeMap<Dropped, usize> {
        let mut m = BTreeMap::new();
        for (_, r) in &self.dropped {
            *m.entry(*r).or_insert(0) += 1;
        }
        m
    }
}

/// Why a buildings file could not be read (one line, naming the element
/// or the position in the file).
pub type Bad = String;

/// Reads a buildings file, by its content: PBF (`OSMHeader` blob), OSM
/// XML (`<osm`), or GeoJSON (`{`).
pub fn read_buildings(path: &Path) -> Result<Buildings, Bad> {
    let head = {
        use std::io::Read;
        let mut f = std::fs::File::open(path).map_err(|e| io_reason(&e))?;
        let mut buf = vec![0u8; 64];
        let n = f.read(&mut buf).map_err(|e| io_reason(&e))?;
        buf.truncate(n);
        buf
    };
    let text_start = head
        .iter()
        .position(|b| !b.is_ascii_whitespace() && *b != 0xEF && *b != 0xBB && *b != 0xBF);
    match text_start.map(|i| head[i]) {
        Some(b'<') => {
            let bytes =
                super::dir::read_capped_to(path, MAX_TEXT_BYTES).map_err(|e| e.to_string())?;
            parse_osm_xml(&bytes)
        }
        Some(b'{') => {
            let bytes =
                super::dir::read_capped_to(path, MAX_TEXT_BYTES).map_err(|e| e.to_string())?;
            parse_geojson_buildings(&bytes)
        }
        _ => read_pbf(path),
    }
}

/// The most bytes an XML or GeoJSON buildings file may have.
pub const MAX_TEXT_BYTES: u64 = 512 * 1024 * 1024;

fn io_reason(e: &std::io::Error) -> String {
    if e.kind() == std::io::ErrorKind::NotFound {
        "no such file".into()
    } else {
        e.to_string()
    }
}

/// The tags that matter, of one way or relation.
#[derive(Clone, Debug, Default)]
struct Tags {
    building: Option<String>,
    part: Option<String>,
    height: Option<String>,
    levels: Option<String>,
    multipolygon: bool,
}

impl Tags {
    fn take(&mut self, k: &str, v: &str) {
        match k {
            "building" => self.building = Some(v.to_string()),
            "building:part" => self.part = Some(v.to_string()),
            "height" => self.height = Some(v.to_string()),
            "building:levels" => self.levels = Some(v.to_string()),
            "type" => self.multipolygon = v == "multipolygon",
            _ => {}
        }
    }

    fn is_building(&self) -> bool {
        self.building.as_deref().is_some_and(|b| b != "no")
    }

    fn is_part(&self) -> bool {
        !self.is_building() && self.part.as_deref().is_some_and(|b| b != "no")
    }

    fn height(&self) -> Option<f64> {
        self.height
            .as_deref()
            .and_then(parse_height)
            .or_else(|| self.levels.as_deref().and_then(parse_levels).map(|l| l * 3.0))
    }
}

/// A height tag in metres: `12`, `12.5`, `12 m`, `12m`, `40 ft`, `40'`,
/// several values `12;15` (the largest counts). `None` when unreadable or
/// not a finite number ≥ 0.
pub fn parse_height(text: &str) -> Option<f64> {
    let mut best: Option<f64> = None;
    for part in text.split(';') {
        let t = part.trim().replace(',', ".");
        let (num, factor) = if let Some(n) = t.strip_suffix("ft").or_else(|| t.strip_suffix("feet"))
        {
            (n.trim().to_string(), 0.3048)
        } else if let Some(n) = t.strip_suffix('\'') {
            (n.trim().to_string(), 0.3048)
        } else if let Some(n) = t
            .strip_suffix("metres")
            .or_else(|| t.strip_suffix("meters"))
            .or_else(|| t.strip_suffix('m'))
        {
            (n.trim().to_string(), 1.0)
        } else {
            (t.clone(), 1.0)
        };
        let v: f64 = num.parse().ok()?;
        if !(v.is_finite() && v >= 0.0) {
            return None;
        }
        let v = v * factor;
        best = Some(best.map_or(v, |b: f64| b.max(v)));
    }
    best
}

fn parse_levels(text: &str) -> Option<f64> {
    let mut best: Option<f64> = None;
    for part in text.split(';') {
        let v: f64 = part.trim().replace(',', ".").parse().ok()?;
        if !(v.is_finite() && v >= 0.0) {
            return None;
        }
        best = Some(best.map_or(v, |b: f64| b.max(v)));
    }
    best
}

/// A way as far as buildings need it.
#[derive(Clone, Debug)]
struct Way {
    refs: Vec<i64>,
    tags: Tags,
}

/// A relation member that is a way.
#[derive(Clone, Debug)]
struct Member {
    way: i64,
    inner: bool,
}

#[derive(Clone, Debug)]
struct Relation {
    id: i64,
    members: Vec<Member>,
    /// Members that are not ways (nodes, relations): ignored.
    tags: Tags,
}

/// OSM elements kept for assembly: nodes in decimicro-degrees (1e-7°,
/// as OSM stores them), ways and building relations.
#[derive(Debug, Default)]
struct Elements {
    nodes: HashMap<i64, (i32, i32)>,
    /// Way ids in file order (for a deterministic output).
    way_order: Vec<i64>,
    ways: HashMap<i64, Way>,
    relations: Vec<Relation>,
    extent: Option<Rect>,
}

/// Grows `bbox` (degrees) to hold a node at `lat`, `lon` (1e-7 degrees).
fn take_in(bbox: &mut Option<Rect>, lat: i32, lon: i32) {
    let (x, y) = (f64::from(lon) * 1e-7, f64::from(lat) * 1e-7);
    let b = bbox.get_or_insert(Rect { min_x: x, min_y: y, max_x: x, max_y: y });
    b.min_x = b.min_x.min(x);
    b.min_y = b.min_y.min(y);
    b.max_x = b.max_x.max(x);
    b.max_y = b.max_y.max(y);
}

fn read_pbf(path: &Path) -> Result<Buildings, Bad> {
    use super::pbf::{for_each_block, Block, MemberKind};
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read: {e}"))?;
    // Pass 1: the header, the relations, and which ways they need.
    let mut header_bbox = None;
    let mut seen_header = false;
    let mut relations = Vec::new();
    let mut member_ways: HashSet<i64> = HashSet::new();
    for_each_block(&bytes, |block| {
        match block {
            Block::Header(h) => {
                seen_header = true;
                if let Some((left, bottom, right, top)) = h.bbox {
                    header_bbox =
                        Some(Rect { min_x: left, min_y: bottom, max_x: right, max_y: top });
                }
                for f in h.required {
                    if !matches!(
                        f.as_str(),
                        "OsmSchema-V0.6" | "DenseNodes" | "HistoricalInformation"
                    ) {
                        return Err(format!("not supported: the file needs the feature {f:?}"));
                    }
                }
            }
            Block::Data(block) => {
                if !seen_header {
                    return Err(
                        "not an OSM PBF file: it does not start with an OSMHeader block".into()
                    );
                }
                block.relations(|r| {
                    let mut tags = Tags::default();
                    for (k, v) in r.tags {
                        tags.take(k, v);
                    }
                    if !(tags.multipolygon && tags.is_building()) {
                        return;
                    }
                    let mut members = Vec::new();
                    for (kind, id, role) in r.members {
                        if kind == MemberKind::Way {
                            members.push(Member { way: id, inner: role == "inner" });
                            member_ways.insert(id);
                        }
                    }
                    relations.push(Relation { id: r.id, members, tags });
                })?;
            }
            Block::Other => {}
        }
        Ok(())
    })?;
    if !seen_header {
        return Err("not an OSM PBF file: no OSMHeader block".into());
    }
    // Pass 2: building ways and the member ways; which nodes they need.
    let mut el = Elements { relations, ..Elements::default() };
    let mut needed: HashSet<i64> = HashSet::new();
    for_each_block(&bytes, |block| {
        if let Block::Data(block) = block {
            block.ways(|w| {
                let mut tags = Tags::default();
                for (k, v) in w.tags {
                    tags.take(k, v);
                }
                if tags.is_building() || tags.is_part() || member_ways.contains(&w.id) {
                    needed.extend(w.refs.iter().copied());
                    el.way_order.push(w.id);
                    el.ways.insert(w.id, Way { refs: w.refs, tags });
                }
            })?;
        }
        Ok(())
    })?;
    // Pass 3: the nodes (all of them for the extent, the needed ones kept).
    let mut bbox: Option<Rect> = None;
    for_each_block(&bytes, |block| {
        if let Block::Data(block) = block {
            block.nodes(|id, lat, lon| {
                take_in(&mut bbox, lat, lon);
                if needed.contains(&id) {
                    el.nodes.insert(id, (lat, lon));
                }
            })?;
        }
        Ok(())
    })?;
    el.extent = header_bbox.or(bbox);
    Ok(assemble(el))
}

/// Parses OSM XML (an `.osm` export): `<node>`, `<way>` with `<nd>` and
/// `<tag>`, `<relation>` with `<member>` and `<tag>`, and `<bounds>`.
pub fn parse_osm_xml(bytes: &[u8]) -> Result<Buildings, Bad> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_reader(bytes);
    reader.config_mut().trim_text(true);
    let mut el = Elements::default();
    let mut bounds: Option<Rect> = None;
    let mut bbox: Option<Rect> = None;
    let mut saw_osm = false;
    // The element being read.
    enum Cur {
        None,
        Way(i64, Way),
        Rel(Relation),
    }
    let mut cur = Cur::None;
    let mut buf = Vec::new();
    let line = |r: &quick_xml::Reader<&[u8]>| {
        let pos = r.buffer_position() as usize;
        bytes[..pos.min(bytes.len())].iter().filter(|&&b| b == b'\n').count() + 1
    };
    loop {
        let ev = reader
            .read_event_into(&mut buf)
            .map_err(|e| format!("line {}: not valid XML: {e}", line(&reader)))?;
        let (start, empty) = match &ev {
            Event::Start(s) => (Some(s.clone()), false),
            Event::Empty(s) => (Some(s.clone()), true),
            _ => (None, false),
        };
        if let Some(s) = start {
            let name = s.name().as_ref().to_vec();
            let mut attrs: HashMap<String, String> = HashMap::new();
            for a in s.attributes() {
                let a = a.map_err(|e| format!("line {}: bad attribute: {e}", line(&reader)))?;
                let v = a
                    .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                    .map_err(|e| format!("line {}: bad attribute value: {e}", line(&reader)))?;
                attrs.insert(String::from_utf8_lossy(a.key.as_ref()).into_owned(), v.into_owned());
            }
            let wh = || format!("line {}", line(&reader));
            let int = |k: &str| -> Result<i64, Bad> {
                attrs.get(k).and_then(|v| v.parse::<i64>().ok()).ok_or_else(|| {
                    format!("{}: <{}> needs an integer {k}", wh(), String::from_utf8_lossy(&name))
                })
            };
            let deg = |k: &str, lim: f64| -> Result<i32, Bad> {
                let v = attrs
                    .get(k)
                    .and_then(|v| v.parse::<f64>().ok())
                    .filter(|v| v.is_finite() && v.abs() <= lim)
                    .ok_or_else(|| {
                        format!("{}: <{}> needs a number {k}", wh(), String::from_utf8_lossy(&name))
                    })?;
                Ok((v * 1e7).round() as i32)
            };
            match name.as_slice() {
                b"osm" => saw_osm = true,
                b"bounds" => {
                    let (s, w, n, e) = (
                        deg("minlat", 90.0)?,
                        deg("minlon", 180.0)?,
                        deg("maxlat", 90.0)?,
                        deg("maxlon", 180.0)?,
                    );
                    bounds = Some(Rect {
                        min_x: f64::from(w) * 1e-7,
                        min_y: f64::from(s) * 1e-7,
                        max_x: f64::from(e) * 1e-7,
                        max_y: f64::from(n) * 1e-7,
                    });
                }
                b"node" => {
                    let id = int("id")?;
                    // Deleted or history nodes may lack a position.
                    if attrs.contains_key("lat") {
                        let (lat, lon) = (deg("lat", 90.0)?, deg("lon", 180.0)?);
                        take_in(&mut bbox, lat, lon);
                        el.nodes.insert(id, (lat, lon));
                    }
                }
                b"way" => {
                    let id = int("id")?;
                    let w = Way { refs: Vec::new(), tags: Tags::default() };
                    if empty {
                        el.way_order.push(id);
                        el.ways.insert(id, w);
                    } else {
                        cur = Cur::Way(id, w);
                    }
                }
                b"relation" => {
                    let r = Relation { id: int("id")?, members: Vec::new(), tags: Tags::default() };
                    if !empty {
                        cur = Cur::Rel(r);
                    }
                }
                b"nd" => {
                    if let Cur::Way(_, w) = &mut cur {
                        w.refs.push(int("ref")?);
                    }
                }
                b"tag" => {
                    let (k, v) = (
                        attrs.get("k").cloned().unwrap_or_default(),
                        attrs.get("v").cloned().unwrap_or_default(),
                    );
                    match &mut cur {
                        Cur::Way(_, w) => w.tags.take(&k, &v),
                        Cur::Rel(r) => r.tags.take(&k, &v),
                        Cur::None => {}
                    }
                }
                b"member" => {
                    if let Cur::Rel(r) = &mut cur {
                        if attrs.get("type").map(String::as_str) == Some("way") {
                            let inner = attrs.get("role").map(String::as_str) == Some("inner");
                            r.members.push(Member { way: int("ref")?, inner });
                        }
                    }
                }
                _ => {}
            }
            if !saw_osm && name.as_slice() != b"osm" {
                return Err(format!(
                    "line {}: not OSM XML (the root element is not <osm>)",
                    line(&reader)
                ));
            }
            continue;
        }
        match ev {
            Event::End(e) => match e.name().as_ref() {
                b"way" => {
                    if let Cur::Way(id, w) = std::mem::replace(&mut cur, Cur::None) {
                        el.way_order.push(id);
                        el.ways.insert(id, w);
                    }
                }
                b"relation" => {
                    if let Cur::Rel(r) = std::mem::replace(&mut cur, Cur::None) {
                        if r.tags.multipolygon && r.tags.is_building() {
                            el.relations.push(r);
                        }
                    }
                }
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
        buf.clear();
    }
    if !saw_osm {
        return Err("not OSM XML: no <osm> element".into());
    }
    el.extent = bounds.or(bbox);
    Ok(assemble(el))
}

/// Turns the kept elements into footprints, counting what is dropped.
fn assemble(el: Elements) -> Buildings {
    let mut out = Buildings { osm: true, extent: el.extent, ..Buildings::default() };
    let pos = |id: &i64| {
        el.nodes.get(id).map(|&(lat, lon)| Point::new(f64::from(lon) * 1e-7, f64::from(lat) * 1e-7))
    };
    for id in &el.way_order {
        let w = &el.ways[id];
        let part = w.tags.is_part();
        if !(w.tags.is_building() || part) {
            continue;
        }
        if part {
            out.parts += 1;
        } else {
            out.ways += 1;
        }
        let label = format!("way/{id}");
        if w.refs.len() < 2 || w.refs.first() != w.refs.last() {
            out.dropped.push((label, Dropped::UnclosedWay));
            continue;
        }
        let Some(points) = w.refs.iter().map(pos).collect::<Option<Vec<Point>>>() else {
            out.dropped.push((label, Dropped::MissingNodes));
            continue;
        };
        match clean_ring(&points) {
            Some(ring) => out.footprints.push(Footprint {
                id: label,
                outers: vec![ring],
                inners: Vec::new(),
                height: w.tags.height(),
                part,
            }),
            None => out.dropped.push((label, Dropped::DegenerateRing)),
        }
    }
    for r in &el.relations {
        out.relations += 1;
        let label = format!("relation/{}", r.id);
        let mut missing = false;
        let mut lines: [Vec<Vec<i64>>; 2] = [Vec::new(), Vec::new()];
        for m in &r.members {
            match el.ways.get(&m.way) {
                Some(w) if w.refs.len() >= 2 && w.refs.iter().all(|n| el.nodes.contains_key(n)) => {
                    lines[usize::from(m.inner)].push(w.refs.clone());
                }
                _ => missing = true,
            }
        }
        let (outer_rings, outer_open) = join_rings(std::mem::take(&mut lines[0]));
        let (inner_rings, _) = join_rings(std::mem::take(&mut lines[1]));
        let to_points = |rings: Vec<Vec<i64>>| -> Vec<Vec<Point>> {
            rings
                .into_iter()
                .filter_map(|ids| {
                    let pts: Vec<Point> =
                        ids.iter().map(|n| pos(n).expect("checked above")).collect();
                    clean_ring(&pts)
                })
                .collect()
        };
        let outers = to_points(outer_rings);
        let inners = to_points(inner_rings);
        if outers.is_empty() {
            let reason = if missing {
                Dropped::MissingNodes
            } else if outer_open {
                Dropped::UnclosedRelation
            } else {
                Dropped::DegenerateRing
            };
            out.dropped.push((label, reason));
            continue;
        }
        // Outer rings that did close are used even when others, cut by the
        // extract's edge, did not: what is there is an obstacle.
        out.footprints.push(Footprint {
            id: label,
            outers,
            inners,
            height: r.tags.height(),
            part: false,
        });
    }
    out
}

/// Joins ways (node id lists) end to end into closed rings, reversing ways
/// as needed. Returns the closed rings (with the closing id repeated) and
/// whether some ways were left over unclosed. Deterministic: ways are
/// taken in member order; a ring grows from its first way by the first
/// unused way that meets its open end.
fn join_rings(mut ways: Vec<Vec<i64>>) -> (Vec<Vec<i64>>, bool) {
    let mut rings = Vec::new();
    let mut open = false;
    let mut used = vec![false; ways.len()];
    // End node → ways touching it.
    let mut at: HashMap<i64, Vec<usize>> = HashMap::new();
    for (k, w) in ways.iter().enumerate() {
        at.entry(w[0]).or_default().push(k);
        at.entry(*w.last().expect("two refs at least")).or_default().push(k);
    }
    for start in 0..ways.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut ring = std::mem::take(&mut ways[start]);
        while ring.first() != ring.last() {
            let end = *ring.last().expect("not empty");
            let next = at.get(&end).and_then(|c| c.iter().copied().find(|&k| !used[k]));
            let Some(k) = next else { break };
            used[k] = true;
            let mut w = std::mem::take(&mut ways[k]);
            if w[0] != end {
                w.reverse();
            }
            ring.extend_from_slice(&w[1..]);
        }
        if ring.len() >= 4 && ring.first() == ring.last() {
            rings.push(ring);
        } else {
            open = true;
        }
    }
    (rings, open)
}

/// A closed ring without its repeated closing position and consecutive
/// duplicates, or `None` when fewer than three distinct positions remain
/// or it has no area.
fn clean_ring(points: &[Point]) -> Option<Vec<Point>> {
    let mut ring: Vec<Point> = Vec::with_capacity(points.len());
    for &p in points {
        if !p.is_finite() {
            return None;
        }
        if ring.last() != Some(&p) {
            ring.push(p);
        }
    }
    while ring.len() > 1 && ring.first() == ring.last() {
        ring.pop();
    }
    if ring.len() < 3 || crate::geometry::ring_area2(&ring) == 0.0 {
        return None;
    }
    Some(ring)
}

/// Parses GeoJSON footprints: a FeatureCollection (or one Feature, or a
/// bare geometry) of Polygon / MultiPolygon geometries; other geometries
/// are skipped. `height` / `building:levels` properties are read as OSM
/// tags; the id is the feature's `id`, else its `@id`, `id` or `osm_id`
/// property, else `feature/N`.
pub fn parse_geojson_buildings(bytes: &[u8]) -> Result<Buildings, Bad> {
    use serde_json::Value;
    let v: Value = serde_json::from_slice(bytes).map_err(|e| format!("not valid JSON: {e}"))?;
    let mut out = Buildings::default();
    let features: Vec<Value> = match v.get("type").and_then(Value::as_str) {
        Some("FeatureCollection") => v
            .get("features")
            .and_then(Value::as_array)
            .cloned()
            .ok_or("'features' is not a list")?,
        Some("Feature") => vec![v.clone()],
        Some("Polygon" | "MultiPolygon") => {
            vec![serde_json::json!({"type": "Feature", "properties": {}, "geometry": v})]
        }
        _ => return Err("not a GeoJSON FeatureCollection, Feature, Polygon or MultiPolygon".into()),
    };
    let mut bbox: Option<Rect> = None;
    for (k, f) in features.iter().enumerate() {
        let wh = format!("features[{k}]");
        let Some(g) = f.get("geometry").filter(|g| g.is_object()) else { continue };
        let polys: Vec<&Value> = match g.get("type").and_then(Value::as_str) {
            Some("Polygon") => vec![g.get("coordinates").unwrap_or(&Value::Null)],
            Some("MultiPolygon") => g
                .get("coordinates")
                .and_then(Value::as_array)
                .ok_or_else(|| format!("{wh}: MultiPolygon coordinates are not a list"))?
                .iter()
                .collect(),
            _ => continue,
        };
        out.features += 1;
        let props = f.get("properties").cloned().unwrap_or(Value::Null);
        let text = |v: &Value| match v {
            Value::String(s) => Some(s.clone()),
            Value::Number(n) => Some(n.to_string()),
            _ => None,
        };
        let id = f
            .get("id")
            .and_then(text)
            .or_else(|| {
                ["@id", "id", "osm_id"].iter().find_map(|key| props.get(*key).and_then(text))
            })
            .unwrap_or_else(|| format!("feature/{k}"));
        let mut tags = Tags::default();
        for key in ["height", "building:levels"] {
            if let Some(t) = props.get(key).and_then(text) {
                tags.take(key, &t);
            }
        }
        let mut outers = Vec::new();
        let mut inners = Vec::new();
        let mut degenerate = false;
        for (pi, poly) in polys.iter().enumerate() {
            let rings = poly.as_array().ok_or_else(|| {
                format!("{wh}: polygon {pi}: coordinates are not a list of rings")
            })?;
            for (ri, ring) in rings.iter().enumerate() {
                let pts = ring.as_array().ok_or_else(|| {
                    format!("{wh}: polygon {pi} ring {ri}: not a list of positions")
                })?;
                let mut points = Vec::with_capacity(pts.len());
                for p in pts {
                    let xy = p
                        .as_array()
                        .filter(|a| a.len() >= 2)
                        .and_then(|a| Some((a[0].as_f64()?, a[1].as_f64()?)));
                    let Some((x, y)) = xy.filter(|(x, y)| {
                        x.is_finite() && y.is_finite() && x.abs() <= 180.0 && y.abs() <= 90.0
                    }) else {
                        return Err(format!(
                            "{wh}: polygon {pi} ring {ri}: position {p} is not [lng, lat]"
                        ));
                    };
                    let b = bbox.get_or_insert(Rect { min_x: x, min_y: y, max_x: x, max_y: y });
                    b.min_x = b.min_x.min(x);
                    b.min_y = b.min_y.min(y);
                    b.max_x = b.max_x.max(x);
                    b.max_y = b.max_y.max(y);
                    points.push(Point::new(x, y));
                }
                match clean_ring(&points) {
                    Some(r) if ri == 0 => outers.push(r),
                    Some(r) => inners.push(r),
                    None if ri == 0 => degenerate = true,
                    None => {}
                }
            }
        }
        if outers.is_empty() {
            let _ = degenerate;
            out.dropped.push((id, Dropped::DegenerateRing));
            continue;
        }
        out.footprints.push(Footprint { id, outers, inners, height: tags.height(), part: false });
    }
    out.extent = bbox;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heights_in_the_forms_mappers_write() {
        assert_eq!(parse_height("12"), Some(12.0));
        assert_eq!(parse_height("12 m"), Some(12.0));
        assert_eq!(parse_height("12m"), Some(12.0));
        assert_eq!(parse_height("12.5"), Some(12.5));
        assert_eq!(parse_height("12,5"), Some(12.5));
        assert_eq!(parse_height("12;15"), Some(15.0));
        assert_eq!(parse_height("10 ft").map(|h| (h * 1e4).round()), Some(30480.0));
        assert_eq!(parse_height("tall"), None);
        assert_eq!(parse_height("-3"), None);
        let mut t = Tags::default();
        t.take("building:levels", "3.5");
        assert_eq!(t.height(), Some(10.5));
        t.take("height", "20 m");
        assert_eq!(t.height(), Some(20.0));
    }

    #[test]
    fn rings_join_from_reversed_and_split_ways() {
        // A square split into three ways, the middle one reversed.
        let (rings, open) = join_rings(vec![vec![1, 2], vec![3, 2], vec![3, 4, 1]]);
        assert!(!open);
        assert_eq!(rings, vec![vec![1, 2, 3, 4, 1]]);
        // One way missing: nothing closes.
        let (rings, open) = join_rings(vec![vec![1, 2], vec![3, 4, 1]]);
        assert!(open && rings.is_empty());
        // Two rings from four ways in any order.
        let (rings, open) =
            join_rings(vec![vec![1, 2, 3], vec![10, 11, 12], vec![3, 1], vec![12, 10]]);
        assert!(!open);
        assert_eq!(rings.len(), 2);
    }

    const XML: &str = r#"<?xml version="1.0"?>
<osm version="0.6">
 <bounds minlat="60.0" minlon="25.0" maxlat="60.01" maxlon="25.01"/>
 <node id="1" lat="60.001" lon="25.001"/>
 <node id="2" lat="60.001" lon="25.002"/>
 <node id="3" lat="60.002" lon="25.002"/>
 <node id="4" lat="60.002" lon="25.001"/>
 <node id="5" lat="60.003" lon="25.003"/>
 <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="1"/><tag k="building" v="yes"/><tag k="height" v="12 m"/></way>
 <way id="11"><nd ref="1"/><nd ref="2"/><nd ref="5"/><tag k="building" v="yes"/></way>
 <way id="12"><nd ref="1"/><nd ref="2"/><nd ref="99"/><nd ref="1"/><tag k="building" v="yes"/></way>
 <way id="13"><nd ref="1"/><nd ref="2"/><nd ref="1"/><tag k="building" v="yes"/></way>
 <way id="14"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="1"/><tag k="building" v="no"/></way>
 <way id="20"><nd ref="1"/><nd ref="2"/><nd ref="3"/></way>
 <way id="21"><nd ref="1"/><nd ref="4"/><nd ref="3"/></way>
 <relation id="30"><member type="way" ref="20" role="outer"/><member type="way" ref="21" role="outer"/>
  <tag k="type" v="multipolygon"/><tag k="building" v="yes"/><tag k="building:levels" v="2"/></relation>
 <relation id="31"><member type="way" ref="20" role="outer"/><member type="way" ref="77" role="outer"/>
  <tag k="type" v="multipolygon"/><tag k="building" v="yes"/></relation>
</osm>"#;

    #[test]
    fn osm_xml_ways_and_relations_with_reasons() {
        let b = parse_osm_xml(XML.as_bytes()).unwrap();
        assert_eq!((b.ways, b.relations, b.read()), (4, 2, 6), "building=no is not a building");
        let ids: Vec<&str> = b.footprints.iter().map(|f| f.id.as_str()).collect();
        assert_eq!(ids, ["way/10", "relation/30"]);
        assert_eq!(b.footprints[0].height, Some(12.0));
        assert_eq!(b.footprints[1].height, Some(6.0));
        assert_eq!(b.footprints[1].outers[0].len(), 4);
        let dropped: Vec<(&str, Dropped)> =
            b.dropped.iter().map(|(i, r)| (i.as_str(), *r)).collect();
        assert_eq!(
            dropped,
            [
                ("way/11", Dropped::UnclosedWay),
                ("way/12", Dropped::MissingNodes),
                ("way/13", Dropped::DegenerateRing),
                ("relation/31", Dropped::MissingNodes),
            ]
        );
        let e = b.extent.unwrap();
        assert_eq!((e.min_x, e.max_y), (25.0, 60.01));
    }

    #[test]
    fn geojson_polygons_and_multipolygons() {
        let text = r#"{"type":"FeatureCollection","features":[
          {"type":"Feature","id":"way/5","properties":{"height":"9"},"geometry":{"type":"Polygon","coordinates":[[[0,0],[1,0],[1,1],[0,0]]]}},
          {"type":"Feature","properties":{},"geometry":{"type":"MultiPolygon","coordinates":[[[[2,2],[3,2],[3,3],[2,2]]],[[[4,4],[5,4],[5,5],[4,4]]]]}},
          {"type":"Feature","properties":{},"geometry":{"type":"Point","coordinates":[0,0]}},
          {"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[0,0],[1,1],[0,0]]]}}]}"#;
        let b = parse_geojson_buildings(text.as_bytes()).unwrap();
        assert_eq!(b.read(), 3);
        assert_eq!(b.footprints.len(), 2);
        assert_eq!(b.footprints[0].id, "way/5");
        assert_eq!(b.footprints[0].height, Some(9.0));
        assert_eq!(b.footprints[1].outers.len(), 2);
        assert_eq!(b.dropped, vec![("feature/3".to_string(), Dropped::DegenerateRing)]);
        assert!(parse_geojson_buildings(b"[1,2]").is_err());
    }
}
