//! The fleet day viewer: the page of a single flight (same policy, font,
//! styles, sensor details and stepping controls) around the day's map
//! ([`render::day_svg`]), with a list of sorties (depot, moves, sensors,
//! duration): click one to highlight it, zoom to it and step through it
//! move by move; hover a sensor for its details; pan (drag) and zoom
//! (wheel, +/−, Fit) for big cities.
//!
//! Built for cities of 10,000 sensors: one listener per kind of event on
//! the map (delegation) instead of one per marker, the sensors of each
//! sortie indexed once, and only those touched on each step.

use serde_json::json;

use super::page::{page_end, page_start, script_safe};
use super::player::*;
use crate::render::{self, DayMap};

fn data_json(map: &DayMap, notes: &[String]) -> String {
    let l = map.layout().layout;
    let r = |v: f64| (v * 100.0).round() / 100.0;
    let sorties: Vec<_> = map
        .sorties
        .iter()
        .map(|t| {
            let pts: Vec<_> = t
                .path
                .iter()
                .map(|p| {
                    let (x, y) = l.to_canvas(*p);
                    json!([r(x), r(y), p.x, p.y])
                })
                .collect();
            json!({
                "n": t.number,
                "depot": map.depots[t.depot].0,
                "moves": t.path.len().saturating_sub(1),
                "reads": t.reads,
                "metres": t.metres.round(),
                "seconds": t.seconds.round(),
                "colour": render::sortie_colour(t.number),
                "pts": pts,
            })
        })
        .collect();
    let sensors: Vec<_> = map
        .sensors
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let state = if map.unreachable[i] {
                "unreachable: no sortie can read it".to_string()
            } else {
                s.state()
            };
            json!({
                "location": s.location,
                "lng": s.position.x,
                "lat": s.position.y,
                "colour": s.colour,
                "symbol": s.symbol.map(|m| m.name()),
                "state": state,
                "reading": s.reading,
                "battery": s.battery,
                "sortie": map.read_by[i],
                "read_at": s.read_at,
            })
        })
        .collect();
    let batteries: Vec<usize> = (0..map.sensors.len())
        .filter(|&i| {
            map.read_by[i].is_some()
                && map.sensors[i].battery.is_some_and(|b| b < crate::world::LOW_BATTERY)
        })
        .collect();
    script_safe(
        json!({
            "title": map.title,
            "subtitle": map.subtitle,
            "speed": map.speed_m_s,
            "sorties": sorties,
            "sensors": sensors,
            "batteries": batteries,
            "read_range_px": r(map.read_range * l.scale),
            "size": [l.width, l.height],
            "notes": notes,
        })
        .to_string(),
    )
}

