//! A fleet day people can use: the day's map (pixels and SVG), the viewer
//! (self-contained, and run in headless Chromium), the mission files per
//! sortie and for the day, and the crew sheet, on a small generated city
//! with one sensor no sortie can read; plus loading a plan directory
//! (refused when illegal) and, in the slow suite, the example city-400.

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use aqmaps::dayplan::DayPlan;
use aqmaps::export::{Scope, WaypointSelection};
use aqmaps::generate::{generate_city, CityParams};
use aqmaps::geometry::Point;
use aqmaps::render::{self, DayMap};
use aqmaps::world::{Reading, Sensor, World, WorldParts};
use kml::{Kml, KmlReader};
use resvg::tiny_skia::Pixmap;
use serde_json::Value;

use crate::export::check_plan_fenced;
use crate::util::{aqmaps, code, shared, slow_tests_enabled, stderr};
use crate::view::{chromium, data_of, run_chromium};

/// The location of the sensor no sortie can read.
const FAR: &str = "far.away.sensor";

/// A generated city of 150 sensors and 3 depots, dated, plus one sensor
/// outside the area beyond read range of it.
fn world() -> World {
    let base = generate_city(&CityParams { depots: Some(3), ..CityParams::new(150, 11) });
    let b = base.area().bbox();
    let mut sensors = base.sensors().to_vec();
    sensors.push(Sensor {
        location: FAR.into(),
        position: Point::new(b.max_x + 4.0 * base.rules().read_range(), 0.5 * (b.min_y + b.max_y)),
        battery: 50.0,
        reading: Reading::Value(100.0),
    });
    World::build(WorldParts {
        sensors,
        zones: base.zones().to_vec(),
        area: base.area().clone(),
        rules: base.rules().clone(),
        depots: base.depots().to_vec(),
        name: Some("Testville".into()),
        date: Some("2021-06-15".into()),
    })
    .unwrap()
}

struct Planned {
    _tmp: tempfile::TempDir,
    world: World,
    world_path: PathBuf,
    dir: PathBuf,
    plan: Value,
}

/// The world planned once by `aqmaps fleet` with the map, plan and KML
/// missions and two drones per depot.
fn planned() -> &'static Planned {
    static P: OnceLock<Planned> = OnceLock::new();
    P.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let world = world();
        let world_path = tmp.path().join("city.geojson");
        std::fs::write(&world_path, aqmaps::source::world_to_geojson(&world)).unwrap();
        let dir = tmp.path().join("plan");
        let out = aqmaps()
            .args([
                "fleet", "--effort", "fast", "--render", "--export", "plan,kml", "--drones", "2",
            ])
            .arg("--world")
            .arg(&world_path)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap();
        assert_eq!(code(&out), 4, "one sensor is unreachable: {}", stderr(&out));
        assert!(stderr(&out).contains(FAR), "{}", stderr(&out));
        let plan: Value =
            serde_json::from_slice(&std::fs::read(dir.join("plan.json")).unwrap()).unwrap();
        assert!(plan["sorties"].as_array().unwrap().len() >= 3, "{plan}");
        Planned { _tmp: tmp, world, world_path, dir, plan }
    })
}

fn day_of(p: &Planned) -> DayPlan {
    aqmaps::run::day::load_plan_dir(&p.dir, &p.world).expect("the plan directory loads")
}

fn hex(c: &str) -> (u8, u8, u8) {
    let v = u32::from_str_radix(c.trim_start_matches('#'), 16).unwrap();
    ((v >> 16) as u8, (v >> 8) as u8, v as u8)
}

fn pixel(p: &Pixmap, x: f64, y: f64) -> (u8, u8, u8) {
    let px = p.pixel(x.round() as u32, y.round() as u32).unwrap();
    (px.red(), px.green(), px.blue())
}

