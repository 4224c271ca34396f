//! The map of a fleet day: the area, the zones, the depots, every sortie in
//! its own colour with its number at its depot, the sensors in their
//! marker colours and symbols (grey with a dashed ring when unreachable),
//! a legend and a title with the date, sorties, total moves and the lower
//! bound. The same drawing primitives as a single flight's map (markers,
//! glyphs, halo text, number formatting, the layout's plane) are used, so a
//! sensor looks the same on both.
//!
//! # Scale
//!
//! The map is `1400·√(n/400)` units wide for n sensors (1,400 to 4,800), so
//! a city of the example's density keeps about 60 units between sensors at
//! 400 and about 40 at 10,000; markers are 0.14 of the mean spacing
//! (3.5 to 8 units) and sortie lines a third of that. Sortie colours come
//! from the Okabe–Ito colour-blind-safe palette, cycled with four dash
//! patterns (32 distinct styles); every sortie's number is a badge at its
//! depot, placed in the sortie's direction and pushed out along a spiral
//! until it overlaps no other badge or depot mark, with a leader line when
//! it had to move away.
//!
//! Elements the viewer relies on: `.sortie` polylines with `data-sortie`
//! (the number) and id `sortie-K`, `.sensor` groups with `data-i` (index
//! into [`DayMap::sensors`]), `#badges`, `#overlay` (an empty group on top).

use std::fmt::Write as _;

use super::marks::{
    area_key, background, batteries_phrase, canvas_points, escape, glyph, halo_text, legend_box,
    legend_heading, long_date, map_frame, marker, n, svg_open, Layout, SensorMark, Symbol,
    BAND_COLOURS, BUILDING_FILL, LOW_BATTERY_COLOUR, MARKER_R, NOT_VISITED_COLOUR, PAD, TITLE_H,
};
use crate::dayplan::DayPlan;
use crate::geometry::{Point, Rect};
use crate::stats::{self, Projection};
use crate::world::{Reading, World};

/// The sortie colours: the Okabe–Ito palette (Okabe & Ito 2008), ordered
/// so that neighbours differ most and the weak yellow comes last.
pub const SORTIE_COLOURS: [&str; 8] =
    ["#0072b2", "#e69f00", "#009e73", "#d55e00", "#cc79a7", "#56b4e9", "#000000", "#f0e442"];
/// The dash patterns that cycle with the colours (`stroke-dasharray` in
/// multiples of the line width; empty is solid).
pub const SORTIE_DASHES: [&str; 4] = ["", "4 2", "1 2", "6 2 1 2"];

/// The colour of sortie `number` (1-based).
pub fn sortie_colour(number: usize) -> &'static str {
    SORTIE_COLOURS[(number.max(1) - 1) % SORTIE_COLOURS.len()]
}

/// The dash pattern index of sortie `number` (1-based).
pub fn sortie_dash(number: usize) -> usize {
    (number.max(1) - 1) / SORTIE_COLOURS.len() % SORTIE_DASHES.len()
}

/// One sortie as the map shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct SortieTrack {
    /// Its number.
    pub number: usize,
    /// Index into [`DayMap::depots`].
    pub depot: usize,
    /// The depot, then the position after every move.
    pub path: Vec<Point>,
    /// Sensors read.
    pub reads: usize,
    /// Horizontal length in metres.
    pub metres: f64,
    /// Seconds in the air at the map's speed.
    pub seconds: f64,
}