/// The viewer page of a fleet day, with `notes` shown to the reader.
pub fn day_html(map: &DayMap, notes: &[String]) -> String {
    let svg = render::day_svg(map);
    let mut page = page_start(&map.title, 2 * svg.len() + 96 * 1024, DAY_CSS);
    page.push_str(concat!(
        "<div id=\"controls\" role=\"toolbar\" aria-label=\"Step through a sortie\">",
        "<button id=\"first\" title=\"Back to take-off (Home)\">Start</button>",
        "<button id=\"prev\" title=\"Previous move (Left arrow)\">&#x25C0; Back</button>",
        "<button id=\"play\" title=\"Play or pause (Space)\">Play</button>",
        "<button id=\"next\" title=\"Next move (Right arrow)\">Next &#x25B6;</button>",
        "<button id=\"last\" title=\"The whole sortie (End)\">End</button>",
        "<input id=\"move\" type=\"range\" min=\"0\" value=\"0\" step=\"1\" aria-label=\"Move\">",
        "<button id=\"zoom-in\" title=\"Zoom in (+)\">+</button>",
        "<button id=\"zoom-out\" title=\"Zoom out (-)\">&#x2212;</button>",
        "<button id=\"fit\" title=\"The whole day (0)\">Fit</button>",
        "<span id=\"move-info\" aria-live=\"polite\"></span></div>\n",
        "<div id=\"layout\"><div id=\"map\">",
    ));
    page.push_str(&svg);
    page.push_str(concat!(
        "</div>\n<aside id=\"panel\">",
        "<section><h2>Sorties</h2><div id=\"sortie-box\"><table id=\"sortie-list\"><thead><tr>",
        "<th>#</th><th>Depot</th><th>Moves</th><th>Sensors</th><th>Time</th></tr></thead><tbody></tbody></table></div></section>",
        "<section><h2>Sensor</h2><div id=\"sensor-info\"><p class=\"hint\">Hover over or click a marker.</p></div></section>",
        "<section><h2>Batteries to replace</h2><ul id=\"battery-list\"></ul></section>",
        "<section id=\"notes-box\"><h2>Notes</h2><ul id=\"notes\"></ul></section>",
        "<section><h2>Keys</h2><p class=\"hint\">Click a sortie in the list or on the map. &#x2190; &#x2192; step, Home/End, Space plays, ",
        "+/&#x2212; zoom, 0 fits; drag to pan, wheel to zoom. ",
        "Add <code>#sortie=2&amp;move=12</code> or <code>#sensor=3</code> to the address to open there.</p></section>",
        "</aside></div>\n<div id=\"tooltip\" hidden></div>\n",
        "<script id=\"flight-data\" type=\"application/json\">",
    ));
    page_end(page, &data_json(map, notes), DAY_JS)
}

const DAY_CSS: &str = r##"
#map { overflow: hidden; cursor: grab; touch-action: none; }
#map.dragging { cursor: grabbing; }
#sortie-box { max-height: 38vh; overflow: auto; border: 1px solid #dde1e7; border-radius: 4px; }
#sortie-list { width: 100%; border-collapse: collapse; font-size: 13px; }
#sortie-list th { position: sticky; top: 0; background: #f0f2f5; text-align: right; padding: 3px 6px; font-weight: 600; }
#sortie-list td { text-align: right; padding: 2px 6px; border-top: 1px solid #eef0f3; white-space: nowrap; }
#sortie-list th:nth-child(2), #sortie-list td:nth-child(2) { text-align: left; }
#sortie-list tbody tr { cursor: pointer; }
#sortie-list tbody tr:hover { background: #eef3fb; }
#sortie-list tbody tr.active { background: #dbe8fb; font-weight: 600; }
.chip { display: inline-block; width: 14px; height: 4px; vertical-align: middle; margin-right: 4px; border-radius: 2px; }
#sorties.dim .sortie { stroke-opacity: 0.18; }
#sorties .sortie.active { stroke-opacity: 1; }
.sortie, .badge { cursor: pointer; }
"##;

