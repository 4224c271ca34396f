//! The summaries of a batch, for both kinds: a flight batch's [`Row`] per
//! (day, start) pair and its [`Summary`], a world batch's [`WorldRow`] per
//! fleet day and its [`WorldSummary`], with the statistics both share
//! ([`median`], [`p95`], [`Spread`]) and their text and JSON forms.
//!
//! Everything here is pure: a summary is computed from its rows by
//! `from_rows`, whether the rows were just planned (`run::batch`,
//! `run::worlds`) or read back from shard summaries (`run::shard::merge`),
//! so a merged batch prints exactly what one unsharded run prints. This
//! module plans nothing, reads and writes no files, and knows nothing of
//! the command line.

use chrono::NaiveDate;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use crate::geometry::Point;

/// The median of sorted values (the mean of the middle two for an even
/// count; 0 for none).
pub fn median(sorted: &[f64]) -> f64 {
    match sorted.len() {
        0 => 0.0,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

/// The 95th percentile of sorted values, by nearest rank (0 for none).
pub fn p95(sorted: &[usize]) -> usize {
    if sorted.is_empty() {
        0
    } else {
        let rank = (0.95 * sorted.len() as f64).ceil() as usize;
        sorted[rank.clamp(1, sorted.len()) - 1]
    }
}

/// How a set of counts (moves) spreads: mean, median, 95th percentile and
/// maximum, each 0 for no values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// The mean.
    pub mean: f64,
    /// The median ([`median`]).
    pub median: f64,
    /// The 95th percentile ([`p95`]).
    pub p95: usize,
    /// The largest value.
    pub max: usize,
}

impl Spread {
    /// The spread of `values`.
    pub fn of(mut values: Vec<usize>) -> Spread {
        values.sort_unstable();
        let float: Vec<f64> = values.iter().map(|&v| v as f64).collect();
        Spread {
            mean: float.iter().sum::<f64>() / values.len().max(1) as f64,
            median: median(&float),
            p95: p95(&values),
            max: values.last().copied().unwrap_or(0),
        }
    }
}

/// Mean, median and maximum of durations in seconds (0 for none).
fn seconds_spread(mut values: Vec<f64>) -> (f64, f64, f64) {
    values.sort_by(f64::total_cmp);
    let mean = values.iter().sum::<f64>() / values.len().max(1) as f64;
    (mean, median(&values), values.last().copied().unwrap_or(0.0))
}

/// How many items passed the referee: (legal, complete). A batch is good
/// when it has items and every one is both.
fn tally(verdicts: impl Iterator<Item = (bool, bool)>) -> (usize, usize) {
    verdicts.fold((0, 0), |(l, c), (legal, complete)| {
        (l + usize::from(legal), c + usize::from(complete))
    })
}

/// A start as every summary writes it: `LAT,LON`, shortest round-trip
/// doubles.
pub fn start_text(p: Point) -> String {
    format!("{},{}", p.y, p.x)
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
    /// The flight was planned for an earlier day of the same ground and
    /// start in this run and flown again (`run::job::run_day`); how the work
    /// was shared, like the timings, not part of the result.
    pub reused: bool,
}

impl Row {
    /// The row of a pair that produced no flight, with the reason.
    pub fn failed(date: NaiveDate, start: Point, reason: String) -> Row {
        Row {
            date,
            start,
            moves: 0,
            lower_bound: None,
            sensors_read: 0,
            sensors: 0,
            legal: false,
            complete: false,
            plan_seconds: 0.0,
            bound_seconds: 0.0,
            failure: Some(reason),
            low_battery: Vec::new(),
            metres: 0.0,
            duration_seconds: 0.0,
            reused: false,
        }
    }

    /// The row as `batch --json`'s `per_flight` entries (and shard
    /// summaries) write it.
    pub fn to_json(&self) -> Value {
        json!({
            "date": self.date.to_string(),
            "start": start_text(self.start),
            "moves": self.moves,
            "lower_bound": self.lower_bound,
            "gap": self.lower_bound.map(|b| self.moves as i64 - b as i64),
            "sensors_read": self.sensors_read,
            "sensors": self.sensors,
            "legal": self.legal,
            "complete": self.complete,
            "failure": self.failure,
            "plan_seconds": self.plan_seconds,
            "bound_seconds": self.bound_seconds,
            "metres": self.metres,
            "duration_seconds": self.duration_seconds,
            "reused": self.reused,
            "low_battery": self.low_battery.iter()
                .map(|(l, b)| json!({"location": l, "battery": b}))
                .collect::<Vec<_>>(),
        })
    }

    /// A row read back from its [`Row::to_json`] form (a shard summary's
    /// `per_flight` entry); the message says what is wrong.
    pub fn from_json(value: Value) -> Result<Row, String> {
        #[derive(Deserialize)]
        struct LowBatteryWire {
            location: String,
            battery: f64,
        }
        #[derive(Deserialize)]
        struct FlightWire {
            date: String,
            start: String,
            moves: usize,
            lower_bound: Option<usize>,
            sensors_read: usize,
            sensors: usize,
            legal: bool,
            complete: bool,
            plan_seconds: f64,
            #[serde(default)]
            bound_seconds: f64,
            metres: f64,
            duration_seconds: f64,
            low_battery: Vec<LowBatteryWire>,
            failure: Option<String>,
            #[serde(default)]
            reused: bool,
        }
        let w: FlightWire = serde_json::from_value(value).map_err(|e| e.to_string())?;
        Ok(Row {
            date: crate::source::parse_date(&w.date)?,
            start: crate::source::parse_start(&w.start)?,
            moves: w.moves,
            lower_bound: w.lower_bound,
            sensors_read: w.sensors_read,
            sensors: w.sensors,
            legal: w.legal,
            complete: w.complete,
            plan_seconds: w.plan_seconds,
            bound_seconds: w.bound_seconds,
            failure: w.failure,
            low_battery: w.low_battery.into_iter().map(|l| (l.location, l.battery)).collect(),
            metres: w.metres,
            duration_seconds: w.duration_seconds,
            reused: w.reused,
        })
    }
}

/// Figures over all rows of a flight batch.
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
    /// Flights that flew the plan of an earlier day of the same ground
    /// and start (planning time statistics leave them out).
    pub reused_plans: usize,
    /// Mean time per flight spent on the strong lower bound (0 without it).
    pub mean_bound_seconds: f64,
    /// Flights whose lower bound exceeds their moves (a broken proof; 0).
    pub bound_above_moves: usize,
    /// Wall-clock time of the whole batch.
    pub wall_seconds: f64,
}

