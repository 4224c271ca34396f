//! What `archive add` takes: a single flight's readings file, a batch
//! output directory, a fleet plan directory or another archive; each read,
//! verified by the referee and turned into [`DayRecord`]s before anything
//! is written.
//!
//! A flight's files hold its markers and moves but not its readings or
//! batteries: those come from the day's data ([`crate::source::load_day`]
//! with the source the caller names, or the one a batch recorded in its
//! `batch-inputs.json`). A plan directory's come from its world file. The
//! flight is then checked against that data ([`check::check_files`],
//! [`DayPlan::from_files`]): only a flight that breaks no rule is archived
//! (bad data — a good battery with no reading — is not a broken rule: it
//! is archived with its status). Nothing here writes.

use std::path::{Path, PathBuf};

use chrono::NaiveDate;
use rayon::prelude::*;

use super::record::{DayKind, DayRecord, Sortie};
use super::store::Archive;
use crate::check;
use crate::dayplan::DayPlan;
use crate::dayplan::Route;
use crate::error::Error;
use crate::geometry::Point;
use crate::source::{self, DataSource, DirSource, HttpSource, SampleSource};
use crate::world::World;

/// What a path given to `archive add` is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Input {
    /// A single flight's `readings-DD-MM-YYYY.geojson` (its flightpath
    /// beside it).
    Readings(PathBuf),
    /// A directory of flights (`batch --out`): readings and flightpaths.
    FlightDir(PathBuf),
    /// A fleet plan directory (`plan.json`, `sortie-K.txt`,
    /// `readings.geojson`).
    PlanDir(PathBuf),
    /// Another archive (a shard's, to merge).
    Archive(PathBuf),
}

/// Where the data for the inputs comes from, besides the files.
#[derive(Default)]
pub struct Context<'a> {
    /// The day's data for single flights (`--data`, `--server`, `--sample`).
    pub source: Option<&'a dyn DataSource>,
    /// The world of a plan directory (`--world`).
    pub world: Option<&'a World>,
    /// The bytes of that world file (for the source hash).
    pub world_bytes: Option<&'a [u8]>,
    /// The day, when the file names or the world do not say it (`--date`).
    pub date: Option<NaiveDate>,
}

fn usage(path: &Path, reason: impl std::fmt::Display) -> Error {
    Error::Usage(format!("{}: {reason}", path.display()))
}

/// The SQLite file header.
const SQLITE_MAGIC: &[u8] = b"SQLite format 3\0";

/// Says what `path` is, refusing (exit 2) what `archive add` cannot take.
pub fn classify(path: &Path) -> Result<Input, Error> {
    let meta = std::fs::metadata(path).map_err(|e| usage(path, format!("cannot read it: {e}")))?;
    if meta.is_dir() {
        if path.join("plan.json").is_file() {
            return Ok(Input::PlanDir(path.to_path_buf()));
        }
        let flights = flight_names(path)?;
        if !flights.is_empty() {
            return Ok(Input::FlightDir(path.to_path_buf()));
        }
        let nested = std::fs::read_dir(path)
            .map_err(|e| usage(path, format!("cannot list it: {e}")))?
            .filter_map(Result::ok)
            .any(|e| e.path().is_dir());
        return Err(usage(
            path,
            if nested {
                "holds no readings-DD-MM-YYYY.geojson and no plan.json (a batch of several \
                 starts or worlds writes one sub-directory each: add those)"
            } else {
                "holds no readings-DD-MM-YYYY.geojson and no plan.json"
            },
        ));
    }
    let mut head = [0u8; 16];
    let n = {
        use std::io::Read;
        let mut f =
            std::fs::File::open(path).map_err(|e| usage(path, format!("cannot read it: {e}")))?;
        f.read(&mut head).map_err(|e| usage(path, format!("cannot read it: {e}")))?
    };
    if n == 16 && head == SQLITE_MAGIC {
        return Ok(Input::Archive(path.to_path_buf()));
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    if name.ends_with(".geojson") || name.ends_with(".json") {
        return Ok(Input::Readings(path.to_path_buf()));
    }
    Err(usage(path, "not a readings file, a flight or plan directory, or an archive (.gpkg)"))
}

/// The `readings-DD-MM-YYYY.geojson` files of a directory with their days,
/// by day.
fn flight_names(dir: &Path) -> Result<Vec<(NaiveDate, PathBuf)>, Error> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| usage(dir, format!("cannot list it: {e}")))? {
        let entry = entry.map_err(|e| usage(dir, format!("cannot list it: {e}")))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if let Some(date) = readings_file_date(&name) {
            out.push((date, entry.path()));
        }
    }
    out.sort();
    Ok(out)
}

