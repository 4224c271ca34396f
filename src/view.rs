//! The offline viewer: one self-contained HTML page (inline SVG, CSS, JS
//! and font; no network access) showing the same map as `render`, where
//! hovering or clicking a marker shows the sensor's address, position,
//! reading, battery and state, and the flight can be stepped through move
//! by move. Also [`load`], which builds a [`MapData`] from the files a
//! flight wrote plus a data source.
//!
//! A fleet day has its own page ([`day_html`], in `view/day.rs`) on the
//! same skeleton: a list of sorties to pick from, stepping within the
//! chosen sortie, pan and zoom.
//!
//! The page works opened straight from disk (`file://`): all data is in a
//! JSON `<script>` block, and all text from data is escaped or set through
//! `textContent`.

mod day;

use std::path::{Path, PathBuf};

use chrono::NaiveDate;
use serde_json::json;

use crate::error::Error;
use crate::render::{self, MapData, RenderOptions};
use crate::source::{load_day, load_zones, DataSource};
use crate::world::READ_RANGE;

pub use day::day_html;

/// A map loaded from files, and what the user should know about it.
#[derive(Debug)]
pub struct Loaded {
    /// The map.
    pub map: MapData,
    /// Things that are missing or odd (shown in the viewer, printed by the
    /// command line).
    pub notes: Vec<String>,
}

/// The flightpath file written beside a readings file
/// (`readings-DD-MM-YYYY.geojson` → `flightpath-DD-MM-YYYY.txt`).
pub fn flightpath_beside(readings: &Path) -> Option<PathBuf> {
    let name = readings.file_name()?.to_str()?;
    let rest = name.strip_prefix("readings-")?.strip_suffix(".geojson")?;
    Some(readings.with_file_name(format!("flightpath-{rest}.txt")))
}

/// Loads `readings` with the no-fly zones of `source`. The date is `date`
/// or, failing that, the one in the file name; when it is known, the day's
/// batteries and readings are loaded from `source` if it has them. When
/// `flightpath` is `None` a flightpath file beside the readings is used if
/// there is one, for the move of every read. With the day's data, the
/// title gets the proven lower bound on the moves (`bound` says which).
pub fn load(
    readings: &Path,
    source: &dyn DataSource,
    date: Option<NaiveDate>,
    flightpath: Option<&Path>,
    bound: crate::plan::bound::Strength,
) -> Result<Loaded, Error> {
    let read = crate::source::read_text_file;
    let text = read(readings)?;
    let zones = load_zones(source)?;
    let mut map = MapData::from_readings(&text, &readings.display().to_string(), zones)?;
    let mut notes = Vec::new();
    map.date = date.or_else(|| render::date_from_file_name(&readings.display().to_string()));
    match map.date {
        None => notes.push(
            "the date is unknown (give --date, or name the file readings-DD-MM-YYYY.geojson): \
             readings and batteries are not shown"
                .to_string(),
        ),
        Some(d) => match load_day(source, d) {
            Ok(day) => {
                let matched = map.add_day(&day.world);
                map.lower_bound = lower_bound(&map, &day.world, bound);
                if matched < map.sensors.len() {
                    notes.push(format!(
                        "{} of {} sensors are not in {}'s data for {d}: is the data source right? \
                         (the buildings come from it too)",
                        map.sensors.len() - matched,
                        map.sensors.len(),
                        source.locate("")
                    ));
                }
            }
            Err(e) => notes.push(format!("readings and batteries are not shown: {e}")),
        },
    }
    let fp = match flightpath {
        Some(p) => Some(p.to_path_buf()),
        None => flightpath_beside(readings).filter(|p| p.is_file()),
    };
    match fp {
        Some(p) => {
            map.add_flightpath(&read(&p)?);
        }
        None => notes.push(
            "no flightpath file beside the readings: the move of each read is not known".into(),
        ),
    }
    Ok(Loaded { map, notes })
}

