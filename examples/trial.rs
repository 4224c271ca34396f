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
    let all = args.get(2).is_some_and(|a| a == "all");
    let src = DirSource::new(std::path::Path::new("../shared/webserver")).unwrap();
    let start = Point::new(-3.188396, 55.944425);
    let mut dates = vec![];
    if all {
        let mut d = NaiveDate::from_ymd_opt(2020, 1, 1).unwrap();
        while d.format("%Y").to_string() != "2022" {
            dates.push(d);
            d = d.succ_opt().unwrap();
        }
    } else {
        for m in 1..=12 {
            dates.push(NaiveDate::from_ymd_opt(2020, m, m).unwrap());
        }
    }
    let (mut tm, mut tb, mut tt, mut maxm, mut maxt) = (0usize, 0usize, 0.0f64, 0usize, 0.0f64);
    for d in &dates {
        let day = load_day(&src, *d).unwrap();
        let t0 = Instant::now();
        let p = plan(&day.world, start, &PlanConfig { seed: 5678, effort }).unwrap();
        let dt = t0.elapsed().as_secs_f64();
        let m = p.flight.moves().len();
        let lb = p.lower_bound.unwrap();
        assert!(p.flight.reads() == 33 && p.flight.returned());
        assert!(lb <= m, "bound {lb} > moves {m} on {d}");
        if !all {
            println!("{d} moves {m} bound {lb} time {dt:.3}");
        }
        tm += m;
        tb += lb;
        tt += dt;
        maxm = maxm.max(m);
        maxt = maxt.max(dt);
    }
    let n = dates.len() as f64;
    println!(
        "mean moves {:.2} mean bound {:.2} max {} mean time {:.3} max time {:.3}",
        tm as f64 / n,
        tb as f64 / n,
        maxm,
        tt / n,
        maxt
    );
}