#[test]
fn the_plan_directory_has_everything_and_the_referee_still_passes() {
    let p = planned();
    let names: HashSet<String> = std::fs::read_dir(&p.dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let n = p.plan["sorties"].as_array().unwrap().len();
    for k in 1..=n {
        for ext in ["txt", "plan", "kml"] {
            assert!(names.contains(&format!("sortie-{k}.{ext}")), "sortie-{k}.{ext}");
        }
    }
    for f in ["plan.json", "readings.geojson", "crew.md", "day.png", "day.kml"] {
        assert!(names.contains(f), "{f}");
    }
    assert_eq!(names.len(), 3 * n + 5, "{names:?}");
    let check = aqmaps()
        .args(["check", "--world"])
        .arg(&p.world_path)
        .arg("--dir")
        .arg(&p.dir)
        .output()
        .unwrap();
    assert_eq!(code(&check), 0, "{}", String::from_utf8_lossy(&check.stdout));
    if let Some(tool) = shared("tools/validate_fleet.py") {
        let o = std::process::Command::new("python3")
            .arg(tool)
            .arg("--world")
            .arg(&p.world_path)
            .arg("--dir")
            .arg(&p.dir)
            .arg("--json")
            .output()
            .unwrap();
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!((v["legal"].as_bool(), v["complete"].as_bool()), (Some(true), Some(true)));
    }
    // Read back from the files, the day is the planned one.
    let day = day_of(p);
    assert_eq!(day.sorties.len(), n);
    assert_eq!(day.total_moves() as u64, p.plan["total_moves"].as_u64().unwrap());
    assert_eq!(day.unreachable, vec![p.world.sensor_index(FAR).unwrap()]);
}

#[test]
fn the_day_map_shows_every_sortie_the_depots_and_the_unreachable_sensor() {
    let p = planned();
    let day = day_of(p);
    let map = DayMap::new(&day, &p.world, 5.0);
    let l = map.layout().layout;
    let png = std::fs::read(p.dir.join("day.png")).unwrap();
    let img = Pixmap::decode_png(&png).unwrap();
    assert_eq!(img.width(), l.width as u32);
    assert!(img.width() >= 1200);
    let mut colours: BTreeMap<(u8, u8, u8), usize> = BTreeMap::new();
    for px in img.pixels() {
        *colours.entry((px.red(), px.green(), px.blue())).or_default() += 1;
    }
    for s in &day.sorties {
        let c = hex(render::sortie_colour(s.number));
        assert!(colours.get(&c).copied().unwrap_or(0) >= 20, "sortie {} colour {c:?}", s.number);
    }
    for d in p.world.depots() {
        let (x, y) = l.to_canvas(d.position);
        assert_eq!(pixel(&img, x, y), (0x1b, 0x23, 0x30), "depot {} drawn", d.name);
    }
    let far = p.world.sensor_index(FAR).unwrap();
    let (x, y) = l.to_canvas(p.world.sensors()[far].position);
    assert_eq!(
        pixel(&img, x, y),
        hex(render::NOT_VISITED_COLOUR),
        "the unreachable sensor is grey"
    );
    // A read sensor shows its marker colour.
    let read = day.sorties[0].reads()[0];
    let s = &p.world.sensors()[read];
    let (x, y) = l.to_canvas(s.position);
    let want = hex(s.marker(true).colour());
    let d = 0.7 * map.layout().marker_r;
    let near: Vec<(u8, u8, u8)> = [(0.0, d), (d, 0.0), (-d, 0.0), (0.0, -d)]
        .iter()
        .map(|(dx, dy)| pixel(&img, x + dx, y + dy))
        .collect();
    assert!(near.contains(&want), "{} drawn in {want:?}: {near:?}", s.location);

    // The same picture from the command line, from the files.
    let tmp = tempfile::tempdir().unwrap();
    let again = tmp.path().join("again.png");
    let out = aqmaps()
        .args(["render", "--world"])
        .arg(&p.world_path)
        .arg("--dir")
        .arg(&p.dir)
        .arg("-o")
        .arg(&again)
        .output()
        .unwrap();
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(std::fs::read(&again).unwrap(), png, "render --world --dir equals fleet --render");
}

#[test]
fn the_day_svg_parses_and_names_every_sortie() {
    let p = planned();
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("day.svg");
    let out = aqmaps()
        .args(["render", "--world"])
        .arg(&p.world_path)
        .arg("--dir")
        .arg(&p.dir)
        .arg("-o")
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let text = std::fs::read_to_string(&path).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("the SVG is XML");
    let day = day_of(p);
    for s in &day.sorties {
        let id = format!("sortie-{}", s.number);
        let node = doc
            .descendants()
            .find(|n| n.attribute("id") == Some(id.as_str()))
            .unwrap_or_else(|| panic!("no element {id}"));
        let title = node.children().find(|c| c.has_tag_name("title")).unwrap().text().unwrap();
        let depot = &p.world.depots()[s.depot].name;
        assert_eq!(
            title,
            format!(
                "Sortie {} from {depot}: {} moves, {} sensors",
                s.number,
                s.moves(),
                s.reads().len()
            )
        );
        let badge = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("badge"))
            .find(|n| n.attribute("data-sortie") == Some(s.number.to_string().as_str()));
        assert!(badge.is_some(), "badge of sortie {}", s.number);
    }
    let sensors = doc.descendants().filter(|n| n.attribute("class") == Some("sensor")).count();
    assert_eq!(sensors, p.world.sensors().len());
    let title = doc.descendants().find(|n| n.attribute("id") == Some("subtitle")).unwrap();
    let sub = title.text().unwrap();
    let total = p.plan["total_moves"].as_u64().unwrap();
    assert!(sub.contains(&format!("{} sorties", day.sorties.len())), "{sub}");
    assert!(
        sub.contains(&format!("{total} moves (lower bound {}", p.plan["lower_bound"])),
        "{sub}"
    );
    assert!(sub.contains("1 unreachable"), "{sub}");
    assert!(doc
        .descendants()
        .any(|n| n.text() == Some("Fleet day: Testville, Tuesday 15 June 2021")));
}

