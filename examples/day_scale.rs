//! The fleet day's outputs at scale: for a world file and its plan
//! directory, prints how long loading the directory (refereed), drawing the
//! map (SVG, then PNG), the viewer page, the crew sheet and the mission
//! files take, how big the picture and the page are, and — when headless
//! Chromium is installed (`/usr/bin/chromium` or `AQMAPS_CHROMIUM`) — how
//! long the page takes to load in it (wall time of a `--dump-dom` run, and
//! the page's own time from navigation to "ready"), three times.
//!
//!     cargo run --release --example day_scale -- WORLD.geojson PLAN_DIR [OUT_DIR]
//!
//! `OUT_DIR` (default: a temporary directory) receives `day.png`,
//! `day.svg` and `day.html`.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use aqmaps::crew::{CrewOptions, CrewSheet};
use aqmaps::export::{ExportOptions, Format};
use aqmaps::render::{self, DayMap};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: day_scale WORLD.geojson PLAN_DIR [OUT_DIR]");
        std::process::exit(2);
    }
    let world_path = PathBuf::from(&args[1]);
    let dir = PathBuf::from(&args[2]);
    let tmp = tempfile::tempdir().expect("a temporary directory");
    let out = args.get(3).map_or_else(|| tmp.path().to_path_buf(), PathBuf::from);
    std::fs::create_dir_all(&out).expect("the output directory");

    let t = Instant::now();
    let world = aqmaps::source::load_world_file(&world_path).expect("the world loads");
    let world_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let day = aqmaps::run::day::load_plan_dir(&dir, &world).expect("the plan directory loads");
    let load_s = t.elapsed().as_secs_f64();
    println!(
        "world: {} sensors, {} zones, {} depots; plan: {} sorties, {} moves",
        world.sensors().len(),
        world.zones().len(),
        world.depots().len(),
        day.sorties.len(),
        day.total_moves()
    );
    println!("load world: {world_s:.2} s; load and referee the plan directory: {load_s:.2} s");

    let t = Instant::now();
    let map = DayMap::new(&day, &world, 5.0);
    let svg = render::day_svg(&map);
    let svg_s = t.elapsed().as_secs_f64();
    let l = map.layout();
    let t = Instant::now();
    let png = render::png(&svg, l.layout.width as u32).expect("the PNG renders");
    let png_s = t.elapsed().as_secs_f64();
    std::fs::write(out.join("day.svg"), &svg).unwrap();
    std::fs::write(out.join("day.png"), &png).unwrap();
    println!(
        "map: SVG {:.2} s ({:.1} MB), PNG {:.2} s ({} x {} px, {:.1} MB, marker radius {:.1}, line {:.1}); render total {:.2} s",
        svg_s,
        svg.len() as f64 / 1e6,
        png_s,
        l.layout.width as u32,
        l.layout.height as u32,
        png.len() as f64 / 1e6,
        l.marker_r,
        l.line_w,
        svg_s + png_s
    );

    let t = Instant::now();
    let page = aqmaps::view::day_html(&map, &[]);
    let page_s = t.elapsed().as_secs_f64();
    let page_path = out.join("day.html");
    std::fs::write(&page_path, &page).unwrap();
    println!("viewer: {:.2} s, {:.2} MB", page_s, page.len() as f64 / 1e6);

    let t = Instant::now();
    let sheet = CrewSheet::build(&day, &world, CrewOptions { drones: 2, ..CrewOptions::default() });
    let text = sheet.to_markdown(&day, &world);
    println!("crew sheet: {:.3} s, {} bytes", t.elapsed().as_secs_f64(), text.len());
    let t = Instant::now();
    let files = aqmaps::export::day_files(
        &day,
        &world,
        &[Format::Plan, Format::Kml],
        &ExportOptions::default(),
    )
    .expect("mission files");
    let bytes: usize = files.iter().map(|(_, b)| b.len()).sum();
    println!(
        "mission files (.plan and .kml per sortie, day.kml): {:.2} s, {} files, {:.1} MB",
        t.elapsed().as_secs_f64(),
        files.len(),
        bytes as f64 / 1e6
    );

    match chromium() {
        None => println!("chromium: not installed, page load not measured"),
        Some(bin) => {
            // The browser's own start-up and dump, on an empty page.
            let blank = out.join("blank.html");
            std::fs::write(
                &blank,
                "<!DOCTYPE html><html><body data-ready-ms=\"0\"></body></html>\n",
            )
            .unwrap();
            for run in 1..=2 {
                let (wall, _, _) = load_in_chromium(&bin, &blank);
                println!(
                    "chromium on an empty page {run}: {wall:.2} s wall (start-up and dump only)"
                );
            }
            for run in 1..=3 {
                let (wall, ready, errors) = load_in_chromium(&bin, &page_path);
                println!(
                    "chromium load {run}: {wall:.2} s wall (start, load, dump), page ready after {} ms{}",
                    ready.map_or("?".to_string(), |v| v.to_string()),
                    if errors { ", SCRIPT ERRORS" } else { ", no script errors" }
                );
            }
        }
    }
}

fn chromium() -> Option<PathBuf> {
    [std::env::var_os("AQMAPS_CHROMIUM").map(PathBuf::from), Some("/usr/bin/chromium".into())]
        .into_iter()
        .flatten()
        .find(|p| p.is_file())
}

/// Loads `page` in headless Chromium with a fresh profile: the wall time,
/// the page's `data-ready-ms` and whether it recorded script errors.
fn load_in_chromium(bin: &Path, page: &Path) -> (f64, Option<u64>, bool) {
    let profile = tempfile::tempdir().unwrap();
    let t = Instant::now();
    let out = Command::new(bin)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-dev-shm-usage",
            "--no-first-run",
            "--no-default-browser-check",
            "--window-size=1400,900",
            "--dump-dom",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg(format!("file://{}#sortie=1", page.display()))
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .output()
        .expect("chromium runs");
    let wall = t.elapsed().as_secs_f64();
    let dom = String::from_utf8_lossy(&out.stdout);
    let ready = dom
        .split("data-ready-ms=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .and_then(|v| v.parse().ok());
    (wall, ready, dom.contains("data-errors=\""))
}
