//! The map of a single flight: [`MapData`] (what it shows, from a
//! readings GeoJSON file or from a planned flight with
//! [`MapData::of_flight`]), its [`layout`] on the canvas and the SVG
//! document [`svg`] draws: the confinement area with the named buildings,
//! the flight with its start and end, the sensors, a legend and a title.

use std::fmt::Write as _;

use chrono::{Datelike, NaiveDate};
use serde_json::Value;

use super::marks::{
    area_key, background, batteries_phrase, canvas_points, escape, halo_text, legend_box,
    legend_heading, long_date, map_frame, marker, n, svg_open, Layout, SensorMark, Symbol,
    BAND_COLOURS, BUILDING_FILL, LOW_BATTERY_COLOUR, MARKER_R, NOT_VISITED_COLOUR, PAD,
    PATH_COLOUR, TITLE_H,
};
use crate::error::Error;
use crate::flight::Flight;
use crate::geometry::{Point, Rect};
use crate::world::{NoFlyZone, Reading, World, CONFINEMENT, LOW_BATTERY};

/// Everything a map shows.
#[derive(Clone, Debug)]
pub struct MapData {
    /// The sensors, in the order of the readings file.
    pub sensors: Vec<SensorMark>,
    /// The flight: the start, then the position after every move (empty
    /// when the file has no flight line).
    pub path: Vec<Point>,
    /// The no-fly buildings.
    pub zones: Vec<NoFlyZone>,
    /// The confinement area.
    pub area: Rect,
    /// The day, if known.
    pub date: Option<NaiveDate>,
    /// The proven lower bound on the moves, if known.
    pub lower_bound: Option<usize>,
}

fn bad(what: &str, reason: impl Into<String>) -> Error {
    Error::BadData { location: what.to_string(), reason: reason.into() }
}

fn coords(v: &Value, what: &str) -> Result<Point, Error> {
    let pair = v
        .as_array()
        .filter(|a| a.len() >= 2)
        .ok_or_else(|| bad(what, "a position is not an array [longitude, latitude]".to_string()))?;
    let x = pair[0].as_f64();
    let y = pair[1].as_f64();
    match (x, y) {
        (Some(x), Some(y)) if x.is_finite() && y.is_finite() => Ok(Point::new(x, y)),
        _ => Err(bad(what, "a position is not two finite numbers")),
    }
}

fn valid_colour(c: &str) -> bool {
    c.len() == 7 && c.starts_with('#') && c[1..].chars().all(|ch| ch.is_ascii_hexdigit())
}

impl MapData {
    /// Parses a readings GeoJSON text (`what` names it in errors): one Point
    /// per sensor with `location`, `rgb-string` and an optional
    /// `marker-symbol`, and at most one LineString, the flight.
    pub fn from_readings(text: &str, what: &str, zones: Vec<NoFlyZone>) -> Result<MapData, Error> {
        let doc: Value =
            serde_json::from_str(text).map_err(|e| bad(what, format!("not valid JSON: {e}")))?;
        if doc.get("type").and_then(Value::as_str) != Some("FeatureCollection") {
            return Err(bad(what, "not a GeoJSON FeatureCollection"));
        }
        let features = doc
            .get("features")
            .and_then(Value::as_array)
            .ok_or_else(|| bad(what, "the FeatureCollection has no features array"))?;
        let mut sensors = Vec::new();
        let mut path: Option<Vec<Point>> = None;
        for (i, f) in features.iter().enumerate() {
            let here = format!("{what}: feature {}", i + 1);
            let geometry = f.get("geometry").ok_or_else(|| bad(&here, "no geometry"))?;
            let props = f.get("properties");
            let prop = |name: &str| props.and_then(|p| p.get(name)).and_then(Value::as_str);
            match geometry.get("type").and_then(Value::as_str) {
                Some("Point") => {
                    let position =
                        coords(geometry.get("coordinates").unwrap_or(&Value::Null), &here)?;
                    let location = prop("location")
                        .ok_or_else(|| bad(&here, "a Point without a location property"))?;
                    let colour = prop("rgb-string")
                        .or_else(|| prop("marker-color"))
                        .ok_or_else(|| bad(&here, format!("{location} has no rgb-string")))?;
                    if !valid_colour(colour) {
                        return Err(bad(
                            &here,
                            format!("{location}: rgb-string {colour:?} is not #rrggbb"),
                        ));
                    }
                    let symbol = match prop("marker-symbol") {
                        None => None,
                        Some(s) => Some(Symbol::from_name(s).ok_or_else(|| {
                            bad(&here, format!("{location}: unknown marker-symbol {s:?}"))
                        })?),
                    };
                    sensors.push(SensorMark {
                        location: location.to_string(),
                        position,
                        colour: colour.to_ascii_lowercase(),
                        symbol,
                        battery: None,
                        reading: None,
                        read_at: None,
                    });
                }
                Some("LineString") => {
                    if path.is_some() {
                        return Err(bad(&here, "more than one LineString"));
                    }
                    let pts = geometry
                        .get("coordinates")
                        .and_then(Value::as_array)
                        .ok_or_else(|| bad(&here, "a LineString without coordinates"))?;
                    path = Some(pts.iter().map(|p| coords(p, &here)).collect::<Result<_, _>>()?);
                }
                other => {
                    return Err(bad(
                        &here,
                        format!("unexpected geometry type {}", other.unwrap_or("(none)")),
                    ))
                }
            }
        }
        Ok(MapData {
            sensors,
            path: path.unwrap_or_default(),
            zones,
            area: CONFINEMENT,
            date: None,
            lower_bound: None,
        })
    }

