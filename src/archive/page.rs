//! `archive view`: one self-contained HTML page (no network, opens from
//! disk) with the calendar of the network's daily mean; click a day to see
//! that day's map (sensors in their marker colours, the flights), click a
//! sensor for its series against the network's median and middle 50 %.
//! Arrow keys step through the days; `#day=YYYY-MM-DD&sensor=NAME` in the
//! address opens there.
//!
//! The calendar is [`super::plot::calendar_svg`]'s drawing; the day map
//! and the series are drawn by the page's script from the embedded data.

use std::fmt::Write as _;

use rusqlite::params;
use serde_json::{json, Value};

use super::gpkg;
use super::plot::{self, PlotData};
use super::record::Status;
use super::store::Archive;
use crate::error::Error;

/// Coordinates in the page are rounded to 1e-7 degrees (about a
/// centimetre): enough to draw, a third of the bytes.
fn c(v: f64) -> Value {
    json!((v * 1e7).round() / 1e7)
}

fn data_json(archive: &Archive, data: &PlotData) -> Result<String, Error> {
    let path = archive.path();
    let bad = |e: rusqlite::Error| {
        Error::Usage(format!("{}: cannot read the archive: {e}", path.display()))
    };
    let index: std::collections::HashMap<&str, usize> =
        data.sensors.iter().enumerate().map(|(i, s)| (s.location.as_str(), i)).collect();
    let sensors: Vec<Value> = data
        .sensors
        .iter()
        .map(|s| {
            json!([
                s.location,
                c(s.position.x),
                c(s.position.y),
                s.mean.map(|m| (m * 100.0).round() / 100.0),
                (s.percent_complete * 10.0).round() / 10.0,
                s.valid,
                s.expected,
                s.longest_gap
            ])
        })
        .collect();
    let days: Vec<Value> = data
        .days
        .iter()
        .map(|d| {
            let r2 = |v: Option<f64>| v.map(|v| (v * 100.0).round() / 100.0);
            json!([
                d.date.to_string(),
                r2(d.mean),
                r2(d.median),
                r2(d.q1),
                r2(d.q3),
                d.valid,
                d.expected
            ])
        })
        .collect();
    let day_index: std::collections::HashMap<String, usize> =
        data.days.iter().enumerate().map(|(i, d)| (d.date.to_string(), i)).collect();
    let mut rows: Vec<Vec<Value>> = vec![Vec::new(); data.days.len()];
    {
        let mut st = archive
            .conn()
            .prepare("SELECT day, location, status, reading, battery, sortie, geom FROM readings ORDER BY day, location")
            .map_err(bad)?;
        let mut q = st.query([]).map_err(bad)?;
        while let Some(r) = q.next().map_err(bad)? {
            let day: String = r.get(0).map_err(bad)?;
            let loc: String = r.get(1).map_err(bad)?;
            let status: String = r.get(2).map_err(bad)?;
            let reading: Option<f64> = r.get(3).map_err(bad)?;
            let battery: Option<f64> = r.get(4).map_err(bad)?;
            let sortie: Option<i64> = r.get(5).map_err(bad)?;
            let blob: Vec<u8> = r.get(6).map_err(bad)?;
            let p = gpkg::decode_point(&blob)
                .map_err(|e| Error::Usage(format!("{}: {e}", path.display())))?;
            let s = Status::ALL.iter().position(|s| s.name() == status).unwrap_or(0);
            if let (Some(&di), Some(&si)) = (day_index.get(&day), index.get(loc.as_str())) {
                rows[di].push(json!([
                    si,
                    s,
                    reading,
                    battery.map(|b| (b * 10.0).round() / 10.0),
                    sortie,
                    c(p.x),
                    c(p.y)
                ]));
            }
        }
    }
    let mut flights: Vec<Vec<Value>> = vec![Vec::new(); data.days.len()];
    {
        let mut st = archive
            .conn()
            .prepare(
                "SELECT day, sortie, depot, moves, metres, geom FROM flights ORDER BY day, sortie",
            )
            .map_err(bad)?;
        let mut q = st.query(params![]).map_err(bad)?;
        while let Some(r) = q.next().map_err(bad)? {
            let day: String = r.get(0).map_err(bad)?;
            let sortie: i64 = r.get(1).map_err(bad)?;
            let depot: Option<String> = r.get(2).map_err(bad)?;
            let moves: i64 = r.get(3).map_err(bad)?;
            let metres: f64 = r.get(4).map_err(bad)?;
            let blob: Vec<u8> = r.get(5).map_err(bad)?;
            let pts = gpkg::decode_linestring(&blob)
                .map_err(|e| Error::Usage(format!("{}: {e}", path.display())))?;
            let flat: Vec<Value> = pts.iter().flat_map(|p| [c(p.x), c(p.y)]).collect();
            if let Some(&di) = day_index.get(&day) {
                flights[di].push(json!([sortie, depot, moves, metres.round(), flat]));
            }
        }
    }
    let v = json!({
        "statuses": Status::ALL.iter().map(|s| s.name()).collect::<Vec<_>>(),
        "sensors": sensors,
        "days": days,
        "rows": rows,
        "flights": flights,
        "palette": crate::render::SORTIE_COLOURS,
    });
    // Safe inside a <script> element.
    Ok(v.to_string().replace("</", "<\\/"))
}