const DAY_JS: &str = concat!(
    r##""use strict";
(function () {
  var errors = [];
  window.addEventListener("error", function (e) {
    errors.push(String(e.message));
    document.body.setAttribute("data-errors", errors.join(" | "));
  });
"##,
    player_start!(),
    r##"  var sortiesGroup = svg.querySelector("#sorties");
  var markers = [];
  Array.prototype.forEach.call(svg.querySelectorAll(".sensor"), function (m) {
    markers[Number(m.getAttribute("data-i"))] = m;
    var t = m.querySelector("title"); if (t) t.parentNode.removeChild(t);
  });
  var lines = {};
  Array.prototype.forEach.call(svg.querySelectorAll(".sortie"), function (p) {
    lines[p.getAttribute("data-sortie")] = p;
    var t = p.querySelector("title"); if (t) t.parentNode.removeChild(t);
  });
  var bySortie = {};
  data.sensors.forEach(function (s, i) {
    if (s.sortie !== null) (bySortie[s.sortie] = bySortie[s.sortie] || []).push(i);
  });
  var current = null, path = [], moves = 0, k = 0, timer = null, selected = -1, touched = [];

"##,
    player_helpers!(),
    r##"  function duration(s) {
    s = Math.round(s); var m = Math.floor(s / 60), r = s % 60;
    return m + " min " + (r < 10 ? "0" : "") + r + " s";
  }

  // Pan and zoom: the SVG's viewBox.
  var full = [0, 0, data.size[0], data.size[1]], vb = full.slice();
  function setView(v) {
    var w = Math.min(full[2] * 1.5, Math.max(full[2] / 60, v[2])), h = v[3] * w / v[2];
    var cx = v[0] + v[2] / 2, cy = v[1] + v[3] / 2;
    vb = [cx - w / 2, cy - h / 2, w, h];
    svg.setAttribute("viewBox", vb.map(function (x) { return fmt(x, 2); }).join(" "));
  }
  function zoom(f, cx, cy) {
    if (cx === undefined) { cx = vb[0] + vb[2] / 2; cy = vb[1] + vb[3] / 2; }
    setView([cx - (cx - vb[0]) / f, cy - (cy - vb[1]) / f, vb[2] / f, vb[3] / f]);
  }
  function toSvg(e) {
    var r = svg.getBoundingClientRect();
    return [vb[0] + (e.clientX - r.left) / r.width * vb[2], vb[1] + (e.clientY - r.top) / r.height * vb[3]];
  }
  function fitBox(x0, y0, x1, y1) {
    var pad = 40, w = x1 - x0 + 2 * pad, h = y1 - y0 + 2 * pad, aspect = full[3] / full[2];
    if (h / w > aspect) w = h / aspect; else h = w * aspect;
    setView([(x0 + x1) / 2 - w / 2, (y0 + y1) / 2 - h / 2, w, h]);
  }
  var mapBox = byId("map"), drag = null;
  mapBox.addEventListener("wheel", function (e) {
    e.preventDefault(); var p = toSvg(e); zoom(e.deltaY < 0 ? 1.25 : 0.8, p[0], p[1]);
  }, { passive: false });
  mapBox.addEventListener("pointerdown", function (e) {
    if (e.button !== 0) return;
    drag = { x: e.clientX, y: e.clientY, vb: vb.slice(), moved: false };
  });
  window.addEventListener("pointermove", function (e) {
    if (!drag) return;
    var r = svg.getBoundingClientRect(), dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    if (!drag.moved && Math.abs(dx) + Math.abs(dy) < 4) return;
    drag.moved = true; mapBox.classList.add("dragging");
    setView([drag.vb[0] - dx / r.width * drag.vb[2], drag.vb[1] - dy / r.height * drag.vb[3], drag.vb[2], drag.vb[3]]);
  });
  window.addEventListener("pointerup", function () {
    if (drag && drag.moved) { mapBox.classList.remove("dragging"); setTimeout(function () { drag = null; }, 0); }
    else drag = null;
  });
  byId("zoom-in").addEventListener("click", function () { zoom(1.5); });
  byId("zoom-out").addEventListener("click", function () { zoom(1 / 1.5); });
  byId("fit").addEventListener("click", function () { setView(full.slice()); });

  // The step overlay.
  var flown = el("polyline", { id: "flown", fill: "none", stroke: "#e11d48", "stroke-width": "5",
    "stroke-opacity": "0.35", "stroke-linecap": "round", "stroke-linejoin": "round" });
  sensorsGroup.parentNode.insertBefore(flown, sensorsGroup);
"##,
    player_read_range!(),
    r##"  var move = el("line", { id: "current-move", stroke: "#e11d48", "stroke-width": "4", "stroke-linecap": "round" });
  var drone = el("circle", { id: "drone", r: "6", fill: "#e11d48", stroke: "#fff", "stroke-width": "2" });
  [range, move, drone].forEach(function (e) { e.setAttribute("visibility", "hidden"); overlay.appendChild(e); });
  var slider = byId("move");

"##,
    player_heading!(),
    r##"  function clearMarks() {
    touched.forEach(function (i) { markers[i].classList.remove("pending", "just-read"); });
    touched = [];
  }
  function setMove(n) {
    if (!current) { byId("move-info").textContent = "Choose a sortie in the list or on the map to step through it."; return; }
    k = Math.max(0, Math.min(moves, n));
    slider.value = String(k);
    var p = path[k];
    flown.setAttribute("points", path.slice(0, k + 1).map(function (q) { return q[0] + "," + q[1]; }).join(" "));
    [drone, range].forEach(function (e) { e.setAttribute("visibility", "visible"); e.setAttribute("cx", p[0]); e.setAttribute("cy", p[1]); });
    var text = "Sortie " + current.n + " from " + current.depot + " \u00b7 ";
    if (k === 0) {
      move.setAttribute("visibility", "hidden");
      text += "take-off (move 0 of " + moves + ") at " + pos(p[3], p[2]) + ".";
    } else {
      var a = path[k - 1];
      move.setAttribute("visibility", "visible");
      move.setAttribute("x1", a[0]); move.setAttribute("y1", a[1]);
      move.setAttribute("x2", p[0]); move.setAttribute("y2", p[1]);
      text += "move " + k + " of " + moves + ": heading " + heading(a, p) + "\u00b0, from " +
        pos(a[3], a[2]) + " to " + pos(p[3], p[2]) + ".";
      var read = (bySortie[current.n] || []).filter(function (i) { return data.sensors[i].read_at === k; });
      text += read.length ? " Read " + read.map(function (i) { return data.sensors[i].location; }).join(", ") + "." : " No sensor read.";
    }
    if (k === moves && moves > 0) text += " Landed.";
    byId("move-info").textContent = text;
    clearMarks();
    (bySortie[current.n] || []).forEach(function (i) {
      var s = data.sensors[i];
      if (s.read_at > k) { markers[i].classList.add("pending"); touched.push(i); }
      else if (s.read_at === k && k > 0) { markers[i].classList.add("just-read"); touched.push(i); }
    });
  }

  var rows = {};
  function selectSortie(n, keepView) {
    stop();
    var s = null;
    data.sorties.forEach(function (t) { if (t.n === n) s = t; });
    if (current) { lines[current.n].classList.remove("active"); rows[current.n].classList.remove("active"); }
    current = s;
    if (!s) { sortiesGroup.classList.remove("dim"); clearMarks(); [range, move, drone].forEach(function (e) { e.setAttribute("visibility", "hidden"); }); flown.setAttribute("points", ""); setMove(0); return; }
    sortiesGroup.classList.add("dim");
    lines[n].classList.add("active");
    lines[n].parentNode.appendChild(lines[n]);
    rows[n].classList.add("active");
    path = s.pts; moves = s.moves; slider.max = String(moves);
    if (!keepView) {
      var x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
      path.forEach(function (q) { x0 = Math.min(x0, q[0]); y0 = Math.min(y0, q[1]); x1 = Math.max(x1, q[0]); y1 = Math.max(y1, q[1]); });
      fitBox(x0, y0, x1, y1);
    }
    setMove(moves);
  }

  var tbody = document.querySelector("#sortie-list tbody");
  data.sorties.forEach(function (t) {
    var tr = document.createElement("tr");
    tr.setAttribute("data-sortie", t.n);
    var cells = [t.n, t.depot, t.moves, t.reads, duration(t.seconds)];
    cells.forEach(function (c, j) {
      var td = document.createElement("td");
      if (j === 0) { var chip = document.createElement("span"); chip.className = "chip"; chip.style.background = t.colour; td.appendChild(chip); }
      td.appendChild(document.createTextNode(String(c)));
      tr.appendChild(td);
    });
    tr.title = t.metres + " m at " + data.speed + " m/s";
    tr.addEventListener("click", function () { selectSortie(current && current.n === t.n ? null : t.n); });
    tbody.appendChild(tr);
    rows[t.n] = tr;
  });
  svg.addEventListener("click", function (e) {
    if (drag && drag.moved) return;
    var t = e.target.closest ? e.target.closest(".sortie, .badge") : null;
    if (t) { var n = Number(t.getAttribute("data-sortie")); selectSortie(n, false); rows[n].scrollIntoView({ block: "nearest" }); }
  });

  function details(i) {
    var s = data.sensors[i];
    return [
      ["Address", s.location],
      ["Position", pos(s.lat, s.lng) + " (lat, lng)"],
      ["State", s.state],
      ["Reading", s.reading !== null ? s.reading : "unknown"],
      ["Battery", s.battery !== null ? fmt(s.battery, 1) + " %" : "unknown"],
      ["Read by", s.sortie !== null ? "sortie " + s.sortie + ", move " + s.read_at : "no sortie"],
      ["Marker", s.colour + (s.symbol ? ", " + s.symbol : ", no symbol")]
    ];
  }
"##,
    player_details_box!(),
    r##"    if (s.sortie !== null) {
      var b = document.createElement("button");
      b.textContent = "Go to sortie " + s.sortie + ", move " + s.read_at;
      b.addEventListener("click", function () { if (!current || current.n !== s.sortie) selectSortie(s.sortie, true); setMove(s.read_at); });
      box.appendChild(b);
    }
  }
  function select(i) {
    if (selected >= 0) markers[selected].classList.remove("selected");
    selected = i;
    if (i >= 0) { markers[i].classList.add("selected"); showDetails(i); }
  }
  var tip = byId("tooltip");
  function markerOf(e) { return e.target.closest ? e.target.closest(".sensor") : null; }
  sensorsGroup.addEventListener("mouseover", function (e) {
    var m = markerOf(e); if (!m) return;
    var i = Number(m.getAttribute("data-i"));
    if (selected < 0) showDetails(i);
    tip.textContent = details(i).slice(0, 6).map(function (r) { return r[0] + ": " + r[1]; }).join("\n");
    tip.hidden = false;
  });
  sensorsGroup.addEventListener("mousemove", function (e) {
    var x = e.clientX + 14, y = e.clientY + 14;
    if (x + 330 > window.innerWidth) x = e.clientX - 334;
    tip.style.left = x + "px"; tip.style.top = y + "px";
  });
  sensorsGroup.addEventListener("mouseout", function (e) { if (markerOf(e)) tip.hidden = true; });
  sensorsGroup.addEventListener("click", function (e) {
    if (drag && drag.moved) return;
    var m = markerOf(e); if (!m) return;
    e.stopPropagation();
    var i = Number(m.getAttribute("data-i"));
    select(selected === i ? -1 : i);
  });

