//! The archive's four pictures, drawn as plain SVG (PNG through
//! [`crate::render::png`], the same resvg layer and bundled font as the
//! maps):
//!
//! - [`calendar_svg`]: a calendar heat map of the network's daily mean,
//!   one row of weeks per year, days with no archived flight hatched and
//!   days without a valid reading dark;
//! - [`series_svg`]: one sensor's readings against the network's daily
//!   median and middle-50 % band, lines broken at gaps, its low-battery
//!   and no-value days marked in a strip below;
//! - [`capture_svg`]: the data-capture matrix, sensors × days coloured by
//!   status, with each sensor's percent complete;
//! - [`map_svg`]: each sensor at its place in the marker colour of its
//!   mean reading.
//!
//! Why not `plotters` (measured: 0.3.7 with default features off and
//! `svg_backend`, `line_series`, `point_series` builds in 14 s and writes
//! captions and axis labels as SVG text without fonts): it has no calendar
//! or matrix chart, no hatch patterns and no per-element attributes (the
//! page's calendar needs a `data-day` on every cell), so these pictures
//! would be rectangles drawn by hand either way; the project's own SVG and
//! resvg layer (bundled font) adds no dependency and draws the calendar of
//! 731 days in under 10 ms.
//!
//! [`PlotData`] is read once from the archive; the drawing functions are
//! pure. A long file: the four pictures share their data, scales, text and
//! legend helpers, and read best side by side.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;

use chrono::{Datelike, NaiveDate};

use super::record::Status;
use super::store::{self, Archive, SensorSummary};
use crate::error::Error;
use crate::render::escape;
use crate::world::Marker;

const FONT: &str = "Aqmaps Sans, DejaVu Sans, Verdana, Arial, sans-serif";
/// The top of the reading scale.
const READING_MAX: f64 = 256.0;

/// The network on one archived day.
#[derive(Clone, Debug, PartialEq)]
pub struct DayFigures {
    /// The day.
    pub date: NaiveDate,
    /// Sensors listed.
    pub expected: usize,
    /// Valid readings.
    pub valid: usize,
    /// Mean, median, first and third quartiles of the valid readings.
    pub mean: Option<f64>,
    /// The median.
    pub median: Option<f64>,
    /// The first quartile.
    pub q1: Option<f64>,
    /// The third quartile.
    pub q3: Option<f64>,
}

/// What the pictures are drawn from.
#[derive(Clone, Debug, Default)]
pub struct PlotData {
    /// Archived days, by date.
    pub days: Vec<DayFigures>,
    /// Per sensor, by location.
    pub sensors: Vec<SensorSummary>,
    /// Per sensor: (day, status, reading), by day.
    pub series: BTreeMap<String, Vec<(NaiveDate, Status, Option<f64>)>>,
}

/// The quantile `q` of sorted values (linear interpolation).
fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (i, f) = (pos.floor() as usize, pos - pos.floor());
    Some(match sorted.get(i + 1) {
        Some(next) => sorted[i] + f * (next - sorted[i]),
        None => sorted[i],
    })
}

impl PlotData {
    /// Reads everything the pictures need.
    pub fn load(archive: &Archive) -> Result<PlotData, Error> {
        let path = archive.path();
        let bad = |e: rusqlite::Error| {
            Error::Usage(format!("{}: cannot read the archive: {e}", path.display()))
        };
        let rows = store::sensor_rows(archive.conn()).map_err(bad)?;
        let mut per_day: BTreeMap<NaiveDate, (usize, Vec<f64>)> = BTreeMap::new();
        let mut series: BTreeMap<String, Vec<(NaiveDate, Status, Option<f64>)>> = BTreeMap::new();
        for (location, day, status, reading, _) in &rows {
            let e = per_day.entry(*day).or_default();
            e.0 += 1;
            if let (Status::Valid, Some(v)) = (status, reading) {
                e.1.push(*v);
            }
            series.entry(location.clone()).or_default().push((*day, *status, *reading));
        }
        // Days with no sensor rows still count (an empty day).
        let mut st = archive.conn().prepare("SELECT day FROM days").map_err(bad)?;
        for d in st.query_map([], |r| r.get::<_, String>(0)).map_err(bad)? {
            let d = store::parse_day(&d.map_err(bad)?).map_err(Error::Usage)?;
            per_day.entry(d).or_default();
        }
        let days = per_day
            .into_iter()
            .map(|(date, (expected, mut v))| {
                v.sort_by(f64::total_cmp);
                DayFigures {
                    date,
                    expected,
                    valid: v.len(),
                    mean: (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64),
                    median: quantile(&v, 0.5),
                    q1: quantile(&v, 0.25),
                    q3: quantile(&v, 0.75),
                }
            })
            .collect();
        Ok(PlotData { days, sensors: store::summarise_sensors(rows), series })
    }