    /// The map of a planned flight: its readings file (`readings`, the
    /// bytes of `readings-DD-MM-YYYY.geojson` for `date`), with the day's
    /// batteries and readings, the move of every read and the lower bound.
    pub fn of_flight(
        readings: &[u8],
        date: NaiveDate,
        world: &World,
        flight: &Flight,
        lower_bound: Option<usize>,
    ) -> Result<MapData, Error> {
        let text = std::str::from_utf8(readings)
            .map_err(|_| bad("readings", "the readings file is not UTF-8"))?;
        let name = crate::report::readings_name(date);
        let mut map = MapData::from_readings(text, &name, world.zones().to_vec())?;
        map.area = world.area().bbox();
        map.date = Some(date);
        map.lower_bound = lower_bound;
        map.add_day(world);
        map.add_reads(flight, world);
        Ok(map)
    }

    /// Fills in battery and reading from the day's data, matching sensors
    /// by address; returns how many sensors were matched.
    pub fn add_day(&mut self, world: &World) -> usize {
        let mut matched = 0;
        for s in &mut self.sensors {
            if let Some(i) = world.sensor_index(&s.location) {
                let w = &world.sensors()[i];
                s.battery = Some(w.battery);
                s.reading = Some(match &w.reading {
                    Reading::Value(v) => format!("{v}"),
                    Reading::Missing(t) => t.clone(),
                });
                matched += 1;
            }
        }
        matched
    }

    fn add_reads(&mut self, flight: &Flight, world: &World) {
        for (k, m) in flight.moves().iter().enumerate() {
            if let Some(i) = m.read {
                let loc = &world.sensors()[i].location;
                if let Some(s) = self.sensors.iter_mut().find(|s| &s.location == loc) {
                    s.read_at = Some(k + 1);
                }
            }
        }
    }

    /// Fills in the move of every read from a flightpath log
    /// (`n,lng,lat,heading,lng,lat,location` lines); returns how many reads
    /// were matched. Lines that do not parse are ignored.
    pub fn add_flightpath(&mut self, text: &str) -> usize {
        let mut matched = 0;
        for line in text.lines() {
            let fields: Vec<&str> = line.trim_end_matches('\r').split(',').collect();
            let (Some(n), Some(loc)) = (fields.first(), fields.get(6)) else { continue };
            let Ok(n) = n.parse::<usize>() else { continue };
            if *loc == "null" {
                continue;
            }
            if let Some(s) = self.sensors.iter_mut().find(|s| s.location == *loc) {
                s.read_at = Some(n);
                matched += 1;
            }
        }
        matched
    }

    /// Moves flown.
    pub fn moves(&self) -> usize {
        self.path.len().saturating_sub(1)
    }

    /// Sensors visited (with a symbol).
    pub fn sensors_read(&self) -> usize {
        self.sensors.iter().filter(|s| s.visited()).count()
    }

