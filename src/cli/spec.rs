//! The team's command line, kept exactly:
//! `aqmaps DD MM YYYY LATITUDE LONGITUDE SEED PORT` flies one day from
//! `http://localhost:PORT` into the current directory, as `fly` does.

use std::path::Path;

use chrono::NaiveDate;
use clap::Parser;

use super::args::EXIT_CODES;
use super::fly::fly;
use crate::error::{Error, ExitCode};
use crate::geometry::Point;
use crate::plan::Effort;
use crate::run::job::Job;

/// The team's positional command line.
#[derive(Debug, Parser)]
#[command(
    name = "aqmaps",
    about = "aqmaps DD MM YYYY LATITUDE LONGITUDE SEED PORT: fly one day from http://localhost:PORT",
    after_help = EXIT_CODES
)]
pub(super) struct SpecArgs {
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

pub(super) fn run(a: SpecArgs) -> Result<ExitCode, Error> {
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
    let src = super::args::http_source(&format!("http://localhost:{}", a.port));
    fly(&src, job, Path::new("."), false, None, crate::stats::DEFAULT_SPEED_M_S, false)
}
