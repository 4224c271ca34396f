//! `aqmaps::render`: the golden SVG of a fixed sample flight, escaping,
//! true aspect ratio, PNG size and pixel colours, text with only the
//! bundled font, maps of fresh outcomes, and the `render` / `--render`
//! command lines.
//!
//! Set `AQMAPS_BLESS=1` to rewrite `tests/golden/map-sample.svg` after an
//! intended change of the drawing.

use std::path::{Path, PathBuf};

use aqmaps::geometry::{Point, Polygon};
use aqmaps::plan::Effort;
use aqmaps::render::{self, Fonts, MapData, RenderOptions, Symbol};
use aqmaps::run::job::{self, Job};
use aqmaps::source::{DirSource, SampleSource};
use aqmaps::world::NoFlyZone;
use chrono::NaiveDate;
use resvg::tiny_skia::Pixmap;

use crate::util::{code, run_in, stderr};

pub fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// The fixed sample flight: 2020-01-01 from 55.944425,-3.188396, planned
/// once and kept as files, with the sample world's files for that day, so
/// that changes to the planner or the sample world do not move the golden.
pub fn sample_readings() -> PathBuf {
    golden_dir().join("sample-2020-01-01/readings-01-01-2020.geojson")
}

/// The sample world of that day, in the server layout.
pub fn sample_world() -> PathBuf {
    golden_dir().join("sample-2020-01-01/world")
}

pub fn sample_source() -> DirSource {
    DirSource::new(&sample_world()).expect("the golden world exists")
}

pub fn sample_map() -> MapData {
    aqmaps::view::load(&sample_readings(), &sample_source(), None, None, Default::default())
        .expect("the sample flight loads")
        .map
}

fn date() -> NaiveDate {
    NaiveDate::from_ymd_opt(2020, 1, 1).unwrap()
}

#[test]
fn golden_svg_of_the_sample_flight() {
    let mut map = sample_map();
    // The bound comes from the planner's code; fix it so that a better
    // bound does not move the golden.
    map.lower_bound = Some(64);
    let svg = render::svg(&map, &RenderOptions::default());
    let golden = golden_dir().join("map-sample.svg");
    if std::env::var_os("AQMAPS_BLESS").is_some() {
        std::fs::write(&golden, &svg).unwrap();
        eprintln!("blessed {}", golden.display());
        return;
    }
    let want = std::fs::read_to_string(&golden)
        .expect("tests/golden/map-sample.svg exists (AQMAPS_BLESS=1 writes it)");
    if svg != want {
        let actual = std::env::temp_dir().join("aqmaps-map-sample.actual.svg");
        std::fs::write(&actual, &svg).unwrap();
        let line = svg.lines().zip(want.lines()).position(|(a, b)| a != b);
        panic!(
            "the SVG differs from {} (first differing line: {:?}); actual output in {}; \
             rerun with AQMAPS_BLESS=1 if the change is intended",
            golden.display(),
            line.map(|l| l + 1),
            actual.display()
        );
    }
}

