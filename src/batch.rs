//! Many flights at once: every (day, start) pair of a date range, planned in
//! parallel with rayon, each re-checked by the referee, summarised in one
//! table or JSON object.
//!
//! With a [`Shard`] it plans only that share of the pairs (see
//! [`crate::shard`]); with `resume` it takes a pair whose reports are
//! already written and pass the referee from disk ([`job::finished`])
//! instead of planning it again.
//!
//! The summary's statistics are computed by [`Summary::from_rows`], which is
//! pure and unit-tested (and also rebuilds a sharded batch's summary in
//! `merge`); this module decides nothing about printing beyond the
//! summary's own text and JSON forms.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use chrono::NaiveDate;
use rayon::prelude::*;

use crate::error::Error;
use crate::geometry::Point;
use crate::job::{self, Job};
use crate::plan::Effort;
use crate::shard::{self, Shard};
use crate::source::DataSource;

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

/// The result of one (day, start) pair.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The day.
    pub date: NaiveDate,
    /// The start.
    pub start: Point,
    /// Moves flown (0 if no flight was planned).
    pub moves: usize,
    /// The proven lower bound, if known.
    pub lower_bound: Option<usize>,
    /// Sensors read.
    pub sensors_read: usize,
    /// Sensors of the day.
    pub sensors: usize,
    /// Passed every rule of the referee.
    pub legal: bool,
    /// Read every sensor and returned.
    pub complete: bool,
    /// Seconds spent planning.
    pub plan_seconds: f64,
    /// Seconds spent on the strong lower bound (0 with the pairwise one).
    pub bound_seconds: f64,
    /// Why the pair failed, if it did.
    pub failure: Option<String>,
    /// Visited sensors with a low battery: (address, battery %).
    pub low_battery: Vec<(String, f64)>,
    /// Flight length in metres (see `stats`; 0 if no flight was planned).
    pub metres: f64,
    /// Estimated flight time in seconds at the batch's speed.
    pub duration_seconds: f64,
}

/// Figures over all rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Every row, in (date, start) order.
    pub rows: Vec<Row>,
    /// Number of pairs.
    pub flights: usize,
    /// Pairs whose flight passed the referee.
    pub legal: usize,
    /// Pairs whose flight read everything and returned.
    pub complete: usize,
    /// Mean moves over planned flights.
    pub mean_moves: f64,
    /// Median moves (mean of the two middle values for an even count).
    pub median_moves: f64,
    /// 95th percentile of moves (nearest rank).
    pub p95_moves: usize,
    /// Most moves.
    pub max_moves: usize,
    /// Mean lower bound over planned flights.
    pub mean_lower_bound: f64,
    /// Mean of (moves − lower bound).
    pub mean_gap: f64,
    /// Mean planning time per flight.
    pub mean_plan_seconds: f64,
    /// Median planning time per flight.
    pub median_plan_seconds: f64,
    /// Longest planning time.
    pub max_plan_seconds: f64,
    /// Mean time per flight spent on the strong lower bound (0 without it).
    pub mean_bound_seconds: f64,
    /// Flights whose lower bound exceeds their moves (a broken proof; 0).
    pub bound_above_moves: usize,
    /// Wall-clock time of the whole batch.
    pub wall_seconds: f64,
}