    /// Visited sensors marked with a cross whose battery is low or unknown:
    /// the ones someone should go to.
    pub fn battery_list(&self) -> Vec<&SensorMark> {
        self.sensors
            .iter()
            .filter(|s| {
                s.symbol == Some(Symbol::Cross) && s.battery.is_none_or(|b| b < LOW_BATTERY)
            })
            .collect()
    }

    /// Did the flight end strictly within 0.0003 of its start?
    pub fn returned(&self) -> bool {
        match (self.path.first(), self.path.last()) {
            (Some(a), Some(b)) if self.path.len() > 1 => a.dist(*b) < crate::world::RETURN_RANGE,
            _ => false,
        }
    }
}

/// Default width of a PNG map in pixels (one pixel per SVG unit).
pub const DEFAULT_WIDTH: u32 = 1520;

/// `map-DD-MM-YYYY.png`, the picture written beside the reports.
pub fn map_name(date: NaiveDate) -> String {
    format!("map-{:02}-{:02}-{:04}.png", date.day(), date.month(), date.year())
}

/// The date in a file name of the form `…-DD-MM-YYYY.ext` (for example
/// `readings-15-06-2021.geojson`).
pub fn date_from_file_name(name: &str) -> Option<NaiveDate> {
    let stem = name.rsplit(['/', '\\']).next()?;
    let stem = stem.split('.').next()?;
    let parts: Vec<&str> = stem.rsplitn(4, '-').collect();
    if parts.len() < 3 {
        return None;
    }
    let (y, m, d) = (parts[0], parts[1], parts[2]);
    if y.len() != 4 || m.len() != 2 || d.len() != 2 {
        return None;
    }
    NaiveDate::from_ymd_opt(y.parse().ok()?, m.parse().ok()?, d.parse().ok()?)
}

/// How a map is drawn.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Draw the legend beside the map.
    pub legend: bool,
    /// Replace the generated title.
    pub title: Option<String>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions { legend: true, title: None }
    }
}

const FOOT_H: f64 = 34.0;

const LEGEND_W: f64 = 288.0;

const MAP_W: f64 = 1160.0;

/// Height of the legend box.
const LEGEND_H: f64 = 533.0;

/// Room around the confinement area so that markers at its edge show.
const VIEW_MARGIN: f64 = 0.00009;

/// The layout of `map` drawn with `opts`.
pub fn layout(map: &MapData, opts: &RenderOptions) -> Layout {
    let a = map.area;
    let mut view = Rect {
        min_x: a.min_x - VIEW_MARGIN,
        min_y: a.min_y - VIEW_MARGIN,
        max_x: a.max_x + VIEW_MARGIN,
        max_y: a.max_y + VIEW_MARGIN,
    };
    // Widen the view for points a little outside the area; points far away
    // (a sensor on the wrong side of town) would shrink the map to nothing.
    let near = |p: &Point| {
        p.x > a.min_x - a.width()
            && p.x < a.max_x + a.width()
            && p.y > a.min_y - a.height()
            && p.y < a.max_y + a.height()
    };
    for p in map.sensors.iter().map(|s| &s.position).chain(&map.path).filter(|p| near(p)) {
        view.min_x = view.min_x.min(p.x - VIEW_MARGIN);
        view.max_x = view.max_x.max(p.x + VIEW_MARGIN);
        view.min_y = view.min_y.min(p.y - VIEW_MARGIN);
        view.max_y = view.max_y.max(p.y + VIEW_MARGIN);
    }
    let scale = MAP_W / view.width();
    let map_h = view.height() * scale;
    let legend_w = if opts.legend { LEGEND_W + PAD } else { 0.0 };
    let height = TITLE_H + map_h.max(if opts.legend { LEGEND_H } else { 0.0 }) + FOOT_H;
    Layout {
        view,
        scale,
        x_scale: scale,
        map_x: PAD,
        map_y: TITLE_H,
        map_w: MAP_W,
        map_h,
        width: PAD + MAP_W + legend_w + PAD,
        height: height.ceil(),
    }
}