impl Summary {
    /// Computes the figures over `rows`. Move statistics cover only pairs
    /// that produced a flight, time statistics only the flights planned
    /// (not those that reused a plan).
    pub fn from_rows(rows: Vec<Row>, wall_seconds: f64) -> Summary {
        let planned: Vec<&Row> = rows.iter().filter(|r| r.moves > 0).collect();
        let timed: Vec<&Row> = planned.iter().copied().filter(|r| !r.reused).collect();
        let n = timed.len().max(1) as f64;
        let moves = Spread::of(planned.iter().map(|r| r.moves).collect());
        let bounds: Vec<(usize, usize)> =
            planned.iter().filter_map(|r| r.lower_bound.map(|b| (r.moves, b))).collect();
        let nb = bounds.len().max(1) as f64;
        let (mean_plan, median_plan, max_plan) =
            seconds_spread(timed.iter().map(|r| r.plan_seconds).collect());
        let (legal, complete) = tally(rows.iter().map(|r| (r.legal, r.complete)));
        Summary {
            flights: rows.len(),
            legal,
            complete,
            mean_moves: moves.mean,
            median_moves: moves.median,
            p95_moves: moves.p95,
            max_moves: moves.max,
            mean_lower_bound: bounds.iter().map(|&(_, b)| b as f64).sum::<f64>() / nb,
            mean_gap: bounds.iter().map(|&(m, b)| m as f64 - b as f64).sum::<f64>() / nb,
            mean_plan_seconds: mean_plan,
            median_plan_seconds: median_plan,
            max_plan_seconds: max_plan,
            reused_plans: planned.len() - timed.len(),
            mean_bound_seconds: timed.iter().map(|r| r.bound_seconds).sum::<f64>() / n,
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
    pub fn to_json(&self) -> Value {
        let failures: Vec<Value> = self
            .failures()
            .map(|r| {
                json!({
                    "date": r.date.to_string(),
                    "start": format!("{},{}", r.start.y, r.start.x),
                    "reason": r.failure.clone().unwrap_or_default(),
                })
            })
            .collect();
        let planned = || self.rows.iter().filter(|r| r.moves > 0);
        json!({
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
            "reused_plans": self.reused_plans,
            "mean_bound_seconds": self.mean_bound_seconds,
            "bound_above_moves": self.bound_above_moves,
            "wall_seconds": self.wall_seconds,
            "mean_metres": crate::stats::mean(planned().map(|r| r.metres)),
            "mean_duration_seconds": crate::stats::mean(planned().map(|r| r.duration_seconds)),
            "failures": failures,
            "per_flight": self.rows.iter().map(Row::to_json).collect::<Vec<_>>(),
        })
    }

    /// The summary as a small human-readable table.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = counts_text(self.flights, "flights", self.legal, self.complete);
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
        if self.reused_plans > 0 {
            let _ = writeln!(
                s,
                "reused plans       {} flights flew the plan of an earlier day with the same sensors",
                self.reused_plans
            );
        }
        if self.mean_bound_seconds > 0.0 {
            let _ = writeln!(s, "bound time         mean {:.3} s", self.mean_bound_seconds);
        }
        if self.bound_above_moves > 0 {
            let _ = writeln!(s, "BOUND ABOVE MOVES  {} flights (a bug)", self.bound_above_moves);
        }
        let _ = writeln!(s, "wall time          {:.1} s", self.wall_seconds);
        s.push_str(&failures_text(self.failures().map(|r| {
            let what = format!("{} from ({}, {})", r.date, r.start.y, r.start.x);
            (what, r.failure.as_deref())
        })));
        s
    }
}

/// The first lines of both summaries' tables: items, legal, complete.
fn counts_text(items: usize, what: &str, legal: usize, complete: usize) -> String {
    format!("{what:<19}{items}\nlegal              {legal}\ncomplete           {complete}\n")
}

/// The last lines of both summaries' tables: the failing items, each with
/// its reason (nothing when none failed).
fn failures_text<'a>(failures: impl Iterator<Item = (String, Option<&'a str>)>) -> String {
    let lines: Vec<String> = failures
        .map(|(what, reason)| format!("  {what}: {}\n", reason.unwrap_or("failed")))
        .collect();
    if lines.is_empty() {
        return String::new();
    }
    format!("failures           {}\n{}", lines.len(), lines.concat())
}

