//! Many flights at once: every (day, start) pair of a date range, planned in
//! parallel with rayon, each re-checked by the referee, summarised in one
//! table or JSON object.
//!
//! With a [`Shard`] it plans only that share of the pairs (see
//! `run::shard`); with `resume` it takes a pair whose reports are
//! already written and pass the referee from disk ([`job::finished`])
//! instead of planning it again.
//!
//! Each pair gives a [`Row`]; the figures over them are
//! [`Summary::from_rows`] (`run::summary`, pure, also used by `merge`).
//! This module does not parse command lines or print.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use chrono::NaiveDate;
use rayon::prelude::*;

use super::files::remove_stale_temporaries;
use super::job::{self, Job};
use super::progress;
use super::shard::{self, Shard};
use super::summary::{Row, Summary};
use crate::error::Error;
use crate::geometry::Point;
use crate::plan::Effort;
use crate::plan::Plan;
use crate::source::{load_day, DataSource, Day};

/// What to run.
#[derive(Clone, Debug)]
pub struct BatchConfig {
    /// The days to fly (see [`dates`] for a range).
    pub dates: Vec<NaiveDate>,
    /// The starts; every day is flown from each.
    pub starts: Vec<Point>,
    /// Planner seed.
    pub seed: u64,
    /// Planner effort.
    pub effort: Effort,
    /// Which lower bound each flight reports.
    pub bound: crate::plan::bound::Strength,
    /// Worker threads (0 = one per core).
    pub jobs: usize,
    /// Where to write every flight's reports, if anywhere.
    pub out: Option<PathBuf>,
    /// Show a progress bar (only sensible on a terminal).
    pub progress: bool,
    /// Also export every flight in this format beside its reports (only
    /// when `out` is set).
    pub export: Option<crate::export::Format>,
    /// Cruise speed for the duration estimate, in m/s.
    pub speed: f64,
    /// Also draw every flight's map as `map-DD-MM-YYYY.png` beside its
    /// reports (only when `out` is set).
    pub render: bool,
    /// Plan only this share of the pairs ([`shard::members`]).
    pub shard: Option<Shard>,
    /// Take pairs whose outputs are already in `out` and pass the referee
    /// from there instead of planning them (only when `out` is set).
    pub resume: bool,
    /// A test hook: stop (as if killed, with an error and no summary) once
    /// this many flights have been planned and written in this run.
    pub stop_after: Option<usize>,
}

/// Every date from `from` to `to`, inclusive.
pub fn dates(from: NaiveDate, to: NaiveDate) -> Vec<NaiveDate> {
    from.iter_days().take_while(|d| *d <= to).collect()
}

/// Where the reports of one pair go inside `out`: directly when there is
/// one start, else a sub-directory per start.
fn out_dir(out: &std::path::Path, start: Point, many: bool) -> PathBuf {
    if many {
        out.join(format!("start_{}_{}", start.y, start.x))
    } else {
        out.to_path_buf()
    }
}

/// Runs the batch: every pair, or the pairs of `cfg.shard`, in the order
/// the batch enumerates them. Returns the summary and how many pairs were
/// taken from disk (`cfg.resume`).
pub fn run(source: &dyn DataSource, cfg: &BatchConfig) -> Result<(Summary, usize), Error> {
    run_with_archive(source, cfg, None)
}

