//! A quick planner trial on real days (developer tool):
//! `cargo run --release --example trial -- [fast|default|max] [YYYY-MM-DD ...]`
//! prints moves, bound and planning time per day. Needs ../shared/webserver.
use aqmaps::geometry::Point;
use aqmaps::plan::{plan, Effort, PlanConfig};
use aqmaps::source::{load_day, DirSource};
use chrono::NaiveDate;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let effort = match args.get(1).map(String::as_str) {
        Some("fast") => Effort::Fast,
        Some("max") => Effort::Max,
        _ => Effort::Default,
    };
    let src = DirSource::new(std::path::Path::new("../shared/webserver")).expect("shared data");
    let start = Point::new(-3.188396, 55.944425);
    let mut dates: Vec<NaiveDate> =
        args.iter().skip(2).filter_map(|a| NaiveDate::parse_from_str(a, "%Y-%m-%d").ok()).collect();
    if dates.is_empty() {
        dates = (1..=12).map(|m| NaiveDate::from_ymd_opt(2020, m, m).unwrap()).collect();
    }
    let (mut tm, mut tb, mut tt, mut maxt) = (0usize, 0usize, 0.0f64, 0.0f64);
    for d in &dates {
        let day = load_day(&src, *d).expect("day loads");
        let t0 = Instant::now();
        let seed = std::env::var("SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(5678);
        let p = plan(&day.world, start, &PlanConfig { seed, effort }).expect("plans");
        let dt = t0.elapsed().as_secs_f64();
        let m = p.flight.moves().len();
        let lb = p.lower_bound.unwrap_or(0);
        println!("{d} moves {m} bound {lb} time {dt:.3}");
        tm += m;
        tb += lb;
        tt += dt;
        maxt = maxt.max(dt);
    }
    let n = dates.len() as f64;
    println!(
        "mean moves {:.2} mean bound {:.2} mean time {:.3} max time {:.3}",
        tm as f64 / n,
        tb as f64 / n,
        tt / n,
        maxt
    );
}
