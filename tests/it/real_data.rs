//! The real-data suite: every day of 2020–2021 from the markers' start (one
//! `aqmaps batch`), and the 24 days DD=MM from the spec's example start
//! (flown by the library), checked by our referee, written, and re-checked
//! by the independent Python referee `../shared/tools/validate.py`.
//!
//! Slow (a few minutes): it runs in CI (where `CI` is set, and where the
//! data missing is a failure) or with `AQMAPS_SLOW_TESTS=1`.

use std::path::{Path, PathBuf};
use std::process::Command;

use aqmaps::geometry::Point;
use aqmaps::plan::bound::Strength;
use aqmaps::plan::Effort;
use aqmaps::run::job::{self, Job};
use aqmaps::source::DirSource;
use chrono::{Datelike, NaiveDate};
use rayon::prelude::*;

use crate::util::{shared, slow_tests_enabled, webserver};

/// The real web-server data when the slow suite runs (in CI, where missing
/// data fails the test, or with `AQMAPS_SLOW_TESTS=1`); `None`, with a
/// note, otherwise.
fn slow_suite_data() -> Option<PathBuf> {
    if !slow_tests_enabled() {
        eprintln!("note: slow real-data suite skipped (set AQMAPS_SLOW_TESTS=1)");
        return None;
    }
    webserver()
}

/// Flies every date from `start`, asserts each flight is legal, complete
/// and above its lower bound, writes the reports into `out`; returns moves.
fn fly_all(
    web: &Path,
    dates: &[NaiveDate],
    start: Point,
    out: &Path,
    bound: Strength,
) -> Vec<usize> {
    let src = DirSource::new(web).unwrap();
    dates
        .par_iter()
        .map(|&date| {
            let job = Job { date, start, seed: 5678, effort: Effort::Default, bound };
            let o = job::run(&src, job).unwrap_or_else(|e| panic!("{date}: {e}"));
            let r = &o.report;
            assert!(
                r.legal(),
                "{date}: illegal: {:?}",
                r.violations.first().map(|v| v.to_string())
            );
            assert_eq!(r.sensors_read, 33, "{date}: read {} sensors", r.sensors_read);
            assert!(r.returned, "{date}: did not return");
            let bound = o.plan.lower_bound.expect("a bound");
            assert!(
                bound <= r.moves,
                "{date}: lower bound {bound} above the {} moves flown",
                r.moves
            );
            job::write_reports(out, &o).unwrap();
            r.moves
        })
        .collect()
}

/// Runs the Python referee over a whole directory of outputs.
fn referee(web: &Path, out: &Path, start: Point, dates: &[NaiveDate]) {
    let Some(validate) = shared("tools/validate.py") else { return };
    let list: Vec<String> = dates.iter().map(|d| d.to_string()).collect();
    let res = Command::new("python3")
        .arg(validate)
        .args(["--data", web.to_str().unwrap(), "--dir", out.to_str().unwrap()])
        .args([
            "--start",
            &format!("{},{}", start.y, start.x),
            "--dates",
            &list.join(","),
            "--json",
        ])
        .output()
        .expect("python3 runs");
    let text = String::from_utf8_lossy(&res.stdout);
    assert_eq!(
        res.status.code(),
        Some(0),
        "validate.py refused some flights: {}",
        &text[..text.len().min(3000)]
    );
}