/// The title and subtitle lines of `map`.
pub fn titles(map: &MapData) -> (String, String) {
    let title = match map.date {
        Some(d) => format!("Air-quality drone flight, {}", long_date(d)),
        None => "Air-quality drone flight".to_string(),
    };
    let mut parts = Vec::new();
    let moves = map.moves();
    parts.push(match map.lower_bound {
        Some(b) => format!("{moves} moves (lower bound {b})"),
        None => format!("{moves} moves"),
    });
    parts.push(format!("{} of {} sensors read", map.sensors_read(), map.sensors.len()));
    let low = map.battery_list().len();
    parts.push(batteries_phrase(low));
    if let Some(p) = map.path.first() {
        parts.push(format!("start {:.6}, {:.6}", p.y, p.x));
    }
    if !map.path.is_empty() {
        parts.push(if map.returned() { "returned to start" } else { "did NOT return" }.into());
    }
    (title, parts.join("  ·  "))
}

/// The start: a ring with a white halo, open in the middle so that what
/// is under it still shows.
fn start_mark(out: &mut String, x: f64, y: f64) {
    let _ = write!(
        out,
        r##"<circle cx="{x}" cy="{y}" r="9" fill="none" stroke="#fff" stroke-width="6"/><circle cx="{x}" cy="{y}" r="9" fill="none" stroke="{PATH_COLOUR}" stroke-width="3.5"/>"##,
        x = n(x),
        y = n(y)
    );
}

/// The end: a square frame with a white halo.
fn end_mark(out: &mut String, x: f64, y: f64) {
    let _ = write!(
        out,
        r##"<rect x="{x}" y="{y}" width="16" height="16" fill="none" stroke="#fff" stroke-width="6"/><rect x="{x}" y="{y}" width="16" height="16" fill="none" stroke="{PATH_COLOUR}" stroke-width="3"/>"##,
        x = n(x - 8.0),
        y = n(y - 8.0)
    );
}

/// Where to put a 13 px bold label for the point (x, y): the first of
/// eight places around it that covers the fewest obstacles (circles
/// x, y, r). Returns the text position, its anchor and circles covering
/// the label, to avoid in later labels.
fn place_label(
    x: f64,
    y: f64,
    text: &str,
    obstacles: &[(f64, f64, f64)],
    frame: (f64, f64, f64, f64),
) -> (f64, f64, &'static str, Vec<(f64, f64, f64)>) {
    let w = 9.0 * text.chars().count() as f64;
    let h = 13.0;
    let candidates = [
        (x + 13.0, y - 8.0, "start"),
        (x - 13.0, y - 8.0, "end"),
        (x + 13.0, y + 18.0, "start"),
        (x - 13.0, y + 18.0, "end"),
        (x, y - 15.0, "middle"),
        (x, y + 26.0, "middle"),
        (x + 15.0, y + 5.0, "start"),
        (x - 15.0, y + 5.0, "end"),
    ];
    let boxed = |(tx, ty, anchor): (f64, f64, &str)| {
        let left = match anchor {
            "start" => tx,
            "end" => tx - w,
            _ => tx - w / 2.0,
        };
        (left, ty - h + 2.0, left + w, ty + 2.0)
    };
    let cost = |c: (f64, f64, &str)| {
        let (x0, y0, x1, y1) = boxed(c);
        let outside = x0 < frame.0 || y0 < frame.1 || x1 > frame.2 || y1 > frame.3;
        let outside = if outside { 1e6 } else { 0.0 };
        outside
            + obstacles
                .iter()
                .filter(|&&(cx, cy, r)| {
                    let dx = cx - cx.clamp(x0, x1);
                    let dy = cy - cy.clamp(y0, y1);
                    dx * dx + dy * dy < r * r
                })
                .map(|&(_, _, r)| r)
                .sum::<f64>()
    };
    let mut best = candidates[0];
    let mut best_cost = f64::INFINITY;
    for c in candidates {
        let k = cost(c);
        if k < best_cost {
            best = c;
            best_cost = k;
        }
    }
    let (x0, y0, x1, y1) = boxed(best);
    let cy = 0.5 * (y0 + y1);
    let cover = (0..=4).map(|i| (x0 + (x1 - x0) * f64::from(i) / 4.0, cy, 0.5 * h + 3.0)).collect();
    (best.0, best.1, best.2, cover)
}

