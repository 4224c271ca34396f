//! What both maps draw alike, so that a sensor, a zone and a legend look
//! the same on a single flight's map (`flight.rs`) and a fleet day's
//! (`day.rs`): the marker symbols and colours ([`Symbol`], [`SensorMark`],
//! the band colours), the canvas [`Layout`] of the plane, number and text
//! formatting (escaped), the marker, glyph and halo-text drawing, and the
//! document, frame and legend pieces.

use std::fmt::Write as _;

use chrono::NaiveDate;

use crate::geometry::{Point, Rect};
use crate::world::LOW_BATTERY;

/// The symbol drawn inside a visited sensor's marker (the GeoJSON
/// `marker-symbol`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Symbol {
    /// A reading below 128.
    Lighthouse,
    /// A reading of 128 or more.
    Danger,
    /// Low battery (or no usable reading).
    Cross,
}

impl Symbol {
    /// The symbol called `name` in the GeoJSON.
    pub fn from_name(name: &str) -> Option<Symbol> {
        match name {
            "lighthouse" => Some(Symbol::Lighthouse),
            "danger" => Some(Symbol::Danger),
            "cross" => Some(Symbol::Cross),
            _ => None,
        }
    }

    /// The GeoJSON name.
    pub fn name(self) -> &'static str {
        match self {
            Symbol::Lighthouse => "lighthouse",
            Symbol::Danger => "danger",
            Symbol::Cross => "cross",
        }
    }
}

/// One sensor as the map shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorMark {
    /// The What3Words address.
    pub location: String,
    /// Where it is.
    pub position: Point,
    /// The marker colour, `#rrggbb` in lower case.
    pub colour: String,
    /// The symbol; `None` for a sensor that was not visited.
    pub symbol: Option<Symbol>,
    /// Battery in percent, when the day's data is known.
    pub battery: Option<f64>,
    /// The reading string, when the day's data is known.
    pub reading: Option<String>,
    /// The move (1-based) after which it was read, when known.
    pub read_at: Option<usize>,
}

impl SensorMark {
    /// Was it visited (does it carry a symbol)?
    pub fn visited(&self) -> bool {
        self.symbol.is_some()
    }

    /// One line on the sensor's state, from what is known.
    pub fn state(&self) -> String {
        match self.symbol {
            None => "not visited".into(),
            Some(Symbol::Cross) => match self.battery {
                Some(b) if b < LOW_BATTERY => {
                    "visited; battery below 10 %: replace it (reading discarded)".into()
                }
                Some(_) => "visited; no usable reading".into(),
                None => "visited; low battery or no usable reading".into(),
            },
            Some(_) => match band_of(&self.colour) {
                Some(n) => {
                    format!("visited; reading in band {}–{}", n * 32, n * 32 + 32)
                }
                None => "visited".into(),
            },
        }
    }
}

/// The colours of the eight reading bands, lowest first (the spec's table).
pub const BAND_COLOURS: [&str; 8] =
    ["#00ff00", "#40ff00", "#80ff00", "#c0ff00", "#ffc000", "#ff8000", "#ff4000", "#ff0000"];

/// The colour of a low-battery marker.
pub const LOW_BATTERY_COLOUR: &str = "#000000";

/// The colour of a sensor that was not visited.
pub const NOT_VISITED_COLOUR: &str = "#aaaaaa";

/// The fill of a no-fly building.
pub const BUILDING_FILL: &str = "#cfd5de";

/// The colour of the flight line.
pub const PATH_COLOUR: &str = "#1e4fb3";

pub(super) fn band_of(colour: &str) -> Option<u32> {
    BAND_COLOURS.iter().position(|c| *c == colour).map(|n| n as u32)
}

