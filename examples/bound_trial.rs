//! The lower bounds on real days (developer tool and the figures of issue 14):
//! `cargo run --release --example bound_trial -- [--all | YYYY-MM-DD ...]`
//! prints, per day, the pairwise bound, the shared-read-point bound and the
//! time each took, then the means over the days and over the 12 days DD=MM
//! of 2020 among them. Start (55.944425, −3.188396); all 33 sensors (every
//! real day's flight reads them all). One thread, so times are per day.
//! Each day also asks the memoised `bound::strongest` (`plan::memo`), which
//! must give the computed bound (it panics otherwise), and prints its time:
//! the first day of each distinct set of sensors computes, the rest look up.
//! Needs ../shared/webserver.
use aqmaps::geometry::Point;
use aqmaps::plan::{bound, coupled, legs};
use aqmaps::source::{load_day, DirSource};
use chrono::{Datelike, NaiveDate};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let src = DirSource::new(std::path::Path::new("../shared/webserver")).expect("shared data");
    let start = Point::new(-3.188396, 55.944425);
    let mut dates: Vec<NaiveDate> =
        args.iter().filter_map(|a| NaiveDate::parse_from_str(a, "%Y-%m-%d").ok()).collect();
    if args.iter().any(|a| a == "--all") {
        let from = NaiveDate::from_ymd_opt(2020, 1, 1).unwrap();
        dates = from.iter_days().take(731).collect();
    } else if dates.is_empty() {
        dates = (1..=12).map(|m| NaiveDate::from_ymd_opt(2020, m, m).unwrap()).collect();
    }
    let mut rows = Vec::new();
    for d in &dates {
        let day = load_day(&src, *d).expect("day loads");
        let w = &day.world;
        let all: Vec<usize> = (0..w.sensors().len()).collect();
        let t0 = Instant::now();
        let mins = legs::leg_mins(w, start, &all);
        let pair = bound::pairwise_bound(w.rules(), &mins);
        let t1 = Instant::now();
        let shared = coupled::lower_bound(w, start, &all, &mins);
        let t2 = Instant::now();
        if std::env::var_os("DETAIL").is_some() {
            let m = coupled::model(w, start, &all, &mins);
            let t3 = Instant::now();
            let k: usize = std::env::var("DETAIL").unwrap().parse().unwrap_or(usize::MAX);
            let h = coupled::lp_relaxation(&m, coupled::Coupling::Split, k);
            let t4 = Instant::now();
            let pos = m.delta.iter().filter(|&&d| d > 0).count();
            println!(
                "  model {:.3} s ({pos} triples with delta > 0), split LP with {k} neighbours {h:?} in {:.3} s",
                (t3 - t2).as_secs_f64(),
                (t4 - t3).as_secs_f64()
            );
        }
        let strong = shared.map_or(pair, |s| s.max(pair));
        let (tp, ts) = ((t1 - t0).as_secs_f64(), (t2 - t1).as_secs_f64());
        // The memoised bound (`plan::memo`) must be the one just computed,
        // whether it is remembered from an earlier day or computed now.
        let t5 = Instant::now();
        let memo = bound::strongest(w, start, &all);
        let tm = t5.elapsed().as_secs_f64();
        assert_eq!(memo, strong, "{d}: the memo's bound differs from the computed one");
        println!(
            "{d} pairwise {pair} shared {shared:?} strongest {strong} time {tp:.3} {ts:.3} memo {tm:.4}"
        );
        rows.push((*d, pair, strong, tp, ts, tm));
    }
    let summary = |name: &str, rows: &[&(NaiveDate, usize, usize, f64, f64, f64)]| {
        if rows.is_empty() {
            return;
        }
        let n = rows.len() as f64;
        let mut ts: Vec<f64> = rows.iter().map(|r| r.4).collect();
        ts.sort_by(f64::total_cmp);
        println!(
            "{name}: {} days, pairwise mean {:.2}, strongest mean {:.2}, shared-bound time mean {:.3} s, median {:.3} s, max {:.3} s; memoised strongest mean {:.4} s",
            rows.len(),
            rows.iter().map(|r| r.1 as f64).sum::<f64>() / n,
            rows.iter().map(|r| r.2 as f64).sum::<f64>() / n,
            ts.iter().sum::<f64>() / n,
            ts[ts.len() / 2],
            ts[ts.len() - 1],
            rows.iter().map(|r| r.5).sum::<f64>() / n,
        );
    };
    summary("all", &rows.iter().collect::<Vec<_>>());
    summary(
        "DD=MM 2020",
        &rows.iter().filter(|r| r.0.year() == 2020 && r.0.day() == r.0.month()).collect::<Vec<_>>(),
    );
}