/// [`run`], adding every planned and written flight to the readings
/// archive at `archive` as it goes (`batch --archive`; a resumed flight
/// is added too, so a rerun completes the archive). Only with `cfg.out`
/// and one start; a flight that cannot be archived is a failed row.
pub fn run_with_archive(
    source: &dyn DataSource,
    cfg: &BatchConfig,
    archive: Option<&std::path::Path>,
) -> Result<(Summary, usize), Error> {
    if archive.is_some() && (cfg.out.is_none() || cfg.starts.len() > 1) {
        return Err(Error::Usage(
            "--archive needs --out and one start (the archive holds one flight a day)".into(),
        ));
    }
    if cfg.starts.is_empty() {
        return Err(Error::Usage("no start positions given".into()));
    }
    if cfg.dates.is_empty() {
        return Err(Error::Usage("no days to fly".into()));
    }
    let days = &cfg.dates;
    let mut pairs: Vec<(NaiveDate, Point)> =
        days.iter().flat_map(|&d| cfg.starts.iter().map(move |&s| (d, s))).collect();
    if let Some(shard) = cfg.shard {
        let keys = shard::pair_keys(days, cfg.starts.len());
        pairs = shard::members(&keys, shard).into_iter().map(|i| pairs[i]).collect();
    }
    let many = cfg.starts.len() > 1;
    if let Some(out) = &cfg.out {
        for &s in &cfg.starts {
            let dir = out_dir(out, s, many);
            std::fs::create_dir_all(&dir)
                .map_err(|source| Error::Write { path: dir.display().to_string(), source })?;
        }
    }
    if let (Some(out), true) = (&cfg.out, cfg.resume) {
        // What a killed run of this shard left half-written.
        let mut names: std::collections::HashMap<PathBuf, std::collections::HashSet<String>> =
            Default::default();
        for &(date, start) in &pairs {
            let set = names.entry(out_dir(out, start, many)).or_default();
            set.extend(output_names(date, cfg.export, cfg.render));
        }
        for (dir, set) in &names {
            remove_stale_temporaries(dir, set);
        }
    }
    let bar = progress::bar(pairs.len() as u64, "flights ({eta} left)", cfg.progress);
    let pool = progress::pool(cfg.jobs)?;
    let planned = AtomicUsize::new(0);
    let resumed = AtomicUsize::new(0);
    let stop = cfg.stop_after.unwrap_or(usize::MAX);
    let t0 = Instant::now();
    let job_of =
        |date, start| Job { date, start, seed: cfg.seed, effort: cfg.effort, bound: cfg.bound };
    let out_of = |start| cfg.out.as_ref().map(|o| out_dir(o, start, many));
    // First every pair's day, or its finished outputs when resuming.
    let slots: Vec<Slot> = pool.install(|| {
        pairs
            .par_iter()
            .map(|&(date, start)| {
                let job = job_of(date, start);
                let done = match out_of(start) {
                    Some(dir) if cfg.resume => {
                        let names = output_names(date, cfg.export, cfg.render);
                        job::finished(source, job, &dir, &names[2..])
                    }
                    _ => None,
                };
                if let Some(outcome) = done {
                    resumed.fetch_add(1, Ordering::SeqCst);
                    bar.inc(1);
                    let mut row = row_of(&outcome, cfg.speed);
                    archive_flight(archive, &outcome, &mut row);
                    return Slot::Done(Box::new(row));
                }
                match load_day(source, date) {
                    Ok(day) => Slot::Load(Box::new(day)),
                    Err(e) => {
                        bar.inc(1);
                        Slot::Done(Box::new(Row::failed(date, start, e.to_string())))
                    }
                }
            })
            .collect()
    });
    // Days that are the same ground from the same start fly the same
    // flight (`job::run_day`): the first of each kind is planned, the
    // others fly its plan.
    let mut days: Vec<Option<Day>> = Vec::with_capacity(slots.len());
    let mut rows: Vec<Option<Row>> = Vec::with_capacity(slots.len());
    for slot in slots {
        match slot {
            Slot::Done(row) => {
                days.push(None);
                rows.push(Some(*row));
            }
            Slot::Load(day) => {
                days.push(Some(*day));
                rows.push(None);
            }
        }
    }
    let mut first_of: Vec<Option<usize>> = vec![None; days.len()];
    let mut kinds: std::collections::HashMap<Vec<u64>, Vec<usize>> = Default::default();
    for i in 0..days.len() {
        let Some(day) = &days[i] else { continue };
        let reps = kinds.entry(ground_key(&day.world, pairs[i].1)).or_default();
        let same = |&&r: &&usize| {
            days[r].as_ref().is_some_and(|d| d.world.same_ground(&day.world))
                && pairs[r].1 == pairs[i].1
        };
        match reps.iter().find(same) {
            Some(&r) => first_of[i] = Some(r),
            None => reps.push(i),
        }
    }
    let fly = |i: usize, day: Day, reuse: Option<&Plan>| -> Flown {
        if planned.load(Ordering::SeqCst) >= stop {
            return None;
        }
        let (date, start) = pairs[i];
        let job = job_of(date, start);
        let flown = flight_row(day, job, reuse, out_of(start), cfg, archive);
        planned.fetch_add(1, Ordering::SeqCst);
        bar.inc(1);
        Some(flown)
    };
    let firsts: Vec<(usize, Day)> = (0..days.len())
        .filter(|&i| first_of[i].is_none())
        .filter_map(|i| days[i].take().map(|d| (i, d)))
        .collect();
    let planned_first: Vec<(usize, Flown)> =
        pool.install(|| firsts.into_par_iter().map(|(i, day)| (i, fly(i, day, None))).collect());
    let mut plans: Vec<Option<Plan>> = vec![None; days.len()];
    let mut stopped = false;
    for (i, flown) in planned_first {
        match flown {
            Some((row, plan)) => {
                rows[i] = Some(row);
                plans[i] = plan;
            }
            None => stopped = true,
        }
    }
    let rest: Vec<(usize, Day)> =
        (0..days.len()).filter_map(|i| days[i].take().map(|d| (i, d))).collect();
    let reused: Vec<(usize, Flown)> = pool.install(|| {
        rest.into_par_iter()
            .map(|(i, day)| {
                let plan = first_of[i].and_then(|r| plans[r].as_ref());
                (i, fly(i, day, plan))
            })
            .collect()
    });
    for (i, flown) in reused {
        match flown {
            Some((row, _)) => rows[i] = Some(row),
            None => stopped = true,
        }
    }
    let rows = if stopped { None } else { rows.into_iter().collect::<Option<Vec<Row>>>() };
    bar.finish_and_clear();
    let Some(rows) = rows else {
        return Err(Error::Usage(format!(
            "stopped after {} planned flights, as AQMAPS_STOP_AFTER (a test hook) asks; \
             no summary written (rerun with --resume)",
            planned.load(Ordering::SeqCst)
        )));
    };
    Ok((Summary::from_rows(rows, t0.elapsed().as_secs_f64()), resumed.load(Ordering::SeqCst)))
}

