//! `aqmaps::view`: the page is self-contained and safe with hostile names,
//! `load` finds the date and the flightpath, the `view` command works, and
//! a real headless Chromium runs the page from disk.
//!
//! The browser test needs `/usr/bin/chromium` (Debian package `chromium`;
//! `.ci/install-browser.sh` installs it, or set AQMAPS_CHROMIUM). Without
//! it the test fails when CI is set and is skipped with a note otherwise.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use aqmaps::render::MapData;
use aqmaps::view;
use resvg::tiny_skia::Pixmap;

use crate::render::{sample_map, sample_readings, sample_source, sample_world};
use crate::util::{code, run_in, stderr};

/// The JSON data block of a page.
pub fn data_of(page: &str) -> serde_json::Value {
    let start = page.find(r#"<script id="flight-data" type="application/json">"#).unwrap();
    let rest = &page[start..];
    let body = &rest[rest.find('>').unwrap() + 1..rest.find("</script>").unwrap()];
    serde_json::from_str(body).expect("the data block is JSON")
}

#[test]
fn the_page_is_self_contained() {
    let page = view::html(&sample_map(), &[]);
    assert!(page.starts_with("<!DOCTYPE html>"));
    for bad in
        ["<link", "src=\"http", "href=\"http", "url(http", "@import", "fetch(", "XMLHttpRequest"]
    {
        assert!(!page.contains(bad), "the page refers to something outside it: {bad}");
    }
    // The only URLs are XML namespaces.
    for (i, _) in page.match_indices("://") {
        let tail = &page[i.saturating_sub(4)..(i + 30).min(page.len())];
        assert!(tail.starts_with("http://www.w3.org/2000/svg"), "{tail}");
    }
    assert!(page.contains("font/ttf;base64,"), "the font is embedded");
    let data = data_of(&page);
    assert_eq!(data["moves"], 75);
    assert_eq!(data["sensors"].as_array().unwrap().len(), 33);
    assert_eq!(data["path"].as_array().unwrap().len(), 76);
    assert_eq!(data["reads_known"], true);
    assert_eq!(data["day_known"], true);
    let s0 = &data["sensors"][0];
    assert!(s0["battery"].is_number() && s0["reading"].is_string() && s0["read_at"].is_number());
}

#[test]
fn hostile_names_stay_text() {
    let evil = "</script><script>alert(1)</script><!--";
    let text = format!(
        r##"{{"type":"FeatureCollection","features":[{{"type":"Feature","geometry":{{"type":"Point","coordinates":[-3.19,55.945]}},"properties":{{"location":{},"rgb-string":"#aaaaaa"}}}},{{"type":"Feature","geometry":{{"type":"LineString","coordinates":[[-3.188,55.944],[-3.1877,55.944]]}},"properties":{{}}}}]}}"##,
        serde_json::to_string(evil).unwrap()
    );
    let map = MapData::from_readings(&text, "evil.geojson", vec![]).unwrap();
    let page = view::html(&map, &[evil.to_string()]);
    assert_eq!(page.matches("<script").count(), 2, "only the page's own scripts");
    assert!(!page.contains("<!--"));
    let data = data_of(&page);
    assert_eq!(data["sensors"][0]["location"], evil);
    assert_eq!(data["notes"][0], evil);
}

#[test]
fn load_finds_the_date_the_day_and_the_flightpath() {
    let loaded =
        view::load(&sample_readings(), &sample_source(), None, None, Default::default()).unwrap();
    assert!(loaded.notes.is_empty(), "{:?}", loaded.notes);
    assert_eq!(loaded.map.date.unwrap().to_string(), "2020-01-01");
    assert!(loaded.map.sensors.iter().all(|s| s.battery.is_some() && s.read_at.is_some()));

    // Under another name: no date, no flightpath; the map still loads.
    let tmp = tempfile::tempdir().unwrap();
    let copy = tmp.path().join("flight.geojson");
    std::fs::copy(sample_readings(), &copy).unwrap();
    let loaded = view::load(&copy, &sample_source(), None, None, Default::default()).unwrap();
    assert_eq!(loaded.map.date, None);
    assert!(loaded.map.sensors.iter().all(|s| s.battery.is_none() && s.read_at.is_none()));
    assert_eq!(loaded.notes.len(), 2, "{:?}", loaded.notes);
    // With the date given, the day's data is back.
    let date = chrono::NaiveDate::from_ymd_opt(2020, 1, 1).unwrap();
    let loaded = view::load(&copy, &sample_source(), Some(date), None, Default::default()).unwrap();
    assert!(loaded.map.sensors.iter().all(|s| s.battery.is_some()));
}

#[test]
fn view_command_writes_the_page() {
    let tmp = tempfile::tempdir().unwrap();
    let r = sample_readings();
    let w = sample_world();
    let out = run_in(tmp.path(), &["view", r.to_str().unwrap(), "--data", w.to_str().unwrap()]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let page = std::fs::read_to_string(tmp.path().join("view.html")).unwrap();
    assert_eq!(data_of(&page)["moves"], 75);
    let out = run_in(
        tmp.path(),
        &["view", "missing.geojson", "--data", w.to_str().unwrap(), "-o", "x.html"],
    );
    assert_eq!(code(&out), 3, "{}", stderr(&out));
}

pub fn chromium() -> Option<PathBuf> {
    let candidates = [
        std::env::var_os("AQMAPS_CHROMIUM").map(PathBuf::from),
        Some(PathBuf::from("/usr/bin/chromium")),
        Some(PathBuf::from("/usr/bin/chromium-browser")),
    ];
    let found = candidates.into_iter().flatten().find(|p| p.is_file());
    if found.is_none() {
        assert!(
            std::env::var_os("CI").is_none(),
            "chromium is missing: run .ci/install-browser.sh (or set AQMAPS_CHROMIUM)"
        );
        eprintln!("note: skipping the browser test: /usr/bin/chromium is missing (apt-get install chromium)");
    }
    found
}

/// Runs headless Chromium with `args` and a fresh profile; returns stdout.
pub fn run_chromium(bin: &Path, args: &[String]) -> String {
    let profile = tempfile::tempdir().unwrap();
    let mut child = Command::new(bin)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-dev-shm-usage",
            "--no-first-run",
            "--no-default-browser-check",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("chromium starts");
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut stdout, &mut s).ok();
        s
    });
    let deadline = Instant::now() + Duration::from_secs(90);
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within 90 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    reader.join().unwrap()
}

