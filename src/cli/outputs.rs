//! The commands that turn written flights and plan directories into what
//! people look at and fly: `aqmaps render` (a map picture), `aqmaps view`
//! (the offline viewer) and `aqmaps export` (mission files). Each reads
//! and re-checks its input first and refuses an illegal one.

use std::path::{Path, PathBuf};

use chrono::NaiveDate;
use clap::{Args, ValueEnum};

use super::args::{
    bound_strength, export_format, load_day_dir, parse_positive, source, BoundArg, DayDirArgs,
    ExportFormatArg, SourceArgs,
};
use crate::error::{Error, ExitCode};
use crate::geometry::Point;
use crate::run::files::write_file;
use crate::source::read_text_file;

#[derive(Debug, Args)]
pub(super) struct RenderArgs {
    /// The readings-DD-MM-YYYY.geojson file to draw.
    #[arg(required_unless_present = "world")]
    readings: Option<PathBuf>,
    #[command(flatten)]
    source: SourceArgs,
    /// Output file: .png or .svg.
    #[arg(short, long, default_value = "map.png", value_name = "FILE")]
    output: PathBuf,
    /// Width of a PNG in pixels (the height follows the map's true aspect ratio) [default: 1520, or the day map's own width].
    #[arg(long, value_name = "PX")]
    width: Option<u32>,
    /// The day, YYYY-MM-DD (default: from the file name readings-DD-MM-YYYY.geojson).
    #[arg(long, value_parser = crate::source::parse_date, conflicts_with = "world")]
    date: Option<NaiveDate>,
    /// Which proven lower bound the title shows.
    #[arg(long, value_enum, default_value = "pairwise")]
    bound: BoundArg,
    #[command(flatten)]
    day: DayDirArgs,
}

#[derive(Debug, Args)]
pub(super) struct ViewArgs {
    /// The readings-DD-MM-YYYY.geojson file to show.
    #[arg(required_unless_present = "world")]
    readings: Option<PathBuf>,
    #[command(flatten)]
    source: SourceArgs,
    /// Output HTML file.
    #[arg(short, long, default_value = "view.html", value_name = "FILE")]
    output: PathBuf,
    /// The day, YYYY-MM-DD, for readings and batteries (default: from the file name).
    #[arg(long, value_parser = crate::source::parse_date, conflicts_with = "world")]
    date: Option<NaiveDate>,
    /// Which proven lower bound the title shows.
    #[arg(long, value_enum, default_value = "pairwise")]
    bound: BoundArg,
    /// The flightpath file, for the move of every read (default: flightpath-DD-MM-YYYY.txt beside the readings).
    #[arg(long, value_name = "FILE", conflicts_with = "world")]
    flightpath: Option<PathBuf>,
    #[command(flatten)]
    day: DayDirArgs,
}

#[derive(Debug, Args)]
pub(super) struct ExportArgs {
    /// The flightpath-DD-MM-YYYY.txt file to export (it is checked first).
    #[arg(required_unless_present = "world")]
    flightpath: Option<PathBuf>,
    /// The day the flight is for, YYYY-MM-DD.
    #[arg(long, value_parser = crate::source::parse_date, required_unless_present = "world")]
    date: Option<NaiveDate>,
    /// The start position LAT,LON (home of the mission).
    #[arg(long, value_parser = crate::source::parse_start, allow_hyphen_values = true, required_unless_present = "world")]
    start: Option<Point>,
    /// Instead of one flight: export every sortie of the fleet plan directory --dir over this world file (sortie-K.EXT and day.kml, into -o DIR or the plan directory).
    #[arg(long, value_name = "FILE", requires = "dir", conflicts_with_all = ["flightpath", "date", "start", "server", "data", "sample"])]
    world: Option<PathBuf>,
    /// The plan directory (as written by aqmaps fleet); it is checked against --world first.
    #[arg(long, value_name = "DIR", requires = "world")]
    dir: Option<PathBuf>,
    #[command(flatten)]
    source: SourceArgs,
    /// The file format.
    #[arg(long, value_enum)]
    format: ExportFormatArg,
    /// Output file; default mission-DD-MM-YYYY.plan / .waypoints or flight-DD-MM-YYYY.kml in the current directory; - for stdout.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Mission altitude in metres above home (the start), for every waypoint.
    #[arg(long, value_name = "M", default_value_t = crate::export::DEFAULT_ALTITUDE_M, value_parser = parse_positive)]
    altitude: f64,
    /// Cruise/hover speed in m/s written into the mission.
    #[arg(long, value_name = "M_PER_S", default_value_t = crate::stats::DEFAULT_SPEED_M_S, value_parser = parse_positive)]
    speed: f64,
    /// Which points become mission waypoints.
    #[arg(long, value_enum, default_value = "moves")]
    waypoints: WaypointsArg,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum WaypointsArg {
    /// One waypoint per move end point (the proven-legal path).
    Moves,
    /// Only the points where a sensor is read (straight legs may cross no-fly zones).
    Reads,
}

pub(super) fn render(a: RenderArgs) -> Result<ExitCode, Error> {
    use crate::render::{png, svg, RenderOptions};
    let ext = a.output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("png" | "svg")) {
        return Err(Error::Usage(format!(
            "{}: the output must end in .png or .svg",
            a.output.display()
        )));
    }
    let (drawing, default_width) = if let (Some(world), Some(dir)) = (&a.day.world, &a.day.dir) {
        let (world, day, _) = load_day_dir(world, dir)?;
        let map = crate::render::DayMap::new(&day, &world, a.day.speed);
        let width = map.layout().layout.width as u32;
        (crate::render::day_svg(&map), width)
    } else {
        let Some(readings) = &a.readings else {
            return Err(Error::Usage("render needs READINGS (or --world and --dir)".into()));
        };
        let src = source(&a.source)?;
        let loaded =
            crate::view::load(readings, src.as_ref(), a.date, None, bound_strength(a.bound))?;
        for note in loaded.notes.iter().filter(|n| !n.contains("flightpath file")) {
            eprintln!("aqmaps: note: {note}");
        }
        (svg(&loaded.map, &RenderOptions::default()), crate::render::DEFAULT_WIDTH)
    };
    let width = a.width.unwrap_or(default_width);
    let bytes =
        if ext.as_deref() == Some("svg") { drawing.into_bytes() } else { png(&drawing, width)? };
    write_file(&a.output, &bytes)?;
    eprintln!("wrote {}", a.output.display());
    Ok(ExitCode::Success)
}