    fn span(&self) -> Option<(NaiveDate, NaiveDate)> {
        Some((self.days.first()?.date, self.days.last()?.date))
    }

    fn span_text(&self) -> String {
        match self.span() {
            Some((a, b)) if a == b => long(a),
            Some((a, b)) => format!("{} to {}", long(a), long(b)),
            None => "no days".into(),
        }
    }

    /// Calendar days in the span with no archived day.
    fn absent_days(&self) -> usize {
        self.days.windows(2).map(|w| ((w[1].date - w[0].date).num_days() - 1) as usize).sum()
    }
}

fn long(d: NaiveDate) -> String {
    d.format("%-d %b %Y").to_string()
}

/// A number for the SVG: two decimals, no negative zero.
fn n(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".into()
    } else {
        s.to_string()
    }
}

fn open_svg(out: &mut String, w: f64, h: f64) {
    let _ = write!(
        out,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}" font-family="{FONT}"><rect width="{0}" height="{1}" fill="#ffffff"/>"##,
        n(w),
        n(h)
    );
    out.push_str(
        r##"<defs><pattern id="hatch" width="5" height="5" patternUnits="userSpaceOnUse" patternTransform="rotate(45)"><rect width="5" height="5" fill="#ffffff"/><line x1="0" y1="0" x2="0" y2="5" stroke="#c03030" stroke-width="1.6"/></pattern></defs>"##,
    );
}

#[allow(clippy::too_many_arguments)]
fn text(
    out: &mut String,
    x: f64,
    y: f64,
    size: f64,
    anchor: &str,
    weight: &str,
    fill: &str,
    s: &str,
) {
    let _ = write!(
        out,
        r#"<text x="{}" y="{}" font-size="{}" text-anchor="{anchor}" font-weight="{weight}" fill="{fill}">{}</text>"#,
        n(x),
        n(y),
        n(size),
        escape(s)
    );
}

fn title(out: &mut String, x: f64, title_line: &str, sub: &str) {
    text(out, x, 34.0, 22.0, "start", "bold", "#111", title_line);
    text(out, x, 58.0, 14.0, "start", "normal", "#444", sub);
}