#[test]
fn the_viewer_runs_in_headless_chromium() {
    let Some(bin) = chromium() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let page = tmp.path().join("view.html");
    let (readings, world) = (sample_readings(), sample_world());
    let out = run_in(
        tmp.path(),
        &[
            "view",
            readings.to_str().unwrap(),
            "--data",
            world.to_str().unwrap(),
            "-o",
            page.to_str().unwrap(),
        ],
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let url = format!("file://{}#move=5&sensor=0", page.display());
    let map = sample_map();

    let dom = run_chromium(
        &bin,
        &["--virtual-time-budget=3000".into(), "--dump-dom".into(), url.clone()],
    );
    assert!(
        dom.contains(r#"data-ready="yes""#),
        "the script did not finish:\n{}",
        &dom[..dom.len().min(2000)]
    );
    assert_eq!(dom.matches(r#"class="sensor"#).count(), 33, "sensor markers");
    assert!(dom.contains(r#"id="flight-path""#), "flight line");
    assert!(dom.contains(r#"id="drone""#) && dom.contains(r#"id="current-move""#), "step overlay");
    assert!(dom.contains("Move 5 of 75: heading "), "the move step from the address");
    assert!(dom.contains(&map.sensors[0].location), "sensor details");
    assert!(dom.contains("Read after"), "details panel filled");
    // Sensors read after move 5 are dimmed, the others are not.
    let pending = map.sensors.iter().filter(|s| s.read_at.unwrap() > 5).count();
    assert_eq!(dom.matches(r#"class="sensor pending"#).count(), pending);

    let shot = tmp.path().join("shot.png");
    run_chromium(
        &bin,
        &[
            "--window-size=1400,900".into(),
            "--virtual-time-budget=3000".into(),
            format!("--screenshot={}", shot.display()),
            url,
        ],
    );
    let bytes = std::fs::read(&shot).expect("a screenshot");
    assert!(bytes.len() > 20_000, "a screenshot of {} bytes is too small", bytes.len());
    let p = Pixmap::decode_png(&bytes).unwrap();
    assert_eq!((p.width(), p.height()), (1400, 900));
    // Not blank: many colours, including a band colour of a marker.
    let mut colours = std::collections::HashSet::new();
    for px in p.pixels() {
        colours.insert((px.red(), px.green(), px.blue()));
    }
    assert!(colours.len() > 200, "only {} colours", colours.len());
    assert!(colours.contains(&(0x00, 0xff, 0x00)) || colours.contains(&(0x40, 0xff, 0x00)));
}