/// Where things go on the canvas (SVG user units; one unit is one pixel
/// of a PNG at the default width).
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    /// The region of the plane shown (degrees).
    pub view: Rect,
    /// Canvas units per degree of latitude.
    pub scale: f64,
    /// Canvas units per degree of longitude: `scale` on the single-flight
    /// pictures (the spec measures distance in plain degrees, so the
    /// campus is drawn as the planner sees it), `scale · cos φ₀` on a fleet
    /// day's map (the local aspect at the area's middle latitude φ₀, so a
    /// city looks like the city).
    pub x_scale: f64,
    /// Left edge of the map on the canvas.
    pub map_x: f64,
    /// Top edge of the map on the canvas.
    pub map_y: f64,
    /// Map width on the canvas.
    pub map_w: f64,
    /// Map height on the canvas.
    pub map_h: f64,
    /// Canvas width.
    pub width: f64,
    /// Canvas height.
    pub height: f64,
}

pub(super) const PAD: f64 = 24.0;

pub(super) const TITLE_H: f64 = 74.0;

pub(super) const MARKER_R: f64 = 10.0;

pub(super) const FONT: &str = "Aqmaps Sans, DejaVu Sans, Verdana, Arial, sans-serif";

impl Layout {
    /// The canvas position of `p`: x grows east, y grows south.
    pub fn to_canvas(&self, p: Point) -> (f64, f64) {
        (
            self.map_x + (p.x - self.view.min_x) * self.x_scale,
            self.map_y + (self.view.max_y - p.y) * self.scale,
        )
    }
}

/// Escapes text for SVG/HTML content and attribute values, dropping
/// characters XML does not allow.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            '\t' | '\n' | '\r' => out.push(' '),
            c if (c as u32) < 0x20 || c == '\u{fffe}' || c == '\u{ffff}' => {}
            c => out.push(c),
        }
    }
    out
}

/// A number for the SVG: two decimals, no negative zero.
pub(super) fn n(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".into()
    } else {
        s.to_string()
    }
}

pub(super) fn long_date(d: NaiveDate) -> String {
    d.format("%A %-d %B %Y").to_string()
}

/// The glyph drawn inside a marker of radius 10 centred on the origin.
pub(super) fn glyph(symbol: Option<Symbol>) -> &'static str {
    match symbol {
        // A tower on a base with a lamp room and a roof.
        Some(Symbol::Lighthouse) => concat!(
            r##"<path d="M-3.4 6.4L-2 -2.2H2L3.4 6.4Z" fill="#14301a"/>"##,
            r##"<path d="M-2.6 -2.6V-5H2.6V-2.6Z" fill="#fff8c4" stroke="#14301a" stroke-width="1"/>"##,
            r##"<path d="M-3.4 -5L0 -8L3.4 -5Z" fill="#14301a"/>"##,
            r##"<path d="M-4.6 7.2H4.6" stroke="#14301a" stroke-width="1.4"/>"##
        ),
        // A warning triangle with an exclamation mark.
        Some(Symbol::Danger) => concat!(
            r##"<path d="M0 -7.4L7 5.4H-7Z" fill="#2a1200" stroke="#2a1200" stroke-width="1" stroke-linejoin="round"/>"##,
            r##"<path d="M-0.95 -3H0.95L0.55 1.8H-0.55Z" fill="#fff"/>"##,
            r##"<circle cx="0" cy="3.5" r="1" fill="#fff"/>"##
        ),
        // A white diagonal cross.
        Some(Symbol::Cross) => {
            r##"<path d="M-4.6 -4.6L4.6 4.6M4.6 -4.6L-4.6 4.6" stroke="#fff" stroke-width="2.6" stroke-linecap="round"/>"##
        }
        None => "",
    }
}

pub(super) fn marker(
    out: &mut String,
    x: f64,
    y: f64,
    r: f64,
    colour: &str,
    symbol: Option<Symbol>,
) {
    let k = r / MARKER_R;
    let outline = if symbol.is_none() { "#6b6b6b" } else { "#222" };
    let _ = write!(
        out,
        r#"<g transform="translate({} {}){}"><circle r="{}" fill="{}" stroke="{outline}" stroke-width="1.5"/>{}</g>"#,
        n(x),
        n(y),
        if (k - 1.0).abs() > 1e-9 { format!(" scale({})", n(k)) } else { String::new() },
        n(MARKER_R),
        escape(colour),
        glyph(symbol)
    );
}