/// The files a pair writes: its two reports, then its export and map if
/// asked for.
fn output_names(
    date: NaiveDate,
    export: Option<crate::export::Format>,
    render: bool,
) -> Vec<String> {
    let mut names = vec![crate::report::flightpath_name(date), crate::report::readings_name(date)];
    names.extend(export.map(|f| f.file_name(date)));
    if render {
        names.push(crate::render::map_name(date));
    }
    names
}

/// The summary row of a planned (or resumed) flight, before writing.
fn row_of(outcome: &job::Outcome, speed: f64) -> Row {
    let stats = outcome.stats(speed);
    let mut row = Row {
        date: outcome.job.date,
        start: outcome.job.start,
        moves: outcome.report.moves,
        lower_bound: outcome.plan.lower_bound,
        sensors_read: outcome.report.sensors_read,
        sensors: outcome.report.sensors_total,
        legal: outcome.report.legal(),
        complete: outcome.report.complete(),
        plan_seconds: outcome.plan_seconds,
        bound_seconds: outcome.bound_seconds,
        failure: None,
        low_battery: outcome.battery_list(),
        metres: stats.metres,
        duration_seconds: stats.seconds,
        reused: false,
    };
    let mut reasons: Vec<String> = outcome
        .no_reading()
        .iter()
        .map(|(loc, _, reading)| {
            format!("bad data: sensor {loc} was read but gave no reading ({reading:?})")
        })
        .collect();
    if row.sensors_read < row.sensors {
        reasons.push(format!("read {} of {} sensors", row.sensors_read, row.sensors));
    }
    if !outcome.report.returned {
        reasons.push("did not return to the start".into());
    }
    if !reasons.is_empty() {
        row.failure = Some(reasons.join("; "));
    }
    row
}

