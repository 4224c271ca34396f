//! Development harness: how long the fleet's move-cost estimates take to
//! set up on each world (`fleet::costs::Costs::new`: the city's corner
//! graph, each sensor's candidate neighbours and the depots' fields), the
//! fastest of `RUNS` runs, with the corner graph's size.
//! `cargo run --release --example costs_time -- WORLD ...`
use std::time::Instant;

use aqmaps::fleet::costs::Costs;

const RUNS: usize = 3;

fn main() {
    for path in std::env::args().skip(1) {
        let world = aqmaps::source::load_world_file(std::path::Path::new(&path)).unwrap();
        let mut best = f64::INFINITY;
        let mut pairs = 0;
        for _ in 0..RUNS {
            let t = Instant::now();
            let costs = Costs::new(&world);
            best = best.min(t.elapsed().as_secs_f64());
            pairs = costs.cached_pairs();
        }
        println!(
            "{path}: {} zones, {} sensors: {best:.2} s (best of {RUNS}), {pairs} pairs measured",
            world.zones().len(),
            world.sensors().len()
        );
    }
}
