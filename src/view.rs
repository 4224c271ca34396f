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
mod page;
mod player;

use std::path::{Path, PathBuf};

use chrono::NaiveDate;
use serde_json::json;

use crate::error::Error;
use crate::render::{self, MapData, RenderOptions};
use crate::source::{load_day, load_zones, DataSource};
use crate::world::READ_RANGE;
use page::{page_end, page_start, script_safe};
use player::*;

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
    page_end(page, &data_json(map, notes), JS)
}

const JS: &str = concat!(
    r##""use strict";
(function () {
"##,
    player_start!(),
    r##"  var markers = Array.prototype.slice.call(svg.querySelectorAll(".sensor"));
  var path = data.path, moves = data.moves, k = 0, timer = null, selected = -1;

"##,
    player_helpers!(),
    r##"
  var flown = el("polyline", { id: "flown", fill: "none", stroke: "#f59e0b", "stroke-width": "7",
    "stroke-opacity": "0.5", "stroke-linecap": "round", "stroke-linejoin": "round" });
  sensorsGroup.parentNode.insertBefore(flown, sensorsGroup);
"##,
    player_read_range!(),
    r##"  var current = el("line", { id: "current-move", stroke: "#e11d48", "stroke-width": "4.5", "stroke-linecap": "round" });
  var drone = el("circle", { id: "drone", r: "7", fill: "#e11d48", stroke: "#fff", "stroke-width": "2.5" });
  overlay.appendChild(range);
  overlay.appendChild(current);
  overlay.appendChild(drone);

  var slider = byId("move");
  slider.max = String(moves);

"##,
    player_heading!(),
    r##"  function inRange(p) {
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
"##,
    player_details_box!(),
    r##"    if (s.read_at !== null) {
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

"##,
    player_battery_list!(),
    r##"    li.textContent = s.location + (s.battery !== null ? " (" + fmt(s.battery, 1) + " %)" : "");
    li.addEventListener("click", function () { select(i); });
    list.appendChild(li);
  });
"##,
    player_notes_and_stop!(),
    r##"    if (timer) { stop(); return; }
    if (k >= moves) setMove(0);
    byId("play").textContent = "Pause";
    timer = setInterval(function () { if (k >= moves) stop(); else setMove(k + 1); }, 220);
  }
"##,
    player_controls!(),
    r##"  });

"##,
    player_hash!(),
    r##"  setMove(hash.move !== undefined ? parseInt(hash.move, 10) || 0 : moves);
"##,
    player_hash_sensor!(),
    player_ready!()
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flightpath_is_found_beside_the_readings() {
        assert_eq!(
            flightpath_beside(Path::new("/a/readings-15-06-2021.geojson")),
            Some(PathBuf::from("/a/flightpath-15-06-2021.txt"))
        );
        assert_eq!(flightpath_beside(Path::new("/a/map.geojson")), None);
    }
}