/// Viridis, sampled: dark purple (low) to yellow (high).
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The colour of `t` in 0..=1 on the viridis scale.
pub fn viridis(t: f64) -> String {
    let t = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (t.floor() as usize).min(VIRIDIS.len() - 2);
    let f = t - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |x: u8, y: u8| (x as f64 + f * (y as f64 - x as f64)).round() as u8;
    format!("#{:02x}{:02x}{:02x}", mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The colour of no valid reading on a day that was flown.
const NO_VALUE_DAY: &str = "#3a3a3a";

/// A calendar heat map of the network's daily mean.
pub fn calendar_svg(data: &PlotData) -> String {
    let cell = 15.0;
    let (left, top) = (70.0, 96.0);
    let block = 7.0 * cell + 44.0;
    let Some((first, last)) = data.span() else {
        return empty_svg("Network daily mean reading", "the archive has no days");
    };
    let years: Vec<i32> = (first.year()..=last.year()).collect();
    let width = left + 54.0 * cell + 250.0;
    let height = (top + block * years.len() as f64 + 20.0).max(top + 300.0);
    let by_day: HashMap<NaiveDate, &DayFigures> = data.days.iter().map(|d| (d.date, d)).collect();
    // The scale spans the 2nd to the 98th percentile of the daily means,
    // so that one odd day does not wash out the others; days beyond are
    // drawn in the end colours (the legend says so).
    let mut means: Vec<f64> = data.days.iter().filter_map(|d| d.mean).collect();
    means.sort_by(f64::total_cmp);
    let (lo, hi) = match (quantile(&means, 0.02), quantile(&means, 0.98)) {
        (Some(lo), Some(hi)) if hi - lo >= 1.0 => {
            ((lo / 5.0).floor() * 5.0, (hi / 5.0).ceil() * 5.0)
        }
        (Some(m), Some(_)) => ((m - 5.0).max(0.0), m + 5.0),
        _ => (0.0, READING_MAX),
    };
    let clipped_lo = means.first().is_some_and(|&m| m < lo);
    let clipped_hi = means.last().is_some_and(|&m| m > hi);
    let scale = |v: f64| if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
    let mut out = String::new();
    open_svg(&mut out, width, height);
    title(
        &mut out,
        left,
        "Network daily mean reading",
        &format!(
            "{}: {} days archived, {} days without an archived flight; mean of each day's valid readings (raw 0–256 scale)",
            data.span_text(),
            data.days.len(),
            data.absent_days()
        ),
    );
    for (yi, &year) in years.iter().enumerate() {
        let y0 = top + block * yi as f64;
        text(&mut out, left - 62.0, y0 - 6.0, 15.0, "start", "bold", "#222", &year.to_string());
        let jan1 = NaiveDate::from_ymd_opt(year, 1, 1).expect("a date");
        let offset = jan1.weekday().num_days_from_monday() as i64;
        for (wd, label) in [(0, "Mon"), (2, "Wed"), (4, "Fri"), (6, "Sun")] {
            text(
                &mut out,
                left - 6.0,
                y0 + wd as f64 * cell + cell * 0.75,
                10.0,
                "end",
                "normal",
                "#666",
                label,
            );
        }
        let mut d = jan1;
        while d.year() == year {
            let idx = (d - jan1).num_days() + offset;
            let (col, row) = ((idx / 7) as f64, (idx % 7) as f64);
            let (x, y) = (left + col * cell, y0 + row * cell);
            if d.day() == 1 {
                text(
                    &mut out,
                    x,
                    y0 - 6.0,
                    11.0,
                    "start",
                    "normal",
                    "#444",
                    &d.format("%b").to_string(),
                );
            }
            let inside = d >= first && d <= last;
            let fill = match by_day.get(&d) {
                Some(f) => match f.mean {
                    Some(m) => viridis(scale(m)),
                    None => NO_VALUE_DAY.into(),
                },
                None if inside => "url(#hatch)".into(),
                None => "#f4f4f4".into(),
            };
            let _ = write!(
                out,
                r##"<rect x="{}" y="{}" width="{}" height="{}" fill="{fill}" stroke="#ffffff" stroke-width="1"{}><title>{}</title></rect>"##,
                n(x),
                n(y),
                n(cell),
                n(cell),
                if by_day.contains_key(&d) { format!(" data-day=\"{d}\"") } else { String::new() },
                escape(&match by_day.get(&d) {
                    Some(f) => match f.mean {
                        Some(m) => format!(
                            "{d}: mean {m:.1} from {} valid readings of {}",
                            f.valid, f.expected
                        ),
                        None => format!("{d}: no valid reading"),
                    },
                    None if inside => format!("{d}: no flight archived"),
                    None => format!("{d}: outside the archive"),
                })
            );
            d = d.succ_opt().expect("a date");
        }
    }
    // The colour bar and the swatches.
    let lx = left + 54.0 * cell + 50.0;
    let (bar_top, bar_h) = (top, 180.0);
    text(&mut out, lx, bar_top - 10.0, 13.0, "start", "bold", "#222", "daily mean");
    for i in 0..60 {
        let t = 1.0 - i as f64 / 59.0;
        let _ = write!(
            out,
            r#"<rect x="{}" y="{}" width="22" height="{}" fill="{}"/>"#,
            n(lx),
            n(bar_top + bar_h * i as f64 / 60.0),
            n(bar_h / 60.0 + 0.5),
            viridis(t)
        );
    }
    let _ = write!(
        out,
        r##"<rect x="{}" y="{}" width="22" height="{}" fill="none" stroke="#555"/>"##,
        n(lx),
        n(bar_top),
        n(bar_h)
    );
    for k in 0..=4 {
        let v = lo + (hi - lo) * k as f64 / 4.0;
        let y = bar_top + bar_h * (1.0 - k as f64 / 4.0);
        let _ = write!(
            out,
            r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#555"/>"##,
            n(lx + 22.0),
            n(y),
            n(lx + 27.0),
            n(y)
        );
        let label = match k {
            0 if clipped_lo => format!("≤ {v:.0}"),
            4 if clipped_hi => format!("≥ {v:.0}"),
            _ => format!("{v:.0}"),
        };
        text(&mut out, lx + 31.0, y + 4.0, 12.0, "start", "normal", "#222", &label);
    }
    let sy = bar_top + bar_h + 24.0;
    for (i, (fill, label)) in
        [("url(#hatch)", "no flight archived"), (NO_VALUE_DAY, "no valid reading")]
            .iter()
            .enumerate()
    {
        let y = sy + 22.0 * i as f64;
        let _ = write!(
            out,
            r##"<rect x="{}" y="{}" width="15" height="15" fill="{fill}" stroke="#888"/>"##,
            n(lx),
            n(y)
        );
        text(&mut out, lx + 22.0, y + 12.0, 12.0, "start", "normal", "#222", label);
    }
    out.push_str("</svg>");
    out
}

fn empty_svg(t: &str, sub: &str) -> String {
    let mut out = String::new();
    open_svg(&mut out, 900.0, 120.0);
    title(&mut out, 30.0, t, sub);
    out.push_str("</svg>");
    out
}

/// Month ticks along a date axis: (date, label) for the first of each
/// month, labelled every `every` months.
fn month_ticks(first: NaiveDate, last: NaiveDate) -> Vec<(NaiveDate, Option<String>)> {
    let months = (last.year() - first.year()) * 12 + last.month() as i32 - first.month() as i32 + 1;
    let every = match months {
        0..=14 => 1,
        15..=30 => 3,
        31..=72 => 6,
        _ => 12,
    };
    let mut out = Vec::new();
    let mut d = NaiveDate::from_ymd_opt(first.year(), first.month(), 1).expect("a date");
    let mut i = 0;
    while d <= last {
        if d >= first {
            let label = (d.month0() as i32 % every == 0).then(|| d.format("%b %Y").to_string());
            out.push((d, label));
        }
        i += 1;
        d = d.checked_add_months(chrono::Months::new(1)).expect("a date");
        let _ = i;
    }
    out
}

/// One sensor's readings against the network's median and middle 50 %.
pub fn series_svg(data: &PlotData, location: &str) -> Result<String, Error> {
    let rows = data
        .series
        .get(location)
        .ok_or_else(|| Error::Usage(format!("no sensor {location:?} in the archive")))?;
    let summary = data.sensors.iter().find(|s| s.location == location).expect("a sensor with rows");
    let (first, last) = data.span().expect("a sensor's rows make a day");
    let (w, h) = (1300.0, 600.0);
    let (left, right, top) = (96.0, 30.0, 110.0);
    let plot_h = 330.0;
    let strip_y = top + plot_h + 44.0;
    let x0 = left;
    let pw = w - left - right;
    let span = ((last - first).num_days() as f64).max(1.0);
    let x = |d: NaiveDate| x0 + pw * (d - first).num_days() as f64 / span;
    let y = |v: f64| top + plot_h * (1.0 - v / READING_MAX);
    let mut out = String::new();
    open_svg(&mut out, w, h);
    title(
        &mut out,
        left,
        &format!("Sensor {location}: readings against the network"),
        &format!(
            "{}: {} valid readings on {} days listed ({:.1}% complete); mean {}; longest gap {} days",
            data.span_text(),
            summary.valid,
            summary.expected,
            summary.percent_complete,
            summary.mean.map_or("none".into(), |m| format!("{m:.1}")),
            summary.longest_gap
        ),
    );
    // Axes and gridlines at the marker bands.
    for k in 0..=8 {
        let v = 32.0 * k as f64;
        let yy = y(v);
        let _ = write!(
            out,
            r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#e3e3e3"/>"##,
            n(x0),
            n(yy),
            n(x0 + pw),
            n(yy)
        );
        text(&mut out, x0 - 8.0, yy + 4.0, 12.0, "end", "normal", "#333", &format!("{v:.0}"));
    }
    let _ = write!(
        out,
        r##"<text transform="translate({} {}) rotate(-90)" font-size="13" text-anchor="middle" fill="#222">reading (raw, 0–256)</text>"##,
        n(22.0),
        n(top + plot_h / 2.0)
    );
    for (d, label) in month_ticks(first, last) {
        let xx = x(d);
        let _ = write!(
            out,
            r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}"/>"##,
            n(xx),
            n(top),
            n(xx),
            n(top + plot_h + 5.0),
            if label.is_some() { "#cfcfcf" } else { "#f0f0f0" }
        );
        if let Some(l) = label {
            text(&mut out, xx, top + plot_h + 20.0, 12.0, "middle", "normal", "#333", &l);
        }
    }
    let _ = write!(
        out,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#888"/>"##,
        n(x0),
        n(top),
        n(pw),
        n(plot_h)
    );
    // The network's band and median, broken where days are missing.
    let mut runs: Vec<Vec<&DayFigures>> = Vec::new();
    for d in data.days.iter().filter(|d| d.median.is_some()) {
        match runs.last_mut() {
            Some(run) if (d.date - run.last().expect("non-empty").date).num_days() == 1 => {
                run.push(d)
            }
            _ => runs.push(vec![d]),
        }
    }
    for run in &runs {
        let mut pts = String::new();
        for d in run.iter() {
            let _ = write!(pts, "{},{} ", n(x(d.date)), n(y(d.q3.expect("with a median"))));
        }
        for d in run.iter().rev() {
            let _ = write!(pts, "{},{} ", n(x(d.date)), n(y(d.q1.expect("with a median"))));
        }
        let _ = write!(
            out,
            r##"<polygon points="{}" fill="#9ecae1" fill-opacity="0.55" stroke="none"/>"##,
            pts.trim_end()
        );
    }
    for run in &runs {
        let pts: Vec<String> = run
            .iter()
            .map(|d| format!("{},{}", n(x(d.date)), n(y(d.median.expect("median")))))
            .collect();
        let _ = write!(
            out,
            r##"<polyline points="{}" fill="none" stroke="#2166ac" stroke-width="1.3"/>"##,
            pts.join(" ")
        );
    }
    // The sensor: lines only between readings on consecutive days.
    let valid: Vec<(NaiveDate, f64)> = rows
        .iter()
        .filter_map(|(d, s, v)| (*s == Status::Valid).then_some((*d, v.unwrap_or(0.0))))
        .collect();
    let mut run: Vec<(NaiveDate, f64)> = Vec::new();
    let flush = |run: &mut Vec<(NaiveDate, f64)>, out: &mut String| {
        if run.len() > 1 {
            let pts: Vec<String> =
                run.iter().map(|(d, v)| format!("{},{}", n(x(*d)), n(y(*v)))).collect();
            let _ = write!(
                out,
                r##"<polyline points="{}" fill="none" stroke="#d95f02" stroke-width="1.6"/>"##,
                pts.join(" ")
            );
        }
        run.clear();
    };
    for &(d, v) in &valid {
        if run.last().is_some_and(|(p, _)| (d - *p).num_days() != 1) {
            flush(&mut run, &mut out);
        }
        run.push((d, v));
    }
    flush(&mut run, &mut out);
    let r = if valid.len() > 400 { 2.0 } else { 3.0 };
    for &(d, v) in &valid {
        let _ = write!(
            out,
            r##"<circle cx="{}" cy="{}" r="{r}" fill="#d95f02" stroke="#7a3300" stroke-width="0.6"/>"##,
            n(x(d)),
            n(y(v))
        );
    }
    // The status strip: why there is no reading on the other listed days.
    text(&mut out, x0 - 8.0, strip_y + 4.0, 11.0, "end", "normal", "#333", "no value");
    text(&mut out, x0 - 8.0, strip_y + 22.0, 11.0, "end", "normal", "#333", "low battery");
    text(&mut out, x0 - 8.0, strip_y + 40.0, 11.0, "end", "normal", "#333", "not read");
    let _ = write!(
        out,
        r##"<rect x="{}" y="{}" width="{}" height="52" fill="#fafafa" stroke="#ddd"/>"##,
        n(x0),
        n(strip_y - 8.0),
        n(pw)
    );
    for (d, s, _) in rows {
        let xx = x(*d);
        match s {
            Status::Null | Status::NaN | Status::Invalid => {
                let _ = write!(
                    out,
                    r##"<path d="M{} {}l4 7h-8z" fill="#c51b7d"/>"##,
                    n(xx),
                    n(strip_y - 3.0)
                );
            }
            Status::LowBattery => {
                let _ = write!(
                    out,
                    r##"<path d="M{0} {1}l6 6M{2} {1}l-6 6" stroke="#000" stroke-width="1.6"/>"##,
                    n(xx - 3.0),
                    n(strip_y + 15.0),
                    n(xx + 3.0)
                );
            }
            Status::NotVisited => {
                let _ = write!(
                    out,
                    r##"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#999" stroke-width="1.5"/>"##,
                    n(xx),
                    n(strip_y + 33.0),
                    n(strip_y + 41.0)
                );
            }
            Status::Valid => {}
        }
    }
    // Days with no archived flight, along the strip's bottom edge.
    for wnd in data.days.windows(2) {
        if (wnd[1].date - wnd[0].date).num_days() > 1 {
            let (a, b) = (
                x(wnd[0].date.succ_opt().expect("a day")),
                x(wnd[1].date.pred_opt().expect("a day")),
            );
            let _ = write!(
                out,
                r##"<rect x="{}" y="{}" width="{}" height="{}" fill="url(#hatch)" opacity="0.6"/>"##,
                n(a),
                n(top),
                n((b - a).max(1.5)),
                n(plot_h)
            );
        }
    }
    // The legend.
    let ly = h - 40.0;
    let mut lx = x0;
    let item = |out: &mut String, lx: &mut f64, mark: &str, label: &str| {
        out.push_str(&mark.replace("{X}", &n(*lx)).replace("{Y}", &n(ly)));
        text(out, *lx + 22.0, ly + 4.0, 12.0, "start", "normal", "#222", label);
        *lx += 34.0 + 7.0 * label.chars().count() as f64;
    };
    item(
        &mut out,
        &mut lx,
        r##"<circle cx="{X}" cy="{Y}" r="4" fill="#d95f02" transform="translate(8 0)"/>"##,
        "this sensor (valid readings; lines join consecutive days)",
    );
    item(
        &mut out,
        &mut lx,
        r##"<line x1="{X}" y1="{Y}" x2="{X}" y2="{Y}" stroke="#2166ac" stroke-width="2" transform="translate(0 0)"/><rect x="{X}" y="{Y}" width="16" height="3" fill="#2166ac" transform="translate(0 -1.5)"/>"##,
        "network median",
    );
    item(
        &mut out,
        &mut lx,
        r##"<rect x="{X}" y="{Y}" width="16" height="12" fill="#9ecae1" transform="translate(0 -6)"/>"##,
        "network middle 50 %",
    );
    item(
        &mut out,
        &mut lx,
        r##"<rect x="{X}" y="{Y}" width="16" height="12" fill="url(#hatch)" stroke="#c03030" transform="translate(0 -6)"/>"##,
        "no flight archived",
    );
    out.push_str("</svg>");
    Ok(out)
}

/// The colours of the capture matrix.
fn status_colour(s: Status) -> &'static str {
    match s {
        Status::Valid => "#1b9e77",
        Status::Null | Status::NaN | Status::Invalid => "#c51b7d",
        Status::LowBattery => "#000000",
        Status::NotVisited => "#aaaaaa",
    }
}