/// Adds a written flight to the archive, if there is one; a failure fails
/// the row.
fn archive_flight(archive: Option<&std::path::Path>, outcome: &job::Outcome, row: &mut Row) {
    let Some(path) = archive else { return };
    let added = crate::archive::add_flight(
        path,
        outcome.job.date,
        &outcome.world,
        &outcome.flightpath,
        &outcome.readings,
    );
    if let Err(e) = added {
        row.failure = Some(e.to_string());
        row.legal = false;
    }
}

/// Flies one pair on its loaded day (planned, or with `reuse` the plan of
/// an earlier day of the same ground), writes its outputs and archives it;
/// returns its row and the plan, for the days that reuse it.
fn flight_row(
    day: Day,
    job: Job,
    reuse: Option<&Plan>,
    out: Option<PathBuf>,
    cfg: &BatchConfig,
    archive: Option<&std::path::Path>,
) -> (Row, Option<Plan>) {
    let outcome = match job::run_day(day, job, reuse) {
        Ok(outcome) => outcome,
        Err(e) => return (Row::failed(job.date, job.start, e.to_string()), None),
    };
    let mut row = row_of(&outcome, cfg.speed);
    row.reused = reuse.is_some();
    if let Some(dir) = out {
        let speed = cfg.speed;
        if let Err(e) = job::write_reports(&dir, &outcome).and_then(|_| {
            cfg.export.map_or(Ok(()), |f| job::write_export(&dir, &outcome, f, speed).map(drop))
        }) {
            row.failure = Some(e.to_string());
            row.legal = false;
        } else if let Err(e) = cfg.render.then(|| job::write_map(&dir, &outcome)).transpose() {
            row.failure = Some(e.to_string());
            row.legal = false;
        } else {
            archive_flight(archive, &outcome, &mut row);
        }
    }
    (row, Some(outcome.plan))
}

/// A pair before it is flown: done (resumed from disk, or its day would not
/// load), or its day, loaded.
enum Slot {
    Done(Box<Row>),
    Load(Box<Day>),
}

/// A pair flown: its row and its plan (for the days that reuse it); `None`
/// when the batch stopped first (the `AQMAPS_STOP_AFTER` test hook).
type Flown = Option<(Row, Option<Plan>)>;