#[test]
fn every_real_day_from_the_markers_start_is_legal_complete_and_returned() {
    let Some(web) = slow_suite_data() else { return };
    let start = Point::new(-3.188396, 55.944425);
    let from = NaiveDate::from_ymd_opt(2020, 1, 1).unwrap();
    let to = NaiveDate::from_ymd_opt(2021, 12, 31).unwrap();
    let dates: Vec<NaiveDate> = from.iter_days().take_while(|d| *d <= to).collect();
    assert_eq!(dates.len(), 731);
    let out = tempfile::tempdir().unwrap();
    // One `aqmaps batch` over the 731 days, as a user runs it (the strong
    // bound, each day's files checked by our referee before they are
    // written; days of the same ground planned once), and every assertion
    // on that one run: its summary, its rows and its files.
    let run = crate::util::aqmaps()
        .args(["batch", "--from", "2020-01-01", "--to", "2021-12-31"])
        .args(["--start", "55.944425,-3.188396", "--data", web.to_str().unwrap()])
        .args(["--out", out.path().to_str().unwrap(), "--json"])
        .output()
        .expect("the binary runs");
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&run.stderr)));
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    for key in ["flights", "legal", "complete"] {
        assert_eq!(summary[key], 731, "{key}: {}", summary["failures"]);
    }
    assert_eq!(summary["bound_above_moves"], 0);
    let rows = summary["per_flight"].as_array().expect("rows");
    let mut moves = Vec::with_capacity(rows.len());
    let mut bounds = 0;
    for (r, date) in rows.iter().zip(&dates) {
        assert_eq!(r["date"], date.to_string());
        assert_eq!(r["sensors_read"], 33, "{date}");
        let m = r["moves"].as_u64().unwrap();
        let bound = r["lower_bound"].as_u64().expect("a bound");
        assert!(bound <= m, "{date}: lower bound {bound} above the {m} moves flown");
        moves.push(m as usize);
        bounds += bound;
    }
    referee(&web, out.path(), start, &dates);
    crate::archive::archive_real_flights(&web, out.path(), dates.len());
    let mean = moves.iter().sum::<usize>() as f64 / moves.len() as f64;
    let max = *moves.iter().max().unwrap();
    eprintln!(
        "731 days: mean {mean:.2} moves, max {max}, mean strong bound {}, {} flights reused a plan",
        summary["mean_lower_bound"], summary["reused_plans"]
    );
    // Quality ratchet (issue 4's bar is mean <= 73.5 and max <= 85), and
    // the strong bound's sum over the days must not fall (issue 25: mean
    // 67.55, i.e. 49,379 over the 731 days).
    assert!(max <= 85, "a day needs {max} moves");
    assert!(mean <= 73.5, "mean {mean} moves");
    assert!(bounds >= 49_379, "the strong bounds sum to {bounds}, below 49,379");
    let dd_mm: Vec<usize> = dates
        .iter()
        .zip(&moves)
        .filter(|(d, _)| d.year() == 2020 && d.day() == d.month())
        .map(|(_, &m)| m)
        .collect();
    let mean12 = dd_mm.iter().sum::<usize>() as f64 / 12.0;
    eprintln!("12 days DD=MM of 2020: mean {mean12:.2} moves");
    assert!(mean12 <= 80.0, "mean {mean12} on the 12 DD=MM days");
}

#[test]
fn the_24_dd_mm_days_from_the_spec_start() {
    let Some(web) = slow_suite_data() else { return };
    let start = Point::new(-3.1878, 55.9444);
    let dates: Vec<NaiveDate> = [2020, 2021]
        .iter()
        .flat_map(|&y| (1..=12).map(move |m| NaiveDate::from_ymd_opt(y, m, m).unwrap()))
        .collect();
    let out = tempfile::tempdir().unwrap();
    // The strong bound: never above any of these 24 flights.
    fly_all(&web, &dates, start, out.path(), Strength::Strong);
    referee(&web, out.path(), start, &dates);
}

/// The strong bound on the 12 days DD=MM of 2020 from the batch's start
/// never falls below the figures of issue 25 (mean 69.33), the memoised
/// bound (`plan::memo`) is the computed one, and a day with the same
/// sensors as another (2020-04-02 repeats 2020-01-01's set) gets the
/// same bound from the memo as computed afresh.
#[test]
fn strong_bounds_of_the_12_days_hold_and_the_memo_gives_the_computed_ones() {
    use aqmaps::plan::bound::{strongest, strongest_uncached};
    let Some(web) = slow_suite_data() else { return };
    let src = DirSource::new(&web).unwrap();
    let start = Point::new(-3.188396, 55.944425);
    let world = |d: NaiveDate| aqmaps::source::load_day(&src, d).expect("the day loads").world;
    let expected = [69, 67, 66, 71, 68, 74, 69, 66, 69, 72, 72, 69];
    for (m, &want) in (1..=12).zip(&expected) {
        let date = NaiveDate::from_ymd_opt(2020, m, m).unwrap();
        let w = world(date);
        let all: Vec<usize> = (0..w.sensors().len()).collect();
        let fresh = strongest_uncached(&w, start, &all);
        assert!(fresh >= want, "{date}: strong bound {fresh}, was {want}");
        assert_eq!(strongest(&w, start, &all), fresh, "{date}: memo");
        assert_eq!(strongest(&w, start, &all), fresh, "{date}: memo, again");
    }
    let (first, again) = (
        NaiveDate::from_ymd_opt(2020, 1, 1).unwrap(),
        NaiveDate::from_ymd_opt(2020, 4, 2).unwrap(),
    );
    let (w1, w2) = (world(first), world(again));
    let all: Vec<usize> = (0..w2.sensors().len()).collect();
    let positions =
        |w: &aqmaps::world::World| w.sensors().iter().map(|s| s.position).collect::<Vec<_>>();
    assert_eq!(positions(&w1), positions(&w2), "the two days no longer share their sensors");
    assert_eq!(strongest(&w2, start, &all), strongest_uncached(&w2, start, &all));
    assert_eq!(strongest(&w2, start, &all), strongest(&w1, start, &all));
}