/// Everything the day's map (and the day viewer) shows.
#[derive(Clone, Debug)]
pub struct DayMap {
    /// The title line.
    pub title: String,
    /// The line under it.
    pub subtitle: String,
    /// Every sensor of the world, in world order; `read_at` is the move of
    /// its sortie after which it is read.
    pub sensors: Vec<SensorMark>,
    /// The number of the sortie that reads each sensor.
    pub read_by: Vec<Option<usize>>,
    /// Is each sensor listed as unreachable?
    pub unreachable: Vec<bool>,
    /// The sorties, by number.
    pub sorties: Vec<SortieTrack>,
    /// Depot names and positions.
    pub depots: Vec<(String, Point)>,
    /// The zones: name and rings (outer first, then holes).
    pub zones: Vec<(String, Vec<Vec<Point>>)>,
    /// The area's outline.
    pub outline: Vec<Point>,
    /// The area's bounding box.
    pub bbox: Rect,
    /// The world's move length and read range.
    pub move_length: f64,
    /// The world's read range.
    pub read_range: f64,
    /// The speed behind the durations, m/s.
    pub speed_m_s: f64,
}

impl DayMap {
    /// The map of `day` over `world`, with durations at `speed_m_s`.
    pub fn new(day: &DayPlan, world: &World, speed_m_s: f64) -> DayMap {
        let n = world.sensors().len();
        let reads = day.read_by(n);
        let mut unreachable = vec![false; n];
        for &i in &day.unreachable {
            unreachable[i] = true;
        }
        let sensors: Vec<SensorMark> = world
            .sensors()
            .iter()
            .zip(&reads)
            .map(|(s, r)| {
                let m = s.marker(r.is_some());
                SensorMark {
                    location: s.location.clone(),
                    position: s.position,
                    colour: m.colour().to_string(),
                    symbol: m.symbol().and_then(Symbol::from_name),
                    battery: Some(s.battery),
                    reading: Some(match &s.reading {
                        Reading::Value(v) => format!("{v}"),
                        Reading::Missing(t) => t.clone(),
                    }),
                    read_at: r.map(|(_, m)| m),
                }
            })
            .collect();
        let projection = Projection::for_area(world.area().bbox());
        let sorties: Vec<SortieTrack> = day
            .sorties
            .iter()
            .map(|s| {
                let path = s.route.positions();
                let metres = stats::path_length_m(&path, projection);
                SortieTrack {
                    number: s.number,
                    depot: s.depot,
                    path,
                    reads: s.reads().len(),
                    metres,
                    seconds: stats::duration_s(metres, speed_m_s),
                }
            })
            .collect();
        let read = reads.iter().filter(|r| r.is_some()).count();
        let low = sensors.iter().zip(&reads).filter(|(s, r)| {
            r.is_some() && s.battery.is_some_and(|b| b < crate::world::LOW_BATTERY)
        });
        let low = low.count();
        let date = world
            .date()
            .and_then(|d| chrono::NaiveDate::parse_from_str(d, "%Y-%m-%d").ok())
            .map(long_date);
        let title = match (world.name(), date) {
            (Some(name), Some(d)) => format!("Fleet day: {name}, {d}"),
            (Some(name), None) => format!("Fleet day: {name}"),
            (None, Some(d)) => format!("Fleet day, {d}"),
            (None, None) => "Fleet day".to_string(),
        };
        let depots_used = {
            let mut v: Vec<usize> = day.sorties.iter().map(|s| s.depot).collect();
            v.sort_unstable();
            v.dedup();
            v.len()
        };
        let mut parts = vec![
            format!(
                "{} sorties from {} of {} depots",
                day.sorties.len(),
                depots_used,
                world.depots().len()
            ),
            match day.lower_bound {
                Some(b) => format!("{} moves (lower bound {b})", day.total_moves()),
                None => format!("{} moves", day.total_moves()),
            },
            format!("{read} of {n} sensors read"),
        ];
        if !day.unreachable.is_empty() {
            parts.push(format!("{} unreachable", day.unreachable.len()));
        }
        parts.push(batteries_phrase(low));
        DayMap {
            title,
            subtitle: parts.join("  ·  "),
            sensors,
            read_by: reads.iter().map(|r| r.map(|(k, _)| k)).collect(),
            unreachable,
            sorties,
            depots: world.depots().iter().map(|d| (d.name.clone(), d.position)).collect(),
            zones: world
                .zones()
                .iter()
                .map(|z| (z.name.clone(), z.polygon.rings().to_vec()))
                .collect(),
            outline: world.area().outline(),
            bbox: world.area().bbox(),
            move_length: world.rules().move_length(),
            read_range: world.rules().read_range(),
            speed_m_s,
        }
    }