/// The result of one world of a world batch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldRow {
    /// The world's name (its plan is in `OUT/<name>/`).
    pub name: String,
    /// The world file.
    pub world: String,
    /// Sensors in the world (0 if it could not be loaded).
    pub sensors: usize,
    /// Sensors read.
    pub sensors_read: usize,
    /// Sensors reported unreachable (with a proof the referee accepts).
    pub unreachable: usize,
    /// Sorties flown.
    pub sorties: usize,
    /// Moves of all sorties.
    pub total_moves: usize,
    /// The proven lower bound on the total (`plan.json`), if any.
    pub lower_bound: Option<usize>,
    /// The plan directory passed every rule of the referee.
    pub legal: bool,
    /// Every sensor read or provably unreachable.
    pub complete: bool,
    /// Seconds spent on the world (load, plan, check, write); 0 when resumed.
    pub seconds: f64,
    /// Why the world failed, if it did.
    pub failure: Option<String>,
}

impl WorldRow {
    /// The row of a world that produced no plan, with the reason.
    pub fn failed(name: &str, world: &str, reason: String, seconds: f64) -> WorldRow {
        WorldRow {
            name: name.to_string(),
            world: world.to_string(),
            sensors: 0,
            sensors_read: 0,
            unreachable: 0,
            sorties: 0,
            total_moves: 0,
            lower_bound: None,
            legal: false,
            complete: false,
            seconds,
            failure: Some(reason),
        }
    }
}

