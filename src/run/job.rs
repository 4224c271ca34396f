//! One flight job, shared by `fly`, the team's command line and `batch`:
//! load a day, plan, render both reports into memory, check them with the
//! independent referee, and (separately) write them atomically, with the
//! mission file and the map when asked for.
//!
//! Nothing is written unless the check passed: a broken rule is an
//! internal error. Bad data (a good battery but no usable reading) is not:
//! such a flight is returned (it breaks no rule, but the referee's
//! "valid" counts bad data against it). [`finished`] is the way back for
//! `batch --resume`: the outcome of a flight already on disk, re-checked.
//! This module does not parse command lines or print.

use std::path::Path;
use std::time::Instant;

use chrono::NaiveDate;

use super::files::write_atomically;
use crate::check::{self, Report};
use crate::dayplan::Route;
use crate::error::Error;
use crate::export;
use crate::flight::FlightBuilder;
use crate::geometry::{Heading, Point};
use crate::plan::bound::Strength;
use crate::plan::{self, Effort, Plan, PlanConfig, PlanError};
use crate::render::{self, MapData, RenderOptions};
use crate::report;
use crate::source::{load_day, DataSource, Day};
use crate::stats::FlightStats;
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

    /// The flight's figures in metres and seconds at `speed_m_s`, with
    /// [`Outcome::battery_list`] as the batteries to replace.
    pub fn stats(&self, speed_m_s: f64) -> FlightStats {
        FlightStats::compute(&self.plan.flight, &self.world, self.battery_list(), speed_m_s)
    }

    /// The map of the flight: its readings file, with the day's batteries
    /// and readings, the move of every read and the lower bound.
    pub fn map(&self) -> Result<MapData, Error> {
        MapData::of_flight(
            &self.readings,
            self.job.date,
            &self.world,
            &self.plan.flight,
            self.plan.lower_bound,
        )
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
    run_day(load_day(source, job.date)?, job, None)
}

