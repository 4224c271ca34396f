//! Dev: dump the estimate matrix of a world as JSON (for external solvers),
//! in hundredths of a move; `relaxed` as a third argument dumps the
//! pairwise-relaxed model (`costs::Model::Relaxed`) instead.
//! `cargo run --release --example dump_costs -- WORLD OUT.json [relaxed]`
use aqmaps::fleet::costs::{Costs, Model};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let world = aqmaps::source::load_world_file(std::path::Path::new(&a[1])).unwrap();
    let costs = match a.get(3).map(String::as_str) {
        Some("relaxed") => Costs::with_model(&world, Model::Relaxed),
        _ => Costs::new(&world),
    };
    let n = costs.len();
    let nd = world.depots().len();
    let s = 100.0;
    let leg: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 0.0 } else { (costs.leg(i, j) * s).round() }).collect())
        .collect();
    let out: Vec<Vec<f64>> =
        (0..nd).map(|d| (0..n).map(|i| (costs.out(d, i) * s).round()).collect()).collect();
    let ret: Vec<Vec<f64>> =
        (0..nd).map(|d| (0..n).map(|i| (costs.ret(i, d) * s).round()).collect()).collect();
    let j = serde_json::json!({"n": n, "depots": nd, "leg": leg, "out": out, "ret": ret});
    std::fs::write(&a[2], j.to_string()).unwrap();
}