/// The page of the archive.
pub fn html(archive: &Archive, data: &PlotData, title: &str) -> Result<String, Error> {
    let calendar = plot::calendar_svg(data);
    let json = data_json(archive, data)?;
    let mut out = String::with_capacity(json.len() + calendar.len() + 20_000);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><style>{CSS}</style></head><body>\
         <header><h1>{}</h1><p id=\"summary\"></p></header>\
         <section id=\"calendar\">{calendar}</section>\
         <section id=\"panels\"><div class=\"panel\"><h2 id=\"day-title\">Click a day in the calendar</h2>\
         <p id=\"day-info\" class=\"info\"></p><svg id=\"daymap\" viewBox=\"0 0 640 480\"></svg>\
         <p class=\"hint\">Click a sensor for its series. ← → step through the days.</p></div>\
         <div class=\"panel\"><h2 id=\"sensor-title\">Click a sensor on the map</h2>\
         <p id=\"sensor-info\" class=\"info\"></p><svg id=\"series\" viewBox=\"0 0 640 330\"></svg>\
         <p class=\"legend\"><span class=\"sw\" style=\"background:#d95f02\"></span>this sensor \
         <span class=\"sw\" style=\"background:#2166ac\"></span>network median \
         <span class=\"sw\" style=\"background:#9ecae1\"></span>network middle 50 % \
         <span class=\"sw\" style=\"background:#c51b7d\"></span>no value \
         <span class=\"sw\" style=\"background:#000\"></span>low battery</p></div></section>\
         <script id=\"archive-data\" type=\"application/json\">{json}</script><script>{JS}</script></body></html>\n",
        crate::render::escape(title),
        crate::render::escape(title),
    );
    Ok(out)
}

