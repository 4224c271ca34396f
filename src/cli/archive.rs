//! `aqmaps archive add|check|coverage|export|plot|view`: the readings
//! archive (`crate::archive`) on the command line. Parses, prints and
//! picks exit codes; the work is the library's.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

use chrono::NaiveDate;
use clap::{Args, Subcommand, ValueEnum};

use crate::archive::{self, export, ingest, page, plot, verify, AddOptions, Archive};
use crate::error::{Error, ExitCode};
use crate::source::{DataSource, DirSource, SampleSource};

/// `aqmaps archive …`.
#[derive(Debug, Args)]
pub(super) struct ArchiveArgs {
    #[command(subcommand)]
    command: ArchiveCommand,
}

#[derive(Debug, Subcommand)]
enum ArchiveCommand {
    /// Add days to an archive (created if missing): flights' readings files, batch output directories, fleet plan directories (with --world), other archives (merging shards). Re-adding a day changes nothing; a changed day replaces that day whole; one transaction per add
    Add(AddArgs),
    /// Check that a file is a GeoPackage 1.3 of the archive's schema, intact, every row consistent
    Check(CheckArgs),
    /// Per sensor: days expected, observed (valid), percent complete, longest gap
    Coverage(CoverageArgs),
    /// Export readings as CSV (one reading a row) or GeoJSON
    Export(ExportArgs),
    /// Draw a picture: calendar, series, capture or map (SVG or PNG by the file's extension)
    Plot(PlotArgs),
    /// Write one self-contained HTML page: the calendar, each day's map, each sensor's series
    View(ViewArgs),
}

#[derive(Debug, Args)]
struct AddArgs {
    /// The archive file (a GeoPackage, e.g. readings.gpkg)
    archive: PathBuf,
    /// What to add: readings-DD-MM-YYYY.geojson files, batch output directories, plan directories, archives
    #[arg(required = true)]
    paths: Vec<PathBuf>,
    /// The day's data for flights: this web server
    #[arg(long, value_name = "URL", conflicts_with_all = ["data", "sample"])]
    server: Option<String>,
    /// The day's data for flights: a directory with the server's layout, e.g. ../shared/webserver
    #[arg(long, value_name = "DIR", conflicts_with = "sample")]
    data: Option<PathBuf>,
    /// The day's data for flights: the built-in sample world
    #[arg(long)]
    sample: bool,
    /// The world file of a fleet plan directory
    #[arg(long, value_name = "FILE")]
    world: Option<PathBuf>,
    /// The day, YYYY-MM-DD, when a file's name or the world does not give it
    #[arg(long, value_name = "DATE")]
    date: Option<String>,
}