pub(super) fn view(a: ViewArgs) -> Result<ExitCode, Error> {
    if let (Some(world), Some(dir)) = (&a.day.world, &a.day.dir) {
        let (world, day, notes) = load_day_dir(world, dir)?;
        let map = crate::render::DayMap::new(&day, &world, a.day.speed);
        write_file(&a.output, crate::view::day_html(&map, &notes).as_bytes())?;
        eprintln!("wrote {}", a.output.display());
        return Ok(ExitCode::Success);
    }
    let Some(readings) = &a.readings else {
        return Err(Error::Usage("view needs READINGS (or --world and --dir)".into()));
    };
    let src = source(&a.source)?;
    let loaded = crate::view::load(
        readings,
        src.as_ref(),
        a.date,
        a.flightpath.as_deref(),
        bound_strength(a.bound),
    )?;
    for note in &loaded.notes {
        eprintln!("aqmaps: note: {note}");
    }
    write_file(&a.output, crate::view::html(&loaded.map, &loaded.notes).as_bytes())?;
    eprintln!("wrote {}", a.output.display());
    Ok(ExitCode::Success)
}

pub(super) fn export(a: ExportArgs) -> Result<ExitCode, Error> {
    use crate::dayplan::Route;
    use crate::export::{ExportOptions, WaypointSelection};
    let options = ExportOptions {
        altitude_m: a.altitude,
        speed_m_s: a.speed,
        waypoints: match a.waypoints {
            WaypointsArg::Moves => WaypointSelection::Moves,
            WaypointsArg::Reads => WaypointSelection::Reads,
        },
    };
    if let (Some(world), Some(dir)) = (&a.world, &a.dir) {
        return export_day(world, dir, export_format(a.format), &options, a.output.as_deref());
    }
    let (Some(flightpath), Some(date), Some(start)) = (a.flightpath.clone(), a.date, a.start)
    else {
        return Err(Error::Usage(
            "export needs FLIGHTPATH, --date and --start (or --world and --dir)".into(),
        ));
    };
    let src = source(&a.source)?;
    let world = crate::source::load_day(src.as_ref(), date)?.world;
    let text = read_text_file(&flightpath)?;
    let report = crate::check::check_files(&text, None, &world, start);
    if !report.legal() {
        for v in report.violations.iter().chain(&report.bad_data).take(5) {
            eprintln!("{v}");
        }
        eprintln!(
            "aqmaps: error: {} is not a legal flight for {} from ({}, {}); nothing exported",
            flightpath.display(),
            date,
            start.y,
            start.x
        );
        return Ok(ExitCode::CheckFailed);
    }
    let route = Route::parse_flightpath(&text, &world, start)
        .map_err(|reason| Error::BadData { location: flightpath.display().to_string(), reason })?;
    let format = export_format(a.format);
    let bytes = crate::export::render(format, &route, &world, date, &options)
        .map_err(|e| Error::IllegalFlight(format!("export failed: {e}")))?;
    if format != crate::export::Format::Kml {
        for c in crate::export::mission_conflicts(&route, &world, options.waypoints) {
            eprintln!("aqmaps: warning: {c}");
        }
    }
    match a.output.as_deref() {
        Some(p) if p == Path::new("-") => {
            use std::io::Write;
            std::io::stdout()
                .write_all(&bytes)
                .map_err(|source| Error::Write { path: "stdout".into(), source })?;
        }
        output => {
            let default = PathBuf::from(format.file_name(date));
            let path = output.map_or(default, Path::to_path_buf);
            write_file(&path, &bytes)?;
            eprintln!("wrote {}", path.display());
        }
    }
    if !report.complete() {
        eprintln!(
            "aqmaps: warning: the flight is incomplete ({}/{} sensors read, {})",
            report.sensors_read,
            report.sensors_total,
            if report.returned { "returned" } else { "not returned" }
        );
        return Ok(ExitCode::Partial);
    }
    Ok(ExitCode::Success)
}

/// `export --world --dir`: every sortie's mission file and `day.kml`, each
/// written atomically into `out` (default: the plan directory).
fn export_day(
    world: &Path,
    dir: &Path,
    format: crate::export::Format,
    options: &crate::export::ExportOptions,
    out: Option<&Path>,
) -> Result<ExitCode, Error> {
    let (world, day, _) = load_day_dir(world, dir)?;
    let files = crate::export::day_files(&day, &world, &[format], options)
        .map_err(|e| Error::IllegalFlight(format!("export failed: {e}")))?;
    let out = out.unwrap_or(dir);
    if !out.is_dir() {
        return Err(Error::Usage(format!("output directory {} does not exist", out.display())));
    }
    for (name, bytes) in &files {
        crate::run::files::write_atomically(out, name, bytes)?;
    }
    eprintln!(
        "wrote {} files into {} ({} sorties and day.kml)",
        files.len(),
        out.display(),
        day.sorties.len()
    );
    Ok(ExitCode::Success)
}
