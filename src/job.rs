//! One flight job, shared by `fly`, the team's command line and `batch`:
//! load a day, plan, render both reports into memory, check them with the
//! independent referee, and (separately) write them atomically.
//!
//! Nothing is written unless the check passed: a broken rule is an
//! internal error. Bad data (a good battery but no usable reading) is not:
//! such a flight is returned (it breaks no rule, but the referee's
//! "valid" counts bad data against it). This module does not parse
//! command lines or print.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use chrono::NaiveDate;

use crate::check::{self, Report};
use crate::error::Error;
use crate::geometry::Point;
use crate::plan::bound::Strength;
use crate::plan::{self, Effort, Plan, PlanConfig, PlanError};
use crate::report;
use crate::source::{load_day, DataSource};
use crate::world::{Marker, Reading, World};

/// What to fly.
#[derive(Clone, Copy, Debug)]
pub struct Job {
    /// The day.
    pub date: NaiveDate,
    /// Where the drone starts.
    pub start: Point,
    /// Seed for the planner.
    pub seed: u64,
    /// How hard the planner tries.
    pub effort: Effort,
    /// Which lower bound the plan reports (the planner itself computes the
    /// pairwise one; `Strong` adds the shared-read-point bound).
    pub bound: Strength,
}

/// A planned, rendered and checked flight.
pub struct Outcome {
    /// The job.
    pub job: Job,
    /// The day's world.
    pub world: World,
    /// Notes from loading (unusual data that did not stop the job).
    pub notes: Vec<String>,
    /// The plan.
    pub plan: Plan,
    /// The bytes of `flightpath-DD-MM-YYYY.txt`.
    pub flightpath: Vec<u8>,
    /// The bytes of `readings-DD-MM-YYYY.geojson`.
    pub readings: Vec<u8>,
    /// The referee's verdict on both files.
    pub report: Report,
    /// Seconds spent planning.
    pub plan_seconds: f64,
    /// Seconds spent on the strong lower bound (0 for the pairwise one,
    /// which is part of planning).
    pub bound_seconds: f64,
}

impl Outcome {
    /// True when all is well: no rule broken, no bad data, every sensor
    /// read and the drone back (exit 0).
    pub fn complete(&self) -> bool {
        self.report.legal() && self.report.complete()
    }

    /// Visited sensors with a battery of 10 % or more but no usable reading
    /// (`"null"`, `"NaN"`): (address, battery, reading as given). The spec's
    /// marker table has no row for them; they are drawn as a black cross
    /// (needs attention), and the referee reports them as bad data.
    pub fn no_reading(&self) -> Vec<(String, f64, String)> {
        self.world
            .sensors()
            .iter()
            .enumerate()
            .filter(|(i, s)| s.marker(self.plan.flight.was_read(*i)) == Marker::NoReading)
            .map(|(_, s)| {
                let text = match &s.reading {
                    Reading::Missing(text) => text.clone(),
                    Reading::Value(v) => v.to_string(),
                };
                (s.location.clone(), s.battery, text)
            })
            .collect()
    }

    /// Visited sensors with a battery below 10 %: (address, battery).
    pub fn battery_list(&self) -> Vec<(String, f64)> {
        self.world
            .sensors()
            .iter()
            .enumerate()
            .filter(|(i, s)| self.plan.flight.was_read(*i) && s.low_battery())
            .map(|(_, s)| (s.location.clone(), s.battery))
            .collect()
    }
}

/// Checks that `start` is a usable start for `world`, with a clear message.
pub fn check_start(world: &World, start: Point) -> Result<(), Error> {
    if !start.is_finite() || !world.area().contains_strictly(start) {
        let a = world.area().bbox();
        return Err(Error::Usage(format!(
            "start ({}, {}) is not strictly inside the confinement area (latitude {}..{}, longitude {}..{})",
            start.y, start.x, a.min_y, a.max_y, a.min_x, a.max_x
        )));
    }
    if let Some(z) = world.zones().iter().find(|z| z.polygon.contains_closed(start)) {
        return Err(Error::Usage(format!(
            "start ({}, {}) is inside the no-fly zone {}",
            start.y, start.x, z.name
        )));
    }
    Ok(())
}

/// Loads, plans, renders and checks one job.
pub fn run(source: &dyn DataSource, job: Job) -> Result<Outcome, Error> {
    let day = load_day(source, job.date)?;
    let world = day.world;
    check_start(&world, job.start)?;
    let t0 = Instant::now();
    let plan = plan::plan(&world, job.start, &PlanConfig { seed: job.seed, effort: job.effort })
        .map_err(|e| match e {
            PlanError::Start(e) => Error::Usage(e.to_string()),
            other => Error::Usage(other.to_string()),
        })?;
    let plan_seconds = t0.elapsed().as_secs_f64();
    let mut plan = plan;
    let t1 = Instant::now();
    if job.bound == Strength::Strong {
        let read: Vec<usize> =
            (0..world.sensors().len()).filter(|&i| plan.flight.was_read(i)).collect();
        let strong = plan::bound::strongest(&world, job.start, &read);
        plan.lower_bound = Some(plan.lower_bound.map_or(strong, |b| b.max(strong)));
    }
    let bound_seconds =
        if job.bound == Strength::Strong { t1.elapsed().as_secs_f64() } else { 0.0 };
    let mut flightpath = Vec::new();
    let mut readings = Vec::new();
    report::write_flightpath(&mut flightpath, &plan.flight, &world)
        .and_then(|()| report::write_readings(&mut readings, &plan.flight, &world))
        .map_err(|e| Error::IllegalFlight(format!("rendering failed: {e}")))?;
    let report = check::check_files(
        std::str::from_utf8(&flightpath).unwrap_or_default(),
        Some(std::str::from_utf8(&readings).unwrap_or_default()),
        &world,
        job.start,
    );
    // A broken rule is our bug: nothing is written. Bad data (a visited
    // sensor with a good battery but no usable reading, which the spec's
    // marker table cannot colour) is the day's, not the flight's: the
    // flight is written and the caller warns (see `Outcome::no_reading`).
    if let Some(first) = report.violations.first() {
        return Err(Error::IllegalFlight(first.to_string()));
    }
    Ok(Outcome {
        job,
        world,
        notes: day.notes,
        plan,
        flightpath,
        readings,
        report,
        plan_seconds,
        bound_seconds,
    })
}

/// Writes `bytes` to `dir/name` atomically: a temporary file in the same
/// directory, flushed, then renamed over the target. On error the target is
/// untouched and the temporary file removed.
pub fn write_atomically(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), Error> {
    let target = dir.join(name);
    let fail = |source: std::io::Error| Error::Write { path: target.display().to_string(), source };
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(fail)?;
    tmp.write_all(bytes).map_err(fail)?;
    // Temporary files are private (0600); reports are ordinary files.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file().set_permissions(std::fs::Permissions::from_mode(0o644)).map_err(fail)?;
    }
    tmp.as_file().sync_all().map_err(fail)?;
    tmp.persist(&target).map_err(|e| fail(e.error))?;
    Ok(())
}

/// Writes both reports of `outcome` into `dir`; returns the file names.
pub fn write_reports(dir: &Path, outcome: &Outcome) -> Result<[String; 2], Error> {
    let fp = report::flightpath_name(outcome.job.date);
    let rd = report::readings_name(outcome.job.date);
    write_atomically(dir, &fp, &outcome.flightpath)?;
    write_atomically(dir, &rd, &outcome.readings)?;
    Ok([fp, rd])
}
