//! The command line: the team's positional form
//! `aqmaps DD MM YYYY LATITUDE LONGITUDE SEED PORT` and the subcommands
//! `fly`, `check`, `batch`, `merge`, `serve`, `export`, `render`, `view`,
//! `world`, `fleet` and `crew`.
//!
//! This is the only module that knows clap. It lowers arguments into the
//! library's plain config types, runs the job, prints to stdout/stderr and
//! decides the exit code. Both fly forms go through the private `fly` function.

use std::io::IsTerminal;
use std::net::IpAddr;
use std::path::{Path, PathBuf};

use chrono::NaiveDate;
use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::batch::{self, BatchConfig};
use crate::error::{Error, ExitCode};
use crate::geometry::Point;
use crate::job::{self, Job};
use crate::plan::{Effort, Warning};
use crate::source::{read_text_file, DataSource, DirSource, HttpSource, SampleSource};

/// Plan and simulate the daily flight of an air-quality drone.
///
/// The team's command line `aqmaps DD MM YYYY LATITUDE LONGITUDE SEED PORT`
/// loads the day from http://localhost:PORT and writes
/// flightpath-DD-MM-YYYY.txt and readings-DD-MM-YYYY.geojson into the
/// current directory. The subcommands below do the same and more.
#[derive(Debug, Parser)]
#[command(name = "aqmaps", version, about, long_about, after_help = EXIT_CODES)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

const EXIT_CODES: &str = "Exit codes: 0 success; 1 a check failed or a flight is incomplete; \
2 bad command line; 3 input data missing or invalid (server down, bad JSON, ...); \
4 a flight breaking no rule was written, but some sensors were unreachable or gave bad data; 5 cannot write output; \
70 internal error (nothing written)";

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan one day's flight and write its two reports.
    Fly(FlyArgs),
    /// Re-check flight files against the day's data, by every rule of the spec; or, with --world and --dir, a fleet plan directory against its world.
    Check(CheckArgs),
    /// Plan and check every (day, start) pair of a date range in parallel, or every world of a list as a fleet day; optionally one shard of them.
    Batch(BatchArgs),
    /// Merge the shard summaries (summary-K-of-N.json) of a sharded batch into the summary one unsharded run prints.
    Merge(MergeArgs),
    /// Serve a data directory (or the sample world) over HTTP.
    Serve(ServeArgs),
    /// Export a flightpath file to QGroundControl (.plan), Mission Planner (.waypoints) or Google Earth (.kml); or, with --world and --dir, every sortie of a fleet day.
    Export(ExportArgs),
    /// Draw a readings GeoJSON file as a map picture (PNG or SVG); or, with --world and --dir, a fleet day.
    Render(RenderArgs),
    /// Write an offline, interactive HTML viewer for a readings GeoJSON file; or, with --world and --dir, for a fleet day.
    View(ViewArgs),
    /// Write a world file (FLEET.md): a campus day with one depot at the start, or a generated city.
    World(WorldArgs),
    /// Plan a fleet day: sorties from depots over a world file, into a plan directory.
    Fleet(FleetArgs),
    /// Write the crew sheet (crew.md) of a fleet plan directory: sorties per depot in take-off order, drones' timelines, batteries to replace.
    Crew(CrewCmdArgs),
}

/// The team's positional command line.
#[derive(Debug, Parser)]
#[command(
    name = "aqmaps",
    about = "aqmaps DD MM YYYY LATITUDE LONGITUDE SEED PORT: fly one day from http://localhost:PORT",
    after_help = EXIT_CODES
)]
struct SpecArgs {
    /// Day of the month, e.g. 15.
    day: u32,
    /// Month, e.g. 06.
    month: u32,
    /// Year, e.g. 2021.
    year: i32,
    /// Start latitude, e.g. 55.9444.
    #[arg(allow_negative_numbers = true)]
    latitude: f64,
    /// Start longitude, e.g. -3.1878.
    #[arg(allow_negative_numbers = true)]
    longitude: f64,
    /// Random seed for the planner.
    seed: u64,
    /// Port of the web server on localhost.
    port: u16,
}