    /// Canvas length of a degree of longitude over that of a degree of
    /// latitude: the cosine of the area's middle latitude (clamped, so a
    /// world near a pole still draws).
    pub fn aspect(&self) -> f64 {
        let lat = 0.5 * (self.bbox.min_y + self.bbox.max_y);
        lat.to_radians().cos().clamp(0.05, 1.0)
    }

    /// The marker radius, line width and layout of the drawing.
    pub fn layout(&self) -> DayLayout {
        let a = self.bbox;
        let margin = 0.3 * self.move_length;
        let mut view = Rect {
            min_x: a.min_x - margin,
            min_y: a.min_y - margin,
            max_x: a.max_x + margin,
            max_y: a.max_y + margin,
        };
        // Sensors a little outside the area are shown; far ones (on the
        // wrong side of the world) would shrink the map to nothing.
        let near = |p: &Point| {
            p.x > a.min_x - 0.25 * a.width()
                && p.x < a.max_x + 0.25 * a.width()
                && p.y > a.min_y - 0.25 * a.height()
                && p.y < a.max_y + 0.25 * a.height()
        };
        for p in self.sensors.iter().map(|s| &s.position).filter(|p| near(p)) {
            view.min_x = view.min_x.min(p.x - margin);
            view.max_x = view.max_x.max(p.x + margin);
            view.min_y = view.min_y.min(p.y - margin);
            view.max_y = view.max_y.max(p.y + margin);
        }
        let count = self.sensors.len().max(1) as f64;
        let map_w = (1400.0 * (count / 400.0).sqrt()).clamp(1400.0, 4800.0);
        // The local aspect: a degree of longitude is cos φ₀ of a degree of
        // latitude long at the area's middle latitude φ₀.
        let aspect = self.aspect();
        let scale = map_w / (view.width() * aspect);
        let map_h = view.height() * scale;
        let spacing = (map_w * map_h / count).sqrt();
        let marker_r = (0.14 * spacing).clamp(3.5, 8.0);
        let line_w = (marker_r / 3.0).clamp(1.2, 2.6);
        let legend_h = legend_height(self);
        let height = TITLE_H + map_h.max(legend_h) + FOOT_H;
        DayLayout {
            layout: Layout {
                view,
                scale,
                x_scale: scale * aspect,
                map_x: PAD,
                map_y: TITLE_H,
                map_w,
                map_h,
                width: (PAD + map_w + PAD + LEGEND_W + PAD).ceil(),
                height: height.ceil(),
            },
            marker_r,
            line_w,
        }
    }
}

/// The day map's layout: the canvas, the marker radius and the sortie
/// line width.
#[derive(Clone, Copy, Debug)]
pub struct DayLayout {
    /// Where things go.
    pub layout: Layout,
    /// Sensor marker radius.
    pub marker_r: f64,
    /// Sortie line width.
    pub line_w: f64,
}

const LEGEND_W: f64 = 300.0;
const FOOT_H: f64 = 34.0;
/// Sorties listed one by one in the legend up to this many.
const LEGEND_SORTIES: usize = 12;

