//! Another solver's routes flown and repaired exactly as aqmaps' own
//! (`fleet::plan_fleet_with`): whether routes that are cheaper on the
//! estimates also fly shorter. The routes file is what
//! `pyvrp_reference.py --routes` writes: `[{"depot": D, "seq": [i, ...]}]`,
//! depot and sensor indices in the world file's order. helsinki-120:
//! PyVRP's 592.9 estimated moves in 5 routes (our calibrated estimates,
//! cap 142.5 = aqmaps' 0.95 × 150, 60 s) fly 629 moves (141, 143, 93, 148
//! and 104), against aqmaps' own 611.9 estimated and 630 flown.
//!
//!     cargo run --release --bin given -- WORLD.geojson ROUTES.json [SEED]

use aqmaps::fleet::routes::Route;
use aqmaps::fleet::{plan_fleet_with, FleetConfig};
use aqmaps::plan::Effort;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(world), Some(routes)) = (args.first(), args.get(1)) else {
        eprintln!("usage: given WORLD.geojson ROUTES.json [SEED]");
        std::process::exit(2);
    };
    let seed = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5678);
    let world = aqmaps::source::load_world_file(std::path::Path::new(world)).expect("a world");
    let text = std::fs::read_to_string(routes).expect("a routes file");
    let json: serde_json::Value = serde_json::from_str(&text).expect("routes JSON");
    let routes: Vec<Route> = json
        .as_array()
        .expect("a list of routes")
        .iter()
        .map(|r| Route {
            depot: r["depot"].as_u64().expect("a depot index") as usize,
            seq: r["seq"]
                .as_array()
                .expect("a sensor list")
                .iter()
                .map(|x| x.as_u64().expect("a sensor index") as u32)
                .collect(),
        })
        .collect();
    let cfg = FleetConfig { seed, effort: Effort::Default };
    let plan = plan_fleet_with(&world, &cfg, Some(&routes), &|_, _| {}).expect("a plan");
    let moves: Vec<usize> = plan.sorties.iter().map(|s| s.flight.moves().len()).collect();
    println!(
        "{} given routes: {} moves in {} sorties {moves:?}, {} unreachable",
        routes.len(),
        plan.total_moves(),
        moves.len(),
        plan.unreachable.len()
    );
}