/// The day of a `readings-DD-MM-YYYY.geojson` name.
pub fn readings_file_date(name: &str) -> Option<NaiveDate> {
    let rest = name.strip_prefix("readings-")?.strip_suffix(".geojson")?;
    NaiveDate::parse_from_str(rest, "%d-%m-%Y")
        .ok()
        .filter(|d| crate::report::readings_name(*d) == name)
}

/// The source a batch recorded in `DIR/batch-inputs.json`, if any.
pub fn recorded_source(dir: &Path) -> Result<Option<Box<dyn DataSource>>, Error> {
    let path = dir.join("batch-inputs.json");
    if !path.is_file() {
        return Ok(None);
    }
    let text = source::read_text_file(&path)?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| usage(&path, format!("not a batch inputs record: {e}")))?;
    if value.get("starts").and_then(|s| s.as_array()).is_some_and(|s| s.len() > 1) {
        return Err(usage(
            &path,
            "a batch of several starts: add each start's sub-directory, naming the data",
        ));
    }
    let Some(text) = value.get("source").and_then(|s| s.as_str()) else { return Ok(None) };
    source_from_text(text).map(Some).map_err(|reason| usage(&path, reason))
}

/// A source from the form batches record it in: `sample`, `data DIR`,
/// `server URL`.
pub fn source_from_text(text: &str) -> Result<Box<dyn DataSource>, String> {
    if text == "sample" {
        return Ok(Box::new(SampleSource::new()));
    }
    if let Some(dir) = text.strip_prefix("data ") {
        return DirSource::new(Path::new(dir))
            .map(|s| Box::new(s) as Box<dyn DataSource>)
            .map_err(|e| e.to_string());
    }
    if let Some(url) = text.strip_prefix("server ") {
        return Ok(Box::new(HttpSource::new(url)));
    }
    Err(format!("unknown source {text:?}"))
}

/// Reads and verifies every input, in parallel where there are many days.
/// Returns the days in input order (a directory's by date).
pub fn load(inputs: &[Input], ctx: &Context) -> Result<Vec<DayRecord>, Error> {
    let mut days = Vec::new();
    for input in inputs {
        match input {
            Input::Readings(path) => {
                let date =
                    match (ctx.date, path.file_name().and_then(|n| n.to_str())) {
                        (Some(d), _) => d,
                        (None, Some(name)) if readings_file_date(name).is_some() => {
                            readings_file_date(name).expect("checked")
                        }
                        _ => return Err(usage(
                            path,
                            "no day in the file name (readings-DD-MM-YYYY.geojson); give --date",
                        )),
                    };
                let dir =
                    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
                let recorded;
                let source = match ctx.source {
                    Some(s) => s,
                    None => {
                        recorded = recorded_source(dir)?.ok_or_else(|| no_source(path))?;
                        recorded.as_ref()
                    }
                };
                days.push(load_flight(path, date, source)?);
            }
            Input::FlightDir(dir) => {
                let recorded;
                let source = match ctx.source {
                    Some(s) => s,
                    None => {
                        recorded = recorded_source(dir)?.ok_or_else(|| no_source(dir))?;
                        recorded.as_ref()
                    }
                };
                let files = flight_names(dir)?;
                let loaded: Vec<Result<DayRecord, Error>> =
                    files.par_iter().map(|(date, path)| load_flight(path, *date, source)).collect();
                for d in loaded {
                    days.push(d?);
                }
            }
            Input::PlanDir(dir) => {
                let world = ctx.world.ok_or_else(|| {
                    usage(dir, "a fleet plan directory: name its world with --world FILE")
                })?;
                days.push(load_plan(dir, world, ctx.world_bytes.unwrap_or_default(), ctx.date)?);
            }
            Input::Archive(path) => days.extend(Archive::open_read(path)?.days()?),
        }
    }
    Ok(days)
}

fn no_source(path: &Path) -> Error {
    usage(
        path,
        "a flight's files do not hold its readings and batteries: name the day's data with \
         --data DIR, --server URL or --sample",
    )
}

/// One flight: its readings file, the flightpath beside it, and the day's
/// data from `source`, checked by the referee.
pub fn load_flight(
    path: &Path,
    date: NaiveDate,
    source: &dyn DataSource,
) -> Result<DayRecord, Error> {
    let readings = read_named(path)?;
    let name = crate::report::flightpath_name(date);
    let fp_path = path.with_file_name(&name);
    if !fp_path.is_file() {
        return Err(usage(
            path,
            format!("no {name} beside it: the flight's move log is needed to verify it"),
        ));
    }
    let flightpath = read_named(&fp_path)?;
    let day = source::load_day(source, date)?;
    flight_record(date, &day.world, &flightpath, &readings).map_err(|reason| usage(path, reason))
}