/// Figures over all worlds of a world batch.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldSummary {
    /// Every row, in the list's order.
    pub rows: Vec<WorldRow>,
    /// Number of worlds.
    pub worlds: usize,
    /// Worlds whose plan is legal.
    pub legal: usize,
    /// Worlds whose plan is complete.
    pub complete: usize,
    /// Unreachable sensors over all worlds.
    pub unreachable: usize,
    /// Sorties over all worlds.
    pub sorties: usize,
    /// Moves over all worlds.
    pub total_moves: usize,
    /// Sum of the lower bounds of the planned worlds that have one.
    pub lower_bound: usize,
    /// Sum of the totals of those same worlds (to compare with the bound).
    pub bounded_moves: usize,
    /// Mean total moves per planned world.
    pub mean_total_moves: f64,
    /// Median total moves per planned world.
    pub median_total_moves: f64,
    /// 95th percentile (nearest rank) of total moves per planned world.
    pub p95_total_moves: usize,
    /// Largest total of a world.
    pub max_total_moves: usize,
    /// Mean seconds per planned world.
    pub mean_seconds: f64,
    /// Longest world.
    pub max_seconds: f64,
    /// Wall-clock time of the whole batch.
    pub wall_seconds: f64,
}

impl WorldSummary {
    /// Computes the figures over `rows`; per-world statistics cover the
    /// worlds that were planned (a plan was written or found).
    pub fn from_rows(rows: Vec<WorldRow>, wall_seconds: f64) -> WorldSummary {
        let planned: Vec<&WorldRow> = rows.iter().filter(|r| r.failure.is_none()).collect();
        let totals = Spread::of(planned.iter().map(|r| r.total_moves).collect());
        let bounded: Vec<(usize, usize)> =
            planned.iter().filter_map(|r| r.lower_bound.map(|b| (r.total_moves, b))).collect();
        let (mean_seconds, _, max_seconds) =
            seconds_spread(planned.iter().map(|r| r.seconds).collect());
        let (legal, complete) = tally(rows.iter().map(|r| (r.legal, r.complete)));
        WorldSummary {
            worlds: rows.len(),
            legal,
            complete,
            unreachable: rows.iter().map(|r| r.unreachable).sum(),
            sorties: rows.iter().map(|r| r.sorties).sum(),
            total_moves: rows.iter().map(|r| r.total_moves).sum(),
            lower_bound: bounded.iter().map(|&(_, b)| b).sum(),
            bounded_moves: bounded.iter().map(|&(m, _)| m).sum(),
            mean_total_moves: totals.mean,
            median_total_moves: totals.median,
            p95_total_moves: totals.p95,
            max_total_moves: totals.max,
            mean_seconds,
            max_seconds,
            wall_seconds,
            rows,
        }
    }

    /// True when every world's plan is legal and complete.
    pub fn all_good(&self) -> bool {
        self.worlds > 0 && self.legal == self.worlds && self.complete == self.worlds
    }

    /// The rows that failed.
    pub fn failures(&self) -> impl Iterator<Item = &WorldRow> {
        self.rows.iter().filter(|r| !(r.legal && r.complete))
    }

    /// The summary as one JSON object.
    pub fn to_json(&self) -> Value {
        let failures: Vec<Value> = self
            .failures()
            .map(|r| json!({"world": r.name, "reason": r.failure.clone().unwrap_or_default()}))
            .collect();
        json!({
            "worlds": self.worlds,
            "legal": self.legal,
            "complete": self.complete,
            "unreachable": self.unreachable,
            "sorties": self.sorties,
            "total_moves": self.total_moves,
            "lower_bound": self.lower_bound,
            "bounded_moves": self.bounded_moves,
            "mean_total_moves": self.mean_total_moves,
            "median_total_moves": self.median_total_moves,
            "p95_total_moves": self.p95_total_moves,
            "max_total_moves": self.max_total_moves,
            "mean_seconds": self.mean_seconds,
            "max_seconds": self.max_seconds,
            "wall_seconds": self.wall_seconds,
            "failures": failures,
            "per_world": self.rows,
        })
    }