/// The most sensors the capture matrix shows (the least complete first
/// when there are more).
pub const CAPTURE_MAX_SENSORS: usize = 150;

/// The data-capture matrix: sensors × days coloured by status, and each
/// sensor's percent complete.
pub fn capture_svg(data: &PlotData, locations: &[String]) -> Result<String, Error> {
    let Some((first, last)) = data.span() else {
        return Ok(empty_svg("Data capture", "the archive has no days"));
    };
    for l in locations {
        if !data.series.contains_key(l) {
            return Err(Error::Usage(format!("no sensor {l:?} in the archive")));
        }
    }
    let mut shown: Vec<&SensorSummary> = data
        .sensors
        .iter()
        .filter(|s| locations.is_empty() || locations.contains(&s.location))
        .collect();
    let all = shown.len();
    let note = if shown.len() > CAPTURE_MAX_SENSORS {
        shown.sort_by(|a, b| {
            a.percent_complete.total_cmp(&b.percent_complete).then(a.location.cmp(&b.location))
        });
        shown.truncate(CAPTURE_MAX_SENSORS);
        shown.sort_by(|a, b| a.location.cmp(&b.location));
        format!("; the {CAPTURE_MAX_SENSORS} least complete of {all} sensors")
    } else {
        String::new()
    };
    let days = (last - first).num_days() as usize + 1;
    let cw = (1000.0 / days as f64).clamp(1.0, 40.0);
    let rh = if shown.len() > 120 {
        8.0
    } else if shown.len() > 60 {
        10.0
    } else {
        12.0
    };
    let label_w = 8.0 + 6.6 * shown.iter().map(|s| s.location.len()).max().unwrap_or(8) as f64;
    let (left, top) = (20.0 + label_w, 110.0);
    let mw = cw * days as f64;
    let w = (left + mw + 260.0).max(1120.0);
    let h = top + rh * shown.len() as f64 + 90.0;
    let mut out = String::new();
    open_svg(&mut out, w, h);
    let expected: usize = shown.iter().map(|s| s.expected).sum();
    let valid: usize = shown.iter().map(|s| s.valid).sum();
    title(
        &mut out,
        20.0,
        "Data capture: sensors × days",
        &format!(
            "{}: {valid} of {expected} expected readings valid ({:.1}%){note}",
            data.span_text(),
            if expected > 0 { 100.0 * valid as f64 / expected as f64 } else { 0.0 }
        ),
    );
    let archived: std::collections::HashSet<NaiveDate> = data.days.iter().map(|d| d.date).collect();
    // Columns of days with no archived flight.
    let mut d = first;
    while d <= last {
        if !archived.contains(&d) {
            let xx = left + cw * (d - first).num_days() as f64;
            let _ = write!(
                out,
                r##"<rect x="{}" y="{}" width="{}" height="{}" fill="url(#hatch)"/>"##,
                n(xx),
                n(top),
                n(cw),
                n(rh * shown.len() as f64)
            );
        }
        d = d.succ_opt().expect("a day");
    }
    for (ti, (dd, label)) in month_ticks(first, last).into_iter().enumerate() {
        let xx = left + cw * (dd - first).num_days() as f64;
        let _ = write!(
            out,
            r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#bbb"/>"##,
            n(xx),
            n(top - 6.0),
            n(xx),
            n(top)
        );
        if let Some(l) = label {
            text(&mut out, xx + 2.0, top - 10.0, 11.0, "start", "normal", "#333", &l);
        }
        let _ = ti;
    }
    let pct_x = left + mw + 16.0;
    text(&mut out, pct_x, top - 10.0, 11.0, "start", "bold", "#333", "% complete");
    for (i, s) in shown.iter().enumerate() {
        let yy = top + rh * i as f64;
        text(&mut out, left - 6.0, yy + rh - 1.5, rh - 1.0, "end", "normal", "#222", &s.location);
        for (day, status, _) in &data.series[&s.location] {
            let xx = left + cw * (*day - first).num_days() as f64;
            let _ = write!(
                out,
                r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}"/>"#,
                n(xx),
                n(yy + 0.5),
                n(cw + 0.05),
                n(rh - 1.0),
                status_colour(*status)
            );
        }
        let bar = 120.0 * s.percent_complete / 100.0;
        let _ = write!(
            out,
            r##"<rect x="{}" y="{}" width="120" height="{}" fill="#eeeeee"/><rect x="{}" y="{}" width="{}" height="{}" fill="#1b9e77"/>"##,
            n(pct_x),
            n(yy + 1.0),
            n(rh - 2.0),
            n(pct_x),
            n(yy + 1.0),
            n(bar),
            n(rh - 2.0)
        );
        text(
            &mut out,
            pct_x + 126.0,
            yy + rh - 1.5,
            rh - 1.0,
            "start",
            "normal",
            "#222",
            &format!("{:.1}", s.percent_complete),
        );
    }
    let _ = write!(
        out,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#888"/>"##,
        n(left),
        n(top),
        n(mw),
        n(rh * shown.len() as f64)
    );
    let ly = h - 40.0;
    let mut lx = left;
    for (fill, label) in [
        ("#1b9e77", "valid reading"),
        ("#c51b7d", "null / NaN / invalid"),
        ("#000000", "low battery (discarded)"),
        ("#aaaaaa", "listed, not read"),
        ("#ffffff", "not listed that day"),
        ("url(#hatch)", "no flight archived"),
    ] {
        let _ = write!(
            out,
            r##"<rect x="{}" y="{}" width="16" height="12" fill="{fill}" stroke="#888"/>"##,
            n(lx),
            n(ly - 6.0)
        );
        text(&mut out, lx + 22.0, ly + 4.0, 12.0, "start", "normal", "#222", label);
        lx += 40.0 + 7.0 * label.len() as f64;
    }
    out.push_str("</svg>");
    Ok(out)
}

