//! Moves against time of the gap-targeted search (`plan::targeted`) for
//! several thresholds, derived from two batch summaries (developer tool):
//!
//!     cargo run --release --example gap_curve -- DEFAULT.json MAX.json [T ...]
//!
//! `DEFAULT.json` is `aqmaps batch --json` with the default effort and the
//! strong bound (its rows have each day's moves, bound and times);
//! `MAX.json` the same pairs with `--effort max` (any subset of the days).
//! With threshold `T` a day runs Max's search when its default flight is at
//! least `T` moves above the strong bound, and then flies Max's moves (Max
//! never flies more than the default); its time is the default's planning
//! and bound time plus Max's planning time. Days whose worlds are the same
//! (the same start and sensor positions: the campus's 731 days have 92
//! distinct sets, each recurring every 92 days) fly the same flights, the
//! planner being deterministic, so a day missing from `MAX.json` takes the
//! row of a day with the same world (read from ../shared/webserver); a
//! threshold whose searched days have no such row is reported as such, not
//! guessed.
//!
//! `--verify T DAY ...` (after the two files) plans those days with
//! `plan_targeted` at threshold `T` and checks that each flies the moves
//! the derivation assumes. Needs ../shared/webserver for that.
use aqmaps::geometry::Point;
use aqmaps::plan::targeted::plan_targeted;
use aqmaps::source::{load_day, DirSource};
use chrono::NaiveDate;
use std::collections::BTreeMap;

/// A row of a batch summary: moves, lower bound, planning and bound seconds.
type Row = (usize, usize, f64, f64);

fn rows(path: &str) -> BTreeMap<String, Row> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let v: serde_json::Value = serde_json::from_str(&text).expect("a batch summary");
    let mut out = BTreeMap::new();
    for r in v["per_flight"].as_array().expect("per_flight rows") {
        let key = format!("{} {}", r["date"].as_str().unwrap(), r["start"].as_str().unwrap());
        let num = |k: &str| r[k].as_f64().unwrap_or(0.0);
        out.insert(
            key,
            (
                num("moves") as usize,
                num("lower_bound") as usize,
                num("plan_seconds"),
                num("bound_seconds"),
            ),
        );
    }
    out
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    assert!(args.len() >= 2, "usage: gap_curve DEFAULT.json MAX.json [T ...] [--verify T DAY ...]");
    let (default, mut max) = (rows(&args[0]), rows(&args[1]));
    // Fill in the days of MAX.json's worlds (same start and sensors).
    let src = DirSource::new(std::path::Path::new("../shared/webserver")).expect("shared data");
    let world_key = |key: &str| -> Vec<u64> {
        let date = NaiveDate::parse_from_str(&key[..10], "%Y-%m-%d").expect("a date");
        let w = load_day(&src, date).expect("day loads").world;
        let mut k: Vec<u64> = key[11..].bytes().map(u64::from).collect();
        k.extend(w.sensors().iter().flat_map(|s| [s.position.x.to_bits(), s.position.y.to_bits()]));
        k
    };
    let known: BTreeMap<Vec<u64>, Row> = max.iter().map(|(k, r)| (world_key(k), *r)).collect();
    let mut filled = 0;
    for key in default.keys() {
        if !max.contains_key(key) {
            if let Some(r) = known.get(&world_key(key)) {
                max.insert(key.clone(), *r);
                filled += 1;
            }
        }
    }
    println!("Max rows: {} run, {filled} more days with the same worlds", known.len());
    let split = args.iter().position(|a| a == "--verify").unwrap_or(args.len());
    let mut thresholds: Vec<usize> = args[2..split].iter().filter_map(|a| a.parse().ok()).collect();
    if thresholds.is_empty() {
        thresholds = (0..=14).collect();
    }
    let n = default.len() as f64;
    let base_time: f64 = default.values().map(|r| r.2 + r.3).sum();
    let mut gaps: BTreeMap<usize, usize> = BTreeMap::new();
    for r in default.values() {
        *gaps.entry(r.0.saturating_sub(r.1)).or_default() += 1;
    }
    println!(
        "{} flights; default mean moves {:.3}; gaps (gap: days) {gaps:?}",
        default.len(),
        default.values().map(|r| r.0 as f64).sum::<f64>() / n
    );
    println!("threshold  searched  shorter  mean moves  time / default");
    for &t in &thresholds {
        let (mut moves, mut time, mut searched, mut shorter, mut missing) =
            (0usize, base_time, 0, 0, 0);
        for (key, d) in &default {
            if d.0.saturating_sub(d.1) < t {
                moves += d.0;
                continue;
            }
            searched += 1;
            match max.get(key) {
                Some(m) => {
                    moves += m.0.min(d.0);
                    shorter += usize::from(m.0 < d.0);
                    time += m.2;
                }
                None => missing += 1,
            }
        }
        if missing > 0 {
            println!("{t:>9}  {searched:>8}  (Max not run on {missing} of them)");
        } else {
            println!(
                "{t:>9}  {searched:>8}  {shorter:>7}  {:>10.3}  {:>14.2}",
                moves as f64 / n,
                time / base_time
            );
        }
    }
    if split < args.len() {
        let t: usize = args[split + 1].parse().expect("a threshold");
        for day in &args[split + 2..] {
            let date = NaiveDate::parse_from_str(day, "%Y-%m-%d").expect("YYYY-MM-DD");
            let key =
                default.keys().find(|k| k.starts_with(day.as_str())).expect("a row for the day");
            let start_text = key.split(' ').nth(1).unwrap();
            let (lat, lon) = start_text.split_once(',').unwrap();
            let start = Point::new(lon.parse().unwrap(), lat.parse().unwrap());
            let w = load_day(&src, date).expect("day loads").world;
            let got = plan_targeted(&w, start, 5678, t).expect("plans");
            let d = default[key];
            let expect = if d.0.saturating_sub(d.1) >= t { max[key].0.min(d.0) } else { d.0 };
            let moves = got.plan.flight.moves().len();
            println!("{day}: targeted {moves} moves (searched {}), derived {expect}", got.searched);
            assert_eq!(moves, expect, "{day}: the derivation does not hold");
        }
    }
}