/// The planner's proven lower bound for a flight from the map's start
/// reading the map's visited sensors, when they are all in `world` and the
/// start is a free position.
fn lower_bound(
    map: &MapData,
    world: &crate::world::World,
    bound: crate::plan::bound::Strength,
) -> Option<usize> {
    let start = *map.path.first()?;
    if !world.position_is_free(start) {
        return None;
    }
    let read: Option<Vec<usize>> = map
        .sensors
        .iter()
        .filter(|s| s.visited())
        .map(|s| world.sensor_index(&s.location))
        .collect();
    let read = read?;
    Some(match bound {
        crate::plan::bound::Strength::Pairwise => {
            crate::plan::bound::lower_bound(world, start, &read)
        }
        crate::plan::bound::Strength::Strong => crate::plan::bound::strongest(world, start, &read),
    })
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let b = [c[0], c.get(1).copied().unwrap_or(0), c.get(2).copied().unwrap_or(0)];
        let v = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= c.len() {
                out.push(A[((v >> (18 - 6 * i)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The page's data as JSON, safe to put inside a `<script>` element.
fn data_json(map: &MapData, notes: &[String]) -> String {
    let opts = RenderOptions::default();
    let l = render::layout(map, &opts);
    let r = |v: f64| (v * 100.0).round() / 100.0;
    let path: Vec<_> = map
        .path
        .iter()
        .map(|p| {
            let (x, y) = l.to_canvas(*p);
            json!([r(x), r(y), p.x, p.y])
        })
        .collect();
    let sensors: Vec<_> = map
        .sensors
        .iter()
        .map(|s| {
            let (x, y) = l.to_canvas(s.position);
            json!({
                "location": s.location,
                "lng": s.position.x,
                "lat": s.position.y,
                "x": r(x),
                "y": r(y),
                "colour": s.colour,
                "symbol": s.symbol.map(|m| m.name()),
                "state": s.state(),
                "reading": s.reading,
                "battery": s.battery,
                "read_at": s.read_at,
            })
        })
        .collect();
    let batteries: Vec<usize> = map
        .sensors
        .iter()
        .enumerate()
        .filter(|(_, s)| map.battery_list().iter().any(|b| b.location == s.location))
        .map(|(i, _)| i)
        .collect();
    let (title, subtitle) = render::titles(map);
    let data = json!({
        "title": title,
        "subtitle": subtitle,
        "moves": map.moves(),
        "path": path,
        "sensors": sensors,
        "batteries": batteries,
        "reads_known": map.sensors.iter().any(|s| s.read_at.is_some()),
        "day_known": map.sensors.iter().any(|s| s.battery.is_some()),
        "read_range": READ_RANGE,
        "read_range_px": r(READ_RANGE * l.scale),
        "notes": notes,
    });
    // Nothing in the JSON may close the script element.
    script_safe(data.to_string())
}

/// The start of a viewer page up to and including `<body>`: the security
/// policy (nothing from the network), the title, the embedded font and
/// the styles (`CSS`, then `extra_css`).
fn page_start(title: &str, capacity: usize, extra_css: &str) -> String {
    let mut page = String::with_capacity(capacity);
    page.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    page.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    page.push_str(
        "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; \
         style-src 'unsafe-inline'; script-src 'unsafe-inline'; font-src data:; img-src data:\">\n",
    );
    page.push_str(&format!("<title>{}</title>\n<style>\n", render::escape(title)));
    page.push_str(&format!(
        "@font-face {{ font-family: \"{f}\"; font-weight: normal; src: url(data:font/ttf;base64,{}) format(\"truetype\"); }}\n\
         @font-face {{ font-family: \"{f}\"; font-weight: bold; src: url(data:font/ttf;base64,{}) format(\"truetype\"); }}\n",
        base64(render::bundled_font()),
        base64(render::bundled_bold_font()),
        f = render::FAMILY,
    ));
    page.push_str(CSS);
    page.push_str(extra_css);
    page.push_str("</style>\n</head>\n<body>\n");
    page
}

/// Makes JSON safe to put inside a `<script>` element.
fn script_safe(json: String) -> String {
    json.replace('<', "\\u003c").replace('>', "\\u003e").replace('&', "\\u0026")
}

/// The viewer page for `map`, with `notes` shown to the reader.
pub fn html(map: &MapData, notes: &[String]) -> String {
    let svg = render::svg(map, &RenderOptions::default());
    let (title, _) = render::titles(map);
    let mut page = page_start(&title, svg.len() + 96 * 1024, "");
    page.push_str(concat!(
        "<div id=\"controls\" role=\"toolbar\" aria-label=\"Step through the flight\">",
        "<button id=\"first\" title=\"Back to the start (Home)\">Start</button>",
        "<button id=\"prev\" title=\"Previous move (Left arrow)\">&#x25C0; Back</button>",
        "<button id=\"play\" title=\"Play or pause (Space)\">Play</button>",
        "<button id=\"next\" title=\"Next move (Right arrow)\">Next &#x25B6;</button>",
        "<button id=\"last\" title=\"The whole flight (End)\">End</button>",
        "<input id=\"move\" type=\"range\" min=\"0\" value=\"0\" step=\"1\" aria-label=\"Move\">",
        "<span id=\"move-info\" aria-live=\"polite\"></span></div>\n",
        "<div id=\"layout\"><div id=\"map\">",
    ));
    page.push_str(&svg);
    page.push_str(concat!(
        "</div>\n<aside id=\"panel\">",
        "<section><h2>Sensor</h2><div id=\"sensor-info\"><p class=\"hint\">Hover over or click a marker.</p></div></section>",
        "<section><h2>Batteries to replace</h2><ul id=\"battery-list\"></ul></section>",
        "<section id=\"notes-box\"><h2>Notes</h2><ul id=\"notes\"></ul></section>",
        "<section><h2>Keys</h2><p class=\"hint\">&#x2190; &#x2192; step, Home/End, Space plays. ",
        "Add <code>#move=12</code> or <code>#sensor=3</code> to the address to open there.</p></section>",
        "</aside></div>\n<div id=\"tooltip\" hidden></div>\n",
        "<script id=\"flight-data\" type=\"application/json\">",
    ));
    page.push_str(&data_json(map, notes));
    page.push_str("</script>\n<script>\n");
    page.push_str(JS);
    page.push_str("</script>\n</body>\n</html>\n");
    page
}

const CSS: &str = r##"
* { box-sizing: border-box; }
body { margin: 0; font-family: "Aqmaps Sans", "DejaVu Sans", Verdana, Arial, sans-serif; color: #1b2330; background: #eef0f3; }
#controls { position: sticky; top: 0; z-index: 2; display: flex; gap: 6px; align-items: center; padding: 8px 12px; background: #1b2330; color: #fff; flex-wrap: wrap; }
#controls button { font: inherit; min-width: 40px; padding: 4px 10px; border: 1px solid #5a6374; border-radius: 4px; background: #2c3646; color: #fff; cursor: pointer; }
#controls button:hover { background: #3b4960; }
#move { flex: 1 1 240px; }
#move-info { flex: 1 1 100%; font-size: 14px; min-height: 1.3em; }
#layout { display: flex; gap: 12px; padding: 12px; align-items: flex-start; }
#map { flex: 1 1 auto; min-width: 0; background: #fff; border-radius: 6px; box-shadow: 0 1px 3px rgba(0,0,0,.15); }
#map svg { display: block; width: 100%; height: auto; }
#panel { flex: 0 0 300px; background: #fff; border-radius: 6px; padding: 4px 14px 10px; box-shadow: 0 1px 3px rgba(0,0,0,.15); font-size: 14px; }
#panel h2 { font-size: 15px; margin: 12px 0 6px; }
#panel dl { display: grid; grid-template-columns: auto 1fr; gap: 3px 10px; margin: 0; }
#panel dt { color: #5b6574; }
#panel dd { margin: 0; overflow-wrap: anywhere; }
#panel ul { margin: 0; padding-left: 18px; }
#panel li { cursor: pointer; }
#panel li:hover { text-decoration: underline; }
.hint { color: #5b6574; margin: 0; }
.swatch { display: inline-block; width: 12px; height: 12px; border-radius: 50%; border: 1px solid #333; vertical-align: -1px; margin-right: 4px; }
.sensor { cursor: pointer; }
.sensor:hover > g > circle:first-child, .sensor.selected > g > circle:first-child { stroke: #e11d48; stroke-width: 3.5; }
.sensor.pending { opacity: .45; }
.sensor.pending.selected, .sensor.pending:hover { opacity: 1; }
.sensor.just-read > g > circle:first-child { stroke: #e11d48; stroke-width: 4; }
#overlay { pointer-events: none; }
#tooltip { position: fixed; z-index: 3; max-width: 320px; padding: 6px 9px; background: rgba(27,35,48,.95); color: #fff; border-radius: 4px; font-size: 13px; pointer-events: none; white-space: pre-line; }
@media (max-width: 900px) { #layout { flex-direction: column; } #panel { flex-basis: auto; width: 100%; } }
"##;

const JS: &str = r##""use strict";
(function () {
  var data = JSON.parse(document.getElementById("flight-data").textContent);
  var NS = "http://www.w3.org/2000/svg";
  var svg = document.querySelector("#map svg");
  var overlay = svg.querySelector("#overlay");
  var sensorsGroup = svg.querySelector("#sensors");
  var markers = Array.prototype.slice.call(svg.querySelectorAll(".sensor"));
  var path = data.path, moves = data.moves, k = 0, timer = null, selected = -1;

  function el(name, attrs) {
    var e = document.createElementNS(NS, name);
    for (var a in attrs) e.setAttribute(a, attrs[a]);
    return e;
  }
  function byId(id) { return document.getElementById(id); }
  function fmt(v, d) { return Number(v).toFixed(d); }
  function pos(lat, lng) { return fmt(lat, 6) + ", " + fmt(lng, 6); }

  var flown = el("polyline", { id: "flown", fill: "none", stroke: "#f59e0b", "stroke-width": "7",
    "stroke-opacity": "0.5", "stroke-linecap": "round", "stroke-linejoin": "round" });
  sensorsGroup.parentNode.insertBefore(flown, sensorsGroup);
  var range = el("circle", { id: "read-range", r: data.read_range_px, fill: "#e11d48", "fill-opacity": "0.07",
    stroke: "#e11d48", "stroke-width": "1.2", "stroke-dasharray": "4 3" });
  var current = el("line", { id: "current-move", stroke: "#e11d48", "stroke-width": "4.5", "stroke-linecap": "round" });
  var drone = el("circle", { id: "drone", r: "7", fill: "#e11d48", stroke: "#fff", "stroke-width": "2.5" });
  overlay.appendChild(range);
  overlay.appendChild(current);
  overlay.appendChild(drone);

  var slider = byId("move");
  slider.max = String(moves);

  function heading(a, b) {
    var deg = Math.atan2(b[3] - a[3], b[2] - a[2]) * 180 / Math.PI;
    return ((Math.round(deg / 10) * 10) % 360 + 360) % 360;
  }
  function inRange(p) {
    var out = [];
    data.sensors.forEach(function (s, i) {
      if (Math.hypot(s.lng - p[2], s.lat - p[3]) < data.read_range) out.push(i);
    });
    return out;
  }

  function setMove(n) {
    if (!path.length) { byId("move-info").textContent = "This file has no flight line."; return; }
    k = Math.max(0, Math.min(moves, n));
    slider.value = String(k);
    var p = path[k];
    flown.setAttribute("points", path.slice(0, k + 1).map(function (q) { return q[0] + "," + q[1]; }).join(" "));
    drone.setAttribute("cx", p[0]); drone.setAttribute("cy", p[1]);
    range.setAttribute("cx", p[0]); range.setAttribute("cy", p[1]);
    var text;
    if (k === 0) {
      current.setAttribute("visibility", "hidden");
      text = "Start (move 0 of " + moves + ") at " + pos(p[3], p[2]) + ".";
    } else {
      var a = path[k - 1];
      current.setAttribute("visibility", "visible");
      current.setAttribute("x1", a[0]); current.setAttribute("y1", a[1]);
      current.setAttribute("x2", p[0]); current.setAttribute("y2", p[1]);
      text = "Move " + k + " of " + moves + ": heading " + heading(a, p) + "\u00b0, from " +
        pos(a[3], a[2]) + " to " + pos(p[3], p[2]) + ".";
      if (data.reads_known) {
        var read = [];
        data.sensors.forEach(function (s) { if (s.read_at === k) read.push(s.location); });
        text += read.length ? " Read " + read.join(", ") + "." : " No sensor read.";
      } else {
        var near = inRange(p).map(function (i) { return data.sensors[i].location; });
        if (near.length) text += " In range: " + near.join(", ") + ".";
      }
    }
    if (k === moves && moves > 0) text += " End of the flight.";
    byId("move-info").textContent = text;
    markers.forEach(function (m) {
      var s = data.sensors[Number(m.getAttribute("data-i"))];
      var known = data.reads_known && s.read_at !== null;
      m.classList.toggle("pending", known && s.read_at > k);
      m.classList.toggle("just-read", known && s.read_at === k && k > 0);
    });
  }

  function details(i) {
    var s = data.sensors[i];
    var rows = [
      ["Address", s.location],
      ["Position", pos(s.lat, s.lng) + " (lat, lng)"],
      ["State", s.state],
      ["Reading", s.reading !== null ? s.reading : (data.day_known ? "not in the day's data" : "unknown (day's data not loaded)")],
      ["Battery", s.battery !== null ? fmt(s.battery, 1) + " %" : (data.day_known ? "not in the day's data" : "unknown (day's data not loaded)")],
      ["Read after", s.read_at !== null ? "move " + s.read_at : (s.symbol === null ? "not read" : "unknown move")],
      ["Marker", s.colour + (s.symbol ? ", " + s.symbol : ", no symbol")]
    ];
    return rows;
  }
  function showDetails(i) {
    var box = byId("sensor-info");
    box.textContent = "";
    var dl = document.createElement("dl");
    details(i).forEach(function (r) {
      var dt = document.createElement("dt"); dt.textContent = r[0];
      var dd = document.createElement("dd"); dd.textContent = r[1];
      if (r[0] === "Marker") {
        var sw = document.createElement("span"); sw.className = "swatch";
        sw.style.background = data.sensors[i].colour; dd.insertBefore(sw, dd.firstChild);
      }
      dl.appendChild(dt); dl.appendChild(dd);
    });
    box.appendChild(dl);
    var s = data.sensors[i];
    if (s.read_at !== null) {
      var b = document.createElement("button");
      b.textContent = "Go to move " + s.read_at;
      b.addEventListener("click", function () { stop(); setMove(s.read_at); });
      box.appendChild(b);
    }
  }
  function select(i) {
    selected = i;
    markers.forEach(function (m) { m.classList.toggle("selected", Number(m.getAttribute("data-i")) === i); });
    showDetails(i);
  }

  var tip = byId("tooltip");
  markers.forEach(function (m) {
    var i = Number(m.getAttribute("data-i"));
    var t = m.querySelector("title");
    if (t) t.parentNode.removeChild(t);
    m.addEventListener("mouseenter", function () { if (selected < 0) showDetails(i); });
    m.addEventListener("mousemove", function (e) {
      tip.textContent = details(i).slice(0, 6).map(function (r) { return r[0] + ": " + r[1]; }).join("\n");
      tip.hidden = false;
      var x = e.clientX + 14, y = e.clientY + 14;
      if (x + 330 > window.innerWidth) x = e.clientX - 334;
      tip.style.left = x + "px"; tip.style.top = y + "px";
    });
    m.addEventListener("mouseleave", function () { tip.hidden = true; });
    m.addEventListener("click", function () { select(selected === i ? -1 : i); if (selected < 0) markers.forEach(function (q) { q.classList.remove("selected"); }); });
  });

  var list = byId("battery-list");
  if (!data.batteries.length) {
    var li = document.createElement("li"); li.textContent = "none"; li.style.cursor = "default"; list.appendChild(li);
  }
  data.batteries.forEach(function (i) {
    var s = data.sensors[i];
    var li = document.createElement("li");
    li.textContent = s.location + (s.battery !== null ? " (" + fmt(s.battery, 1) + " %)" : "");
    li.addEventListener("click", function () { select(i); });
    list.appendChild(li);
  });
  if (data.notes.length) {
    data.notes.forEach(function (n) { var li = document.createElement("li"); li.textContent = n; li.style.cursor = "default"; byId("notes").appendChild(li); });
  } else {
    byId("notes-box").hidden = true;
  }

  function stop() { if (timer) { clearInterval(timer); timer = null; byId("play").textContent = "Play"; } }
  function play() {
    if (timer) { stop(); return; }
    if (k >= moves) setMove(0);
    byId("play").textContent = "Pause";
    timer = setInterval(function () { if (k >= moves) stop(); else setMove(k + 1); }, 220);
  }
  byId("first").addEventListener("click", function () { stop(); setMove(0); });
  byId("prev").addEventListener("click", function () { stop(); setMove(k - 1); });
  byId("next").addEventListener("click", function () { stop(); setMove(k + 1); });
  byId("last").addEventListener("click", function () { stop(); setMove(moves); });
  byId("play").addEventListener("click", play);
  slider.addEventListener("input", function () { stop(); setMove(Number(slider.value)); });
  document.addEventListener("keydown", function (e) {
    if (e.target && e.target.tagName === "INPUT") return;
    if (e.key === "ArrowRight") { stop(); setMove(k + 1); e.preventDefault(); }
    else if (e.key === "ArrowLeft") { stop(); setMove(k - 1); e.preventDefault(); }
    else if (e.key === "Home") { stop(); setMove(0); e.preventDefault(); }
    else if (e.key === "End") { stop(); setMove(moves); e.preventDefault(); }
    else if (e.key === " ") { play(); e.preventDefault(); }
  });

  var hash = {};
  location.hash.replace(/^#/, "").split("&").forEach(function (kv) {
    var p = kv.split("="); if (p.length === 2) hash[p[0]] = p[1];
  });
  setMove(hash.move !== undefined ? parseInt(hash.move, 10) || 0 : moves);
  if (hash.sensor !== undefined) {
    var si = parseInt(hash.sensor, 10);
    if (si >= 0 && si < data.sensors.length) select(si);
  }
  document.body.setAttribute("data-ready", "yes");
})();
"##;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_standard_alphabet() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(base64(&[0xff, 0xfe, 0x00]), "//4A");
    }

    #[test]
    fn the_flightpath_is_found_beside_the_readings() {
        assert_eq!(
            flightpath_beside(Path::new("/a/readings-15-06-2021.geojson")),
            Some(PathBuf::from("/a/flightpath-15-06-2021.txt"))
        );
        assert_eq!(flightpath_beside(Path::new("/a/map.geojson")), None);
    }
}