/// Each sensor at its place, in the marker colour of its mean reading.
pub fn map_svg(data: &PlotData) -> String {
    if data.sensors.is_empty() {
        return empty_svg("Mean reading per sensor", "the archive has no sensors");
    }
    let (mut min_x, mut max_x, mut min_y, mut max_y) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for s in &data.sensors {
        min_x = min_x.min(s.position.x);
        max_x = max_x.max(s.position.x);
        min_y = min_y.min(s.position.y);
        max_y = max_y.max(s.position.y);
    }
    let pad = 0.06 * (max_x - min_x).max(max_y - min_y).max(1e-4);
    let (min_x, max_x, min_y, max_y) = (min_x - pad, max_x + pad, min_y - pad, max_y + pad);
    let map_w = 1000.0;
    // One degree is the same length both ways, as the spec measures.
    let k = map_w / (max_x - min_x);
    let map_h = ((max_y - min_y) * k).clamp(200.0, 1400.0);
    let k = k.min(map_h / (max_y - min_y));
    let (left, top) = (80.0, 100.0);
    let w = left + map_w + 300.0;
    let h = top + map_h + 70.0;
    let px = |x: f64| left + (x - min_x) * k;
    let py = |y: f64| top + map_h - (y - min_y) * k;
    let mut out = String::new();
    open_svg(&mut out, w, h);
    let with = data.sensors.iter().filter(|s| s.mean.is_some()).count();
    title(
        &mut out,
        left,
        "Mean reading per sensor",
        &format!(
            "{}: {} sensors, {with} with valid readings; colour = the marker band of the sensor's mean; degrees at one scale both ways, as the spec measures",
            data.span_text(),
            data.sensors.len()
        ),
    );
    let _ = write!(
        out,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="#f7f7f4" stroke="#888"/>"##,
        n(left),
        n(top),
        n(map_w),
        n(map_h)
    );
    // Degree ticks.
    let step = nice_step((max_x - min_x) / 6.0);
    let mut t = (min_x / step).ceil() * step;
    while t <= max_x {
        let xx = px(t);
        let _ = write!(
            out,
            r##"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#e4e4e0"/>"##,
            n(xx),
            n(top),
            n(top + map_h)
        );
        text(
            &mut out,
            xx,
            top + map_h + 18.0,
            11.0,
            "middle",
            "normal",
            "#333",
            &format!("{t:.4}"),
        );
        t += step;
    }
    let mut t = (min_y / step).ceil() * step;
    while t <= max_y {
        let yy = py(t);
        let _ = write!(
            out,
            r##"<line x1="{1}" y1="{0}" x2="{2}" y2="{0}" stroke="#e4e4e0"/>"##,
            n(yy),
            n(left),
            n(left + map_w)
        );
        text(&mut out, left - 6.0, yy + 4.0, 11.0, "end", "normal", "#333", &format!("{t:.4}"));
        t += step;
    }
    text(
        &mut out,
        left + map_w / 2.0,
        top + map_h + 40.0,
        13.0,
        "middle",
        "normal",
        "#222",
        "longitude (°E)",
    );
    let _ = write!(
        out,
        r##"<text transform="translate({} {}) rotate(-90)" font-size="13" text-anchor="middle" fill="#222">latitude (°N)</text>"##,
        n(20.0),
        n(top + map_h / 2.0)
    );
    let r = (700.0 / (data.sensors.len() as f64).sqrt()).clamp(1.5, 9.0);
    let mut order: Vec<&SensorSummary> = data.sensors.iter().collect();
    // Higher means on top, so hot spots stay visible in dense cities.
    order.sort_by(|a, b| a.mean.unwrap_or(-1.0).total_cmp(&b.mean.unwrap_or(-1.0)));
    for s in order {
        let _ = write!(
            out,
            r##"<circle cx="{}" cy="{}" r="{}" fill="{}" stroke="{}" stroke-width="{}"><title>{}</title></circle>"##,
            n(px(s.position.x)),
            n(py(s.position.y)),
            n(r),
            s.marker_color(),
            if s.mean.is_some() { "#222" } else { "#6b6b6b" },
            n((r / 6.0).clamp(0.3, 1.2)),
            escape(&format!(
                "{}: mean {} over {} valid readings, {:.1}% complete",
                s.location,
                s.mean.map_or("none".into(), |m| format!("{m:.1}")),
                s.valid,
                s.percent_complete
            ))
        );
    }
    // The legend: the spec's bands.
    let lx = left + map_w + 30.0;
    text(&mut out, lx, top + 10.0, 13.0, "start", "bold", "#222", "mean reading");
    for b in 0..8u8 {
        let yy = top + 30.0 + 24.0 * f64::from(7 - b);
        let _ = write!(
            out,
            r##"<circle cx="{}" cy="{}" r="8" fill="{}" stroke="#222"/>"##,
            n(lx + 8.0),
            n(yy),
            Marker::Band(b).colour()
        );
        let count = data
            .sensors
            .iter()
            .filter(|s| s.mean.is_some() && s.marker_color() == Marker::Band(b).colour())
            .count();
        text(
            &mut out,
            lx + 24.0,
            yy + 4.0,
            12.0,
            "start",
            "normal",
            "#222",
            &format!("{} – {}  ({count})", 32 * u32::from(b), 32 * u32::from(b) + 32),
        );
    }
    let yy = top + 30.0 + 24.0 * 8.0 + 10.0;
    let _ = write!(
        out,
        r##"<circle cx="{}" cy="{}" r="8" fill="#aaaaaa" stroke="#6b6b6b"/>"##,
        n(lx + 8.0),
        n(yy)
    );
    text(
        &mut out,
        lx + 24.0,
        yy + 4.0,
        12.0,
        "start",
        "normal",
        "#222",
        &format!("no valid reading  ({})", data.sensors.len() - with),
    );
    out.push_str("</svg>");
    out
}