#[test]
fn mission_files_fly_each_sortie_inside_its_fences() {
    let p = planned();
    let day = day_of(p);
    let outline = p.world.area().outline();
    let mut fewer = false;
    for s in &day.sorties {
        let text = std::fs::read(p.dir.join(format!("sortie-{}.plan", s.number))).unwrap();
        let scope = Scope::near(&s.route, &p.world);
        // The fences near the sortie, computed here from the rule.
        let margin = 5.0 * p.world.rules().move_length();
        let pts = s.route.positions();
        let (x0, x1) = pts.iter().fold((f64::MAX, f64::MIN), |(a, b), q| (a.min(q.x), b.max(q.x)));
        let (y0, y1) = pts.iter().fold((f64::MAX, f64::MIN), |(a, b), q| (a.min(q.y), b.max(q.y)));
        let near: Vec<usize> = (0..p.world.zones().len())
            .filter(|&i| {
                let z = &p.world.zones()[i].polygon;
                let (a, b) = (z.bbox_min(), z.bbox_max());
                a.x <= x1 + margin && b.x >= x0 - margin && a.y <= y1 + margin && b.y >= y0 - margin
            })
            .collect();
        assert_eq!(scope.zones, near);
        // Every zone a move touches is fenced.
        for w in pts.windows(2) {
            for (i, z) in p.world.zones().iter().enumerate() {
                let d = aqmaps::geometry::point_segment_dist(z.polygon.vertices()[0], w[0], w[1]);
                if d < p.world.rules().move_length() {
                    assert!(near.contains(&i), "zone {i} beside sortie {}", s.number);
                }
            }
        }
        fewer |= near.len() < p.world.zones().len();
        let zones: Vec<(&str, &[Point])> = near
            .iter()
            .map(|&i| (p.world.zones()[i].name.as_str(), p.world.zones()[i].polygon.vertices()))
            .collect();
        check_plan_fenced(&text, &s.route, &outline, &zones, WaypointSelection::Moves);
        let v: Value = serde_json::from_slice(&text).unwrap();
        let home = &v["mission"]["plannedHomePosition"];
        let depot = p.world.depots()[s.depot].position;
        assert_eq!((home[0].as_f64().unwrap(), home[1].as_f64().unwrap()), (depot.y, depot.x));
    }
    assert!(fewer, "a sortie's fences are a part of the city's zones");
}