fn dash_attr(number: usize, w: f64) -> String {
    let pattern = SORTIE_DASHES[sortie_dash(number)];
    if pattern.is_empty() {
        return String::new();
    }
    let scaled: Vec<String> =
        pattern.split(' ').map(|v| n(v.parse::<f64>().unwrap_or(1.0) * w)).collect();
    format!(r#" stroke-dasharray="{}""#, scaled.join(" "))
}

/// The glyphs, defined once (`#glyph-lighthouse`, …) for [`shared_marker`].
fn glyph_defs(out: &mut String) {
    out.push_str("<defs>");
    for sym in [Symbol::Lighthouse, Symbol::Danger, Symbol::Cross] {
        let _ = write!(out, r#"<g id="glyph-{}">{}</g>"#, sym.name(), glyph(Some(sym)));
    }
    out.push_str("</defs>");
}

/// A sensor marker as [`marker`] draws it, with its glyph by reference to
/// [`glyph_defs`] (a tenth of the bytes at 10,000 sensors).
fn shared_marker(out: &mut String, x: f64, y: f64, r: f64, colour: &str, symbol: Option<Symbol>) {
    let k = r / MARKER_R;
    let outline = if symbol.is_none() { "#6b6b6b" } else { "#222" };
    let _ = write!(
        out,
        r#"<g transform="translate({} {}) scale({})"><circle r="{}" fill="{}" stroke="{outline}" stroke-width="1.5"/>"#,
        n(x),
        n(y),
        n(k),
        n(MARKER_R),
        escape(colour),
    );
    if let Some(sym) = symbol {
        let _ = write!(out, r##"<use href="#glyph-{}"/>"##, sym.name());
    }
    out.push_str("</g>");
}

fn ring_path(d: &mut String, ring: &[Point], l: &Layout) {
    for (i, p) in ring.iter().enumerate() {
        let (x, y) = l.to_canvas(*p);
        let _ = write!(d, "{}{} {}", if i == 0 { "M" } else { "L" }, n(x), n(y));
    }
    d.push('Z');
}

/// A depot: a dark square with a white border.
fn depot_mark(out: &mut String, x: f64, y: f64, half: f64) {
    let _ = write!(
        out,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="#1b2330" stroke="#fff" stroke-width="2"/>"##,
        n(x - half),
        n(y - half),
        n(2.0 * half),
        n(2.0 * half)
    );
}

type Box4 = (f64, f64, f64, f64);

fn overlaps(a: Box4, b: Box4) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Badge boxes for every sortie: (sortie index, centre, box), placed in
/// the sortie's direction from its depot, pushed out until free.
fn place_badges(map: &DayMap, dl: &DayLayout) -> Vec<(usize, (f64, f64), Box4)> {
    let l = &dl.layout;
    let frame = (l.map_x + 2.0, l.map_y + 2.0, l.map_x + l.map_w - 2.0, l.map_y + l.map_h - 2.0);
    let mut taken: Vec<Box4> = Vec::new();
    let half = depot_half(dl);
    for (name, p) in &map.depots {
        let (x, y) = l.to_canvas(*p);
        taken.push((x - half - 1.0, y - half - 1.0, x + half + 1.0, y + half + 1.0));
        // The depot's name under it (11 px bold, about 7 px a character).
        let w = 7.0 * name.chars().count() as f64 + 6.0;
        taken.push((x - w / 2.0, y + half + 2.0, x + w / 2.0, y + half + 17.0));
    }
    let mut out = Vec::with_capacity(map.sorties.len());
    for (k, s) in map.sorties.iter().enumerate() {
        let (dx, dy) = l.to_canvas(map.depots[s.depot].1);
        let toward = s.path.get(s.path.len().min(4).saturating_sub(1)).copied();
        let theta = toward
            .map(|p| {
                let (x, y) = l.to_canvas(p);
                (y - dy).atan2(x - dx)
            })
            .filter(|t| t.is_finite())
            .unwrap_or(0.0);
        let digits = s.number.to_string().len() as f64;
        let (w, h) = (9.0 + 7.0 * digits, 15.0);
        let mut chosen = None;
        'search: for ring in 0..40 {
            let rho = half + 12.0 + 14.0 * ring as f64;
            for j in 0..24i32 {
                let step = f64::from(if j % 2 == 0 { j / 2 } else { -(j + 1) / 2 });
                let a = theta + step * std::f64::consts::PI / 12.0;
                let (cx, cy) = (dx + rho * a.cos(), dy + rho * a.sin());
                let b = (cx - w / 2.0, cy - h / 2.0, cx + w / 2.0, cy + h / 2.0);
                let inside = b.0 >= frame.0 && b.1 >= frame.1 && b.2 <= frame.2 && b.3 <= frame.3;
                if inside && !taken.iter().any(|t| overlaps(*t, b)) {
                    chosen = Some(((cx, cy), b));
                    break 'search;
                }
            }
        }
        // Nowhere free within 40 rings (hundreds of sorties on one depot):
        // the first ring in the sortie's direction.
        let (c, b) = chosen.unwrap_or_else(|| {
            let rho = half + 12.0;
            let (cx, cy) = (dx + rho * theta.cos(), dy + rho * theta.sin());
            ((cx, cy), (cx - w / 2.0, cy - h / 2.0, cx + w / 2.0, cy + h / 2.0))
        });
        taken.push(b);
        out.push((k, c, b));
    }
    out
}

fn depot_half(dl: &DayLayout) -> f64 {
    (dl.marker_r + 1.0).clamp(5.0, 8.0)
}

fn legend_height(map: &DayMap) -> f64 {
    let sortie_rows = if map.sorties.len() <= LEGEND_SORTIES {
        map.sorties.len()
    } else {
        SORTIE_COLOURS.len() + 1 + SORTIE_DASHES.len()
    };
    // Headings and rows, as drawn by `legend`.
    26.0 + 10.0
        + 22.0 * sortie_rows as f64
        + 38.0
        + 10.0
        + 25.0 * 8.0
        + 31.0
        + 40.0
        + 34.0
        + 38.0
        + 30.0
        + 28.0
        + 28.0
        + 28.0
        + 22.0
        + 30.0
}

/// The day's map as a standalone SVG document.
pub fn day_svg(map: &DayMap) -> String {
    let dl = map.layout();
    let l = dl.layout;
    let r = dl.marker_r;
    let lw = dl.line_w;
    let mut s = String::with_capacity(512 * map.sensors.len() + 64 * 1024);
    svg_open(&mut s, &l, &map.title);
    glyph_defs(&mut s);
    background(&mut s, &l);
    let _ = write!(
        s,
        r##"<text id="title" x="{}" y="34" font-size="25" font-weight="bold" fill="#1b2330">{}</text>"##,
        n(PAD),
        escape(&map.title)
    );
    let _ = write!(
        s,
        r##"<text id="subtitle" x="{}" y="60" font-size="16" fill="#3c4656">{}</text>"##,
        n(PAD),
        escape(&map.subtitle)
    );

    map_frame(&mut s, &l);
    let mut d = String::new();
    ring_path(&mut d, &map.outline, &l);
    let _ = write!(
        s,
        r##"<path id="area" d="{d}" fill="#fbfbf7" stroke="#7a8291" stroke-width="1.5" stroke-dasharray="7 5"/>"##
    );

    s.push_str(r##"<g id="zones" fill=""##);
    s.push_str(BUILDING_FILL);
    let _ = write!(
        s,
        r##"" fill-rule="evenodd" stroke="#5a6374" stroke-width="{}" stroke-linejoin="round">"##,
        n((lw * 0.5).max(0.6))
    );
    for (name, rings) in &map.zones {
        let mut d = String::new();
        for ring in rings {
            ring_path(&mut d, ring, &l);
        }
        let _ = write!(s, r#"<path d="{d}"><title>{} (no-fly zone)</title></path>"#, escape(name));
    }
    s.push_str("</g>");

    let _ = write!(
        s,
        r##"<g id="sorties" fill="none" stroke-width="{}" stroke-linejoin="round" stroke-linecap="round">"##,
        n(lw)
    );
    for t in &map.sorties {
        let pts = canvas_points(&t.path, &l);
        let _ = write!(
            s,
            r#"<polyline id="sortie-{k}" class="sortie" data-sortie="{k}" points="{}" stroke="{}"{}><title>Sortie {k} from {}: {} moves, {} sensors</title></polyline>"#,
            pts,
            sortie_colour(t.number),
            dash_attr(t.number, lw),
            escape(&map.depots[t.depot].0),
            t.path.len().saturating_sub(1),
            t.reads,
            k = t.number,
        );
    }
    s.push_str("</g>");

    s.push_str(r#"<g id="sensors">"#);
    for (i, m) in map.sensors.iter().enumerate() {
        let (x, y) = l.to_canvas(m.position);
        let _ = write!(
            s,
            r#"<g class="sensor" data-i="{i}"><title>{} – {}</title>"#,
            escape(&m.location),
            escape(&if map.unreachable[i] {
                "unreachable: no sortie can read it".into()
            } else {
                m.state()
            })
        );
        if map.unreachable[i] {
            let _ = write!(
                s,
                r##"<circle class="unreachable" cx="{}" cy="{}" r="{}" fill="none" stroke="#4a4a4a" stroke-width="1.2" stroke-dasharray="2 2"/>"##,
                n(x),
                n(y),
                n(r + 3.0)
            );
        }
        shared_marker(&mut s, x, y, r, &m.colour, m.symbol);
        s.push_str("</g>");
    }
    s.push_str("</g>");

    // Depots, then the sortie badges and the depot names on top.
    let half = depot_half(&dl);
    s.push_str(r#"<g id="depots">"#);
    for (name, p) in &map.depots {
        let (x, y) = l.to_canvas(*p);
        let _ = write!(s, r#"<g class="depot"><title>depot {}</title>"#, escape(name));
        depot_mark(&mut s, x, y, half);
        s.push_str("</g>");
    }
    s.push_str("</g>");
    s.push_str(r#"<g id="badges" font-size="11" font-weight="bold" text-anchor="middle">"#);
    for (k, (cx, cy), b) in place_badges(map, &dl) {
        let t = &map.sorties[k];
        let (dx, dy) = l.to_canvas(map.depots[t.depot].1);
        let colour = sortie_colour(t.number);
        let far = (cx - dx).hypot(cy - dy) > half + 20.0;
        let _ = write!(s, r#"<g class="badge" data-sortie="{}">"#, t.number);
        if far {
            // From the depot mark's edge, so the mark stays whole.
            let len = (cx - dx).hypot(cy - dy);
            let k = (half + 2.0) / len;
            let _ = write!(
                s,
                r#"<path d="M{} {}L{} {}" stroke="{colour}" stroke-width="1"/>"#,
                n(dx + k * (cx - dx)),
                n(dy + k * (cy - dy)),
                n(cx),
                n(cy)
            );
        }
        let _ = write!(
            s,
            r##"<rect x="{}" y="{}" width="{}" height="{}" rx="3" fill="#ffffff" stroke="{colour}" stroke-width="2"/><text x="{}" y="{}" fill="#1b2330">{}</text></g>"##,
            n(b.0),
            n(b.1),
            n(b.2 - b.0),
            n(b.3 - b.1),
            n(cx),
            n(cy + 4.0),
            t.number
        );
    }
    s.push_str("</g>");
    s.push_str(r#"<g id="depot-names">"#);
    for (name, p) in &map.depots {
        let (x, y) = l.to_canvas(*p);
        halo_text(&mut s, x, y + half + 13.0, 11.0, "bold", "middle", name);
    }
    s.push_str(r#"</g><g id="overlay"/></g>"#);

    let _ = write!(
        s,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#8a909b" stroke-width="1"/>"##,
        n(l.map_x),
        n(l.map_y),
        n(l.map_w),
        n(l.map_h)
    );
    let foot_y = l.map_y + l.map_h + 22.0;
    // A scale bar of a round number of metres, about 150 canvas units long.
    let projection = Projection::for_area(map.bbox);
    let px_per_m = l.x_scale / projection.metres_per_deg_lon;
    let metres = round_metres(150.0 / px_per_m);
    let bar = metres * px_per_m;
    let _ = write!(
        s,
        r##"<path d="M{} {}v6h{}v-6" fill="none" stroke="#3c4656" stroke-width="1.5"/>"##,
        n(l.map_x),
        n(foot_y - 10.0),
        n(bar),
    );
    let _ = write!(
        s,
        r##"<text x="{}" y="{}" font-size="13" fill="#3c4656">{} m  ·  longitude east, latitude north, drawn at the local aspect (a degree of longitude is {:.3} of a degree of latitude)</text>"##,
        n(l.map_x + bar + 10.0),
        n(foot_y - 3.0),
        metres,
        map.aspect(),
    );
    legend(&mut s, map, &dl);
    s.push_str("</svg>\n");
    s
}

fn legend(out: &mut String, map: &DayMap, dl: &DayLayout) {
    let l = &dl.layout;
    let x0 = l.map_x + l.map_w + PAD;
    let mx = x0 + 22.0;
    let tx = x0 + 44.0;
    let mut y = l.map_y;
    let mut body = String::new();
    let s = &mut body;
    let heading = |s: &mut String, y: f64, text: &str| legend_heading(s, x0, y, text);
    let label = |s: &mut String, y: f64, text: &str| {
        let _ = write!(
            s,
            r##"<text x="{}" y="{}" font-size="13" fill="#222831">{}</text>"##,
            n(tx),
            n(y + 5.0),
            escape(text)
        );
    };
    let line = |s: &mut String, y: f64, colour: &str, dash: &str| {
        let _ = write!(
            s,
            r#"<path d="M{} {}h26" stroke="{colour}" stroke-width="2.6" fill="none"{dash}/>"#,
            n(mx - 13.0),
            n(y)
        );
    };
    y += 26.0;
    heading(s, y, "Sorties");
    y += 10.0;
    if map.sorties.len() <= LEGEND_SORTIES {
        for t in &map.sorties {
            y += 22.0;
            line(s, y, sortie_colour(t.number), &dash_attr(t.number, 2.6));
            label(
                s,
                y,
                &format!(
                    "{}  {} · {} moves",
                    t.number,
                    map.depots[t.depot].0,
                    t.path.len().saturating_sub(1)
                ),
            );
        }
    } else {
        for (k, c) in SORTIE_COLOURS.iter().enumerate() {
            y += 22.0;
            line(s, y, c, "");
            label(s, y, &format!("sorties {}, {}, {}, …", k + 1, k + 9, k + 17));
        }
        y += 22.0;
        label(s, y, "then with dashes, every 8 sorties:");
        for k in 0..SORTIE_DASHES.len() {
            y += 22.0;
            let number = 1 + k * SORTIE_COLOURS.len();
            line(s, y, "#3c4656", &dash_attr(number, 2.6));
            label(s, y, &format!("sorties {}–{}", number, number + 7));
        }
    }
    y += 38.0;
    heading(s, y, "Sensor reading");
    y += 10.0;
    for (i, c) in BAND_COLOURS.iter().enumerate() {
        y += 25.0;
        let sym = if i < 4 { Symbol::Lighthouse } else { Symbol::Danger };
        marker(s, mx, y, 9.0, c, Some(sym));
        label(s, y, &format!("{} – {}", i * 32, i * 32 + 32));
    }
    y += 31.0;
    marker(s, mx, y, 9.0, LOW_BATTERY_COLOUR, Some(Symbol::Cross));
    label(s, y, "Battery below 10 %: replace it");
    y += 40.0;
    marker(s, mx, y, 9.0, NOT_VISITED_COLOUR, None);
    label(s, y, "Not read");
    y += 34.0;
    let _ = write!(
        s,
        r##"<circle cx="{}" cy="{}" r="12" fill="none" stroke="#4a4a4a" stroke-width="1.2" stroke-dasharray="2 2"/>"##,
        n(mx),
        n(y)
    );
    marker(s, mx, y, 9.0, NOT_VISITED_COLOUR, None);
    label(s, y, "Unreachable (no sortie can read it)");
    y += 38.0;
    heading(s, y, "Map");
    y += 30.0;
    depot_mark(s, mx, y, 7.0);
    label(s, y, "Depot (take-off and landing)");
    y += 28.0;
    let _ = write!(
        s,
        r##"<rect x="{}" y="{}" width="24" height="15" rx="3" fill="#fff" stroke="{}" stroke-width="2"/><text x="{}" y="{}" font-size="11" font-weight="bold" text-anchor="middle" fill="#1b2330">7</text>"##,
        n(mx - 12.0),
        n(y - 7.5),
        SORTIE_COLOURS[6],
        n(mx),
        n(y + 4.0)
    );
    label(s, y, "Sortie number, at its depot");
    y += 28.0;
    let _ = write!(
        s,
        r##"<path d="M{} {}h22v15h-22Z" fill="{BUILDING_FILL}" stroke="#5a6374" stroke-width="1.2"/>"##,
        n(mx - 11.0),
        n(y - 7.5)
    );
    label(s, y, "No-fly zone");
    y += 28.0;
    area_key(s, mx, y);
    label(s, y, "Area (stay strictly inside)");
    y += 22.0;
    legend_box(out, x0, l.map_y, LEGEND_W, y + 8.0 - l.map_y, &body);
    debug_assert!(y + 8.0 - l.map_y <= legend_height(map) + 1e-6, "legend {}", y - l.map_y);
}

/// The largest of 1, 2 or 5 times a power of ten metres not above `m`.
fn round_metres(m: f64) -> f64 {
    if !m.is_finite() || m <= 1.0 {
        return 1.0;
    }
    let p = 10f64.powf(m.log10().floor());
    [5.0, 2.0, 1.0].into_iter().map(|k| k * p).find(|&v| v <= m).unwrap_or(p)
}

#[cfg(test)]
mod tests {
    #[test]
    fn scale_bars_are_round_numbers_of_metres() {
        assert_eq!(super::round_metres(173.0), 100.0);
        assert_eq!(super::round_metres(260.0), 200.0);
        assert_eq!(super::round_metres(999.0), 500.0);
        assert_eq!(super::round_metres(0.3), 1.0);
    }

    use super::*;

    #[test]
    fn colours_and_dashes_cycle() {
        assert_eq!(sortie_colour(1), SORTIE_COLOURS[0]);
        assert_eq!(sortie_colour(9), SORTIE_COLOURS[0]);
        assert_eq!(sortie_dash(8), 0);
        assert_eq!(sortie_dash(9), 1);
        assert_eq!(sortie_dash(33), 0);
        let styles: std::collections::HashSet<(&str, usize)> =
            (1..=32).map(|k| (sortie_colour(k), sortie_dash(k))).collect();
        assert_eq!(styles.len(), 32, "32 distinct styles before they repeat");
    }

    #[test]
    fn badges_overlap_nothing() {
        use crate::dayplan::{DayPlan, DaySortie};
        use crate::dayplan::{Leg, Route};
        use crate::generate::{generate_city, CityParams};
        let world = generate_city(&CityParams { depots: Some(2), ..CityParams::new(50, 4) });
        // Forty sorties out of one depot in the same direction.
        let start = world.depots()[0].position;
        let step = world.rules().move_length();
        let sorties = (1..=40)
            .map(|k| DaySortie {
                number: k,
                depot: 0,
                route: Route {
                    start,
                    legs: vec![
                        Leg { to: Point::new(start.x + step, start.y), read: None },
                        Leg { to: start, read: None },
                    ],
                },
            })
            .collect();
        let day = DayPlan { sorties, unreachable: vec![], lower_bound: None, complete: true };
        let map = DayMap::new(&day, &world, 5.0);
        let dl = map.layout();
        let badges = place_badges(&map, &dl);
        assert_eq!(badges.len(), 40);
        for (i, a) in badges.iter().enumerate() {
            for b in &badges[i + 1..] {
                assert!(!overlaps(a.2, b.2), "badges {} and {} overlap", a.0, b.0);
            }
        }
    }
}