"##,
    player_battery_list!(),
    r##"    li.textContent = s.location + " (sortie " + s.sortie + ", " + fmt(s.battery, 1) + " %)";
    li.addEventListener("click", function () {
      select(i);
      var m = markers[i].querySelector("g");
      var t = (m.getAttribute("transform") || "").match(/translate\(([-\d.]+) ([-\d.]+)\)/);
      if (t) { var x = Number(t[1]), y = Number(t[2]); fitBox(x - 60, y - 60, x + 60, y + 60); }
    });
    list.appendChild(li);
  });
"##,
    player_notes_and_stop!(),
    r##"    if (!current) return;
    if (timer) { stop(); return; }
    if (k >= moves) setMove(0);
    byId("play").textContent = "Pause";
    timer = setInterval(function () { if (k >= moves) stop(); else setMove(k + 1); }, 160);
  }
"##,
    player_controls!(),
    r##"    else if (e.key === "+" || e.key === "=") { zoom(1.5); }
    else if (e.key === "-") { zoom(1 / 1.5); }
    else if (e.key === "0") { setView(full.slice()); }
  });

"##,
    player_hash!(),
    r##"  var first = hash.sortie !== undefined ? parseInt(hash.sortie, 10) : NaN;
  if (rows[first]) {
    selectSortie(first, false);
    if (hash.move !== undefined) setMove(parseInt(hash.move, 10) || 0);
  } else {
    setMove(0);
  }
"##,
    player_hash_sensor!(),
    r##"  document.body.setAttribute("data-ready-ms", String(Math.round(performance.now())));
"##,
    player_ready!()
);
