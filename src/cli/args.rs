//! The option groups several commands share, each defined once and
//! flattened where it is used: where the day's data comes from
//! ([`SourceArgs`]), effort, bound, export formats, the crew sheet's
//! settings and a plan directory with its world; the small value parsers
//! clap needs; the lowering of each into the library's types; and the
//! exit codes every help text ends with.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use crate::error::Error;
use crate::plan::Effort;
use crate::source::{DataSource, DirSource, HttpSource, SampleSource};

/// The exit codes, as every help text ends.
pub(super) const EXIT_CODES: &str = "Exit codes: 0 success; 1 a check failed or a flight is incomplete; \
2 bad command line; 3 input data missing or invalid (server down, bad JSON, ...); \
4 a flight breaking no rule was written, but some sensors were unreachable or gave bad data; 5 cannot write output; \
70 internal error (nothing written)";

#[derive(Debug, Args)]
#[group(multiple = false)]
pub(super) struct SourceArgs {
    /// Load data from this web server, e.g. http://localhost:8080.
    #[arg(long, value_name = "URL")]
    pub(super) server: Option<String>,
    /// Load data from a directory with the server's layout, e.g. ../shared/webserver.
    #[arg(long, value_name = "DIR")]
    pub(super) data: Option<PathBuf>,
    /// Use the built-in sample world (the default when no source is given).
    #[arg(long)]
    pub(super) sample: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub(super) enum EffortArg {
    /// About 0.07 s a day; on average half a move more than default.
    Fast,
    /// About 0.2 s a day.
    Default,
    /// A few seconds a day; never more moves than default, fewer on about a third of the days.
    Max,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub(super) enum BoundArg {
    /// The pairwise relaxation (each leg on its own): milliseconds.
    Pairwise,
    /// Also the shared-read-point bound (consecutive legs share the read point between them; an LP): a few tenths of a second a day, about 6 moves higher.
    Strong,
}

pub(super) fn bound_strength(b: BoundArg) -> crate::plan::bound::Strength {
    match b {
        BoundArg::Pairwise => crate::plan::bound::Strength::Pairwise,
        BoundArg::Strong => crate::plan::bound::Strength::Strong,
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub(super) enum ExportFormatArg {
    /// QGroundControl mission plan (JSON, PX4), mission-DD-MM-YYYY.plan.
    Plan,
    /// QGC WPL 110 for Mission Planner / ArduPilot, mission-DD-MM-YYYY.waypoints.
    Waypoints,
    /// Google Earth, flight-DD-MM-YYYY.kml.
    Kml,
}

pub(super) fn export_format(f: ExportFormatArg) -> crate::export::Format {
    match f {
        ExportFormatArg::Plan => crate::export::Format::Plan,
        ExportFormatArg::Waypoints => crate::export::Format::Waypoints,
        ExportFormatArg::Kml => crate::export::Format::Kml,
    }
}

/// A fleet plan directory and its world, for render, view, export and crew.
#[derive(Debug, Args)]
pub(super) struct DayDirArgs {
    /// Instead of one flight: draw the fleet plan directory --dir over this world file.
    #[arg(long, value_name = "FILE", requires = "dir", conflicts_with_all = ["readings", "server", "data", "sample"])]
    pub(super) world: Option<PathBuf>,
    /// The plan directory (as written by aqmaps fleet); it is checked against --world first.
    #[arg(long, value_name = "DIR", requires = "world")]
    pub(super) dir: Option<PathBuf>,
    /// Cruise speed in m/s for sortie durations.
    #[arg(long, value_name = "M_PER_S", default_value_t = crate::stats::DEFAULT_SPEED_M_S, value_parser = parse_positive)]
    pub(super) speed: f64,
}

/// The crew sheet's settings.
#[derive(Debug, Args)]
pub(super) struct CrewArgs {
    /// Cruise speed in m/s for the sortie durations (crew sheet, map, missions).
    #[arg(long, value_name = "M_PER_S", default_value_t = crate::stats::DEFAULT_SPEED_M_S, value_parser = parse_positive)]
    pub(super) speed: f64,
    /// Drones per depot: the crew sheet assigns each depot's sorties to them, longest first.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub(super) drones: u32,
    /// Seconds on the ground between two sorties of one drone (battery swap).
    #[arg(long, value_name = "SECONDS", default_value_t = crate::crew::DEFAULT_TURNAROUND_S, value_parser = parse_non_negative)]
    pub(super) turnaround: f64,
}

impl CrewArgs {
    pub(super) fn options(&self) -> crate::crew::CrewOptions {
        crate::crew::CrewOptions {
            speed_m_s: self.speed,
            drones: self.drones as usize,
            turnaround_s: self.turnaround,
        }
    }
}

pub(super) fn parse_non_negative(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("{s:?} is not a number ≥ 0")),
    }
}

pub(super) fn parse_positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{s:?} is not a positive number")),
    }
}

pub(super) fn effort(e: EffortArg) -> Effort {
    match e {
        EffortArg::Fast => Effort::Fast,
        EffortArg::Default => Effort::Default,
        EffortArg::Max => Effort::Max,
    }
}

pub(super) fn effort_name(e: EffortArg) -> &'static str {
    match e {
        EffortArg::Fast => "fast",
        EffortArg::Default => "default",
        EffortArg::Max => "max",
    }
}

pub(super) fn export_name(f: ExportFormatArg) -> &'static str {
    match f {
        ExportFormatArg::Plan => "plan",
        ExportFormatArg::Waypoints => "waypoints",
        ExportFormatArg::Kml => "kml",
    }
}

/// An HTTP source; `AQMAPS_HTTP_TIMEOUT` (seconds) overrides the connect
/// and read timeouts (default 5 s and 10 s).
pub(super) fn http_source(url: &str) -> HttpSource {
    match std::env::var("AQMAPS_HTTP_TIMEOUT").ok().and_then(|v| v.parse::<f64>().ok()) {
        Some(secs) if secs > 0.0 && secs.is_finite() => {
            let t = std::time::Duration::from_secs_f64(secs);
            HttpSource::with_timeouts(url, t, t)
        }
        _ => HttpSource::new(url),
    }
}

pub(super) fn source(args: &SourceArgs) -> Result<Box<dyn DataSource>, Error> {
    if let Some(url) = &args.server {
        Ok(Box::new(http_source(url)))
    } else if let Some(dir) = &args.data {
        Ok(Box::new(DirSource::new(dir)?))
    } else {
        Ok(Box::new(SampleSource::new()))
    }
}

/// The source as the inputs record names it: `sample`, `data DIR`
/// (absolute, links resolved) or `server URL`.
pub(super) fn source_label(args: &SourceArgs) -> String {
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

/// A fleet plan directory and its world, loaded and refereed, with notes
/// for the reader.
pub(super) fn load_day_dir(
    world: &Path,
    dir: &Path,
) -> Result<(crate::world::World, crate::dayplan::DayPlan, Vec<String>), Error> {
    let world = crate::source::load_world_file(world)?;
    let day = crate::run::day::load_plan_dir(dir, &world)?;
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

/// `AQMAPS_STOP_AFTER=N`, a test hook: a batch stops (as if killed) after
/// planning N flights or worlds.
pub(super) fn stop_after() -> Option<usize> {
    std::env::var("AQMAPS_STOP_AFTER").ok().and_then(|v| v.trim().parse().ok())
}