fn folders(k: &Kml, out: &mut Vec<(String, Vec<Kml>)>) {
    match k {
        Kml::KmlDocument(d) => d.elements.iter().for_each(|e| folders(e, out)),
        Kml::Document { elements, .. } => elements.iter().for_each(|e| folders(e, out)),
        Kml::Folder(f) => {
            out.push((f.name.clone().unwrap_or_default(), f.elements.clone()));
            f.elements.iter().for_each(|e| folders(e, out));
        }
        _ => {}
    }
}

#[test]
fn the_day_kml_has_a_folder_per_sortie_with_its_route() {
    let p = planned();
    let day = day_of(p);
    let text = std::fs::read_to_string(p.dir.join("day.kml")).unwrap();
    let k: Kml<f64> = KmlReader::<_, f64>::from_string(&text).read().expect("the KML parses");
    let mut all = Vec::new();
    folders(&k, &mut all);
    let sortie_folders: Vec<&(String, Vec<Kml>)> =
        all.iter().filter(|(n, _)| n.starts_with("Sortie ")).collect();
    assert_eq!(sortie_folders.len(), day.sorties.len());
    for (s, (name, elements)) in day.sorties.iter().zip(sortie_folders) {
        let depot = &p.world.depots()[s.depot].name;
        assert_eq!(name, &format!("Sortie {} from {depot} ({} moves)", s.number, s.moves()));
        let Some(Kml::Placemark(pm)) = elements.first() else { panic!("{name}: no placemark") };
        let Some(kml::types::Geometry::LineString(line)) = &pm.geometry else {
            panic!("{name}: no line")
        };
        let pts = s.route.positions();
        assert_eq!(line.coords.len(), pts.len());
        for (c, q) in line.coords.iter().zip(&pts) {
            assert!((c.x - q.x).abs() < 1e-12 && (c.y - q.y).abs() < 1e-12);
        }
    }
    for f in ["Sensors", "Depots", "No-fly zones", "Area"] {
        assert!(all.iter().any(|(n, _)| n == f), "folder {f}");
    }
    // Each sortie's own KML parses too and shows only its sensors.
    let s = &day.sorties[0];
    let text = std::fs::read_to_string(p.dir.join("sortie-1.kml")).unwrap();
    let k: Kml<f64> = KmlReader::<_, f64>::from_string(&text).read().expect("sortie KML parses");
    let mut all = Vec::new();
    folders(&k, &mut all);
    let sensors = all.iter().find(|(n, _)| n == "Sensors").unwrap();
    assert_eq!(sensors.1.len(), s.reads().len());
}

/// One row of a crew sheet's sortie table.
struct Row {
    depot: String,
    sortie: usize,
    drone: usize,
    takeoff: u64,
    landing: u64,
    moves: u64,
    read: u64,
}

/// The crew sheet's table rows.
fn crew_rows(text: &str) -> Vec<Row> {
    let mut depot = String::new();
    let mut rows = Vec::new();
    let secs = |t: &str| {
        let t = t.trim().strip_prefix("T+").unwrap();
        let v: Vec<u64> = t.split(':').map(|x| x.parse().unwrap()).collect();
        v[0] * 3600 + v[1] * 60 + v[2]
    };
    for line in text.lines() {
        if let Some(h) = line.strip_prefix("## ") {
            depot = h.split(' ').next().unwrap().to_string();
        } else if line.starts_with("| ") && depot.starts_with("depot") {
            let c: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
            if c.len() == 10 && c[0].parse::<usize>().is_ok() {
                rows.push(Row {
                    depot: depot.clone(),
                    sortie: c[1].parse().unwrap(),
                    drone: c[2].parse().unwrap(),
                    takeoff: secs(c[3]),
                    landing: secs(c[4]),
                    moves: c[5].parse().unwrap(),
                    read: c[8].parse().unwrap(),
                });
            }
        }
    }
    rows
}