#[derive(Debug, Args)]
struct CheckArgs {
    /// The archive file
    archive: PathBuf,
    /// Print the report as JSON
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
struct CoverageArgs {
    /// The archive file
    archive: PathBuf,
    /// Only these sensors (repeat, or separate with commas)
    #[arg(long, value_name = "NAME", value_delimiter = ',')]
    location: Vec<String>,
    /// Print JSON
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum FormatArg {
    /// One reading a row, ISO dates, units in the header
    Csv,
    /// A FeatureCollection of points
    Geojson,
}

#[derive(Debug, Args)]
struct ExportArgs {
    /// The archive file
    archive: PathBuf,
    /// csv or geojson
    #[arg(long)]
    format: FormatArg,
    /// First day, YYYY-MM-DD
    #[arg(long, value_name = "DATE")]
    from: Option<String>,
    /// Last day, YYYY-MM-DD
    #[arg(long, value_name = "DATE")]
    to: Option<String>,
    /// Only these sensors (repeat, or separate with commas)
    #[arg(long, value_name = "NAME", value_delimiter = ',')]
    location: Vec<String>,
    /// Write here (default: stdout; `-` is stdout)
    #[arg(short = 'o', long = "out", value_name = "FILE")]
    out: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum PlotKind {
    /// A calendar heat map of the network's daily mean, missing days hatched
    Calendar,
    /// One sensor's readings against the network median and middle 50 % (needs --location)
    Series,
    /// Sensors × days coloured by status, with percent complete
    Capture,
    /// Each sensor at its place in the marker colour of its mean
    Map,
}

#[derive(Debug, Args)]
struct PlotArgs {
    /// Which picture
    kind: PlotKind,
    /// The archive file
    archive: PathBuf,
    /// The picture to write: FILE.svg or FILE.png
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// The sensor of a series; the sensors of a capture matrix (repeat, or separate with commas)
    #[arg(long, value_name = "NAME", value_delimiter = ',')]
    location: Vec<String>,
    /// Width of a PNG in pixels (default: the drawing's own width)
    #[arg(long, value_name = "PX")]
    width: Option<u32>,
}

#[derive(Debug, Args)]
struct ViewArgs {
    /// The archive file
    archive: PathBuf,
    /// The page to write
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

fn parse_day(flag: &str, s: &str) -> Result<NaiveDate, Error> {
    NaiveDate::parse_from_str(s, "%Y-%m-%d")
        .map_err(|_| Error::Usage(format!("{flag} {s:?} is not a date of the form YYYY-MM-DD")))
}

fn opt_day(flag: &str, s: &Option<String>) -> Result<Option<NaiveDate>, Error> {
    s.as_deref().map(|s| parse_day(flag, s)).transpose()
}

/// The test hook of the kill and concurrency tests: `AQMAPS_ARCHIVE_HOLD`
/// seconds to hold the add's transaction open before committing.
pub(super) fn add_options() -> AddOptions {
    let hold = std::env::var("AQMAPS_ARCHIVE_HOLD")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|s| *s > 0.0 && s.is_finite())
        .map(Duration::from_secs_f64);
    AddOptions { hold, ..AddOptions::default() }
}

/// Runs `aqmaps archive …`.
pub(super) fn run(a: ArchiveArgs) -> Result<ExitCode, Error> {
    match a.command {
        ArchiveCommand::Add(a) => add(a),
        ArchiveCommand::Check(a) => check(a),
        ArchiveCommand::Coverage(a) => coverage(a),
        ArchiveCommand::Export(a) => export_cmd(a),
        ArchiveCommand::Plot(a) => plot_cmd(a),
        ArchiveCommand::View(a) => view(a),
    }
}

fn add(a: AddArgs) -> Result<ExitCode, Error> {
    let date = opt_day("--date", &a.date)?;
    let inputs = a.paths.iter().map(|p| ingest::classify(p)).collect::<Result<Vec<_>, _>>()?;
    let source: Option<Box<dyn DataSource>> = if let Some(url) = &a.server {
        Some(Box::new(super::args::http_source(url)))
    } else if let Some(dir) = &a.data {
        Some(Box::new(DirSource::new(dir)?))
    } else if a.sample {
        Some(Box::new(SampleSource::new()))
    } else {
        None
    };
    let (world, world_bytes) = match &a.world {
        Some(path) => {
            let w = crate::source::load_world_file(path)?;
            let bytes = std::fs::read(path).map_err(|e| Error::BadWorld {
                path: path.display().to_string(),
                reason: e.to_string(),
            })?;
            (Some(w), Some(bytes))
        }
        None => (None, None),
    };
    let ctx = ingest::Context {
        source: source.as_deref(),
        world: world.as_ref(),
        world_bytes: world_bytes.as_deref(),
        date,
    };
    let days = ingest::load(&inputs, &ctx)?;
    let report = archive::add(&a.archive, &days, &add_options())?;
    eprintln!("{}", report.summary_line(&a.archive));
    Ok(ExitCode::Success)
}

fn check(a: CheckArgs) -> Result<ExitCode, Error> {
    let archive = Archive::open_read(&a.archive)?;
    let report = verify::check(&archive)?;
    if a.json {
        let v = serde_json::json!({
            "ok": report.ok(),
            "days": report.days,
            "readings": report.readings,
            "flights": report.flights,
            "sensors": report.sensors,
            "problems": report.problems,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
    } else {
        for p in &report.problems {
            println!("{p}");
        }
        println!("{}", report.summary_line());
    }
    Ok(if report.ok() { ExitCode::Success } else { ExitCode::CheckFailed })
}

fn coverage(a: CoverageArgs) -> Result<ExitCode, Error> {
    let archive = Archive::open_read(&a.archive)?;
    let c = archive::coverage(&archive, &a.location)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&c.to_json()).expect("JSON"));
    } else {
        print!("{}", c.to_text());
    }
    Ok(ExitCode::Success)
}

fn export_cmd(a: ExportArgs) -> Result<ExitCode, Error> {
    let filter = export::Filter {
        from: opt_day("--from", &a.from)?,
        to: opt_day("--to", &a.to)?,
        locations: a.location.clone(),
    };
    let archive = Archive::open_read(&a.archive)?;
    let format = match a.format {
        FormatArg::Csv => export::Format::Csv,
        FormatArg::Geojson => export::Format::GeoJson,
    };
    match a.out.as_deref() {
        None => {
            let stdout = std::io::stdout();
            let mut lock = std::io::BufWriter::new(stdout.lock());
            export::export(&archive, format, &filter, &mut lock)?;
            lock.flush().map_err(|source| Error::Write { path: "stdout".into(), source })?;
        }
        Some(p) if p == Path::new("-") => {
            let stdout = std::io::stdout();
            let mut lock = std::io::BufWriter::new(stdout.lock());
            export::export(&archive, format, &filter, &mut lock)?;
            lock.flush().map_err(|source| Error::Write { path: "stdout".into(), source })?;
        }
        Some(path) => {
            let mut bytes = Vec::new();
            let n = export::export(&archive, format, &filter, &mut bytes)?;
            crate::run::files::write_file(path, &bytes)?;
            eprintln!("wrote {} ({n} readings)", path.display());
        }
    }
    Ok(ExitCode::Success)
}

/// `FILE.svg` or `FILE.png`, refused otherwise before any work.
fn picture_kind(out: &Path) -> Result<bool, Error> {
    match out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg") => Ok(false),
        Some("png") => Ok(true),
        _ => {
            Err(Error::Usage(format!("{}: the picture must be a .svg or .png file", out.display())))
        }
    }
}

fn plot_cmd(a: PlotArgs) -> Result<ExitCode, Error> {
    let png = picture_kind(&a.out)?;
    let archive = Archive::open_read(&a.archive)?;
    let data = plot::PlotData::load(&archive)?;
    let svg = match a.kind {
        PlotKind::Calendar => plot::calendar_svg(&data),
        PlotKind::Series => {
            let [location] = a.location.as_slice() else {
                return Err(Error::Usage("archive plot series needs one --location NAME".into()));
            };
            plot::series_svg(&data, location)
                .map_err(|e| Error::Usage(format!("{}: {e}", a.archive.display())))?
        }
        PlotKind::Capture => plot::capture_svg(&data, &a.location)
            .map_err(|e| Error::Usage(format!("{}: {e}", a.archive.display())))?,
        PlotKind::Map => plot::map_svg(&data),
    };
    let bytes = if png {
        let width = match a.width {
            Some(w) => w,
            None => plot::svg_width(&svg).unwrap_or(1200.0).round() as u32,
        };
        crate::render::png(&svg, width)?
    } else {
        svg.into_bytes()
    };
    crate::run::files::write_file(&a.out, &bytes)?;
    eprintln!("wrote {}", a.out.display());
    Ok(ExitCode::Success)
}

fn view(a: ViewArgs) -> Result<ExitCode, Error> {
    let archive = Archive::open_read(&a.archive)?;
    let data = plot::PlotData::load(&archive)?;
    let name = a.archive.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let html = page::html(&archive, &data, &format!("Readings archive {name}"))?;
    crate::run::files::write_file(&a.out, html.as_bytes())?;
    eprintln!(
        "wrote {} ({} days, {} sensors)",
        a.out.display(),
        data.days.len(),
        data.sensors.len()
    );
    Ok(ExitCode::Success)
}

/// The archive of `batch --archive FILE`: `FILE` itself, or with
/// `--shard K/N` `FILE` with `-K-of-N` before its extension, so that the
/// shards of a cluster never share one SQLite file (`archive add` merges
/// them).
pub(super) fn batch_archive(file: &Path, shard: Option<(usize, usize)>) -> PathBuf {
    let Some((k, n)) = shard else { return file.to_path_buf() };
    let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let name = match file.extension() {
        Some(ext) => format!("{stem}-{k}-of-{n}.{}", ext.to_string_lossy()),
        None => format!("{stem}-{k}-of-{n}"),
    };
    file.with_file_name(name)
}

/// The day a `fleet --archive` plan is archived under: the world's date,
/// checked before planning.
pub(super) fn fleet_archive_date(
    world: &crate::world::World,
    world_path: &Path,
) -> Result<NaiveDate, Error> {
    let bad = |reason: String| Error::Usage(format!("--archive: {reason}"));
    let text = world.date().ok_or_else(|| {
        bad(format!(
            "the world {} has no date (\"aqmaps\": {{\"date\": \"YYYY-MM-DD\"}})",
            world_path.display()
        ))
    })?;
    NaiveDate::parse_from_str(text, "%Y-%m-%d")
        .map_err(|_| bad(format!("the world's date {text:?} is not YYYY-MM-DD")))
}

/// Adds a written fleet day to the archive (`fleet --archive`) and says so.
pub(super) fn add_fleet_day(
    file: &Path,
    date: NaiveDate,
    world: &crate::world::World,
    world_path: &Path,
    plan: &crate::fleet::FleetPlan,
    files: &[(String, Vec<u8>)],
) -> Result<(), Error> {
    let bytes = std::fs::read(world_path).map_err(|e| Error::BadWorld {
        path: world_path.display().to_string(),
        reason: e.to_string(),
    })?;
    let day = crate::dayplan::DayPlan::from_fleet(plan);
    let report = archive::add_fleet_day(file, date, world, &day, files, &bytes)?;
    eprintln!("{}", report.summary_line(file));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_shard_gets_its_own_archive_file() {
        let f = Path::new("out/readings.gpkg");
        assert_eq!(batch_archive(f, None), PathBuf::from("out/readings.gpkg"));
        assert_eq!(batch_archive(f, Some((2, 4))), PathBuf::from("out/readings-2-of-4.gpkg"));
        assert_eq!(batch_archive(Path::new("a"), Some((1, 3))), PathBuf::from("a-1-of-3"));
    }

    #[test]
    fn dates_that_do_not_parse_are_one_line() {
        let e = opt_day("--from", &Some("2020-02-30".into())).unwrap_err();
        assert_eq!(e.to_string(), "--from \"2020-02-30\" is not a date of the form YYYY-MM-DD");
        assert_eq!(e.exit_code(), ExitCode::Usage);
    }
}