/// The centroid of a ring (its vertex mean if it has no area).
fn centroid(ring: &[Point]) -> Point {
    let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 0..ring.len() {
        let (p, q) = (ring[i], ring[(i + 1) % ring.len()]);
        let cross = p.x * q.y - q.x * p.y;
        a2 += cross;
        cx += (p.x + q.x) * cross;
        cy += (p.y + q.y) * cross;
    }
    if a2.abs() < 1e-30 {
        let k = ring.len().max(1) as f64;
        return Point::new(
            ring.iter().map(|p| p.x).sum::<f64>() / k,
            ring.iter().map(|p| p.y).sum::<f64>() / k,
        );
    }
    Point::new(cx / (3.0 * a2), cy / (3.0 * a2))
}

/// A point well inside a zone for its label: the centroid if it is inside,
/// else the middle of the longest horizontal run through the centroid.
fn label_point(zone: &NoFlyZone) -> Point {
    let ring = zone.polygon.vertices();
    let c = centroid(ring);
    if zone.polygon.contains_interior(c) {
        return c;
    }
    let mut xs: Vec<f64> = Vec::new();
    for i in 0..ring.len() {
        let (p, q) = (ring[i], ring[(i + 1) % ring.len()]);
        if (p.y <= c.y) != (q.y <= c.y) {
            xs.push(p.x + (c.y - p.y) / (q.y - p.y) * (q.x - p.x));
        }
    }
    xs.sort_by(f64::total_cmp);
    xs.chunks(2)
        .filter(|w| w.len() == 2)
        .max_by(|a, b| (a[1] - a[0]).total_cmp(&(b[1] - b[0])))
        .map_or(c, |w| Point::new(0.5 * (w[0] + w[1]), c.y))
}

/// Splits a long name into two lines at the space nearest its middle.
fn label_lines(name: &str) -> Vec<String> {
    let name = name.trim();
    if name.chars().count() <= 12 {
        return vec![name.to_string()];
    }
    let mid = name.len() / 2;
    let best = name
        .char_indices()
        .filter(|(_, c)| *c == ' ')
        .min_by_key(|(i, _)| i.abs_diff(mid))
        .map(|(i, _)| i);
    match best {
        Some(i) => vec![name[..i].to_string(), name[i + 1..].to_string()],
        None => vec![name.to_string()],
    }
}

