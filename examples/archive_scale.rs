//! Prints the archive's figures for a directory of flights or a fleet plan
//! directory: reading and refereeing the inputs, adding them to a new
//! archive, adding them again (nothing changes), `archive check`, and the
//! file's size per reading row.
//!
//!     cargo run --release --example archive_scale -- flights DIR DATA_DIR|sample [OUT.gpkg [PICTURES_DIR]]
//!     cargo run --release --example archive_scale -- fleet PLAN_DIR WORLD.geojson [OUT.gpkg [PICTURES_DIR]]
//!
//! With `PICTURES_DIR` it also times and writes the four pictures (SVG and
//! PNG; the series of the sensor with the most valid readings) and the page.
//!
//! (`DIR` as `aqmaps batch --out` writes it; the 731 real days take a few
//! minutes of `batch` to make. The archive is written to a temporary
//! directory unless `OUT.gpkg` is given, which must not exist.)

use std::path::{Path, PathBuf};
use std::time::Instant;

use aqmaps::archive::{self, ingest, AddOptions, Archive};
use aqmaps::source::DirSource;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: archive_scale flights DIR DATA_DIR [OUT.gpkg] | fleet PLAN_DIR WORLD [OUT.gpkg]");
        std::process::exit(2);
    }
    let tmp = tempfile::tempdir().expect("a temporary directory");
    let out: PathBuf = args.get(3).map_or_else(|| tmp.path().join("archive.gpkg"), PathBuf::from);
    let input = Path::new(&args[1]);
    let t = Instant::now();
    let days = match args[0].as_str() {
        "flights" => {
            let source: Box<dyn aqmaps::source::DataSource> = if args[2] == "sample" {
                Box::new(aqmaps::source::SampleSource::new())
            } else {
                Box::new(DirSource::new(Path::new(&args[2])).expect("a data directory"))
            };
            let ctx = ingest::Context { source: Some(source.as_ref()), ..Default::default() };
            ingest::load(&[ingest::classify(input).expect("an input")], &ctx).expect("loads")
        }
        "fleet" => {
            let world_path = Path::new(&args[2]);
            let bytes = std::fs::read(world_path).expect("the world file");
            let world = aqmaps::source::load_world_file(world_path).expect("a world");
            let ctx = ingest::Context {
                world: Some(&world),
                world_bytes: Some(&bytes),
                date: world
                    .date()
                    .is_none()
                    .then(|| chrono::NaiveDate::from_ymd_opt(2020, 1, 1).unwrap()),
                ..Default::default()
            };
            ingest::load(&[ingest::classify(input).expect("an input")], &ctx).expect("loads")
        }
        other => panic!("unknown kind {other}"),
    };
    let load_s = t.elapsed().as_secs_f64();
    let rows: usize = days.iter().map(|d| d.readings.len()).sum();
    let t = Instant::now();
    let first = archive::add(&out, &days, &AddOptions::default()).expect("adds");
    let add_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let again = archive::add(&out, &days, &AddOptions::default()).expect("adds again");
    let again_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let report = archive::verify::check(&Archive::open_read(&out).expect("opens")).expect("checks");
    let check_s = t.elapsed().as_secs_f64();
    let size = std::fs::metadata(&out).expect("the archive").len();
    println!(
        "days {}, reading rows {rows}, flights {}",
        days.len(),
        days.iter().map(|d| d.flights.len()).sum::<usize>()
    );
    println!("read and referee the inputs: {load_s:.2} s");
    println!("add to a new archive:        {add_s:.2} s ({} added)", first.added.len());
    println!("total (the archive add bar): {:.2} s", load_s + add_s);
    println!(
        "add again:                   {again_s:.2} s ({} unchanged, {} added, {} replaced)",
        again.unchanged.len(),
        again.added.len(),
        again.replaced.len()
    );
    println!("archive check:               {check_s:.2} s ({})", report.summary_line());
    println!("file: {size} bytes, {:.1} bytes per reading row", size as f64 / rows.max(1) as f64);
    if let Some(dir) = args.get(4) {
        pictures(&out, Path::new(dir));
    }
}

fn pictures(archive_path: &Path, dir: &Path) {
    std::fs::create_dir_all(dir).expect("the pictures directory");
    let a = Archive::open_read(archive_path).expect("opens");
    let t = Instant::now();
    let data = archive::plot::PlotData::load(&a).expect("loads");
    println!("load the plot data:          {:.2} s", t.elapsed().as_secs_f64());
    let busiest = data
        .sensors
        .iter()
        .max_by_key(|s| (s.valid, std::cmp::Reverse(s.location.clone())))
        .expect("a sensor");
    let pictures = [
        ("calendar", archive::plot::calendar_svg(&data)),
        ("series", archive::plot::series_svg(&data, &busiest.location).expect("a series")),
        ("capture", archive::plot::capture_svg(&data, &[]).expect("a matrix")),
        ("map", archive::plot::map_svg(&data)),
    ];
    for (name, svg) in pictures {
        let t = Instant::now();
        let width = archive::plot::svg_width(&svg).expect("a width").round() as u32;
        let png = aqmaps::render::png(&svg, width).expect("renders");
        println!(
            "{name:<9} SVG {:>8} bytes, PNG {:>8} bytes ({width} px) in {:.2} s",
            svg.len(),
            png.len(),
            t.elapsed().as_secs_f64()
        );
        std::fs::write(dir.join(format!("{name}.svg")), svg).expect("writes");
        std::fs::write(dir.join(format!("{name}.png")), png).expect("writes");
    }
    let t = Instant::now();
    let html = archive::page::html(&a, &data, "Readings archive").expect("a page");
    println!("page: {} bytes in {:.2} s", html.len(), t.elapsed().as_secs_f64());
    std::fs::write(dir.join("view.html"), html).expect("writes");
}
