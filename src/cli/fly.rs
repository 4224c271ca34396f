//! `aqmaps fly`: plan one day's flight, write its two reports (and the
//! mission file and map when asked for), and print the summary.

use std::path::{Path, PathBuf};

use chrono::NaiveDate;
use clap::Args;

use super::args::{
    bound_strength, effort, export_format, parse_positive, source, BoundArg, EffortArg,
    ExportFormatArg, SourceArgs,
};
use crate::error::{Error, ExitCode};
use crate::geometry::Point;
use crate::plan::Warning;
use crate::run::job::{self, Job};
use crate::source::DataSource;

#[derive(Debug, Args)]
pub(super) struct FlyArgs {
    /// The day to fly, YYYY-MM-DD (2020-01-01 to 2021-12-31 on the team's server).
    #[arg(long, value_parser = crate::source::parse_date)]
    date: NaiveDate,
    /// Start position LAT,LON, e.g. 55.944425,-3.188396.
    #[arg(long, value_parser = crate::source::parse_start, allow_hyphen_values = true)]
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

/// `aqmaps fly`.
pub(super) fn run(a: FlyArgs) -> Result<ExitCode, Error> {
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

/// Flies one job and writes its reports into `out`.
pub(super) fn fly(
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
    let stats = outcome.stats(speed);
    eprintln!("{}", stats.summary_line());
    let exported = export.map(|f| job::write_export(out, &outcome, f, speed)).transpose()?;
    if let Some(name) = &exported {
        eprintln!("wrote {}", out.join(name).display());
    }
    if render {
        let name = job::write_map(out, &outcome)?;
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
