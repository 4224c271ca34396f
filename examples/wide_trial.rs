//! How much a wider beam buys on a fixed read order (developer tool and a
//! figure of issue 14): `cargo run --release --example wide_trial` plans
//! the 12 days DD=MM of 2020 from (55.944425, −3.188396) at the default
//! effort, then flies each flight's read order again with beams of every
//! width in `WIDTHS` and de-duplication cell in `CELLS` (degrees), printing
//! moves and time per day and the means. `REV=1` flies the read order
//! backwards. `DIRS=N` lets the moves go N evenly spaced ways instead of
//! the 36 headings (`beam::moves_with_directions`: what the 10° headings
//! cost; such flights are not legal, only counted). `CHAIN=1` also prints
//! the order-fixed lower bound of each flight's read order (`plan::chain`:
//! no flight in that order, whatever its headings, has fewer moves).
//! Needs ../shared/webserver.
//!
//!     WIDTHS=160,1000,5000,20000 CELLS=2e-5,5e-6 cargo run --release --example wide_trial
//!     DIRS=360 WIDTHS=160,1000 CHAIN=1 cargo run --release --example wide_trial
use aqmaps::geometry::Point;
use aqmaps::plan::beam::{moves_with_directions, search, BeamConfig, Estimates};
use aqmaps::plan::chain::bound;
use aqmaps::plan::graph::{Geodesic, Kind};
use aqmaps::plan::{plan, Effort, PlanConfig};
use aqmaps::source::{load_day, DirSource};
use chrono::NaiveDate;
use std::time::Instant;

fn list<T: std::str::FromStr>(var: &str, default: &str) -> Vec<T> {
    let text = std::env::var(var).unwrap_or_else(|_| default.into());
    text.split(',')
        .map(|s| s.trim().parse().unwrap_or_else(|_| panic!("{var}: bad value {s}")))
        .collect()
}

fn main() {
    let src = DirSource::new(std::path::Path::new("../shared/webserver")).expect("shared data");
    let start = Point::new(-3.188396, 55.944425);
    let widths: Vec<usize> = list("WIDTHS", "160,1000,5000");
    let cells: Vec<f64> = list("CELLS", "2e-5");
    let reverse = std::env::var_os("REV").is_some();
    let directions: Option<u16> =
        std::env::var("DIRS").ok().map(|v| v.parse().expect("DIRS: a number of headings"));
    let dates: Vec<NaiveDate> =
        (1..=12).map(|m| NaiveDate::from_ymd_opt(2020, m, m).unwrap()).collect();
    let mut total = vec![0usize; widths.len() * cells.len()];
    let mut died = vec![0usize; widths.len() * cells.len()];
    let mut planned = 0;
    let chain = std::env::var_os("CHAIN").is_some();
    let mut chain_total = 0usize;
    for d in &dates {
        let day = load_day(&src, *d).expect("day loads");
        let w = &day.world;
        let p = plan(w, start, &PlanConfig { seed: 5678, effort: Effort::Default }).expect("plans");
        let mut order: Vec<usize> = p.flight.moves().iter().filter_map(|m| m.read).collect();
        if reverse {
            order.reverse();
        }
        let mut targets: Vec<Point> = w.sensors().iter().map(|s| s.position).collect();
        targets.push(start);
        let graph = Geodesic::new(Kind::Planning, w, &targets);
        let est = Estimates::new(w, &graph, &order, w.sensors().len());
        planned += p.flight.moves().len();
        print!("{d} planned {}", p.flight.moves().len());
        if chain {
            let centres: Vec<Point> = order.iter().map(|&i| w.sensors()[i].position).collect();
            let r = w.rules();
            let t = Instant::now();
            let b = bound(start, &centres, r.read_range(), r.return_range(), r.move_length());
            print!(" order bound {b} ({:.3} s)", t.elapsed().as_secs_f64());
            chain_total += b;
        }
        for (ci, &cell) in cells.iter().enumerate() {
            for (wi, &width) in widths.iter().enumerate() {
                let k = ci * widths.len() + wi;
                let t = Instant::now();
                let cfg = BeamConfig { width, cell, max_moves: 150 };
                let moves = match directions {
                    Some(n) => moves_with_directions(&est, start, &cfg, n),
                    None => search(&est, start, &cfg).map(|steps| steps.len()),
                };
                match moves {
                    Some(moves) => {
                        total[k] += moves;
                        print!("  {width}/{cell}: {moves}");
                    }
                    None => {
                        died[k] += 1;
                        print!("  {width}/{cell}: died");
                    }
                }
                print!(" ({:.2} s)", t.elapsed().as_secs_f64());
            }
        }
        println!();
    }
    let n = dates.len() as f64;
    println!("planned: mean {:.2}", planned as f64 / n);
    if chain {
        println!("order bound: mean {:.2}", chain_total as f64 / n);
    }
    for (ci, &cell) in cells.iter().enumerate() {
        for (wi, &width) in widths.iter().enumerate() {
            let k = ci * widths.len() + wi;
            let flown = dates.len() - died[k];
            let mean = if flown > 0 { total[k] as f64 / flown as f64 } else { f64::NAN };
            println!(
                "width {width}, cell {cell}: mean {mean:.2} over {flown} days, {} died",
                died[k]
            );
        }
    }
}