/// The `width` of a drawing made here (its root element's attribute).
pub fn svg_width(svg: &str) -> Option<f64> {
    let rest = svg.split_once("width=\"")?.1;
    rest.split_once('"')?.0.parse().ok()
}

/// A round step (1, 2 or 5 × 10^k) near `raw`.
fn nice_step(raw: f64) -> f64 {
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), Some(2.5));
        assert_eq!(quantile(&v, 0.25), Some(1.75));
        assert_eq!(quantile(&[], 0.5), None);
    }

    #[test]
    fn viridis_runs_from_purple_to_yellow() {
        assert_eq!(viridis(0.0), "#440154");
        assert_eq!(viridis(1.0), "#fde725");
        assert_eq!(viridis(-3.0), "#440154");
    }

    #[test]
    fn month_ticks_label_every_third_month_over_two_years() {
        let t = month_ticks(
            NaiveDate::from_ymd_opt(2020, 1, 1).unwrap(),
            NaiveDate::from_ymd_opt(2021, 12, 31).unwrap(),
        );
        assert_eq!(t.len(), 24);
        let labels: Vec<_> = t.iter().filter_map(|(_, l)| l.clone()).collect();
        assert_eq!(labels.len(), 8);
        assert_eq!(labels[0], "Jan 2020");
        assert_eq!(labels[1], "Apr 2020");
    }
}
