//! How fleet planning grows with the city: for each size, a generated city
//! (seed 1) is planned, rendered and checked in a child process, which
//! reports its wall time and peak memory (VmHWM from /proc, Linux).
//!
//!     cargo run --release --example fleet_scale -- [--effort fast|default|max] [N ...]
//!
//! Default sizes: 300 1000 3000 10000. Prints one Markdown table row per
//! size. Run it on a quiet machine: it is a benchmark, not a test.

use std::time::Instant;

use aqmaps::fleet::FleetConfig;
use aqmaps::generate::{generate_city, CityParams};
use aqmaps::plan::Effort;

fn effort(name: &str) -> Effort {
    match name {
        "fast" => Effort::Fast,
        "max" => Effort::Max,
        _ => Effort::Default,
    }
}

/// Peak resident memory of this process in kB (0 where /proc is missing).
fn peak_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse().ok()))
        })
        .unwrap_or(0)
}

fn child(n: usize, effort_name: &str) {
    let world = generate_city(&CityParams::new(n, 1));
    let t = Instant::now();
    let cfg = FleetConfig { seed: 5678, effort: effort(effort_name) };
    let outcome = aqmaps::run::day::run(&world, &cfg, &|_, _| {}).expect("a checked plan");
    let secs = t.elapsed().as_secs_f64();
    let plan = &outcome.plan;
    let st = &plan.stats;
    println!(
        "| {n} | {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {} |",
        world.zones().len(),
        world.depots().len(),
        plan.sorties.len(),
        plan.total_moves(),
        plan.lower_bound.map_or("-".into(), |b| b.to_string()),
        st.routing_seconds,
        st.flying_seconds,
        secs,
        peak_kb() as f64 / 1024.0,
        if outcome.report.legal() && outcome.report.complete() { "yes" } else { "NO" },
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--child") {
        child(args[1].parse().expect("a size"), &args[2]);
        return;
    }
    let mut effort_name = "default".to_string();
    let mut sizes = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "--effort" {
            effort_name = it.next().expect("an effort").clone();
        } else {
            sizes.push(a.parse::<usize>().expect("a size"));
        }
    }
    if sizes.is_empty() {
        sizes = vec![300, 1000, 3000, 10000];
    }
    println!("effort {effort_name}, generated cities (seed 1), plan seed 5678");
    println!("| sensors | zones | depots | sorties | moves | lower bound | routing s | flying s | wall s | peak MB | legal & complete |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let me = std::env::current_exe().expect("this program");
    for n in sizes {
        let status = std::process::Command::new(&me)
            .args(["--child", &n.to_string(), &effort_name])
            .status()
            .expect("the child runs");
        assert!(status.success(), "size {n} failed");
    }
}