#[test]
fn the_crew_sheet_adds_up_to_plan_json_and_no_drone_flies_twice_at_once() {
    let p = planned();
    let text = std::fs::read_to_string(p.dir.join("crew.md")).unwrap();
    let rows = crew_rows(&text);
    let sorties = p.plan["sorties"].as_array().unwrap();
    assert_eq!(rows.len(), sorties.len(), "{text}");
    let mut seen = HashSet::new();
    for r in &rows {
        let s = &sorties[r.sortie - 1];
        assert!(seen.insert(r.sortie));
        assert_eq!(s["depot"].as_str().unwrap(), r.depot);
        assert_eq!(s["moves"].as_u64().unwrap(), r.moves);
        assert_eq!(s["sensors"].as_array().unwrap().len() as u64, r.read);
    }
    let total: u64 = rows.iter().map(|r| r.moves).sum();
    assert_eq!(total, p.plan["total_moves"].as_u64().unwrap());
    assert!(text.contains(&format!("Day: {} sorties from ", sorties.len())));
    assert!(text.contains(&format!("{} moves, ", p.plan["total_moves"])));
    assert!(
        text.contains(&format!(
            "{} of {} sensors read, 1 unreachable",
            p.plan["sensors_read"], p.plan["sensors"]
        )),
        "{text}"
    );
    assert!(text.contains(FAR), "the unreachable sensor is listed");
    assert!(text.contains("2 drones per depot"));
    // Two drones: within one drone, sorties do not overlap (a swap between).
    let mut by_drone: BTreeMap<(String, usize), Vec<(u64, u64)>> = BTreeMap::new();
    for r in &rows {
        assert!(r.drone == 1 || r.drone == 2);
        by_drone.entry((r.depot.clone(), r.drone)).or_default().push((r.takeoff, r.landing));
    }
    let mut last = 0;
    for spans in by_drone.values_mut() {
        spans.sort();
        for w in spans.windows(2) {
            assert!(w[1].0 > w[0].1, "a drone flies two sorties at once: {spans:?}");
        }
        last = last.max(spans.last().unwrap().1);
    }
    let finish = text.lines().find(|l| l.starts_with("Finish: ")).unwrap();
    assert!(
        finish.contains(&format!("T+{}:{:02}:{:02}", last / 3600, last / 60 % 60, last % 60)),
        "{finish}"
    );
    // Batteries to replace on each sortie are listed with their sortie.
    let low: Vec<&Value> = sorties
        .iter()
        .flat_map(|s| s["sensors"].as_array().unwrap())
        .filter(|l| {
            p.world.sensors()[p.world.sensor_index(l.as_str().unwrap()).unwrap()].low_battery()
        })
        .collect();
    for l in &low {
        assert!(text.contains(&format!("| {} |", l.as_str().unwrap())), "{l} listed");
    }

    // Regenerated from the directory, with the same settings, it is the same.
    let out = aqmaps()
        .args(["crew", "--drones", "2", "-o", "-", "--world"])
        .arg(&p.world_path)
        .arg("--dir")
        .arg(&p.dir)
        .output()
        .unwrap();
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_eq!(String::from_utf8(out.stdout).unwrap(), text);
    // With one drone per depot, each depot's drone flies all its sorties.
    let out = aqmaps()
        .args(["crew", "-o", "-", "--world"])
        .arg(&p.world_path)
        .arg("--dir")
        .arg(&p.dir)
        .output()
        .unwrap();
    let one = crew_rows(&String::from_utf8(out.stdout).unwrap());
    assert!(one.iter().all(|r| r.drone == 1));
}

#[test]
fn the_day_viewer_is_self_contained_and_lists_every_sortie() {
    let p = planned();
    let tmp = tempfile::tempdir().unwrap();
    let page_path = tmp.path().join("day.html");
    let out = aqmaps()
        .args(["view", "--world"])
        .arg(&p.world_path)
        .arg("--dir")
        .arg(&p.dir)
        .arg("-o")
        .arg(&page_path)
        .output()
        .unwrap();
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let page = std::fs::read_to_string(&page_path).unwrap();
    for bad in [
        "<link",
        "src=\"http",
        "href=\"http",
        "url(http",
        "@import",
        "fetch(",
        "XMLHttpRequest",
        "<img",
        "<iframe",
    ] {
        assert!(!page.contains(bad), "the page refers to something outside it: {bad}");
    }
    for (i, _) in page.match_indices("://") {
        let tail = &page[i.saturating_sub(4)..(i + 30).min(page.len())];
        assert!(tail.starts_with("http://www.w3.org/2000/svg"), "{tail}");
    }
    assert!(page.contains("default-src 'none'"), "the page may load nothing");
    let data = data_of(&page);
    let sorties = p.plan["sorties"].as_array().unwrap();
    assert_eq!(data["sorties"].as_array().unwrap().len(), sorties.len());
    for (d, s) in data["sorties"].as_array().unwrap().iter().zip(sorties) {
        assert_eq!(d["depot"], s["depot"]);
        assert_eq!(d["moves"], s["moves"]);
        assert_eq!(d["reads"].as_u64().unwrap() as usize, s["sensors"].as_array().unwrap().len());
        assert_eq!(d["pts"].as_array().unwrap().len() as u64, s["moves"].as_u64().unwrap() + 1);
        assert!(d["seconds"].as_f64().unwrap() > 0.0);
    }
    assert_eq!(data["sensors"].as_array().unwrap().len(), p.world.sensors().len());
}