/// A text element with a white halo so that it reads over lines.
pub(super) fn halo_text(
    out: &mut String,
    x: f64,
    y: f64,
    size: f64,
    weight: &str,
    anchor: &str,
    text: &str,
) {
    let _ = write!(
        out,
        r##"<text x="{}" y="{}" font-size="{}" font-weight="{weight}" text-anchor="{anchor}" fill="#222831" stroke="#fff" stroke-width="3.2" stroke-linejoin="round" paint-order="stroke">{}</text>"##,
        n(x),
        n(y),
        n(size),
        escape(text)
    );
}

/// Opens an SVG document of the layout's size with the given title.
pub(super) fn svg_open(s: &mut String, l: &Layout, title: &str) {
    let _ = write!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{FONT}">"##,
        w = n(l.width),
        h = n(l.height),
    );
    let _ = write!(s, "<title>{}</title>", escape(title));
}

/// The white page under everything.
pub(super) fn background(s: &mut String, l: &Layout) {
    let _ =
        write!(s, r##"<rect width="{}" height="{}" fill="#ffffff"/>"##, n(l.width), n(l.height));
}

/// Opens the map's frame: a group clipped to it (`#map-layers`, to be
/// closed by the caller) on the surroundings' colour.
pub(super) fn map_frame(s: &mut String, l: &Layout) {
    let _ = write!(
        s,
        r##"<clipPath id="map-clip"><rect x="{x}" y="{y}" width="{w}" height="{h}"/></clipPath><g id="map-layers" clip-path="url(#map-clip)"><rect x="{x}" y="{y}" width="{w}" height="{h}" fill="#e9ebe4"/>"##,
        x = n(l.map_x),
        y = n(l.map_y),
        w = n(l.map_w),
        h = n(l.map_h)
    );
}

/// A path's points on the canvas, as an SVG `points` attribute.
pub(super) fn canvas_points(path: &[Point], l: &Layout) -> String {
    let pts: Vec<String> = path
        .iter()
        .map(|p| {
            let (x, y) = l.to_canvas(*p);
            format!("{},{}", n(x), n(y))
        })
        .collect();
    pts.join(" ")
}

/// "no battery to replace", "1 battery to replace", "K batteries to replace".
pub(super) fn batteries_phrase(low: usize) -> String {
    match low {
        0 => "no battery to replace".to_string(),
        1 => "1 battery to replace".to_string(),
        k => format!("{k} batteries to replace"),
    }
}

/// A legend's section heading, for a legend whose box starts at `x0`.
pub(super) fn legend_heading(s: &mut String, x0: f64, y: f64, text: &str) {
    let _ = write!(
        s,
        r##"<text x="{}" y="{}" font-size="15" font-weight="bold" fill="#1b2330">{}</text>"##,
        n(x0 + 14.0),
        n(y),
        text
    );
}

/// The legend's box at (`x0`, `y0`), `width` by `height`, around its `body`.
pub(super) fn legend_box(out: &mut String, x0: f64, y0: f64, width: f64, height: f64, body: &str) {
    let _ = write!(
        out,
        r##"<g id="legend"><rect x="{}" y="{}" width="{}" height="{}" rx="6" fill="#f6f7f9" stroke="#c9ced6"/>{body}</g>"##,
        n(x0),
        n(y0),
        n(width),
        n(height)
    );
}

/// The legend's key for the area's dashed outline, at marker column `mx`.
pub(super) fn area_key(s: &mut String, mx: f64, y: f64) {
    let _ = write!(
        s,
        r##"<path d="M{} {}h24" stroke="#7a8291" stroke-width="1.5" stroke-dasharray="7 5"/>"##,
        n(mx - 12.0),
        n(y)
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escape_handles_markup_and_control_characters() {
        assert_eq!(
            escape(r#"<a href="x">&'</a>"#),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;"
        );
        assert_eq!(escape("a\u{0}b\u{1b}c\td"), "abc d");
    }

    #[test]
    fn numbers_are_short_and_stable() {
        assert_eq!(n(1.0), "1");
        assert_eq!(n(1.005_000_1), "1.01");
        assert_eq!(n(-0.001), "0");
        assert_eq!(n(12.5), "12.5");
        assert_eq!(n(-3.0), "-3");
    }
}
