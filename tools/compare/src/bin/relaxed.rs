//! The optimistic reference the fleet issue measures quality against: the
//! day routed by aqmaps' own router on the pairwise-relaxed move costs
//! (`fleet::costs::Model::Relaxed`: every leg its whole-move minimum, the
//! read and return ranges taken off), with the move limit as each route's
//! cap and, for comparison, caps of 140, 135 and 128 (a relaxed route
//! flies a few moves longer than its cost, so only the lower caps give
//! routes that fly within the limit). Each day is then flown and
//! repaired exactly as aqmaps' own routes are (`fleet::plan_fleet_with`):
//! whether routing on the relaxed costs would fly fewer moves than on the
//! calibrated ones. helsinki-120, 200 rounds per sensor: caps 150, 140,
//! 135 and 128 give 532, 558, 558 and 563 relaxed moves, flown 731, 712,
//! 701 and 629 (aqmaps' own plan: 632).
//!
//!     cargo run --release --bin relaxed -- WORLD.geojson [ROUNDS_PER_SENSOR]
//!
//! The flown total of a day divided by this relaxed total is the ratio the
//! issue compares with single flights (73.27 / 62.66 = 1.17 on the 731 real
//! days). It is a heuristic's result on the relaxation, not a bound.

use std::time::Instant;

use aqmaps::fleet::costs::{Costs, Model};
use aqmaps::fleet::routes::Solver;
use aqmaps::fleet::{plan_fleet_with, FleetConfig};
use aqmaps::plan::Effort;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: relaxed WORLD.geojson [ROUNDS_PER_SENSOR]");
        std::process::exit(2);
    };
    let rps: f64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1000.0);
    let world = aqmaps::source::load_world_file(std::path::Path::new(path)).expect("a world");
    let costs = Costs::with_model(&world, Model::Relaxed);
    let sensors: Vec<usize> =
        (0..costs.len()).filter(|&i| !costs.depots_of(i).is_empty()).collect();
    println!(
        "world {path}: {} sensors ({} within a depot's reach), {rps} rounds per sensor",
        costs.len(),
        sensors.len()
    );
    println!("| cap | relaxed moves | routes | seconds | flown moves (sorties) |");
    println!("|---|---|---|---|---|");
    let cfg = FleetConfig { seed: 1, effort: Effort::Default };
    for cap in [world.rules().max_moves() as f64, 140.0, 135.0, 128.0] {
        let t = Instant::now();
        let mut solver = Solver::new(&costs, &sensors, cap, 5678);
        solver.construct(&sensors);
        solver.local_search(&sensors);
        solver.iterate((rps * sensors.len() as f64) as usize, 10);
        solver.local_search(&sensors);
        let seconds = t.elapsed().as_secs_f64();
        // The routes flown and repaired as aqmaps' own are.
        let flown =
            plan_fleet_with(&world, &cfg, Some(&solver.routes()), &|_, _| {}).expect("a plan");
        println!(
            "| {cap} | {} | {} | {seconds:.1} | {} ({}) |",
            solver.total(),
            solver.routes().len(),
            flown.total_moves(),
            flown.sorties.len()
        );
    }
}