/// The median of sorted values (the mean of the middle two for an even
/// count; 0 for none).
pub(crate) fn median(sorted: &[f64]) -> f64 {
    match sorted.len() {
        0 => 0.0,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

/// The 95th percentile of sorted values, by nearest rank (0 for none).
pub(crate) fn p95(sorted: &[usize]) -> usize {
    if sorted.is_empty() {
        0
    } else {
        let rank = (0.95 * sorted.len() as f64).ceil() as usize;
        sorted[rank.clamp(1, sorted.len()) - 1]
    }
}

impl Summary {
    /// Computes the figures over `rows`. Move statistics cover only pairs
    /// that produced a flight.
    pub fn from_rows(rows: Vec<Row>, wall_seconds: f64) -> Summary {
        let planned: Vec<&Row> = rows.iter().filter(|r| r.moves > 0).collect();
        let mut moves: Vec<usize> = planned.iter().map(|r| r.moves).collect();
        moves.sort_unstable();
        let movesf: Vec<f64> = moves.iter().map(|&m| m as f64).collect();
        let n = planned.len().max(1) as f64;
        let p95 = p95(&moves);
        let bounds: Vec<(usize, usize)> =
            planned.iter().filter_map(|r| r.lower_bound.map(|b| (r.moves, b))).collect();
        let nb = bounds.len().max(1) as f64;
        let mut times: Vec<f64> = planned.iter().map(|r| r.plan_seconds).collect();
        times.sort_by(f64::total_cmp);
        Summary {
            flights: rows.len(),
            legal: rows.iter().filter(|r| r.legal).count(),
            complete: rows.iter().filter(|r| r.complete).count(),
            mean_moves: movesf.iter().sum::<f64>() / n,
            median_moves: median(&movesf),
            p95_moves: p95,
            max_moves: moves.last().copied().unwrap_or(0),
            mean_lower_bound: bounds.iter().map(|&(_, b)| b as f64).sum::<f64>() / nb,
            mean_gap: bounds.iter().map(|&(m, b)| m as f64 - b as f64).sum::<f64>() / nb,
            mean_plan_seconds: times.iter().sum::<f64>() / n,
            median_plan_seconds: median(&times),
            max_plan_seconds: times.last().copied().unwrap_or(0.0),
            mean_bound_seconds: planned.iter().map(|r| r.bound_seconds).sum::<f64>() / n,
            bound_above_moves: bounds.iter().filter(|&&(m, b)| b > m).count(),
            wall_seconds,
            rows,
        }
    }

    /// True when every flight is legal and complete.
    pub fn all_good(&self) -> bool {
        self.flights > 0 && self.legal == self.flights && self.complete == self.flights
    }

    /// The rows that failed.
    pub fn failures(&self) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(|r| !(r.legal && r.complete))
    }

    /// The summary as one JSON object.
    pub fn to_json(&self) -> serde_json::Value {
        let failures: Vec<serde_json::Value> = self
            .failures()
            .map(|r| {
                serde_json::json!({
                    "date": r.date.to_string(),
                    "start": format!("{},{}", r.start.y, r.start.x),
                    "reason": r.failure.clone().unwrap_or_default(),
                })
            })
            .collect();
        let planned = || self.rows.iter().filter(|r| r.moves > 0);
        let per_flight: Vec<serde_json::Value> = self
            .rows
            .iter()
            .map(|r| {
                serde_json::json!({
                    "date": r.date.to_string(),
                    "start": shard::start_text(r.start),
                    "moves": r.moves,
                    "lower_bound": r.lower_bound,
                    "gap": r.lower_bound.map(|b| r.moves as i64 - b as i64),
                    "sensors_read": r.sensors_read,
                    "sensors": r.sensors,
                    "legal": r.legal,
                    "complete": r.complete,
                    "failure": r.failure,
                    "plan_seconds": r.plan_seconds,
                    "bound_seconds": r.bound_seconds,
                    "metres": r.metres,
                    "duration_seconds": r.duration_seconds,
                    "low_battery": r.low_battery.iter()
                        .map(|(l, b)| serde_json::json!({"location": l, "battery": b}))
                        .collect::<Vec<_>>(),
                })
            })
            .collect();
        serde_json::json!({
            "flights": self.flights,
            "legal": self.legal,
            "complete": self.complete,
            "mean_moves": self.mean_moves,
            "median_moves": self.median_moves,
            "p95_moves": self.p95_moves,
            "max_moves": self.max_moves,
            "mean_lower_bound": self.mean_lower_bound,
            "mean_gap": self.mean_gap,
            "mean_plan_seconds": self.mean_plan_seconds,
            "median_plan_seconds": self.median_plan_seconds,
            "max_plan_seconds": self.max_plan_seconds,
            "mean_bound_seconds": self.mean_bound_seconds,
            "bound_above_moves": self.bound_above_moves,
            "wall_seconds": self.wall_seconds,
            "mean_metres": crate::stats::mean(planned().map(|r| r.metres)),
            "mean_duration_seconds": crate::stats::mean(planned().map(|r| r.duration_seconds)),
            "failures": failures,
            "per_flight": per_flight,
        })
    }

    /// The summary as a small human-readable table.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "flights            {}", self.flights);
        let _ = writeln!(s, "legal              {}", self.legal);
        let _ = writeln!(s, "complete           {}", self.complete);
        let _ = writeln!(
            s,
            "moves              mean {:.2}  median {}  p95 {}  max {}",
            self.mean_moves, self.median_moves, self.p95_moves, self.max_moves
        );
        let _ = writeln!(
            s,
            "lower bound        mean {:.2}  (mean gap {:.2} moves)",
            self.mean_lower_bound, self.mean_gap
        );
        let _ = writeln!(
            s,
            "planning time      mean {:.3} s  median {:.3} s  max {:.3} s",
            self.mean_plan_seconds, self.median_plan_seconds, self.max_plan_seconds
        );
        if self.mean_bound_seconds > 0.0 {
            let _ = writeln!(s, "bound time         mean {:.3} s", self.mean_bound_seconds);
        }
        if self.bound_above_moves > 0 {
            let _ = writeln!(s, "BOUND ABOVE MOVES  {} flights (a bug)", self.bound_above_moves);
        }
        let _ = writeln!(s, "wall time          {:.1} s", self.wall_seconds);
        let failures: Vec<&Row> = self.failures().collect();
        if !failures.is_empty() {
            let _ = writeln!(s, "failures           {}", failures.len());
            for r in failures {
                let _ = writeln!(
                    s,
                    "  {} from ({}, {}): {}",
                    r.date,
                    r.start.y,
                    r.start.x,
                    r.failure.as_deref().unwrap_or("failed")
                );
            }
        }
        s
    }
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
            job::remove_stale_temporaries(dir, set);
        }
    }
    let bar = if cfg.progress {
        let bar = indicatif::ProgressBar::new(pairs.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} flights ({eta} left)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cfg.jobs)
        .build()
        .map_err(|e| Error::Usage(format!("cannot start {} worker threads: {e}", cfg.jobs)))?;
    let planned = AtomicUsize::new(0);
    let resumed = AtomicUsize::new(0);
    let stop = cfg.stop_after.unwrap_or(usize::MAX);
    let t0 = Instant::now();
    let rows: Vec<Option<Row>> = pool.install(|| {
        pairs
            .par_iter()
            .map(|&(date, start)| {
                if planned.load(Ordering::SeqCst) >= stop {
                    return None;
                }
                let job = Job { date, start, seed: cfg.seed, effort: cfg.effort, bound: cfg.bound };
                let out = cfg.out.as_ref().map(|o| out_dir(o, start, many));
                let done = match &out {
                    Some(dir) if cfg.resume => {
                        let names = output_names(date, cfg.export, cfg.render);
                        job::finished(source, job, dir, &names[2..])
                    }
                    _ => None,
                };
                let row = match done {
                    Some(outcome) => {
                        resumed.fetch_add(1, Ordering::SeqCst);
                        row_of(&outcome, cfg.speed)
                    }
                    None => {
                        let row = flight_row(source, job, out, cfg.export, cfg.speed, cfg.render);
                        planned.fetch_add(1, Ordering::SeqCst);
                        row
                    }
                };
                bar.inc(1);
                Some(row)
            })
            .collect()
    });
    bar.finish_and_clear();
    let Some(rows) = rows.into_iter().collect::<Option<Vec<Row>>>() else {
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
    let stats = crate::stats::FlightStats::of_outcome(outcome, speed);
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

fn flight_row(
    source: &dyn DataSource,
    job: Job,
    out: Option<PathBuf>,
    export: Option<crate::export::Format>,
    speed: f64,
    render: bool,
) -> Row {
    let outcome = match job::run(source, job) {
        Ok(outcome) => outcome,
        Err(e) => {
            return Row {
                date: job.date,
                start: job.start,
                moves: 0,
                lower_bound: None,
                sensors_read: 0,
                sensors: 0,
                legal: false,
                complete: false,
                plan_seconds: 0.0,
                bound_seconds: 0.0,
                failure: Some(e.to_string()),
                low_battery: Vec::new(),
                metres: 0.0,
                duration_seconds: 0.0,
            }
        }
    };
    let mut row = row_of(&outcome, speed);
    if let Some(dir) = out {
        if let Err(e) = job::write_reports(&dir, &outcome).and_then(|_| {
            export
                .map_or(Ok(()), |f| crate::export::write_beside(&dir, &outcome, f, speed).map(drop))
        }) {
            row.failure = Some(e.to_string());
            row.legal = false;
        } else if let Err(e) = render.then(|| crate::render::write_map(&dir, &outcome)).transpose()
        {
            row.failure = Some(e.to_string());
            row.legal = false;
        }
    }
    row
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(day: u32, moves: usize, bound: usize, secs: f64, ok: bool) -> Row {
        Row {
            date: NaiveDate::from_ymd_opt(2020, 1, day).unwrap(),
            start: Point::new(-3.1884, 55.9444),
            moves,
            lower_bound: Some(bound),
            sensors_read: if ok { 33 } else { 30 },
            sensors: 33,
            legal: true,
            complete: ok,
            plan_seconds: secs,
            bound_seconds: 0.0,
            failure: (!ok).then(|| "read 30 of 33 sensors".to_string()),
            low_battery: vec![],
            metres: moves as f64 * 25.0,
            duration_seconds: moves as f64 * 5.0,
        }
    }

    #[test]
    fn summary_figures_match_a_hand_computed_case() {
        // Moves 70, 72, 75, 80 and 90; bounds 65, 66, 70, 70 and 80.
        let rows = vec![
            row(1, 72, 66, 0.2, true),
            row(2, 90, 80, 0.5, false),
            row(3, 70, 65, 0.1, true),
            row(4, 80, 70, 0.4, true),
            row(5, 75, 70, 0.3, true),
        ];
        let s = Summary::from_rows(rows, 2.5);
        assert_eq!(s.flights, 5);
        assert_eq!(s.legal, 5);
        assert_eq!(s.complete, 4);
        assert!((s.mean_moves - 77.4).abs() < 1e-12); // 387 / 5
        assert_eq!(s.median_moves, 75.0);
        assert_eq!(s.p95_moves, 90); // rank ceil(4.75) = 5
        assert_eq!(s.max_moves, 90);
        assert!((s.mean_lower_bound - 70.2).abs() < 1e-12); // 351 / 5
        assert!((s.mean_gap - 7.2).abs() < 1e-12); // 36 / 5
        assert!((s.mean_plan_seconds - 0.3).abs() < 1e-12);
        assert_eq!(s.median_plan_seconds, 0.3);
        assert_eq!(s.max_plan_seconds, 0.5);
        assert!(!s.all_good());
        let j = s.to_json();
        assert_eq!(j["failures"].as_array().unwrap().len(), 1);
        assert_eq!(j["failures"][0]["date"], "2020-01-02");
        assert_eq!(j["failures"][0]["reason"], "read 30 of 33 sensors");
    }

    #[test]
    fn even_counts_take_the_mean_of_the_middle_pair() {
        let rows = vec![row(1, 70, 60, 0.1, true), row(2, 75, 60, 0.3, true)];
        let s = Summary::from_rows(rows, 1.0);
        assert_eq!(s.median_moves, 72.5);
        assert_eq!(s.p95_moves, 75);
        assert!(s.all_good());
    }
}
