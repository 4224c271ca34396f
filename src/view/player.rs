//! The step-through player's script, as both viewers share it: the pieces
//! of JavaScript that the single flight's page (`view.rs`) and the fleet
//! day's page (`view/day.rs`) have in common, each written once here and
//! spliced into each page's script with `concat!`, so both pages run the
//! same code for the same job: reading the page's data, the helpers, the
//! read-range circle, headings, the sensor panel, the battery list, the
//! notes, the stepping controls and keys, and the address's `#…` part.
//! What differs (one path or many sorties, pan and zoom) stays in each
//! page's own script.
//!
//! Macros rather than constants, because `concat!` takes only literals and
//! the pages are built at compile time.

/// The page's data and the map's groups the player draws in.
macro_rules! player_start {
    () => {
        r##"  var data = JSON.parse(document.getElementById("flight-data").textContent);
  var NS = "http://www.w3.org/2000/svg";
  var svg = document.querySelector("#map svg");
  var overlay = svg.querySelector("#overlay");
  var sensorsGroup = svg.querySelector("#sensors");
"##
    };
}
pub(super) use player_start;

/// Small helpers: SVG elements, elements by id, numbers and positions as text.
macro_rules! player_helpers {
    () => {
        r##"  function el(name, attrs) {
    var e = document.createElementNS(NS, name);
    for (var a in attrs) e.setAttribute(a, attrs[a]);
    return e;
  }
  function byId(id) { return document.getElementById(id); }
  function fmt(v, d) { return Number(v).toFixed(d); }
  function pos(lat, lng) { return fmt(lat, 6) + ", " + fmt(lng, 6); }
"##
    };
}
pub(super) use player_helpers;

/// The read-range circle that follows the drone.
macro_rules! player_read_range {
    () => {
        r##"  var range = el("circle", { id: "read-range", r: data.read_range_px, fill: "#e11d48", "fill-opacity": "0.07",
    stroke: "#e11d48", "stroke-width": "1.2", "stroke-dasharray": "4 3" });
"##
    };
}
pub(super) use player_read_range;

/// The heading of a move between two path points, to the nearest 10°.
macro_rules! player_heading {
    () => {
        r##"  function heading(a, b) {
    var deg = Math.atan2(b[3] - a[3], b[2] - a[2]) * 180 / Math.PI;
    return ((Math.round(deg / 10) * 10) % 360 + 360) % 360;
  }
"##
    };
}
pub(super) use player_heading;

/// The sensor panel: the rows of the page's `details(i)` as a definition list (each page then adds its own "go to" button).
macro_rules! player_details_box {
    () => {
        r##"  function showDetails(i) {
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
"##
    };
}
pub(super) use player_details_box;

/// The list of batteries to replace (each page words and links its entries).
macro_rules! player_battery_list {
    () => {
        r##"  var list = byId("battery-list");
  if (!data.batteries.length) {
    var li = document.createElement("li"); li.textContent = "none"; li.style.cursor = "default"; list.appendChild(li);
  }
  data.batteries.forEach(function (i) {
    var s = data.sensors[i];
    var li = document.createElement("li");
"##
    };
}
pub(super) use player_battery_list;

/// The notes box, and stopping the playback.
macro_rules! player_notes_and_stop {
    () => {
        r##"  if (data.notes.length) {
    data.notes.forEach(function (n) { var li = document.createElement("li"); li.textContent = n; li.style.cursor = "default"; byId("notes").appendChild(li); });
  } else {
    byId("notes-box").hidden = true;
  }

  function stop() { if (timer) { clearInterval(timer); timer = null; byId("play").textContent = "Play"; } }
  function play() {
"##
    };
}
pub(super) use player_notes_and_stop;

/// The stepping controls: buttons, slider and keys (the day page adds its zoom keys).
macro_rules! player_controls {
    () => {
        r##"  byId("first").addEventListener("click", function () { stop(); setMove(0); });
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
"##
    };
}
pub(super) use player_controls;

/// The address's `#key=value&...` part.
macro_rules! player_hash {
    () => {
        r##"  var hash = {};
  location.hash.replace(/^#/, "").split("&").forEach(function (kv) {
    var p = kv.split("="); if (p.length === 2) hash[p[0]] = p[1];
  });
"##
    };
}
pub(super) use player_hash;

/// `#sensor=N` selects sensor N.
macro_rules! player_hash_sensor {
    () => {
        r##"  if (hash.sensor !== undefined) {
    var si = parseInt(hash.sensor, 10);
    if (si >= 0 && si < data.sensors.length) select(si);
  }
"##
    };
}
pub(super) use player_hash_sensor;

/// The page says it is ready (the browser tests wait for it).
macro_rules! player_ready {
    () => {
        r##"  document.body.setAttribute("data-ready", "yes");
})();
"##
    };
}
pub(super) use player_ready;
