//! `aqmaps check`: re-check a flight's files against its day, or a fleet
//! plan directory against its world, by every rule of the referees, and
//! print the report.

use std::path::{Path, PathBuf};

use chrono::NaiveDate;
use clap::Args;

use super::args::{source, SourceArgs};
use crate::error::{Error, ExitCode};
use crate::geometry::Point;
use crate::source::read_text_file;

#[derive(Debug, Args)]
pub(super) struct CheckArgs {
    /// The day the flight is for, YYYY-MM-DD.
    #[arg(long, value_parser = crate::source::parse_date, required_unless_present = "world")]
    date: Option<NaiveDate>,
    /// The start position LAT,LON the drone was started at.
    #[arg(long, value_parser = crate::source::parse_start, allow_hyphen_values = true, required_unless_present = "world")]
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

pub(super) fn run(a: CheckArgs) -> Result<ExitCode, Error> {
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
