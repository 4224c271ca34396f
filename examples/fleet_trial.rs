//! Development harness: plans a world file and writes the plan directory.
//! `cargo run --release --example fleet_trial -- WORLD OUT [fast|default|max] [seed]`

use aqmaps::fleet::{plan_fleet, FleetConfig};
use aqmaps::plan::Effort;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let world = aqmaps::source::load_world_file(std::path::Path::new(&args[1])).unwrap();
    let effort = match args.get(3).map(String::as_str) {
        Some("fast") => Effort::Fast,
        Some("max") => Effort::Max,
        _ => Effort::Default,
    };
    let seed = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(5678);
    let t = std::time::Instant::now();
    let plan = plan_fleet(&world, &FleetConfig { seed, effort }, &|_, _| {}).unwrap();
    let secs = t.elapsed().as_secs_f64();
    let moves: Vec<usize> = plan.sorties.iter().map(|s| s.flight.moves().len()).collect();
    println!(
        "sorties {} total {} bound {:?} unreachable {} time {:.2}s moves {:?}",
        plan.sorties.len(),
        plan.total_moves(),
        plan.lower_bound,
        plan.unreachable.len(),
        secs,
        moves
    );
    println!("{:?}", plan.stats);
    let costs = aqmaps::fleet::costs::Costs::new(&world);
    // Per-leg statistics: distance between consecutive reads vs moves flown.
    let mut legs: Vec<(f64, usize)> = Vec::new();
    for s in &plan.sorties {
        let reads: Vec<(usize, usize)> = s
            .flight
            .moves()
            .iter()
            .enumerate()
            .filter_map(|(t, m)| m.read.map(|r| (t, r)))
            .collect();
        for w in reads.windows(2) {
            legs.push((costs.dist(w[0].1, w[1].1), w[1].0 - w[0].0));
        }
        let (t0, first) = reads[0];
        let (tl, last) = *reads.last().unwrap();
        eprintln!(
            "END out {} {} ret {} {}",
            costs.depot_dist(s.depot, first).unwrap_or(f64::NAN),
            t0 + 1,
            costs.depot_dist(s.depot, last).unwrap_or(f64::NAN),
            s.flight.moves().len() - tl - 1
        );
    }
    let mut f = std::fs::File::create("/tmp/legs.csv").unwrap();
    use std::io::Write;
    for (d, m) in &legs {
        writeln!(f, "{d},{m}").unwrap();
    }
    for s in &plan.sorties {
        let reads: Vec<usize> = s.flight.moves().iter().filter_map(|m| m.read).collect();
        let mut e = costs.out(s.depot, reads[0]) + costs.ret(*reads.last().unwrap(), s.depot);
        for w in reads.windows(2) {
            e += costs.leg(w[0], w[1]);
        }
        println!(
            "  depot {} reads {} est(flown order) {:.1} flown {} ratio {:.2}",
            s.depot,
            reads.len(),
            e,
            s.flight.moves().len(),
            s.flight.moves().len() as f64 / e
        );
    }
    let out = std::path::Path::new(&args[2]);
    let _ = std::fs::create_dir_all(out);
    for (k, s) in plan.sorties.iter().enumerate() {
        let mut b = Vec::new();
        aqmaps::report::write_flightpath(&mut b, &s.flight, &world).unwrap();
        std::fs::write(out.join(aqmaps::report::sortie_name(k + 1)), b).unwrap();
    }
    let mut b = Vec::new();
    aqmaps::report::write_fleet_readings(&mut b, &plan, &world).unwrap();
    std::fs::write(out.join("readings.geojson"), b).unwrap();
    let mut b = Vec::new();
    aqmaps::report::write_plan_json(&mut b, &plan, &world).unwrap();
    std::fs::write(out.join("plan.json"), b).unwrap();
}