/// The start and every sensor's position, as bits: days with different
/// keys are different ground (equal keys are then compared whole, with
/// [`crate::world::World::same_ground`]).
fn ground_key(world: &crate::world::World, start: Point) -> Vec<u64> {
    let mut key = vec![start.x.to_bits(), start.y.to_bits()];
    for s in world.sensors() {
        key.extend([s.position.x.to_bits(), s.position.y.to_bits()]);
    }
    key
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sample world, except that 2020-01-02 lists 2020-01-01's sensors
    /// (same positions, in the same order) with other readings and
    /// batteries: the same ground on two days.
    struct Repeating(crate::source::SampleSource);

    impl DataSource for Repeating {
        fn locate(&self, path: &str) -> String {
            self.0.locate(path)
        }

        fn fetch(&self, path: &str) -> Result<Vec<u8>, Error> {
            if path != "maps/2020/01/02/air-quality-data.json" {
                return self.0.fetch(path);
            }
            let first = self.0.fetch("maps/2020/01/01/air-quality-data.json")?;
            let mut records: serde_json::Value = serde_json::from_slice(&first).unwrap();
            for (k, r) in records.as_array_mut().unwrap().iter_mut().enumerate() {
                r["reading"] = serde_json::json!(format!("{}.5", (k * 37) % 250));
                r["battery"] = serde_json::json!(if k % 7 == 0 { 5.0 } else { 60.0 + k as f64 });
            }
            Ok(serde_json::to_vec(&records).unwrap())
        }
    }

    #[test]
    fn days_of_the_same_ground_fly_one_plan_and_write_what_planning_each_writes() {
        let tmp = tempfile::tempdir().unwrap();
        let src = Repeating(crate::source::SampleSource::new());
        let start = Point::new(-3.188396, 55.944425);
        let from = NaiveDate::from_ymd_opt(2020, 1, 1).unwrap();
        let cfg = BatchConfig {
            dates: dates(from, NaiveDate::from_ymd_opt(2020, 1, 3).unwrap()),
            starts: vec![start],
            seed: 5678,
            effort: Effort::Fast,
            bound: crate::plan::bound::Strength::Pairwise,
            jobs: 2,
            out: Some(tmp.path().to_path_buf()),
            progress: false,
            export: None,
            speed: 5.0,
            render: false,
            shard: None,
            resume: false,
            stop_after: None,
        };
        let (summary, _) = run(&src, &cfg).unwrap();
        assert!(summary.all_good(), "{}", summary.to_text());
        let reused: Vec<bool> = summary.rows.iter().map(|r| r.reused).collect();
        assert_eq!(reused, [false, true, false]);
        assert_eq!(summary.reused_plans, 1);
        assert_eq!(summary.rows[1].plan_seconds, 0.0);
        // Each day's files are what planning that day on its own writes:
        // the same flight, with the second day's own readings and markers.
        for &date in &cfg.dates {
            let job = Job { date, start, seed: 5678, effort: Effort::Fast, bound: cfg.bound };
            let alone = job::run(&src, job).unwrap();
            let read = |name: String| std::fs::read(tmp.path().join(name)).unwrap();
            assert_eq!(read(crate::report::flightpath_name(date)), alone.flightpath, "{date}");
            assert_eq!(read(crate::report::readings_name(date)), alone.readings, "{date}");
        }
        let days: Vec<Vec<u8>> = ["01-01-2020", "02-01-2020"]
            .iter()
            .map(|d| std::fs::read(tmp.path().join(format!("readings-{d}.geojson"))).unwrap())
            .collect();
        assert_ne!(days[0], days[1], "the second day's markers are its own");
    }

    #[test]
    fn flights_are_archived_as_they_are_written() {
        let tmp = tempfile::tempdir().unwrap();
        let from = NaiveDate::from_ymd_opt(2020, 4, 1).unwrap();
        let cfg = BatchConfig {
            dates: dates(from, NaiveDate::from_ymd_opt(2020, 4, 4).unwrap()),
            starts: vec![Point::new(-3.188396, 55.944425)],
            seed: 1,
            effort: Effort::Fast,
            bound: crate::plan::bound::Strength::Pairwise,
            jobs: 2,
            out: Some(tmp.path().join("out")),
            progress: false,
            export: None,
            speed: 5.0,
            render: false,
            shard: None,
            resume: false,
            stop_after: None,
        };
        let archive = tmp.path().join("a.gpkg");
        let src = crate::source::SampleSource::new();
        let (summary, _) = run_with_archive(&src, &cfg, Some(&archive)).unwrap();
        assert!(summary.all_good());
        // The same as adding the written directory afterwards.
        let inputs = [crate::archive::classify(&tmp.path().join("out")).unwrap()];
        let ctx = crate::archive::Context { source: Some(&src), ..Default::default() };
        let days = crate::archive::ingest::load(&inputs, &ctx).unwrap();
        let after = tmp.path().join("after.gpkg");
        crate::archive::add(&after, &days, &Default::default()).unwrap();
        let dump = |p: &std::path::Path| {
            crate::archive::verify::dump(&crate::archive::Archive::open_read(p).unwrap()).unwrap()
        };
        assert_eq!(dump(&archive), dump(&after));
        assert_eq!(days.len(), 4);
        // Two starts cannot share one archive.
        let two = BatchConfig { starts: vec![cfg.starts[0], Point::new(-3.1878, 55.9444)], ..cfg };
        let e = run_with_archive(&src, &two, Some(&archive)).unwrap_err();
        assert!(e.to_string().contains("one start"), "{e}");
    }
}