#[test]
fn the_sample_map_shows_every_part() {
    let map = sample_map();
    assert_eq!(map.sensors.len(), 33);
    assert_eq!(map.moves(), 75);
    assert_eq!(map.date, Some(date()));
    assert!(map.sensors.iter().all(|s| s.battery.is_some() && s.read_at.is_some()));
    let bound = map.lower_bound.expect("a lower bound from the day's data");
    assert!(bound > 10 && bound <= 75, "{bound}");
    let svg = render::svg(&map, &RenderOptions::default());
    assert!(svg.contains(&format!("75 moves (lower bound {bound})")));
    assert_eq!(svg.matches(r#"<g class="sensor""#).count(), 33);
    for name in ["North Hall", "Glass Cube", "Long Library", "Old Observatory"] {
        assert!(svg.contains(name) || svg.contains(name.split(' ').next().unwrap()), "{name}");
    }
    assert!(svg.contains(r#"id="flight-path""#));
    assert!(svg.contains(r#"id="start""#) && svg.contains(r#"id="end""#));
    assert!(svg.contains("Air-quality drone flight, Wednesday 1 January 2020"));
    assert!(svg.contains("75 moves"));
    assert!(svg.contains("33 of 33 sensors read"));
    for band in ["0 – 32", "224 – 256", "Battery below 10 %", "Not visited", "No-fly building"]
    {
        assert!(svg.contains(band), "legend lacks {band}");
    }
    // It is a well-formed SVG that the rasteriser accepts.
    resvg::usvg::Tree::from_str(&svg, &resvg::usvg::Options::default()).expect("valid SVG");
}

fn attr(tag: &str, name: &str) -> f64 {
    let key = format!(" {name}=\"");
    let start = tag.find(&key).unwrap_or_else(|| panic!("{name} in {tag}")) + key.len();
    tag[start..].split('"').next().unwrap().parse().unwrap()
}

#[test]
fn the_aspect_ratio_is_true_to_the_coordinates() {
    let map = sample_map();
    let svg = render::svg(&map, &RenderOptions::default());
    let tag = svg.split(r#"<rect id="confinement""#).nth(1).unwrap().split('>').next().unwrap();
    let ratio = attr(tag, "width") / attr(tag, "height");
    let want = map.area.width() / map.area.height();
    assert!((ratio - want).abs() < 2e-3, "{ratio} vs {want}");
    // A point one move east and one move north are the same distance away.
    let l = render::layout(&map, &RenderOptions::default());
    let o = Point::new(-3.188, 55.944);
    let (x0, y0) = l.to_canvas(o);
    let (x1, _) = l.to_canvas(o.offset(0.0003, 0.0));
    let (_, y2) = l.to_canvas(o.offset(0.0, 0.0003));
    assert!(((x1 - x0) - (y0 - y2)).abs() < 1e-9);
    assert!(y2 < y0, "north is up");
}

#[test]
fn text_from_data_is_escaped() {
    let evil = r#"</text><script>alert("x")</script>&'"#;
    let ring =
        [Point::new(-3.1880, 55.9440), Point::new(-3.1875, 55.9440), Point::new(-3.1875, 55.9444)];
    let zone = NoFlyZone { name: evil.into(), polygon: Polygon::new(&ring).unwrap() };
    let text = format!(
        r##"{{"type":"FeatureCollection","features":[{{"type":"Feature","geometry":{{"type":"Point","coordinates":[-3.19,55.945]}},"properties":{{"location":{},"rgb-string":"#00FF00","marker-symbol":"lighthouse"}}}}]}}"##,
        serde_json::to_string(evil).unwrap()
    );
    let map = MapData::from_readings(&text, "evil.geojson", vec![zone]).unwrap();
    assert_eq!(map.sensors[0].colour, "#00ff00");
    let svg = render::svg(&map, &RenderOptions::default());
    assert!(!svg.contains("<script"), "raw markup from data");
    assert!(svg.contains("&lt;/text&gt;&lt;script&gt;alert(&quot;x&quot;)"));
    let doc = resvg::usvg::roxmltree::Document::parse(&svg).expect("well-formed XML");
    let texts: Vec<String> = doc
        .descendants()
        .filter(|n| n.has_tag_name("title"))
        .filter_map(|n| n.text().map(str::to_string))
        .collect();
    assert!(texts.iter().any(|t| t.starts_with(evil)), "{texts:?}");
}

fn pixel(p: &Pixmap, x: f64, y: f64) -> String {
    let c = p.pixel(x.round() as u32, y.round() as u32).expect("inside the picture");
    format!("#{:02x}{:02x}{:02x}", c.red(), c.green(), c.blue())
}

/// The index of a visited sensor with no other sensor within `gap` canvas
/// units and no flight line within 4 units of the probe point 7 units left
/// of its centre.
fn isolated_sensor(map: &MapData, l: &render::Layout, gap: f64) -> usize {
    let seg_dist = |p: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let t = (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
    };
    (0..map.sensors.len())
        .find(|&i| {
            let c = l.to_canvas(map.sensors[i].position);
            let probe = (c.0 - 7.0, c.1);
            map.sensors[i].visited()
                && map.sensors.iter().enumerate().all(|(j, o)| {
                    let d = l.to_canvas(o.position);
                    j == i || (c.0 - d.0).hypot(c.1 - d.1) > gap
                })
                && map
                    .path
                    .windows(2)
                    .all(|w| seg_dist(probe, l.to_canvas(w[0]), l.to_canvas(w[1])) > 4.0)
        })
        .expect("some sensor stands alone")
}

/// A point inside `z`, 6 canvas units from its boundary, near a vertex.
fn inside_corner(z: &NoFlyZone, l: &render::Layout) -> Point {
    let v = z.polygon.vertices();
    let c = Point::new(
        v.iter().map(|p| p.x).sum::<f64>() / v.len() as f64,
        v.iter().map(|p| p.y).sum::<f64>() / v.len() as f64,
    );
    let clear = 6.0 / l.scale;
    v.iter()
        .flat_map(|&a| {
            (1..20).map(move |k| {
                a.offset((c.x - a.x) * 0.02 * k as f64, (c.y - a.y) * 0.02 * k as f64)
            })
        })
        .find(|&p| {
            z.polygon.contains_interior(p)
                && z.polygon
                    .edges()
                    .all(|(a, b)| aqmaps::geometry::point_segment_dist(p, a, b) > clear)
        })
        .expect("a corner well inside")
}

#[test]
fn the_png_has_the_expected_size_and_colours() {
    let mut map = sample_map();
    let opts = RenderOptions::default();
    let l = render::layout(&map, &opts);
    let i = isolated_sensor(&map, &l, 30.0);
    let j = (0..map.sensors.len())
        .find(|&j| j != i && map.sensors[j].symbol == Some(Symbol::Lighthouse))
        .unwrap();
    let visited = map.sensors[i].clone();
    // Draw one other sensor as not visited: grey, no symbol.
    map.sensors[j].symbol = None;
    map.sensors[j].colour = render::NOT_VISITED_COLOUR.into();
    let svg = render::svg(&map, &opts);
    for width in [render::DEFAULT_WIDTH, 760, 3040] {
        let bytes = render::png(&svg, width).unwrap();
        let p = Pixmap::decode_png(&bytes).expect("a PNG");
        let k = f64::from(width) / l.width;
        assert_eq!(p.width(), width);
        assert_eq!(p.height(), (l.height * k).ceil() as u32);
        if width < 1000 {
            continue;
        }
        let at = |pt: Point, dx: f64, dy: f64| {
            let (x, y) = l.to_canvas(pt);
            pixel(&p, (x + dx) * k, (y + dy) * k)
        };
        // Inside every building, near a corner (away from its name).
        for z in &map.zones {
            assert_eq!(at(inside_corner(z, &l), 0.0, 0.0), render::BUILDING_FILL, "{}", z.name);
        }
        // The marker's fill, beside its symbol; the grey marker's centre.
        assert_eq!(at(visited.position, -7.0, 0.0), visited.colour, "{}", visited.location);
        assert_eq!(at(map.sensors[j].position, 0.0, 0.0), render::NOT_VISITED_COLOUR);
        // Outside the confinement area and inside it, away from everything.
        assert_eq!(at(Point::new(map.area.min_x, map.area.min_y), -6.0, 6.0), "#e9ebe4");
        assert_eq!(pixel(&p, 5.0 * k, 5.0 * k), "#ffffff");
    }
    assert!(render::png(&svg, 0).is_err());
}

/// Pixels darker than mid-grey in the canvas box (x0, y0)–(x1, y1).
fn dark_pixels(png: &[u8], x0: u32, y0: u32, x1: u32, y1: u32) -> usize {
    let p = Pixmap::decode_png(png).unwrap();
    let mut n = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let c = p.pixel(x, y).unwrap();
            if u32::from(c.red()) + u32::from(c.green()) + u32::from(c.blue()) < 3 * 110 {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn text_shows_with_only_the_bundled_font() {
    let map = sample_map();
    let with = render::svg(&map, &RenderOptions::default());
    let without =
        render::svg(&map, &RenderOptions { title: Some(String::new()), ..Default::default() });
    let w = render::DEFAULT_WIDTH;
    // The title line: 24..700 x 8..42.
    let ink =
        dark_pixels(&render::png_with_fonts(&with, w, Fonts::BundledOnly).unwrap(), 24, 8, 700, 42);
    let blank = dark_pixels(
        &render::png_with_fonts(&without, w, Fonts::BundledOnly).unwrap(),
        24,
        8,
        700,
        42,
    );
    assert_eq!(blank, 0);
    assert!(ink > 1500, "only {ink} dark pixels in the title");
    // The system fonts give the same picture for text the bundled font covers.
    let sys = dark_pixels(&render::png(&with, w).unwrap(), 24, 8, 700, 42);
    assert_eq!(sys, ink);
}

#[test]
fn a_fresh_outcome_maps_with_its_lower_bound_and_reads() {
    let start = Point::new(-3.188396, 55.944425);
    let job =
        Job { date: date(), start, seed: 5678, effort: Effort::Fast, bound: Default::default() };
    let outcome = job::run(&SampleSource::new(), job).unwrap();
    let map = outcome.map().unwrap();
    assert_eq!(map.moves(), outcome.plan.flight.moves().len());
    assert_eq!(map.sensors_read(), outcome.plan.flight.reads());
    assert_eq!(map.lower_bound, outcome.plan.lower_bound);
    assert_eq!(map.battery_list().len(), outcome.battery_list().len());
    for (k, m) in outcome.plan.flight.moves().iter().enumerate() {
        if let Some(i) = m.read {
            let loc = &outcome.world.sensors()[i].location;
            let s = map.sensors.iter().find(|s| &s.location == loc).unwrap();
            assert_eq!(s.read_at, Some(k + 1), "{loc}");
        }
    }
    let svg = render::svg(&map, &RenderOptions::default());
    let bound = outcome.plan.lower_bound.expect("a bound on the sample world");
    assert!(svg.contains(&format!("{} moves (lower bound {bound})", map.moves())), "title");
    let tmp = tempfile::tempdir().unwrap();
    let name = job::write_map(tmp.path(), &outcome).unwrap();
    assert_eq!(name, "map-01-01-2020.png");
    let p = Pixmap::decode_png(&std::fs::read(tmp.path().join(name)).unwrap()).unwrap();
    assert_eq!(p.width(), render::DEFAULT_WIDTH);
}

#[test]
fn render_command_writes_png_and_svg() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let readings = sample_readings();
    let r = readings.to_str().unwrap();
    let world = sample_world();
    let w = world.to_str().unwrap();
    let out = run_in(dir, &["render", r, "--data", w, "-o", "m.svg"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let svg = std::fs::read_to_string(dir.join("m.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("1 January 2020"));
    let out = run_in(dir, &["render", r, "--data", w, "--width", "800"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let p = Pixmap::decode_png(&std::fs::read(dir.join("map.png")).unwrap()).unwrap();
    assert_eq!(p.width(), 800);
    let out = run_in(dir, &["render", r, "--data", w, "--date", "2021-06-15", "-o", "d.svg"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let svg = std::fs::read_to_string(dir.join("d.svg")).unwrap();
    assert!(svg.contains("15 June 2021"));
    assert!(
        stderr(&out).contains("note: readings and batteries are not shown"),
        "{}",
        stderr(&out)
    );
    let out = run_in(dir, &["render", r, "--data", w, "-o", "m.jpg"]);
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    let out = run_in(dir, &["render", "no-such.geojson", "--data", w]);
    assert_eq!(code(&out), 3, "{}", stderr(&out));
}

#[test]
fn fly_and_batch_render_beside_the_reports() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_str().unwrap();
    let start = "55.944425,-3.188396";
    let out = run_in(
        tmp.path(),
        &[
            "fly",
            "--date",
            "2020-01-01",
            "--start",
            start,
            "--sample",
            "--effort",
            "fast",
            "--render",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(stderr(&out).contains("map-01-01-2020.png"));
    assert!(stderr(&out).contains("sensors needing a new battery"));
    Pixmap::decode_png(&std::fs::read(tmp.path().join("map-01-01-2020.png")).unwrap()).unwrap();

    let out = run_in(
        tmp.path(),
        &[
            "batch",
            "--from",
            "2020-01-02",
            "--to",
            "2020-01-03",
            "--start",
            start,
            "--sample",
            "--effort",
            "fast",
            "--out",
            dir,
            "--render",
            "--jobs",
            "2",
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    for d in ["02", "03"] {
        let png = tmp.path().join(format!("map-{d}-01-2020.png"));
        Pixmap::decode_png(&std::fs::read(&png).unwrap()).unwrap();
    }
    let text = String::from_utf8_lossy(&out.stdout);
    // The sample days have low batteries: the list names each one.
    assert!(text.contains("sensors needing a new battery ("), "{text}");
    assert!(text.contains("2020-01-03 from (55.944425, -3.188396): "), "{text}");
    assert!(text.contains("(battery "), "{text}");
}