#[derive(Debug, Args)]
#[group(multiple = false)]
struct SourceArgs {
    /// Load data from this web server, e.g. http://localhost:8080.
    #[arg(long, value_name = "URL")]
    server: Option<String>,
    /// Load data from a directory with the server's layout, e.g. ../shared/webserver.
    #[arg(long, value_name = "DIR")]
    data: Option<PathBuf>,
    /// Use the built-in sample world (the default when no source is given).
    #[arg(long)]
    sample: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum EffortArg {
    /// About 0.07 s a day; on average half a move more than default.
    Fast,
    /// About 0.2 s a day.
    Default,
    /// A few seconds a day; never more moves than default, fewer on about a third of the days.
    Max,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum BoundArg {
    /// The pairwise relaxation (each leg on its own): milliseconds.
    Pairwise,
    /// Also the shared-read-point bound (consecutive legs share the read point between them; an LP): a few tenths of a second a day, about 6 moves higher.
    Strong,
}

fn bound_strength(b: BoundArg) -> crate::plan::bound::Strength {
    match b {
        BoundArg::Pairwise => crate::plan::bound::Strength::Pairwise,
        BoundArg::Strong => crate::plan::bound::Strength::Strong,
    }
}

#[derive(Debug, Args)]
struct FlyArgs {
    /// The day to fly, YYYY-MM-DD (2020-01-01 to 2021-12-31 on the team's server).
    #[arg(long, value_parser = parse_date)]
    date: NaiveDate,
    /// Start position LAT,LON, e.g. 55.944425,-3.188396.
    #[arg(long, value_parser = parse_start, allow_hyphen_values = true)]
    start: Point,
    /// Random seed for the planner; same inputs and seed give the same files.
    #[arg(long, default_value_t = 5678)]
    seed: u64,
    #[command(flatten)]
    source: SourceArgs,
    /// Directory to write the reports into.
    #[arg(long, default_value = ".")]
    out: PathBuf,
    /// Planning effort: more effort, fewer moves.
    #[arg(long, value_enum, default_value = "default")]
    effort: EffortArg,
    /// Which proven lower bound to report (summary, --json, --render title).
    #[arg(long, value_enum, default_value = "pairwise")]
    bound: BoundArg,
    /// Print a JSON summary of the flight on stdout.
    #[arg(long)]
    json: bool,
    /// Also write the flight as a mission/map file beside the reports (mission-DD-MM-YYYY.plan, mission-DD-MM-YYYY.waypoints or flight-DD-MM-YYYY.kml; 20 m above home).
    #[arg(long, value_enum, value_name = "FORMAT")]
    export: Option<ExportFormatArg>,
    /// Cruise speed in m/s for the flight-time estimate (and the exported mission).
    #[arg(long, value_name = "M_PER_S", default_value_t = crate::stats::DEFAULT_SPEED_M_S, value_parser = parse_positive)]
    speed: f64,
    /// Also draw the map as map-DD-MM-YYYY.png beside the reports.
    #[arg(long)]
    render: bool,
}

#[derive(Debug, Args)]
struct CheckArgs {
    /// The day the flight is for, YYYY-MM-DD.
    #[arg(long, value_parser = parse_date, required_unless_present = "world")]
    date: Option<NaiveDate>,
    /// The start position LAT,LON the drone was started at.
    #[arg(long, value_parser = parse_start, allow_hyphen_values = true, required_unless_present = "world")]
    start: Option<Point>,
    /// The flightpath-DD-MM-YYYY.txt file.
    #[arg(required_unless_present = "world")]
    flightpath: Option<PathBuf>,
    /// The readings-DD-MM-YYYY.geojson file (optional).
    readings: Option<PathBuf>,
    #[command(flatten)]
    source: SourceArgs,
    /// Instead of one flight: check the fleet plan directory --dir against this world file (FLEET.md), as ../shared/tools/validate_fleet.py does.
    #[arg(long, value_name = "FILE", requires = "dir", conflicts_with_all = ["date", "start", "flightpath", "readings", "server", "data", "sample"])]
    world: Option<PathBuf>,
    /// The plan directory (sortie-K.txt, readings.geojson, plan.json) to check against --world.
    #[arg(long, value_name = "DIR", requires = "world")]
    dir: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
struct BatchArgs {
    /// First day, YYYY-MM-DD.
    #[arg(long, value_parser = parse_date, requires = "to", required_unless_present_any = ["dates", "worlds"])]
    from: Option<NaiveDate>,
    /// Last day (inclusive), YYYY-MM-DD.
    #[arg(long, value_parser = parse_date, requires = "from")]
    to: Option<NaiveDate>,
    /// Instead of a range: a comma-separated list of days, YYYY-MM-DD,...
    #[arg(long, value_delimiter = ',', value_parser = parse_date, conflicts_with_all = ["from", "to"])]
    dates: Vec<NaiveDate>,
    /// One start position LAT,LON for every day.
    #[arg(long, value_parser = parse_start, allow_hyphen_values = true, conflicts_with = "starts", required_unless_present_any = ["starts", "worlds"])]
    start: Option<Point>,
    /// A file with one start LAT,LON per line (# starts a comment).
    #[arg(long, value_name = "FILE")]
    starts: Option<PathBuf>,
    /// Instead of days: a file listing world files (FLEET.md), one per line (# comments; relative paths are relative to the list), each planned as a fleet day into OUT/<world-name>/ (needs --out).
    #[arg(long, value_name = "LIST", requires = "out", conflicts_with_all = ["from", "to", "dates", "start", "starts", "server", "data", "sample", "export", "render"])]
    worlds: Option<PathBuf>,
    #[command(flatten)]
    source: SourceArgs,
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Write every flight's reports into this directory (one sub-directory per start when there are several).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Random seed for the planner.
    #[arg(long, default_value_t = 5678)]
    seed: u64,
    /// Planning effort.
    #[arg(long, value_enum, default_value = "default")]
    effort: EffortArg,
    /// Which proven lower bound each flight reports (rows, mean bound and gap).
    #[arg(long, value_enum, default_value = "strong")]
    bound: BoundArg,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    json: bool,
    /// Also write each flight as a mission/map file beside its reports (needs --out).
    #[arg(long, value_enum, value_name = "FORMAT", requires = "out")]
    export: Option<ExportFormatArg>,
    /// Also draw every flight's map as map-DD-MM-YYYY.png beside its reports (needs --out).
    #[arg(long, requires = "out")]
    render: bool,
    /// Plan only shard K of N (1 <= K <= N): every N-th of the sorted (day, start) pairs or worlds, and write OUT/summary-K-of-N.json for `aqmaps merge` (needs --out).
    #[arg(long, value_name = "K/N", requires = "out")]
    shard: Option<String>,
    /// Skip every pair or world whose outputs are already in OUT and pass the checker (after a killed or preempted run); needs --out.
    #[arg(long, requires = "out")]
    resume: bool,
}

#[derive(Debug, Args)]
struct MergeArgs {
    /// The output directory of the shards (holding summary-1-of-N.json ... summary-N-of-N.json).
    dir: PathBuf,
    /// Also write the merged summary as JSON to this file.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Print the merged summary as one JSON object on stdout (as batch --json does).
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
struct RenderArgs {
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
    #[arg(long, value_parser = parse_date, conflicts_with = "world")]
    date: Option<NaiveDate>,
    /// Which proven lower bound the title shows.
    #[arg(long, value_enum, default_value = "pairwise")]
    bound: BoundArg,
    #[command(flatten)]
    day: DayDirArgs,
}

/// A fleet plan directory and its world, for render, view, export and crew.
#[derive(Debug, Args)]
struct DayDirArgs {
    /// Instead of one flight: draw the fleet plan directory --dir over this world file.
    #[arg(long, value_name = "FILE", requires = "dir", conflicts_with_all = ["readings", "server", "data", "sample"])]
    world: Option<PathBuf>,
    /// The plan directory (as written by aqmaps fleet); it is checked against --world first.
    #[arg(long, value_name = "DIR", requires = "world")]
    dir: Option<PathBuf>,
    /// Cruise speed in m/s for sortie durations.
    #[arg(long, value_name = "M_PER_S", default_value_t = crate::stats::DEFAULT_SPEED_M_S, value_parser = parse_positive)]
    speed: f64,
}

#[derive(Debug, Args)]
struct ViewArgs {
    /// The readings-DD-MM-YYYY.geojson file to show.
    #[arg(required_unless_present = "world")]
    readings: Option<PathBuf>,
    #[command(flatten)]
    source: SourceArgs,
    /// Output HTML file.
    #[arg(short, long, default_value = "view.html", value_name = "FILE")]
    output: PathBuf,
    /// The day, YYYY-MM-DD, for readings and batteries (default: from the file name).
    #[arg(long, value_parser = parse_date, conflicts_with = "world")]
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
struct FleetArgs {
    /// The world file (FLEET.md): area, no-fly zones, sensors, depots, rules.
    #[arg(long, value_name = "FILE")]
    world: PathBuf,
    /// The plan directory to write (sortie-K.txt, readings.geojson, plan.json); created, or replaced if it holds an earlier plan.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Planning effort: more effort, fewer moves.
    #[arg(long, value_enum, default_value = "default")]
    effort: EffortArg,
    /// Random seed; the same world and seed give the same plan directory.
    #[arg(long, default_value_t = 5678)]
    seed: u64,
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Print the summary (plan.json's fields plus timings) as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Also draw the day's map as DIR/day.png.
    #[arg(long)]
    render: bool,
    /// Also write mission files per sortie (DIR/sortie-K.plan, .waypoints or .kml; comma-separated for several) and DIR/day.kml.
    #[arg(long, value_enum, value_name = "FORMAT", value_delimiter = ',')]
    export: Vec<ExportFormatArg>,
    #[command(flatten)]
    crew: CrewArgs,
}

/// The crew sheet's settings.
#[derive(Debug, Args)]
struct CrewArgs {
    /// Cruise speed in m/s for the sortie durations (crew sheet, map, missions).
    #[arg(long, value_name = "M_PER_S", default_value_t = crate::stats::DEFAULT_SPEED_M_S, value_parser = parse_positive)]
    speed: f64,
    /// Drones per depot: the crew sheet assigns each depot's sorties to them, longest first.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    drones: u32,
    /// Seconds on the ground between two sorties of one drone (battery swap).
    #[arg(long, value_name = "SECONDS", default_value_t = crate::crew::DEFAULT_TURNAROUND_S, value_parser = parse_non_negative)]
    turnaround: f64,
}

impl CrewArgs {
    fn options(&self) -> crate::crew::CrewOptions {
        crate::crew::CrewOptions {
            speed_m_s: self.speed,
            drones: self.drones as usize,
            turnaround_s: self.turnaround,
        }
    }
}

#[derive(Debug, Args)]
struct CrewCmdArgs {
    /// The world file of the plan.
    #[arg(long, value_name = "FILE")]
    world: PathBuf,
    /// The plan directory (as written by aqmaps fleet); it is checked against --world first.
    #[arg(long, value_name = "DIR")]
    dir: PathBuf,
    #[command(flatten)]
    crew: CrewArgs,
    /// Output file [default: DIR/crew.md]; - for stdout.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct WorldArgs {
    /// The campus day, YYYY-MM-DD.
    #[arg(long, value_parser = parse_date, required_unless_present = "generate")]
    date: Option<NaiveDate>,
    /// The start position LAT,LON: the world's one depot, called "start".
    #[arg(long, value_parser = parse_start, allow_hyphen_values = true, required_unless_present = "generate")]
    start: Option<Point>,
    #[command(flatten)]
    source: SourceArgs,
    /// Instead of a campus day, generate a synthetic city (deterministic: same numbers, same file).
    #[arg(long, requires = "sensors", conflicts_with_all = ["date", "start", "server", "data", "sample"])]
    generate: bool,
    /// With --generate: how many sensors (1 to 100000).
    #[arg(long, requires = "generate", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    sensors: Option<u32>,
    /// With --generate: the random seed [default: 1].
    #[arg(long, requires = "generate")]
    seed: Option<u64>,
    /// With --generate: how many depots [default: one per 100 sensors, at least 1].
    #[arg(long, requires = "generate", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    depots: Option<u32>,
    /// The world file to write.
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
}

#[derive(Debug, Args)]
struct ServeArgs {
    /// The directory to serve (server layout: maps/, words/, buildings/).
    #[arg(conflicts_with = "sample", required_unless_present = "sample")]
    dir: Option<PathBuf>,
    /// Serve the built-in sample world instead.
    #[arg(long)]
    sample: bool,
    /// Port to listen on; 0 picks a free port and prints it.
    #[arg(long, default_value_t = 80)]
    port: u16,
    /// Address to bind.
    #[arg(long, default_value = "127.0.0.1")]
    bind: IpAddr,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ExportFormatArg {
    /// QGroundControl mission plan (JSON, PX4), mission-DD-MM-YYYY.plan.
    Plan,
    /// QGC WPL 110 for Mission Planner / ArduPilot, mission-DD-MM-YYYY.waypoints.
    Waypoints,
    /// Google Earth, flight-DD-MM-YYYY.kml.
    Kml,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum WaypointsArg {
    /// One waypoint per move end point (the proven-legal path).
    Moves,
    /// Only the points where a sensor is read (straight legs may cross no-fly zones).
    Reads,
}

#[derive(Debug, Args)]
struct ExportArgs {
    /// The flightpath-DD-MM-YYYY.txt file to export (it is checked first).
    #[arg(required_unless_present = "world")]
    flightpath: Option<PathBuf>,
    /// The day the flight is for, YYYY-MM-DD.
    #[arg(long, value_parser = parse_date, required_unless_present = "world")]
    date: Option<NaiveDate>,
    /// The start position LAT,LON (home of the mission).
    #[arg(long, value_parser = parse_start, allow_hyphen_values = true, required_unless_present = "world")]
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

fn parse_non_negative(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("{s:?} is not a number ≥ 0")),
    }
}

fn parse_positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{s:?} is not a positive number")),
    }
}

fn export_format(f: ExportFormatArg) -> crate::export::Format {
    match f {
        ExportFormatArg::Plan => crate::export::Format::Plan,
        ExportFormatArg::Waypoints => crate::export::Format::Waypoints,
        ExportFormatArg::Kml => crate::export::Format::Kml,
    }
}

fn parse_date(s: &str) -> Result<NaiveDate, String> {
    NaiveDate::parse_from_str(s, "%Y-%m-%d")
        .map_err(|_| format!("{s:?} is not a date of the form YYYY-MM-DD"))
}

/// Parses `LAT,LON`.
pub fn parse_start(s: &str) -> Result<Point, String> {
    let (lat, lon) = s.split_once(',').ok_or_else(|| format!("{s:?} is not LAT,LON"))?;
    let lat: f64 = lat.trim().parse().map_err(|_| format!("{lat:?} is not a latitude"))?;
    let lon: f64 = lon.trim().parse().map_err(|_| format!("{lon:?} is not a longitude"))?;
    if !lat.is_finite() || !lon.is_finite() {
        return Err(format!("{s:?} is not a finite position"));
    }
    Ok(Point::new(lon, lat))
}

/// Reads a `--starts` file: one `LAT,LON` per line, `#` comments, blank
/// lines ignored.
pub fn parse_starts_file(text: &str, path: &Path) -> Result<Vec<Point>, Error> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let p = parse_start(line).map_err(|e| Error::BadData {
            location: format!("{}:{}", path.display(), i + 1),
            reason: e,
        })?;
        out.push(p);
    }
    if out.is_empty() {
        return Err(Error::BadData {
            location: path.display().to_string(),
            reason: "no start positions in the file".into(),
        });
    }
    Ok(out)
}

fn effort(e: EffortArg) -> Effort {
    match e {
        EffortArg::Fast => Effort::Fast,
        EffortArg::Default => Effort::Default,
        EffortArg::Max => Effort::Max,
    }
}

/// An HTTP source; `AQMAPS_HTTP_TIMEOUT` (seconds) overrides the connect
/// and read timeouts (default 5 s and 10 s).
fn http_source(url: &str) -> HttpSource {
    match std::env::var("AQMAPS_HTTP_TIMEOUT").ok().and_then(|v| v.parse::<f64>().ok()) {
        Some(secs) if secs > 0.0 && secs.is_finite() => {
            let t = std::time::Duration::from_secs_f64(secs);
            HttpSource::with_timeouts(url, t, t)
        }
        _ => HttpSource::new(url),
    }
}

fn source(args: &SourceArgs) -> Result<Box<dyn DataSource>, Error> {
    if let Some(url) = &args.server {
        Ok(Box::new(http_source(url)))
    } else if let Some(dir) = &args.data {
        Ok(Box::new(DirSource::new(dir)?))
    } else {
        Ok(Box::new(SampleSource::new()))
    }
}

/// Entry point: parses `args` (including the program name) and runs.
pub fn main_with_args(args: Vec<String>) -> ExitCode {
    // The team's form starts with the day of the month; every subcommand
    // starts with a word.
    let spec_form = args.get(1).is_some_and(|a| a.parse::<u32>().is_ok());
    let result = if spec_form {
        match SpecArgs::try_parse_from(&args) {
            Ok(spec) => run_spec(spec),
            Err(e) => return clap_exit(e),
        }
    } else {
        match Cli::try_parse_from(&args) {
            Ok(cli) => run(cli),
            Err(e) => return clap_exit(e),
        }
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("aqmaps: error: {e}");
            e.exit_code()
        }
    }
}

fn clap_exit(e: clap::Error) -> ExitCode {
    let _ = e.print();
    if e.use_stderr() {
        ExitCode::Usage
    } else {
        ExitCode::Success
    }
}

fn run_spec(a: SpecArgs) -> Result<ExitCode, Error> {
    let date = NaiveDate::from_ymd_opt(a.year, a.month, a.day).ok_or_else(|| {
        Error::Usage(format!(
            "{:02} {:02} {:04} is not a valid date (DD MM YYYY)",
            a.day, a.month, a.year
        ))
    })?;
    let job = Job {
        date,
        start: Point::new(a.longitude, a.latitude),
        seed: a.seed,
        effort: Effort::Default,
        bound: crate::plan::bound::Strength::Pairwise,
    };
    let src = http_source(&format!("http://localhost:{}", a.port));
    fly(&src, job, Path::new("."), false, None, crate::stats::DEFAULT_SPEED_M_S, false)
}

fn run(cli: Cli) -> Result<ExitCode, Error> {
    match cli.command {
        Command::Fly(a) => {
            let src = source(&a.source)?;
            let job = Job {
                date: a.date,
                start: a.start,
                seed: a.seed,
                effort: effort(a.effort),
                bound: bound_strength(a.bound),
            };
            fly(src.as_ref(), job, &a.out, a.json, a.export.map(export_format), a.speed, a.render)
        }
        Command::Check(a) => check(a),
        Command::Batch(a) => run_batch(a),
        Command::Merge(a) => merge(a),
        Command::Serve(a) => serve(a),
        Command::Export(a) => export(a),
        Command::Render(a) => render(a),
        Command::View(a) => view(a),
        Command::World(a) => world(a),
        Command::Fleet(a) => fleet(a),
        Command::Crew(a) => crew(a),
    }
}

fn fleet(a: FleetArgs) -> Result<ExitCode, Error> {
    let world = crate::source::load_world_file(&a.world)?;
    let cfg = crate::fleet::FleetConfig { seed: a.seed, effort: effort(a.effort) };
    let bar = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(0);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} sorties planned",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.jobs)
        .build()
        .map_err(|e| Error::Usage(format!("cannot start {} worker threads: {e}", a.jobs)))?;
    let t = std::time::Instant::now();
    let outputs = crate::day::DayOutputs {
        crew: a.crew.options(),
        render: a.render,
        export: a.export.iter().map(|&f| export_format(f)).collect(),
        export_options: crate::export::ExportOptions {
            speed_m_s: a.crew.speed,
            ..crate::export::ExportOptions::default()
        },
    };
    let outcome = pool.install(|| crate::day::run_with(&world, &cfg, &outputs, &progress))?;
    bar.finish_and_clear();
    crate::day::write_plan_dir(&a.out, &outcome.files)?;
    let wall = t.elapsed().as_secs_f64();
    let plan = &outcome.plan;
    let sensors = world.sensors();
    let read = (0..sensors.len()).filter(|&i| plan.was_read(i)).count();
    let depots_used: std::collections::BTreeSet<usize> =
        plan.sorties.iter().map(|s| s.depot).collect();
    let stem = a.world.file_stem().map(|s| s.to_string_lossy().to_string());
    let title = world.name().map(str::to_string).or(stem).unwrap_or_else(|| "world".into());
    let title = title.as_str();
    eprintln!(
        "{title}: {} sorties from {} of {} depots, {} moves{}, {read}/{} sensors read{}; planned in {:.1} s",
        plan.sorties.len(),
        depots_used.len(),
        world.depots().len(),
        plan.total_moves(),
        plan.lower_bound.map_or(String::new(), |b| format!(
            " (lower bound {b}, gap {})",
            plan.total_moves() as i64 - b as i64
        )),
        sensors.len(),
        if plan.unreachable.is_empty() {
            String::new()
        } else {
            format!(", {} unreachable", plan.unreachable.len())
        },
        wall
    );
    eprintln!("wrote {} ({} files)", a.out.display(), outcome.files.len());
    for (i, reason) in &plan.unreachable {
        eprintln!(
            "aqmaps: warning: sensor {} cannot be read by any sortie ({reason}); it is shown grey",
            sensors[*i].location
        );
    }
    let no_reading = outcome.no_reading(&world);
    for &i in &no_reading {
        let s = &sensors[i];
        eprintln!(
            "aqmaps: warning: sensor {} was read but gave no usable reading ({:?}, battery {:.1} %); \
             it is drawn as a black cross (bad data)",
            s.location,
            match &s.reading {
                crate::world::Reading::Missing(t) => t.clone(),
                crate::world::Reading::Value(v) => v.to_string(),
            },
            s.battery
        );
    }
    let low = outcome.low_battery(&world);
    if !low.is_empty() {
        eprintln!("sensors needing a new battery: {}", low.len());
    }
    if a.json {
        let st = &plan.stats;
        let j = serde_json::json!({
            "world": title,
            "sorties": plan.sorties.iter().enumerate().map(|(k, s)| serde_json::json!({
                "file": crate::report::sortie_name(k + 1),
                "depot": world.depots()[s.depot].name,
                "moves": s.flight.moves().len(),
                "sensors": s.flight.moves().iter().filter_map(|m| m.read.map(|i| sensors[i].location.clone())).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "total_moves": plan.total_moves(),
            "sensors": sensors.len(),
            "sensors_read": read,
            "unreachable": plan.unreachable.iter().map(|(i, _)| sensors[*i].location.clone()).collect::<Vec<_>>(),
            "lower_bound": plan.lower_bound,
            "low_battery": low.iter().map(|&i| sensors[i].location.clone()).collect::<Vec<_>>(),
            "no_reading": no_reading.iter().map(|&i| sensors[i].location.clone()).collect::<Vec<_>>(),
            "timings": {
                "wall_seconds": wall,
                "plan_seconds": outcome.plan_seconds,
                "costs_seconds": st.costs_seconds,
                "routing_seconds": st.routing_seconds,
                "flying_seconds": st.flying_seconds,
                "bound_seconds": st.bound_seconds,
                "check_seconds": outcome.check_seconds,
                "output_seconds": outcome.output_seconds,
            },
            "search": {
                "estimated_total": st.estimated_total,
                "flights_planned": st.flights_planned,
                "repair_rounds": st.repair_rounds,
                "sensors_moved": st.sensors_moved,
                "pairs_measured": st.pairs_measured,
            },
        });
        println!("{j}");
    }
    Ok(if plan.unreachable.is_empty() { ExitCode::Success } else { ExitCode::Partial })
}

fn world(a: WorldArgs) -> Result<ExitCode, Error> {
    if a.generate {
        return generate_world(&a);
    }
    let (Some(date), Some(start)) = (a.date, a.start) else {
        return Err(Error::Usage("give --date and --start, or --generate".into()));
    };
    let src = source(&a.source)?;
    let day = crate::source::load_day(src.as_ref(), date)?;
    for note in &day.notes {
        eprintln!("aqmaps: note: {note}");
    }
    job::check_start(&day.world, start)?;
    let world = crate::source::campus_world(&day.world, start, &date.to_string())
        .map_err(|reason| Error::Usage(format!("the campus day is not a valid world: {reason}")))?;
    let text = crate::source::world_to_geojson(&world);
    write_output(&a.output, text.as_bytes())?;
    eprintln!(
        "wrote {} ({} sensors, {} no-fly zones, 1 depot)",
        a.output.display(),
        world.sensors().len(),
        world.zones().len()
    );
    Ok(ExitCode::Success)
}

/// `aqmaps world --generate`: a synthetic city, written atomically, with
/// one summary line on stderr.
fn generate_world(a: &WorldArgs) -> Result<ExitCode, Error> {
    use crate::generate::{generate_city, CityParams};
    let sensors = a.sensors.ok_or_else(|| Error::Usage("--generate needs --sensors".into()))?;
    let mut params = CityParams::new(sensors as usize, a.seed.unwrap_or(1));
    params.depots = a.depots.map(|k| k as usize);
    let started = std::time::Instant::now();
    let world = generate_city(&params);
    let text = crate::source::world_to_geojson(&world);
    write_output(&a.output, text.as_bytes())?;
    let b = world.area().bbox();
    let step = world.rules().move_length();
    let count = |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
    eprintln!(
        "wrote {} ({}: {}, {}, {}, area {:.0} x {:.0} moves) in {:.2} s",
        a.output.display(),
        world.name().unwrap_or("city"),
        count(world.sensors().len(), "sensor"),
        count(world.zones().len(), "no-fly zone"),
        count(world.depots().len(), "depot"),
        b.width() / step,
        b.height() / step,
        started.elapsed().as_secs_f64()
    );
    Ok(ExitCode::Success)
}

/// Flies one job and writes its reports into `out`.
fn fly(
    src: &dyn DataSource,
    job: Job,
    out: &Path,
    json: bool,
    export: Option<crate::export::Format>,
    speed: f64,
    render: bool,
) -> Result<ExitCode, Error> {
    if !out.is_dir() {
        return Err(Error::Usage(format!("output directory {} does not exist", out.display())));
    }
    let outcome = job::run(src, job)?;
    for note in &outcome.notes {
        eprintln!("aqmaps: note: {note}");
    }
    let files = job::write_reports(out, &outcome)?;
    let flight = &outcome.plan.flight;
    let moves = flight.moves().len();
    let sensors = outcome.world.sensors().len();
    let bound = outcome.plan.lower_bound;
    eprintln!(
        "{} from ({}, {}): {} moves{}, {}/{} sensors read, {}; planned in {:.3} s",
        job.date,
        job.start.y,
        job.start.x,
        moves,
        bound.map_or(String::new(), |b| format!(
            " (lower bound {b}, gap {})",
            moves as i64 - b as i64
        )),
        flight.reads(),
        sensors,
        if flight.returned() { "returned" } else { "NOT returned" },
        outcome.plan_seconds
    );
    eprintln!("wrote {} and {}", out.join(&files[0]).display(), out.join(&files[1]).display());
    let stats = crate::stats::FlightStats::of_outcome(&outcome, speed);
    eprintln!("{}", stats.summary_line());
    let exported =
        export.map(|f| crate::export::write_beside(out, &outcome, f, speed)).transpose()?;
    if let Some(name) = &exported {
        eprintln!("wrote {}", out.join(name).display());
    }
    if render {
        let name = crate::render::write_map(out, &outcome)?;
        eprintln!("wrote {}", out.join(name).display());
    }
    for w in &outcome.plan.warnings {
        let Warning::Unreachable { sensor, reason } = w;
        eprintln!(
            "aqmaps: warning: sensor {} cannot be reached ({reason}); it is shown grey",
            outcome.world.sensors()[*sensor].location
        );
    }
    let no_reading = outcome.no_reading();
    for (loc, battery, reading) in &no_reading {
        eprintln!(
            "aqmaps: warning: sensor {loc} was read but gave no usable reading ({reading:?}, \
             battery {battery:.1} %); the spec's marker table has no row for this, so it is \
             drawn as a black cross and the flight counts as bad data"
        );
    }
    let batteries = outcome.battery_list();
    if !batteries.is_empty() {
        eprintln!("sensors needing a new battery ({}):", batteries.len());
        for (loc, b) in &batteries {
            eprintln!("  {loc}  (battery {b:.1} %)");
        }
    }
    if json {
        let j = serde_json::json!({
            "date": job.date.to_string(),
            "start": format!("{},{}", job.start.y, job.start.x),
            "moves": moves,
            "lower_bound": bound,
            "sensors_read": flight.reads(),
            "sensors": sensors,
            "returned": flight.returned(),
            "plan_seconds": outcome.plan_seconds,
            "files": files,
            "export": exported,
            "stats": stats.to_json(),
            "low_battery": batteries.iter().map(|(l, b)| serde_json::json!({"location": l, "battery": b})).collect::<Vec<_>>(),
            "no_reading": no_reading.iter().map(|(l, b, r)| serde_json::json!({"location": l, "battery": b, "reading": r})).collect::<Vec<_>>(),
            "unreachable": outcome.plan.warnings.iter().map(|w| {
                let Warning::Unreachable { sensor, .. } = w;
                outcome.world.sensors()[*sensor].location.clone()
            }).collect::<Vec<_>>(),
        });
        println!("{j}");
    }
    Ok(if outcome.complete() { ExitCode::Success } else { ExitCode::Partial })
}

fn check(a: CheckArgs) -> Result<ExitCode, Error> {
    if let (Some(world), Some(dir)) = (&a.world, &a.dir) {
        return check_plan_dir(world, dir, a.json);
    }
    let (Some(date), Some(start), Some(flightpath)) = (a.date, a.start, &a.flightpath) else {
        return Err(Error::Usage(
            "check needs --date, --start and FLIGHTPATH (or --world and --dir)".into(),
        ));
    };
    let src = source(&a.source)?;
    let world = crate::source::load_day(src.as_ref(), date)?.world;
    let text = read_text_file(flightpath)?;
    let readings = a.readings.as_deref().map(read_text_file).transpose()?;
    let report = crate::check::check_files(&text, readings.as_deref(), &world, start);
    if a.json {
        println!("{}", report.to_json());
    } else {
        for v in report.violations.iter().chain(&report.bad_data) {
            println!("{v}");
        }
        for w in &report.warnings {
            println!("warning: {w}");
        }
        println!(
            "{}: {} moves, {}/{} sensors read, {}, {}{}",
            flightpath.display(),
            report.moves,
            report.sensors_read,
            report.sensors_total,
            if report.returned { "returned" } else { "not returned" },
            match (report.violations.len(), report.bad_data.len()) {
                (0, 0) => "legal".to_string(),
                (0, n) => format!("no rule broken, but {n} sensor(s) with bad data"),
                (n, _) => format!("ILLEGAL ({n} violation(s))"),
            },
            if report.readings_checked { "" } else { " (readings not checked)" }
        );
    }
    Ok(if report.legal() && report.complete() { ExitCode::Success } else { ExitCode::CheckFailed })
}

/// `check --world FILE --dir DIR`: the plan directory's relevant files
/// (regular files, each capped like any input) checked against the world.
/// A bad world or a missing directory is exit 2; otherwise 0 exactly when
/// the plan is legal and complete.
fn check_plan_dir(world: &Path, dir: &Path, json: bool) -> Result<ExitCode, Error> {
    use crate::check::{check_plan, PlanFiles};
    let world = crate::source::load_world_file(world)?;
    let mut files = PlanFiles::new();
    for (name, contents) in crate::source::read_dir_files(dir, PlanFiles::is_relevant)? {
        match contents {
            Ok(bytes) => files.insert(name, bytes),
            Err(reason) => files.insert_unreadable(name, reason),
        }
    }
    let report = check_plan(&files, &world);
    if json {
        println!("{}", report.to_json());
    } else {
        for issue in &report.issues {
            println!("{issue}");
        }
        for warning in &report.warnings {
            println!("warning {warning}");
        }
        println!("{}", report.summary_line());
    }
    Ok(if report.legal() && report.complete() { ExitCode::Success } else { ExitCode::CheckFailed })
}

fn export(a: ExportArgs) -> Result<ExitCode, Error> {
    use crate::export::{ExportOptions, Route, WaypointSelection};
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
            let name = path
                .file_name()
                .ok_or_else(|| Error::Usage(format!("{} is not a file name", path.display())))?;
            let dir = match path.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            job::write_atomically(dir, &name.to_string_lossy(), &bytes)?;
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
        job::write_atomically(out, name, bytes)?;
    }
    eprintln!(
        "wrote {} files into {} ({} sorties and day.kml)",
        files.len(),
        out.display(),
        day.sorties.len()
    );
    Ok(ExitCode::Success)
}

/// `aqmaps crew`: the crew sheet of a plan directory.
fn crew(a: CrewCmdArgs) -> Result<ExitCode, Error> {
    let (world, day, _) = load_day_dir(&a.world, &a.dir)?;
    let options = a.crew.options();
    options.validate().map_err(Error::Usage)?;
    let sheet = crate::crew::CrewSheet::build(&day, &world, options);
    let text = sheet.to_markdown(&day, &world);
    match a.output.as_deref() {
        Some(p) if p == Path::new("-") => print!("{text}"),
        Some(p) => {
            write_output(p, text.as_bytes())?;
            eprintln!("wrote {}", p.display());
        }
        None => {
            job::write_atomically(&a.dir, crate::day::CREW_FILE, text.as_bytes())?;
            eprintln!("wrote {}", a.dir.join(crate::day::CREW_FILE).display());
        }
    }
    Ok(ExitCode::Success)
}

/// Writes `bytes` to `path` atomically (its directory, or the current one).
fn write_output(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let name = path
        .file_name()
        .ok_or_else(|| Error::Usage(format!("{} is not a file name", path.display())))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    job::write_atomically(dir, &name.to_string_lossy(), bytes)
}

/// A fleet plan directory and its world, loaded and refereed, with notes
/// for the reader.
fn load_day_dir(
    world: &Path,
    dir: &Path,
) -> Result<(crate::world::World, crate::dayplan::DayPlan, Vec<String>), Error> {
    let world = crate::source::load_world_file(world)?;
    let day = crate::day::load_plan_dir(dir, &world)?;
    let mut notes = Vec::new();
    if !day.complete {
        notes.push(format!(
            "{} is legal but not complete: some sensors are neither read nor provably unreachable",
            dir.display()
        ));
    }
    for note in &notes {
        eprintln!("aqmaps: note: {note}");
    }
    Ok((world, day, notes))
}

fn render(a: RenderArgs) -> Result<ExitCode, Error> {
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
    write_output(&a.output, &bytes)?;
    eprintln!("wrote {}", a.output.display());
    Ok(ExitCode::Success)
}

fn view(a: ViewArgs) -> Result<ExitCode, Error> {
    if let (Some(world), Some(dir)) = (&a.day.world, &a.day.dir) {
        let (world, day, notes) = load_day_dir(world, dir)?;
        let map = crate::render::DayMap::new(&day, &world, a.day.speed);
        write_output(&a.output, crate::view::day_html(&map, &notes).as_bytes())?;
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
    write_output(&a.output, crate::view::html(&loaded.map, &loaded.notes).as_bytes())?;
    eprintln!("wrote {}", a.output.display());
    Ok(ExitCode::Success)
}

/// `AQMAPS_STOP_AFTER=N`, a test hook: a batch stops (as if killed) after
/// planning N flights or worlds.
fn stop_after() -> Option<usize> {
    std::env::var("AQMAPS_STOP_AFTER").ok().and_then(|v| v.trim().parse().ok())
}

fn effort_name(e: EffortArg) -> &'static str {
    match e {
        EffortArg::Fast => "fast",
        EffortArg::Default => "default",
        EffortArg::Max => "max",
    }
}

fn export_name(f: ExportFormatArg) -> &'static str {
    match f {
        ExportFormatArg::Plan => "plan",
        ExportFormatArg::Waypoints => "waypoints",
        ExportFormatArg::Kml => "kml",
    }
}

/// The source as the inputs record names it: `sample`, `data DIR`
/// (absolute, links resolved) or `server URL`.
fn source_label(args: &SourceArgs) -> String {
    if let Some(url) = &args.server {
        format!("server {url}")
    } else if let Some(dir) = &args.data {
        let abs = std::fs::canonicalize(dir)
            .or_else(|_| std::path::absolute(dir))
            .unwrap_or_else(|_| dir.clone());
        format!("data {}", abs.display())
    } else {
        "sample".into()
    }
}

fn run_batch(a: BatchArgs) -> Result<ExitCode, Error> {
    let shard =
        a.shard.as_deref().map(crate::shard::Shard::parse).transpose().map_err(Error::Usage)?;
    if let Some(list) = &a.worlds {
        return run_world_batch(&a, list, shard);
    }
    let src = source(&a.source)?;
    let starts = match (&a.start, &a.starts) {
        (Some(p), _) => vec![*p],
        (None, Some(path)) => parse_starts_file(&read_text_file(path)?, path)?,
        (None, None) => return Err(Error::Usage("give --start or --starts".into())),
    };
    let dates = match (a.from, a.to) {
        (Some(from), Some(to)) if to < from => {
            return Err(Error::Usage(format!("--to {to} is before --from {from}")));
        }
        (Some(from), Some(to)) => batch::dates(from, to),
        _ => a.dates.clone(),
    };
    let speed = crate::stats::DEFAULT_SPEED_M_S;
    let inputs = crate::shard::Inputs::flights(
        &dates,
        &starts,
        source_label(&a.source),
        a.seed,
        effort_name(a.effort),
        match a.bound {
            BoundArg::Pairwise => "pairwise",
            BoundArg::Strong => "strong",
        },
        speed,
        a.export.map(|f| export_name(f).to_string()),
        a.render,
    );
    if let (Some(out), true) = (&a.out, shard.is_some() || a.resume) {
        std::fs::create_dir_all(out)
            .map_err(|source| Error::Write { path: out.display().to_string(), source })?;
        crate::shard::claim(out, &inputs)?;
    }
    let cfg = BatchConfig {
        dates,
        starts,
        seed: a.seed,
        effort: effort(a.effort),
        bound: bound_strength(a.bound),
        jobs: a.jobs,
        out: a.out.clone(),
        progress: std::io::stderr().is_terminal(),
        export: a.export.map(export_format),
        speed,
        render: a.render,
        shard,
        resume: a.resume,
        stop_after: stop_after(),
    };
    let (summary, resumed) = batch::run(src.as_ref(), &cfg)?;
    if a.resume {
        eprintln!("resumed {resumed} of {} flights from {}", summary.flights, out_name(&a.out));
    }
    if let (Some(shard), Some(out)) = (shard, &a.out) {
        let path = crate::shard::write_summary(out, shard, &inputs, summary.to_json(), resumed)?;
        eprintln!("wrote {} (shard {shard}: {} flights)", path.display(), summary.flights);
        if summary.flights == 0 {
            print_flight_summary(&summary, a.json);
            return Ok(ExitCode::Success);
        }
    }
    print_flight_summary(&summary, a.json);
    Ok(if summary.all_good() { ExitCode::Success } else { ExitCode::CheckFailed })
}

fn out_name(out: &Option<PathBuf>) -> String {
    out.as_ref().map_or_else(|| "-".into(), |o| o.display().to_string())
}

/// Prints a flight batch's summary as `batch` does: JSON, or the table and
/// the battery list.
fn print_flight_summary(summary: &batch::Summary, json: bool) {
    if json {
        println!("{}", summary.to_json());
        return;
    }
    print!("{}", summary.to_text());
    let low: Vec<String> = summary
        .rows
        .iter()
        .flat_map(|r| {
            r.low_battery.iter().map(move |(l, b)| {
                format!("  {} from ({}, {}): {l}  (battery {b:.1} %)", r.date, r.start.y, r.start.x)
            })
        })
        .collect();
    if !low.is_empty() {
        println!("sensors needing a new battery ({} visits):", low.len());
        for line in &low {
            println!("{line}");
        }
    }
}

/// Prints a world batch's summary (JSON or the table) and returns its exit
/// code: 0 all legal and complete with nothing unreachable, 4 when some
/// sensors are unreachable, 1 when a world failed.
fn print_world_summary(summary: &crate::fleet_batch::WorldSummary, json: bool) -> ExitCode {
    if json {
        println!("{}", summary.to_json());
    } else {
        print!("{}", summary.to_text());
    }
    if !summary.all_good() {
        ExitCode::CheckFailed
    } else if summary.unreachable > 0 {
        ExitCode::Partial
    } else {
        ExitCode::Success
    }
}

/// `batch --worlds LIST --out OUT`: every world of the list as a fleet day.
fn run_world_batch(
    a: &BatchArgs,
    list: &Path,
    shard: Option<crate::shard::Shard>,
) -> Result<ExitCode, Error> {
    use crate::fleet_batch::{parse_world_list, WorldsConfig};
    let Some(out) = &a.out else {
        return Err(Error::Usage("--worlds needs --out".into()));
    };
    let worlds = parse_world_list(&read_text_file(list)?, list)?;
    let paths: Vec<PathBuf> = worlds.iter().map(|w| w.path.clone()).collect();
    let inputs = crate::shard::Inputs::worlds(&paths, a.seed, effort_name(a.effort));
    std::fs::create_dir_all(out)
        .map_err(|source| Error::Write { path: out.display().to_string(), source })?;
    if shard.is_some() || a.resume {
        crate::shard::claim(out, &inputs)?;
    }
    let cfg = WorldsConfig {
        worlds,
        seed: a.seed,
        effort: effort(a.effort),
        jobs: a.jobs,
        out: out.clone(),
        progress: std::io::stderr().is_terminal(),
        shard,
        resume: a.resume,
        stop_after: stop_after(),
    };
    let (summary, resumed) = crate::fleet_batch::run(&cfg)?;
    if a.resume {
        eprintln!("resumed {resumed} of {} worlds from {}", summary.worlds, out.display());
    }
    if let Some(shard) = shard {
        let path = crate::shard::write_summary(out, shard, &inputs, summary.to_json(), resumed)?;
        eprintln!("wrote {} (shard {shard}: {} worlds)", path.display(), summary.worlds);
        if summary.worlds == 0 {
            print_world_summary(&summary, a.json);
            return Ok(ExitCode::Success);
        }
    }
    Ok(print_world_summary(&summary, a.json))
}

/// `merge DIR`: the shards' summaries as one unsharded run's.
fn merge(a: MergeArgs) -> Result<ExitCode, Error> {
    use crate::shard::MergedSummary;
    let merged = crate::shard::merge(&a.dir)?;
    let json = match &merged.summary {
        MergedSummary::Flights(s) => s.to_json(),
        MergedSummary::Worlds(s) => s.to_json(),
    };
    if let Some(path) = &a.output {
        let mut text = serde_json::to_string_pretty(&json).expect("serialises");
        text.push('\n');
        write_output(path, text.as_bytes())?;
    }
    let (items, what) = match &merged.summary {
        MergedSummary::Flights(s) => (s.flights, "flights"),
        MergedSummary::Worlds(s) => (s.worlds, "worlds"),
    };
    eprintln!(
        "merged {} shards of {}: {items} {what} ({} resumed){}",
        merged.shards,
        a.dir.display(),
        merged.resumed,
        a.output.as_ref().map_or(String::new(), |p| format!("; wrote {}", p.display()))
    );
    Ok(match &merged.summary {
        MergedSummary::Flights(s) => {
            print_flight_summary(s, a.json);
            if s.all_good() {
                ExitCode::Success
            } else {
                ExitCode::CheckFailed
            }
        }
        MergedSummary::Worlds(s) => print_world_summary(s, a.json),
    })
}

fn serve(a: ServeArgs) -> Result<ExitCode, Error> {
    use crate::serve::{ServeConfig, ServeRoot, Server};
    let root = match a.dir {
        Some(dir) if !a.sample => {
            if !dir.is_dir() {
                return Err(Error::Usage(format!("{} is not a directory", dir.display())));
            }
            ServeRoot::Dir(dir)
        }
        _ => ServeRoot::Sample,
    };
    let what = match &root {
        ServeRoot::Dir(d) => d.display().to_string(),
        ServeRoot::Sample => "the sample world".to_string(),
    };
    let mut cfg = ServeConfig::new(root);
    cfg.bind = a.bind;
    cfg.port = a.port;
    let server = Server::start(cfg)?;
    let addr = server.addr();
    println!("serving {what} on http://{addr}");
    eprintln!("aqmaps: listening on http://{addr} (Ctrl-C to stop)");
    server.wait();
    Ok(ExitCode::Success)
}