    /// The summary as a small human-readable table, one line per world.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = counts_text(self.worlds, "worlds", self.legal, self.complete);
        let _ = writeln!(
            s,
            "moves              {} in {} sorties (lower bound {} for {} of them)",
            self.total_moves, self.sorties, self.lower_bound, self.bounded_moves
        );
        let _ = writeln!(
            s,
            "per world          mean {:.2}  median {}  p95 {}  max {}",
            self.mean_total_moves,
            self.median_total_moves,
            self.p95_total_moves,
            self.max_total_moves
        );
        let _ = writeln!(s, "unreachable        {} sensors", self.unreachable);
        let _ = writeln!(
            s,
            "planning time      mean {:.3} s  max {:.3} s",
            self.mean_seconds, self.max_seconds
        );
        let _ = writeln!(s, "wall time          {:.1} s", self.wall_seconds);
        for r in &self.rows {
            let _ = writeln!(
                s,
                "  {}: {} moves, {} sorties, lower bound {}, {}/{} sensors read, {} unreachable, {}, {:.1} s",
                r.name,
                r.total_moves,
                r.sorties,
                r.lower_bound.map_or("none".to_string(), |b| b.to_string()),
                r.sensors_read,
                r.sensors,
                r.unreachable,
                match (r.legal, r.complete) {
                    (true, true) => "legal and complete",
                    (true, false) => "legal, NOT complete",
                    _ => "FAILED",
                },
                r.seconds
            );
        }
        s.push_str(&failures_text(self.failures().map(|r| (r.name.clone(), r.failure.as_deref()))));
        s
    }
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
            reused: false,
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
        let text = s.to_text();
        assert!(text.starts_with("flights            5\nlegal              5\n"), "{text}");
        assert!(
            text.ends_with(
                "failures           1\n  2020-01-02 from (55.9444, -3.1884): read 30 of 33 sensors\n"
            ),
            "{text}"
        );
    }

    #[test]
    fn even_counts_take_the_mean_of_the_middle_pair() {
        let rows = vec![row(1, 70, 60, 0.1, true), row(2, 75, 60, 0.3, true)];
        let s = Summary::from_rows(rows, 1.0);
        assert_eq!(s.median_moves, 72.5);
        assert_eq!(s.p95_moves, 75);
        assert!(s.all_good());
        assert!(!s.to_text().contains("failures"));
    }

    #[test]
    fn a_row_reads_back_from_its_json_exactly() {
        let mut r = row(3, 71, 66, 0.123_456_789_012_345_6, false);
        r.low_battery = vec![("a.b.c".into(), 9.5)];
        r.start = Point::new(-3.188_396_000_000_001, 55.944_425);
        assert_eq!(Row::from_json(r.to_json()), Ok(r));
        assert!(Row::from_json(json!({"date": "2020-13-01"})).is_err());
    }

    #[test]
    fn world_summaries_count_only_planned_worlds() {
        let ok = |name: &str, moves: usize, secs: f64| WorldRow {
            name: name.into(),
            world: format!("{name}.geojson"),
            sensors: 10,
            sensors_read: 10,
            unreachable: 0,
            sorties: 2,
            total_moves: moves,
            lower_bound: Some(moves - 10),
            legal: true,
            complete: true,
            seconds: secs,
            failure: None,
        };
        let rows = vec![
            ok("a", 100, 1.0),
            WorldRow::failed("b", "b.geojson", "bad world".into(), 0.5),
            ok("c", 140, 3.0),
        ];
        let s = WorldSummary::from_rows(rows, 4.0);
        assert_eq!((s.worlds, s.legal, s.complete), (3, 2, 2));
        assert_eq!((s.total_moves, s.sorties, s.lower_bound, s.bounded_moves), (240, 4, 220, 240));
        assert_eq!(
            (s.mean_total_moves, s.median_total_moves, s.max_total_moves),
            (120.0, 120.0, 140)
        );
        assert_eq!((s.mean_seconds, s.max_seconds), (2.0, 3.0));
        assert!(!s.all_good());
        assert!(s.to_text().ends_with("failures           1\n  b: bad world\n"));
    }
}