#[test]
fn the_day_viewer_runs_in_headless_chromium() {
    let Some(bin) = chromium() else { return };
    let p = planned();
    let tmp = tempfile::tempdir().unwrap();
    let page = tmp.path().join("day.html");
    let out = aqmaps()
        .args(["view", "--world"])
        .arg(&p.world_path)
        .arg("--dir")
        .arg(&p.dir)
        .arg("-o")
        .arg(&page)
        .output()
        .unwrap();
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    browser_checks(&bin, &page, p);
}

/// Loads the day viewer at sortie 2, move 3: no script errors, the
/// stepping text, every marker and every sortie row, and a screenshot with
/// colour in it.
fn browser_checks(bin: &Path, page: &Path, p: &Planned) {
    let sorties = p.plan["sorties"].as_array().unwrap();
    let url = format!("file://{}#sortie=2&move=3&sensor=0", page.display());
    let dom =
        run_chromium(bin, &["--virtual-time-budget=5000".into(), "--dump-dom".into(), url.clone()]);
    assert!(
        dom.contains(r#"data-ready="yes""#),
        "the script did not finish:\n{}",
        &dom[..dom.len().min(2000)]
    );
    assert!(
        !dom.contains("data-errors=\""),
        "script errors: {}",
        dom.split("data-errors=").nth(1).unwrap_or("").chars().take(300).collect::<String>()
    );
    let depot = sorties[1]["depot"].as_str().unwrap();
    let want = format!("Sortie 2 from {depot} · move 3 of {}: heading ", sorties[1]["moves"]);
    assert!(dom.contains(&want), "stepping: {want}");
    assert_eq!(dom.matches(r#"<tr data-sortie="#).count(), sorties.len(), "one row per sortie");
    assert_eq!(dom.matches(r#"class="sensor"#).count(), p.world.sensors().len());
    assert!(dom.contains(r#"id="sortie-2" class="sortie active""#), "sortie 2 highlighted");
    assert!(dom.contains("Read by"), "sensor details");
    // Sortie 2's sensors read after move 3 are dimmed.
    let pending = sorties[1]["sensors"].as_array().unwrap().len();
    let dimmed = dom.matches(r#"class="sensor pending"#).count();
    assert!(dimmed > 0 && dimmed <= pending, "{dimmed} of {pending}");
    let vb = dom.split(" viewBox=\"").nth(1).and_then(|r| r.split('"').next()).unwrap();
    assert!(!vb.starts_with("0 0 ") && !vb.starts_with("0.00 0.00 "), "zoomed to the sortie: {vb}");

    let shot = page.with_file_name("shot.png");
    run_chromium(
        bin,
        &[
            "--window-size=1400,900".into(),
            "--virtual-time-budget=5000".into(),
            format!("--screenshot={}", shot.display()),
            url,
        ],
    );
    let bytes = std::fs::read(&shot).expect("a screenshot");
    let img = Pixmap::decode_png(&bytes).unwrap();
    assert_eq!((img.width(), img.height()), (1400, 900));
    let colours: HashSet<(u8, u8, u8)> =
        img.pixels().iter().map(|px| (px.red(), px.green(), px.blue())).collect();
    assert!(colours.len() > 200, "only {} colours", colours.len());
}

#[test]
fn a_broken_or_missing_plan_directory_is_refused_in_one_line() {
    let p = planned();
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad");
    std::fs::create_dir(&bad).unwrap();
    for e in std::fs::read_dir(&p.dir).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), bad.join(e.file_name())).unwrap();
    }
    // Move the first move of sortie 1 a little: no longer from the depot.
    let s1 = std::fs::read_to_string(bad.join("sortie-1.txt")).unwrap();
    let mut lines: Vec<String> = s1.lines().map(str::to_string).collect();
    let mut f: Vec<String> = lines[0].split(',').map(str::to_string).collect();
    f[1] = format!("{}", f[1].parse::<f64>().unwrap() + 1e-5);
    lines[0] = f.join(",");
    std::fs::write(bad.join("sortie-1.txt"), lines.join("\n") + "\n").unwrap();
    for cmd in [&["render", "-o"][..], &["view", "-o"][..]] {
        let target = tmp.path().join(if cmd[0] == "render" { "x.png" } else { "x.html" });
        let out = aqmaps()
            .args(cmd)
            .arg(&target)
            .arg("--world")
            .arg(&p.world_path)
            .arg("--dir")
            .arg(&bad)
            .output()
            .unwrap();
        assert_eq!(code(&out), 3, "{}", stderr(&out));
        let err = stderr(&out);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("not a legal plan for this world"), "{err}");
        assert!(!target.exists(), "nothing written");
    }
    let out = aqmaps()
        .args(["crew", "--world"])
        .arg(&p.world_path)
        .arg("--dir")
        .arg(tmp.path().join("missing"))
        .output()
        .unwrap();
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    assert_eq!(stderr(&out).lines().count(), 1);
}

/// The example city (slow suite): the map is at least 1,200 px wide with
/// every sortie's colour, the viewer runs, every sortie's `.plan` passes
/// the export checks, and the crew sheet adds up to `plan.json`.
#[test]
fn city_400_day_outputs() {
    if !slow_tests_enabled() {
        eprintln!("note: skipping city-400 outputs (set AQMAPS_SLOW_TESTS=1)");
        return;
    }
    let Some(world_path) = shared("worlds/city-400.geojson") else { return };
    let world = aqmaps::source::load_world_file(&world_path).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("plan");
    let out = aqmaps()
        .args(["fleet", "--effort", "fast", "--render", "--export", "plan"])
        .arg("--world")
        .arg(&world_path)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let plan: Value =
        serde_json::from_slice(&std::fs::read(dir.join("plan.json")).unwrap()).unwrap();
    let p = Planned { _tmp: tmp, world, world_path, dir, plan };
    let day = day_of(&p);
    let img = Pixmap::decode_png(&std::fs::read(p.dir.join("day.png")).unwrap()).unwrap();
    assert!(img.width() >= 1200, "{} px", img.width());
    let colours: HashSet<(u8, u8, u8)> =
        img.pixels().iter().map(|px| (px.red(), px.green(), px.blue())).collect();
    for s in &day.sorties {
        assert!(colours.contains(&hex(render::sortie_colour(s.number))), "sortie {}", s.number);
    }
    let outline = p.world.area().outline();
    for s in &day.sorties {
        let text = std::fs::read(p.dir.join(format!("sortie-{}.plan", s.number))).unwrap();
        let scope = Scope::near(&s.route, &p.world);
        let zones: Vec<(&str, &[Point])> = scope
            .zones
            .iter()
            .map(|&i| (p.world.zones()[i].name.as_str(), p.world.zones()[i].polygon.vertices()))
            .collect();
        check_plan_fenced(&text, &s.route, &outline, &zones, WaypointSelection::Moves);
    }
    let rows = crew_rows(&std::fs::read_to_string(p.dir.join("crew.md")).unwrap());
    assert_eq!(rows.len(), day.sorties.len());
    assert_eq!(rows.iter().map(|r| r.moves).sum::<u64>(), p.plan["total_moves"].as_u64().unwrap());
    if let Some(bin) = chromium() {
        let page = p.dir.join("day.html");
        let out = aqmaps()
            .args(["view", "--world"])
            .arg(&p.world_path)
            .arg("--dir")
            .arg(&p.dir)
            .arg("-o")
            .arg(&page)
            .output()
            .unwrap();
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        browser_checks(&bin, &page, &p);
    }
}