/// A flight's record from its two files' texts and its day's world, after
/// the referee passed them (a broken rule is refused with the first issue;
/// bad data is kept as the readings' status).
pub fn flight_record(
    date: NaiveDate,
    world: &World,
    flightpath: &str,
    readings: &str,
) -> Result<DayRecord, String> {
    let start = first_start(flightpath)?;
    let report = check::check_files(flightpath, Some(readings), world, start);
    if let Some(first) = report.violations.first() {
        let more = report.violations.len() - 1;
        return Err(format!(
            "not a legal flight for the data of {date}: {first}{}",
            if more > 0 { format!(" (and {more} more issues)") } else { String::new() }
        ));
    }
    let route = Route::parse_flightpath(flightpath, world, start)?;
    DayRecord::flown(
        date,
        DayKind::Flight,
        world,
        &[Sortie { number: 1, depot: None, route: &route }],
        &[flightpath.as_bytes(), readings.as_bytes()],
    )
}

/// The start of a flightpath: line 1's position before the move.
fn first_start(flightpath: &str) -> Result<Point, String> {
    let line =
        flightpath.lines().find(|l| !l.trim().is_empty()).ok_or("the flightpath has no moves")?;
    let f: Vec<&str> = line.split(',').collect();
    let num = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    match (f.get(1).and_then(|s| num(s)), f.get(2).and_then(|s| num(s))) {
        (Some(x), Some(y)) if f.len() == 7 => Ok(Point::new(x, y)),
        _ => Err(format!("flightpath line 1 is not a move line: {line:?}")),
    }
}

/// Reads a file named by the user or found beside one: missing or
/// unreadable is exit 2.
fn read_named(path: &Path) -> Result<String, Error> {
    source::read_text_file(path).map_err(|e| match e {
        Error::Fetch { location, reason } | Error::BadData { location, reason } => {
            Error::Usage(format!("{location}: {reason}"))
        }
        other => other,
    })
}

/// A fleet plan directory against its world, refereed.
pub fn load_plan(
    dir: &Path,
    world: &World,
    world_bytes: &[u8],
    date: Option<NaiveDate>,
) -> Result<DayRecord, Error> {
    let date = match (date, world.date()) {
        (Some(d), _) => d,
        (None, Some(text)) => NaiveDate::parse_from_str(text, "%Y-%m-%d")
            .map_err(|_| usage(dir, format!("the world's date {text:?} is not YYYY-MM-DD")))?,
        (None, None) => return Err(usage(dir, "the world has no date: give --date YYYY-MM-DD")),
    };
    let mut files = check::PlanFiles::new();
    let mut bytes: Vec<(String, Vec<u8>)> = Vec::new();
    for (name, contents) in source::read_dir_files(dir, check::PlanFiles::is_relevant)? {
        match contents {
            Ok(b) => {
                files.insert(name.clone(), b.clone());
                bytes.push((name, b));
            }
            Err(reason) => files.insert_unreadable(name, reason),
        }
    }
    let plan = DayPlan::from_files(&files, world).map_err(|reason| usage(dir, reason))?;
    plan_record(date, world, &plan, &bytes, world_bytes).map_err(|reason| usage(dir, reason))
}

/// A fleet day's record from a checked plan. `files` are the plan
/// directory's files (any order; hashed by name).
pub fn plan_record(
    date: NaiveDate,
    world: &World,
    plan: &DayPlan,
    files: &[(String, Vec<u8>)],
    world_bytes: &[u8],
) -> Result<DayRecord, String> {
    let sorties: Vec<Sortie> = plan
        .sorties
        .iter()
        .map(|s| Sortie {
            number: s.number as u32,
            depot: Some(world.depots()[s.depot].name.as_str()),
            route: &s.route,
        })
        .collect();
    let mut sorted: Vec<&(String, Vec<u8>)> =
        files.iter().filter(|(n, _)| check::PlanFiles::is_relevant(n)).collect();
    sorted.sort_by(|a, b| a.0.cmp(&b.0));
    let mut hashed: Vec<&[u8]> = vec![world_bytes];
    for (name, b) in &sorted {
        hashed.push(name.as_bytes());
        hashed.push(b);
    }
    DayRecord::flown(date, DayKind::Fleet, world, &sorties, &hashed)
}