/// `--effort max` is never worse than default and pays off somewhere: on
/// these days (from a 48-day probe) its extra searches found shorter
/// flights. Each max flight passed the final check inside `job::run`.
#[test]
fn max_effort_is_never_worse_than_default_and_sometimes_better() {
    let Some(web) = slow_suite_data() else { return };
    let src = DirSource::new(&web).unwrap();
    let start = Point::new(-3.188396, 55.944425);
    let days = ["2020-01-01", "2020-04-15", "2020-07-15", "2021-07-15"];
    let moves: Vec<(usize, usize)> = days
        .par_iter()
        .map(|d| {
            let date = NaiveDate::parse_from_str(d, "%Y-%m-%d").unwrap();
            let fly = |effort| {
                let job = Job { date, start, seed: 5678, effort, bound: Default::default() };
                let o = job::run(&src, job).unwrap_or_else(|e| panic!("{date}: {e}"));
                assert!(o.complete(), "{date} {effort:?}: incomplete");
                o.report.moves
            };
            (fly(Effort::Default), fly(Effort::Max))
        })
        .collect();
    for (d, (default, max)) in days.iter().zip(&moves) {
        eprintln!("{d}: default {default}, max {max}");
        assert!(max <= default, "{d}: max {max} moves, default {default}");
    }
    let (default, max): (usize, usize) = moves.iter().fold((0, 0), |(a, b), (d, m)| (a + d, b + m));
    assert!(max < default, "max found nothing shorter on these days ({max} vs {default})");
}

/// A good read order flown backwards by ever wider beams: every beam
/// finishes, and a wider one is never more than a move or two worse than
/// the narrowest. On these two days the reversed order of the default
/// flight made beams 40 to 5,000 wide die (run out of moves) while a beam
/// 6 wide finished: `h` took a run of sensors read on the way for as many
/// separate shortcuts, and the wide beams filled with states that had
/// pulled runs forward.
#[test]
fn wider_beams_finish_a_reversed_good_order() {
    use aqmaps::plan::beam::{search, BeamConfig, Estimates};
    use aqmaps::plan::graph::{Geodesic, Kind};
    use aqmaps::plan::{plan, PlanConfig};
    let Some(web) = webserver() else { return };
    let src = DirSource::new(&web).unwrap();
    let start = Point::new(-3.188396, 55.944425);
    for d in ["2020-05-05", "2020-11-11"] {
        let date = NaiveDate::parse_from_str(d, "%Y-%m-%d").unwrap();
        let day = aqmaps::source::load_day(&src, date).unwrap();
        let w = &day.world;
        let p = plan(w, start, &PlanConfig { seed: 5678, effort: Effort::Default }).unwrap();
        let mut order: Vec<usize> = p.flight.moves().iter().filter_map(|m| m.read).collect();
        order.reverse();
        let mut targets: Vec<Point> = w.sensors().iter().map(|s| s.position).collect();
        targets.push(start);
        let graph = Geodesic::new(Kind::Planning, w, &targets);
        let est = Estimates::new(w, &graph, &order, w.sensors().len());
        let mut narrowest = None;
        for width in [6, 40, 160, 1000] {
            let cfg = BeamConfig { width, cell: 2e-5, max_moves: 150 };
            let steps = search(&est, start, &cfg)
                .unwrap_or_else(|| panic!("{d}: the beam {width} wide died"));
            let moves = steps.len();
            let first = *narrowest.get_or_insert(moves);
            assert!(moves <= first + 2, "{d}: {moves} moves {width} wide, {first} 6 wide");
        }
    }
}