/// The map of `map` as a standalone SVG document.
///
/// Elements the viewer relies on: `#flight-path` (the polyline), `.sensor`
/// groups with `data-i` (index into `map.sensors`), `#overlay` (an empty
/// group on top).
pub fn svg(map: &MapData, opts: &RenderOptions) -> String {
    let l = layout(map, opts);
    let mut s = String::with_capacity(32 * 1024);
    let (title, subtitle) = titles(map);
    let title = opts.title.clone().unwrap_or(title);
    svg_open(&mut s, &l, &title);
    background(&mut s, &l);

    // Title.
    let _ = write!(
        s,
        r##"<text x="{}" y="34" font-size="25" font-weight="bold" fill="#1b2330">{}</text>"##,
        n(PAD),
        escape(&title)
    );
    let _ = write!(
        s,
        r##"<text x="{}" y="60" font-size="16" fill="#3c4656">{}</text>"##,
        n(PAD),
        escape(&subtitle)
    );

    // The map, clipped to its frame: surroundings, then the confinement area.
    map_frame(&mut s, &l);
    let (ax, ay) = l.to_canvas(Point::new(map.area.min_x, map.area.max_y));
    let (bx, by) = l.to_canvas(Point::new(map.area.max_x, map.area.min_y));
    let _ = write!(
        s,
        r##"<rect id="confinement" x="{}" y="{}" width="{}" height="{}" fill="#fbfbf7" stroke="#7a8291" stroke-width="1.5" stroke-dasharray="7 5"/>"##,
        n(ax),
        n(ay),
        n(bx - ax),
        n(by - ay)
    );
    halo_text(&mut s, ax + 8.0, ay + 18.0, 12.0, "normal", "start", "confinement area");

    // Buildings.
    s.push_str(r#"<g id="buildings">"#);
    for z in &map.zones {
        let mut d = String::new();
        for (i, p) in z.polygon.vertices().iter().enumerate() {
            let (x, y) = l.to_canvas(*p);
            let _ = write!(d, "{}{} {}", if i == 0 { "M" } else { "L" }, n(x), n(y));
        }
        d.push('Z');
        let _ = write!(
            s,
            r##"<path class="building" d="{d}" fill="{BUILDING_FILL}" stroke="#5a6374" stroke-width="1.6" stroke-linejoin="round"><title>{} (no-fly zone)</title></path>"##,
            escape(&z.name)
        );
    }
    s.push_str("</g>");

    // The flight.
    if map.path.len() > 1 {
        let pts = canvas_points(&map.path, &l);
        let _ = write!(
            s,
            r##"<polyline id="flight-path" points="{}" fill="none" stroke="{PATH_COLOUR}" stroke-width="2.4" stroke-linejoin="round" stroke-linecap="round" stroke-opacity="0.9"/>"##,
            pts
        );
        // A dot where every move ends.
        s.push_str(&format!(r##"<g id="move-ends" fill="{PATH_COLOUR}">"##));
        for p in &map.path[1..] {
            let (x, y) = l.to_canvas(*p);
            let _ = write!(s, r#"<circle cx="{}" cy="{}" r="2.2"/>"#, n(x), n(y));
        }
        s.push_str("</g>");
        // Direction arrows on every third move.
        s.push_str(r##"<g id="arrows" fill="none" stroke="#1e4fb3" stroke-width="2" stroke-linecap="round" stroke-linejoin="round">"##);
        for k in (1..map.path.len()).filter(|k| k % 3 == 2) {
            let (x0, y0) = l.to_canvas(map.path[k - 1]);
            let (x1, y1) = l.to_canvas(map.path[k]);
            let angle = (y1 - y0).atan2(x1 - x0).to_degrees();
            let _ = write!(
                s,
                r#"<path d="M-4 -4.5L1.5 0L-4 4.5" transform="translate({} {}) rotate({})"/>"#,
                n(0.5 * (x0 + x1)),
                n(0.5 * (y0 + y1)),
                n(angle)
            );
        }
        s.push_str("</g>");
    } else if map.path.len() == 1 {
        let (x, y) = l.to_canvas(map.path[0]);
        let _ = write!(s, r#"<polyline id="flight-path" points="{},{}" fill="none"/>"#, n(x), n(y));
    }

    // Building names, under the markers but over the flight line.
    s.push_str(r#"<g id="building-names">"#);
    for z in &map.zones {
        let lines = label_lines(&z.name);
        // Keep the name on the map even when the building runs off it.
        let (x, y) = l.to_canvas(label_point(z));
        let x = x.clamp(l.map_x + 60.0, l.map_x + l.map_w - 60.0);
        let y = y.clamp(l.map_y + 20.0, l.map_y + l.map_h - 12.0);
        let top = y + 4.5 - 7.5 * (lines.len() as f64 - 1.0);
        for (i, line) in lines.iter().enumerate() {
            halo_text(&mut s, x, top + 15.0 * i as f64, 13.0, "bold", "middle", line);
        }
    }
    s.push_str("</g>");

    // Start and end, under the sensors so that no symbol is hidden.
    if let (Some(a), Some(b)) = (map.path.first(), map.path.last()) {
        let (sx, sy) = l.to_canvas(*a);
        let (ex, ey) = l.to_canvas(*b);
        s.push_str(r#"<g id="end">"#);
        end_mark(&mut s, ex, ey);
        s.push_str(r#"</g><g id="start">"#);
        start_mark(&mut s, sx, sy);
        s.push_str("</g>");
    }

    // Sensors.
    s.push_str(r#"<g id="sensors">"#);
    for (i, m) in map.sensors.iter().enumerate() {
        let (x, y) = l.to_canvas(m.position);
        let _ = write!(
            s,
            r#"<g class="sensor" data-i="{i}" data-location="{}"><title>{} – {}</title>"#,
            escape(&m.location),
            escape(&m.location),
            escape(&m.state())
        );
        marker(&mut s, x, y, MARKER_R, &m.colour, m.symbol);
        s.push_str("</g>");
    }
    s.push_str("</g>");

    // Labels for the start and the end, where they cover the least.
    if let (Some(a), Some(b)) = (map.path.first(), map.path.last()) {
        let (sx, sy) = l.to_canvas(*a);
        let (ex, ey) = l.to_canvas(*b);
        let mut obstacles: Vec<(f64, f64, f64)> = map
            .sensors
            .iter()
            .map(|m| {
                let (x, y) = l.to_canvas(m.position);
                (x, y, MARKER_R + 1.0)
            })
            .collect();
        for w in map.path.windows(2) {
            let (x0, y0) = l.to_canvas(w[0]);
            let (x1, y1) = l.to_canvas(w[1]);
            for t in [0.0, 0.25, 0.5, 0.75] {
                obstacles.push((x0 + t * (x1 - x0), y0 + t * (y1 - y0), 2.0));
            }
        }
        obstacles.push((sx, sy, 11.0));
        obstacles.push((ex, ey, 11.0));
        let mut labels = vec![(sx, sy, "START")];
        if map.path.len() > 1 {
            labels.push((ex, ey, "END"));
        }
        for (x, y, text) in labels {
            let frame =
                (l.map_x + 3.0, l.map_y + 3.0, l.map_x + l.map_w - 3.0, l.map_y + l.map_h - 3.0);
            let (tx, ty, anchor, boxed) = place_label(x, y, text, &obstacles, frame);
            obstacles.extend(boxed);
            halo_text(&mut s, tx, ty, 13.0, "bold", anchor, text);
        }
    }
    s.push_str(r#"<g id="overlay"/></g>"#);

    // Map frame, north arrow and scale bar.
    let _ = write!(
        s,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#8a909b" stroke-width="1"/>"##,
        n(l.map_x),
        n(l.map_y),
        n(l.map_w),
        n(l.map_h)
    );
    let (nx, ny) = (l.map_x + l.map_w - 22.0, l.map_y + 18.0);
    let _ = write!(
        s,
        r##"<g id="north"><path d="M{} {}l7 20l-7 -5l-7 5Z" fill="#3c4656"/>"##,
        n(nx),
        n(ny)
    );
    halo_text(&mut s, nx, ny + 36.0, 13.0, "bold", "middle", "N");
    s.push_str("</g>");
    let foot_y = l.map_y + l.map_h + 22.0;
    let bar = crate::world::MOVE_LENGTH * l.scale;
    let bx0 = l.map_x;
    let _ = write!(
        s,
        r##"<path d="M{} {}v6h{}v-6M{} {}v3" fill="none" stroke="#3c4656" stroke-width="1.5"/>"##,
        n(bx0),
        n(foot_y - 10.0),
        n(bar * 3.0),
        n(bx0 + bar),
        n(foot_y - 7.0),
    );
    let _ = write!(
        s,
        r##"<path d="M{} {}v3" fill="none" stroke="#3c4656" stroke-width="1.5"/>"##,
        n(bx0 + 2.0 * bar),
        n(foot_y - 7.0),
    );
    let _ = write!(
        s,
        r##"<text x="{}" y="{}" font-size="13" fill="#3c4656">3 moves (one move is 0.0003°)  ·  longitude east, latitude north, one degree the same length both ways</text>"##,
        n(bx0 + bar * 3.0 + 10.0),
        n(foot_y - 3.0)
    );

    if opts.legend {
        legend(&mut s, &l);
    }
    s.push_str("</svg>\n");
    s
}

fn legend(out: &mut String, l: &Layout) {
    let x0 = l.map_x + l.map_w + PAD;
    let mut y = l.map_y;
    let mut body = String::new();
    let s = &mut body;
    let tx = x0 + 44.0;
    let mx = x0 + 22.0;
    let heading = |s: &mut String, y: f64, text: &str| legend_heading(s, x0, y, text);
    let small = |s: &mut String, y: f64, text: &str| {
        let _ = write!(
            s,
            r##"<text x="{}" y="{}" font-size="12" fill="#5b6574">{text}</text>"##,
            n(tx),
            n(y + 20.0)
        );
    };
    let label = |s: &mut String, y: f64, text: &str, small: Option<&str>| {
        let _ = write!(
            s,
            r##"<text x="{}" y="{}" font-size="14" fill="#222831">{}"##,
            n(tx),
            n(y + 5.0),
            text
        );
        if let Some(small) = small {
            let _ = write!(s, r##"<tspan dx="8" fill="#5b6574" font-size="12">{small}</tspan>"##);
        }
        s.push_str("</text>");
    };
    y += 26.0;
    heading(s, y, "Sensor reading");
    y += 10.0;
    let words = ["lowest", "", "", "", "", "", "", "highest"];
    for (i, c) in BAND_COLOURS.iter().enumerate() {
        y += 25.0;
        let sym = if i < 4 { Symbol::Lighthouse } else { Symbol::Danger };
        marker(s, mx, y, MARKER_R, c, Some(sym));
        let text = format!("{} – {}", i * 32, i * 32 + 32);
        let small = match words[i] {
            "" => None,
            w => Some(w),
        };
        label(s, y, &text, small);
    }
    y += 31.0;
    marker(s, mx, y, MARKER_R, LOW_BATTERY_COLOUR, Some(Symbol::Cross));
    label(s, y, "Battery below 10 %", None);
    small(s, y, "replace it; reading discarded");
    y += 40.0;
    marker(s, mx, y, MARKER_R, NOT_VISITED_COLOUR, None);
    label(s, y, "Not visited", None);
    y += 38.0;
    heading(s, y, "Map");
    y += 30.0;
    let _ = write!(
        s,
        r##"<path d="M{} {}h22v15h-22Z" fill="{BUILDING_FILL}" stroke="#5a6374" stroke-width="1.6"/>"##,
        n(mx - 11.0),
        n(y - 7.5)
    );
    label(s, y, "No-fly building", None);
    y += 28.0;
    let _ = write!(
        s,
        r##"<path d="M{} {}h24" stroke="{PATH_COLOUR}" stroke-width="2.4"/><path d="M-4 -4.5L1.5 0L-4 4.5" transform="translate({} {})" fill="none" stroke="{PATH_COLOUR}" stroke-width="2" stroke-linecap="round" stroke-linejoin="round"/>"##,
        n(mx - 12.0),
        n(y),
        n(mx + 1.0),
        n(y)
    );
    label(s, y, "Flight path", None);
    small(s, y, "arrows every third move");
    y += 40.0;
    start_mark(s, mx, y);
    label(s, y, "Start", None);
    y += 28.0;
    end_mark(s, mx, y);
    label(s, y, "End", None);
    small(s, y, "within 0.0003° of the start");
    y += 40.0;
    area_key(s, mx, y);
    label(s, y, "Confinement area", None);
    legend_box(out, x0, l.map_y, LEGEND_W, LEGEND_H, &body);
    debug_assert!(
        (y + 22.0 - l.map_y - LEGEND_H).abs() < 1e-9,
        "LEGEND_H is {}",
        y + 22.0 - l.map_y
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_come_from_file_names() {
        let d = NaiveDate::from_ymd_opt(2021, 6, 15).unwrap();
        assert_eq!(date_from_file_name("readings-15-06-2021.geojson"), Some(d));
        assert_eq!(date_from_file_name("/x/y/readings-15-06-2021.geojson"), Some(d));
        assert_eq!(date_from_file_name("map-15-06-2021.png"), Some(d));
        assert_eq!(date_from_file_name("readings.geojson"), None);
        assert_eq!(date_from_file_name("readings-31-02-2021.geojson"), None);
        assert_eq!(map_name(d), "map-15-06-2021.png");
    }

    #[test]
    fn long_names_are_split_near_the_middle() {
        assert_eq!(label_lines("Informatics Forum"), vec!["Informatics", "Forum"]);
        assert_eq!(label_lines("David Hume Tower"), vec!["David Hume", "Tower"]);
        assert_eq!(label_lines("Glass Cube"), vec!["Glass Cube"]);
    }

    #[test]
    fn bad_readings_files_are_refused_with_a_reason() {
        let cases = [
            ("{", "not valid JSON"),
            (r#"{"type":"Feature"}"#, "not a GeoJSON FeatureCollection"),
            (
                r##"{"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":"Point","coordinates":[1,2]},"properties":{"location":"a.b.c","rgb-string":"red"}}]}"##,
                "is not #rrggbb",
            ),
            (
                r##"{"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":"Point","coordinates":[1,2]},"properties":{"location":"a.b.c","rgb-string":"#aaaaaa","marker-symbol":"rocket"}}]}"##,
                "unknown marker-symbol",
            ),
            (
                r##"{"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":"Polygon","coordinates":[]},"properties":{}}]}"##,
                "unexpected geometry type Polygon",
            ),
        ];
        for (text, want) in cases {
            let err = MapData::from_readings(text, "r.geojson", vec![]).unwrap_err().to_string();
            assert!(err.contains(want), "{text}: {err}");
        }
    }
}