/// Plans, renders and checks one job on its loaded `day`. With `reuse`,
/// the plan of an earlier job whose day is the same ground
/// ([`World::same_ground`]) from the same start, seed and effort is flown
/// instead of planning again: the planner would make exactly that flight
/// (it reads nothing that differs), so only the rendering and the check,
/// which do read the day's names, batteries and readings, are done anew.
/// A reused plan reports no planning or bound time.
pub fn run_day(day: Day, job: Job, reuse: Option<&Plan>) -> Result<Outcome, Error> {
    let world = day.world;
    check_start(&world, job.start)?;
    let (plan, plan_seconds, bound_seconds) = match reuse {
        Some(plan) => (plan.clone(), 0.0, 0.0),
        None => {
            let t0 = Instant::now();
            let mut plan =
                plan::plan(&world, job.start, &PlanConfig { seed: job.seed, effort: job.effort })
                    .map_err(|e| match e {
                    PlanError::Start(e) => Error::Usage(e.to_string()),
                    other => Error::Usage(other.to_string()),
                })?;
            let plan_seconds = t0.elapsed().as_secs_f64();
            let bound_seconds = strengthen(&world, job, &mut plan);
            (plan, plan_seconds, bound_seconds)
        }
    };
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

/// Renders `flight` with the report writers and checks the two texts: the
/// whole-flight check run before anything is written.
pub fn check_flight(flight: &crate::flight::Flight, world: &World) -> Report {
    let mut flightpath = Vec::new();
    report::write_flightpath(&mut flightpath, flight, world)
        .expect("writing into memory cannot fail");
    let mut readings = Vec::new();
    report::write_readings(&mut readings, flight, world).expect("writing into memory cannot fail");
    let flightpath = String::from_utf8(flightpath).expect("the writers emit UTF-8");
    let readings = String::from_utf8(readings).expect("the writers emit UTF-8");
    check::check_files(&flightpath, Some(&readings), world, flight.start())
}

/// Writes both reports of `outcome` into `dir`; returns the file names.
pub fn write_reports(dir: &Path, outcome: &Outcome) -> Result<[String; 2], Error> {
    let fp = report::flightpath_name(outcome.job.date);
    let rd = report::readings_name(outcome.job.date);
    write_atomically(dir, &fp, &outcome.flightpath)?;
    write_atomically(dir, &rd, &outcome.readings)?;
    Ok([fp, rd])
}

/// Renders the flight of `outcome` in `format` with the default altitude
/// and waypoints and the given speed, and writes it atomically into `dir`
/// under [`export::Format::file_name`]; returns the file name. Used by
/// `fly --export` and `batch --export`, after the reports are written.
pub fn write_export(
    dir: &Path,
    outcome: &Outcome,
    format: export::Format,
    speed_m_s: f64,
) -> Result<String, Error> {
    let options = export::ExportOptions { speed_m_s, ..export::ExportOptions::default() };
    let route = Route::from_flight(&outcome.plan.flight);
    let bytes = export::render(format, &route, &outcome.world, outcome.job.date, &options)
        .map_err(|e| Error::IllegalFlight(format!("export failed: {e}")))?;
    let name = format.file_name(outcome.job.date);
    write_atomically(dir, &name, &bytes)?;
    Ok(name)
}

/// Draws the map of `outcome` as a PNG and writes it atomically into
/// `dir` as `map-DD-MM-YYYY.png`; returns the file name.
pub fn write_map(dir: &Path, outcome: &Outcome) -> Result<String, Error> {
    let map = outcome.map()?;
    let bytes = render::png(&render::svg(&map, &RenderOptions::default()), render::DEFAULT_WIDTH)?;
    let name = render::map_name(outcome.job.date);
    write_atomically(dir, &name, &bytes)?;
    Ok(name)
}

/// The outcome of a job whose reports are already in `dir` (and the files
/// named in `also`, e.g. an export or a map, exist beside them), for
/// `batch --resume`: `None` unless both reports pass the referee
/// ([`check::check_files`]) as legal and complete for the day and start,
/// and are byte for byte what this flight renders to. The flight is rebuilt
/// from the file's headings and reads by the same checked steps
/// ([`FlightBuilder`]) the planner's flight was made of, and the lower
/// bound is computed as [`plan::plan`] computes it (and strengthened as
/// [`run`] does when the job asks for the strong one), so the outcome gives
/// the same summary row as planning the job again (its `plan_seconds` is 0:
/// nothing was planned). Anything unreadable or different gives `None`:
/// the job is planned again.
pub fn finished(source: &dyn DataSource, job: Job, dir: &Path, also: &[String]) -> Option<Outcome> {
    let fp_name = report::flightpath_name(job.date);
    let rd_name = report::readings_name(job.date);
    if ![&fp_name, &rd_name].into_iter().chain(also).all(|n| dir.join(n).is_file()) {
        return None;
    }
    let flightpath = std::fs::read(dir.join(&fp_name)).ok()?;
    let readings = std::fs::read(dir.join(&rd_name)).ok()?;
    let day = load_day(source, job.date).ok()?;
    let world = day.world;
    check_start(&world, job.start).ok()?;
    let fp_text = std::str::from_utf8(&flightpath).ok()?;
    let report =
        check::check_files(fp_text, Some(std::str::from_utf8(&readings).ok()?), &world, job.start);
    if !(report.legal() && report.complete()) {
        return None;
    }
    let mut b = FlightBuilder::new(&world, job.start).ok()?;
    for line in fp_text.lines().filter(|l| !l.trim().is_empty()) {
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != 7 {
            return None;
        }
        let heading = Heading::new(fields[3].trim().parse().ok()?)?;
        let read = match fields[6].trim() {
            "null" => None,
            location => Some(world.sensor_index(location)?),
        };
        b.step(heading, read).ok()?;
    }
    let flight = b.finish();
    let (mut fp_again, mut rd_again) = (Vec::new(), Vec::new());
    report::write_flightpath(&mut fp_again, &flight, &world).ok()?;
    report::write_readings(&mut rd_again, &flight, &world).ok()?;
    if fp_again != flightpath || rd_again != readings {
        return None;
    }
    let read: Vec<usize> = (0..world.sensors().len()).filter(|&i| flight.was_read(i)).collect();
    let lower_bound = Some(plan::bound::lower_bound(&world, job.start, &read));
    let mut plan = Plan { flight, warnings: Vec::new(), lower_bound };
    let bound_seconds = strengthen(&world, job, &mut plan);
    Some(Outcome {
        job,
        world,
        notes: day.notes,
        plan,
        flightpath,
        readings,
        report,
        plan_seconds: 0.0,
        bound_seconds,
    })
}

/// With [`Strength::Strong`], raises the plan's lower bound to the
/// shared-read-point bound where that is stronger; returns the seconds it
/// took (0 for the pairwise bound, which the plan already carries).
fn strengthen(world: &World, job: Job, plan: &mut Plan) -> f64 {
    if job.bound != Strength::Strong {
        return 0.0;
    }
    let t = Instant::now();
    let read: Vec<usize> =
        (0..world.sensors().len()).filter(|&i| plan.flight.was_read(i)).collect();
    let strong = plan::bound::strongest(world, job.start, &read);
    plan.lower_bound = Some(plan.lower_bound.map_or(strong, |b| b.max(strong)));
    t.elapsed().as_secs_f64()
}