const CSS: &str = r###"
body{font-family:"DejaVu Sans",Verdana,Arial,sans-serif;margin:0 18px 24px;color:#222;background:#fff}
header h1{font-size:22px;margin:14px 0 2px}header p{margin:0 0 8px;color:#444}
#calendar svg{width:100%;height:auto;max-width:1250px}
#calendar rect[data-day]{cursor:pointer}
#calendar rect.sel{stroke:#e41a1c;stroke-width:2.5}
#panels{display:flex;flex-wrap:wrap;gap:18px}
.panel{flex:1 1 560px;border:1px solid #ddd;border-radius:6px;padding:8px 12px}
.panel h2{font-size:17px;margin:4px 0}
.info{margin:2px 0 6px;color:#444;font-size:13px;min-height:1.3em}
.hint,.legend{font-size:12px;color:#555;margin:4px 0}
.sw{display:inline-block;width:12px;height:12px;margin:0 3px 0 10px;vertical-align:-1px;border:1px solid #888}
svg#daymap,svg#series{width:100%;height:auto;background:#fafaf7;border:1px solid #eee}
svg#daymap circle{cursor:pointer}
"###;

const JS: &str = r###""use strict";
const D = JSON.parse(document.getElementById("archive-data").textContent);
const BANDS = ["#00ff00","#40ff00","#80ff00","#c0ff00","#ffc000","#ff8000","#ff4000","#ff0000"];
const NS = "http://www.w3.org/2000/svg";
const dayIndex = new Map(D.days.map((d, i) => [d[0], i]));
const series = D.sensors.map(() => []);
D.rows.forEach((rows, di) => rows.forEach(r => series[r[0]].push([di, r[1], r[2]])));
let curDay = -1, curSensor = -1;
function el(tag, attrs, parent) {
  const e = document.createElementNS(NS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}
function colour(status, reading) {
  const s = D.statuses[status];
  if (s === "not-visited") return "#aaaaaa";
  if (s === "valid") return BANDS[Math.min(7, Math.floor(reading / 32))];
  return "#000000";
}
function fmt(v, d) { return v === null || v === undefined ? "none" : v.toFixed(d); }
const first = D.days.length ? D.days[0][0] : "";
const validDays = D.days.filter(d => d[1] !== null).length;
document.getElementById("summary").textContent = D.days.length
  ? `${D.days.length} days from ${first} to ${D.days[D.days.length - 1][0]}, ${D.sensors.length} sensors, ${validDays} days with valid readings. Click a day.`
  : "The archive has no days.";
function showDay(di) {
  if (di < 0 || di >= D.days.length) return;
  curDay = di;
  const d = D.days[di];
  document.querySelectorAll("#calendar rect.sel").forEach(r => r.classList.remove("sel"));
  const cell = document.querySelector(`#calendar rect[data-day="${d[0]}"]`);
  if (cell) cell.classList.add("sel");
  const rows = D.rows[di], fl = D.flights[di];
  const moves = fl.reduce((a, f) => a + f[2], 0), metres = fl.reduce((a, f) => a + f[3], 0);
  const low = rows.filter(r => D.statuses[r[1]] === "low-battery").length;
  document.getElementById("day-title").textContent = `Day ${d[0]}`;
  document.getElementById("day-info").textContent =
    `${d[5]} valid readings of ${d[6]} sensors; mean ${fmt(d[1], 1)}, median ${fmt(d[2], 1)}; ` +
    `${low} low batteries; ${fl.length} flight${fl.length === 1 ? "" : "s"}, ${moves} moves, ${metres} m`;
  const svg = document.getElementById("daymap");
  svg.innerHTML = "";
  let xs = [], ys = [];
  rows.forEach(r => { xs.push(r[5]); ys.push(r[6]); });
  fl.forEach(f => { for (let i = 0; i < f[4].length; i += 2) { xs.push(f[4][i]); ys.push(f[4][i + 1]); } });
  if (!xs.length) return;
  let x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
  const pad = 0.05 * Math.max(x1 - x0, y1 - y0, 1e-4);
  x0 -= pad; x1 += pad; y0 -= pad; y1 += pad;
  const k = Math.min(620 / (x1 - x0), 460 / (y1 - y0));
  const ox = 10 + (620 - k * (x1 - x0)) / 2, oy = 10 + (460 - k * (y1 - y0)) / 2;
  const px = x => ox + (x - x0) * k, py = y => oy + (y1 - y) * k;
  fl.forEach(f => {
    const pts = [];
    for (let i = 0; i < f[4].length; i += 2) pts.push(px(f[4][i]).toFixed(1) + "," + py(f[4][i + 1]).toFixed(1));
    el("polyline", {points: pts.join(" "), fill: "none", stroke: D.palette[(f[0] - 1) % D.palette.length],
      "stroke-width": rows.length > 500 ? 0.8 : 1.6, "stroke-opacity": 0.8}, svg);
  });
  const r = Math.max(1.5, Math.min(7, 140 / Math.sqrt(rows.length)));
  rows.forEach(row => {
    const s = D.statuses[row[1]];
    const c = el("circle", {cx: px(row[5]).toFixed(1), cy: py(row[6]).toFixed(1), r: r,
      fill: colour(row[1], row[2]), stroke: row[0] === curSensor ? "#e41a1c" : "#333",
      "stroke-width": row[0] === curSensor ? 3 : 0.8}, svg);
    const t = el("title", {}, c);
    t.textContent = `${D.sensors[row[0]][0]}: ${s}` + (row[2] !== null ? ` ${row[2]}` : "") +
      (row[3] !== null ? `, battery ${row[3]} %` : "") + (row[4] !== null ? `, sortie ${row[4]}` : "");
    c.addEventListener("click", () => showSensor(row[0]));
  });
  updateHash();
}
function showSensor(si) {
  curSensor = si;
  const s = D.sensors[si];
  document.getElementById("sensor-title").textContent = `Sensor ${s[0]}`;
  document.getElementById("sensor-info").textContent =
    `${s[5]} valid readings on ${s[6]} days listed (${s[4]} % complete), mean ${fmt(s[3], 1)}, longest gap ${s[7]} days`;
  const svg = document.getElementById("series");
  svg.innerHTML = "";
  const L = 50, T = 10, W = 580, H = 260;
  const t0 = Date.parse(D.days[0][0]), t1 = Date.parse(D.days[D.days.length - 1][0]);
  const span = Math.max(1, t1 - t0);
  const x = di => L + W * (Date.parse(D.days[di][0]) - t0) / span, y = v => T + H * (1 - v / 256);
  for (let v = 0; v <= 256; v += 64) {
    el("line", {x1: L, x2: L + W, y1: y(v), y2: y(v), stroke: "#e3e3e3"}, svg);
    const t = el("text", {x: L - 5, y: y(v) + 4, "font-size": 11, "text-anchor": "end", fill: "#333"}, svg);
    t.textContent = v;
  }
  const lab = el("text", {x: L, y: T + H + 30, "font-size": 11, fill: "#333"}, svg);
  lab.textContent = D.days[0][0];
  const lab2 = el("text", {x: L + W, y: T + H + 30, "font-size": 11, fill: "#333", "text-anchor": "end"}, svg);
  lab2.textContent = D.days[D.days.length - 1][0];
  const ylab = el("text", {x: 12, y: T + H / 2, "font-size": 11, fill: "#333", "text-anchor": "middle",
    transform: `rotate(-90 12 ${T + H / 2})`}, svg);
  ylab.textContent = "reading (raw, 0–256)";
  // The network band and median, broken at days that are not archived.
  let run = [];
  const runs = [];
  D.days.forEach((d, di) => {
    const next = di > 0 && Date.parse(d[0]) - Date.parse(D.days[di - 1][0]) === 86400000;
    if (d[2] === null || !next) { if (run.length) runs.push(run); run = []; }
    if (d[2] !== null) run.push(di);
  });
  if (run.length) runs.push(run);
  runs.forEach(rn => {
    const up = rn.map(di => x(di).toFixed(1) + "," + y(D.days[di][4]).toFixed(1));
    const down = rn.slice().reverse().map(di => x(di).toFixed(1) + "," + y(D.days[di][3]).toFixed(1));
    el("polygon", {points: up.concat(down).join(" "), fill: "#9ecae1", "fill-opacity": 0.55}, svg);
    el("polyline", {points: rn.map(di => x(di).toFixed(1) + "," + y(D.days[di][2]).toFixed(1)).join(" "),
      fill: "none", stroke: "#2166ac", "stroke-width": 1}, svg);
  });
  const rows = series[si];
  let prev = null, pts = [];
  const flush = () => { if (pts.length > 1) el("polyline", {points: pts.join(" "), fill: "none", stroke: "#d95f02", "stroke-width": 1.4}, svg); pts = []; };
  rows.forEach(r => {
    const st = D.statuses[r[1]];
    if (st === "valid") {
      if (prev !== null && Date.parse(D.days[r[0]][0]) - Date.parse(D.days[prev][0]) !== 86400000) flush();
      pts.push(x(r[0]).toFixed(1) + "," + y(r[2]).toFixed(1));
      prev = r[0];
    } else if (st === "low-battery") {
      el("path", {d: `M${x(r[0]) - 3} ${T + H + 6}l6 6M${x(r[0]) + 3} ${T + H + 6}l-6 6`, stroke: "#000", "stroke-width": 1.4}, svg);
    } else if (st !== "not-visited") {
      el("path", {d: `M${x(r[0])} ${T + H + 5}l4 7h-8z`, fill: "#c51b7d"}, svg);
    }
  });
  flush();
  rows.forEach(r => {
    if (D.statuses[r[1]] === "valid") {
      const c = el("circle", {cx: x(r[0]).toFixed(1), cy: y(r[2]).toFixed(1), r: 2.6, fill: "#d95f02"}, svg);
      el("title", {}, c).textContent = `${D.days[r[0]][0]}: ${r[2]}`;
    }
  });
  if (curDay >= 0) {
    el("line", {x1: x(curDay), x2: x(curDay), y1: T, y2: T + H, stroke: "#e41a1c", "stroke-dasharray": "3 3"}, svg);
    document.querySelectorAll("#daymap circle").forEach((c, i) => {
      const row = D.rows[curDay][i];
      c.setAttribute("stroke", row[0] === si ? "#e41a1c" : "#333");
      c.setAttribute("stroke-width", row[0] === si ? 3 : 0.8);
    });
  }
  updateHash();
}
function updateHash() {
  const parts = [];
  if (curDay >= 0) parts.push("day=" + D.days[curDay][0]);
  if (curSensor >= 0) parts.push("sensor=" + encodeURIComponent(D.sensors[curSensor][0]));
  history.replaceState(null, "", "#" + parts.join("&"));
}
document.querySelectorAll("#calendar rect[data-day]").forEach(r =>
  r.addEventListener("click", () => { const i = dayIndex.get(r.getAttribute("data-day")); if (i !== undefined) showDay(i); }));
document.addEventListener("keydown", e => {
  if (e.key === "ArrowRight") showDay(Math.min(D.days.length - 1, curDay + 1));
  if (e.key === "ArrowLeft") showDay(Math.max(0, curDay - 1));
});
const h = new URLSearchParams(location.hash.slice(1));
if (h.get("day") && dayIndex.has(h.get("day"))) showDay(dayIndex.get(h.get("day")));
else if (D.days.length) showDay(D.days.length - 1);
const want = h.get("sensor");
const si = want ? D.sensors.findIndex(s => s[0] === want) : -1;
if (si >= 0) showSensor(si);
else if (D.sensors.length && curDay >= 0 && D.rows[curDay].length) showSensor(D.rows[curDay][0][0]);
"###;
