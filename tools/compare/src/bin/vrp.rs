//! vrp-core as the sortie router, against aqmaps' own, on one world.
//!
//!     cargo run --release --bin vrp -- WORLD.geojson [--seconds S] [--generations G] [--runs R]
//!
//! Both routers get the same problem: aqmaps' move-cost estimates
//! (`fleet::costs::Costs`: out, leg, return), one vehicle type per depot,
//! the same per-route cap (0.95 × the move limit, in estimated moves).
//! vrp-core's routes are then flown and repaired exactly as aqmaps' own
//! (`fleet::plan_fleet_with`), so the flown totals compare the assignment
//! and nothing else. vrp-core gets a dense matrix over sensors and depots,
//! which is what its `SimpleTransportCost` takes (and why it is only run on
//! worlds of a few thousand sensors).

use std::sync::Arc;
use std::time::Instant;

use aqmaps::fleet::costs::Costs;
use aqmaps::fleet::routes::Route;
use aqmaps::fleet::{plan_fleet, plan_fleet_with, FleetConfig};
use aqmaps::plan::Effort;
use vrp_core::construction::features::create_travel_limit_feature;
use vrp_core::prelude::*;

/// Estimates are scaled to integers-ish distances for vrp-core.
const SCALE: f64 = 100.0;
/// Distance where a depot cannot serve a sensor.
const FAR: f64 = 1e9;
/// The per-route cap aqmaps' own router starts from (`fleet::Knobs`).
const CAP_SHARE: f64 = 0.95;

fn arg(args: &[String], name: &str) -> Option<usize> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok())
}

/// Routes from vrp-core for `world`, and their estimated total (moves).
fn solve_vrp(
    world: &aqmaps::world::World,
    costs: &Costs,
    seconds: usize,
    generations: usize,
) -> GenericResult<(Vec<Route>, f64, usize)> {
    let n = world.sensors().len();
    let nd = world.depots().len();
    let size = n + nd;
    // Location i < n is sensor i; n + d is depot d.
    let mut m = vec![0.0; size * size];
    for i in 0..n {
        for j in 0..n {
            if i != j {
                m[i * size + j] = costs.leg(i, j) * SCALE;
            }
        }
        for d in 0..nd {
            let served = costs.depot_dist(d, i).is_some();
            m[(n + d) * size + i] = if served { costs.out(d, i) * SCALE } else { FAR };
            m[i * size + n + d] = if served { costs.ret(i, d) * SCALE } else { FAR };
        }
    }
    let transport: Arc<dyn TransportCost> = Arc::new(SimpleTransportCost::new(m.clone(), m)?);
    let cap = CAP_SHARE * world.rules().max_moves() as f64 * SCALE;

    let jobs = (0..n)
        .map(|i| SingleBuilder::default().id(&format!("s{i}")).location(i)?.build_as_job())
        .collect::<Result<Vec<_>, _>>()?;
    // As many vehicles per depot as the depot could ever need.
    let per_depot = n.div_ceil(4).max(1);
    let mut vehicles = Vec::new();
    for d in 0..nd {
        for k in 0..per_depot {
            vehicles.push(
                VehicleBuilder::default()
                    .id(&format!("d{d}-{k}"))
                    .add_detail(
                        VehicleDetailBuilder::default()
                            .set_start_location(n + d)
                            .set_end_location(n + d)
                            .build()?,
                    )
                    .capacity(SingleDimLoad::new(n as i32))
                    .build()?,
            );
        }
    }
    let minimize_unassigned = MinimizeUnassignedBuilder::new("min-unassigned").build()?;
    let distance = TransportFeatureBuilder::new("min-distance")
        .set_transport_cost(transport.clone())
        .set_time_constrained(false)
        .build_minimize_distance()?;
    let limit = create_travel_limit_feature(
        "battery",
        transport.clone(),
        ViolationCode(10),
        ViolationCode(11),
        Arc::new(move |_| Some(cap)),
        Arc::new(|_| None),
    )?;
    let goal =
        GoalContextBuilder::with_features(&[minimize_unassigned, distance, limit])?.build()?;
    let problem = Arc::new(
        ProblemBuilder::default()
            .add_jobs(jobs.into_iter())
            .add_vehicles(vehicles.into_iter())
            .with_goal(goal)
            .with_transport_cost(transport)
            .build()?,
    );
    // The most repeatable set-up vrp-core offers: its fixed-seed random
    // source, one thread, a generation budget (it still has a time limit).
    let environment = Arc::new(Environment {
        random: Arc::new(DefaultRandom::new_repeatable()),
        parallelism: vrp_core::rosomaxa::utils::Parallelism::new(1, 1),
        logger: Arc::new(|_| {}),
        ..Environment::default()
    });
    let config = VrpConfigBuilder::new(problem.clone())
        .set_environment(environment)
        .prebuild()?
        .with_max_time(Some(seconds))
        .with_max_generations(Some(generations))
        .build()?;
    let solution = Solver::new(problem, config).solve()?;
    let mut routes = Vec::new();
    for locs in solution.get_locations() {
        let locs: Vec<usize> = locs.collect();
        let depot = locs.first().copied().unwrap_or(n) - n;
        let seq: Vec<u32> = locs.iter().filter(|&&l| l < n).map(|&l| l as u32).collect();
        if !seq.is_empty() {
            routes.push(Route { depot, seq });
        }
    }
    let est: f64 = routes
        .iter()
        .map(|r| {
            let s = &r.seq;
            costs.out(r.depot, s[0] as usize)
                + s.windows(2).map(|w| costs.leg(w[0] as usize, w[1] as usize)).sum::<f64>()
                + costs.ret(s[s.len() - 1] as usize, r.depot)
        })
        .sum();
    Ok((routes, est, solution.unassigned.len()))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: vrp WORLD.geojson [--seconds S] [--generations G] [--runs R]");
        std::process::exit(2);
    };
    let seconds = arg(&args, "--seconds").unwrap_or(60);
    let generations = arg(&args, "--generations").unwrap_or(3000);
    let runs = arg(&args, "--runs").unwrap_or(3);
    let world = aqmaps::source::load_world_file(std::path::Path::new(path)).expect("a world");
    let cfg = FleetConfig { seed: 5678, effort: Effort::Default };
    println!(
        "world {path}: {} sensors, {} depots; vrp-core 1.25.0 ({seconds} s / {generations} generations, 1 thread, repeatable random)",
        world.sensors().len(),
        world.depots().len()
    );
    println!("| router | run | routing s | estimated moves | unassigned | flown moves | sorties | total s |");
    println!("|---|---|---|---|---|---|---|---|");

    let t = Instant::now();
    let ours = plan_fleet(&world, &cfg, &|_, _| {}).expect("a plan");
    println!(
        "| aqmaps (default) | 1 | {:.1} | {:.1} | 0 | {} | {} | {:.1} |",
        ours.stats.routing_seconds,
        ours.stats.estimated_total,
        ours.total_moves(),
        ours.sorties.len(),
        t.elapsed().as_secs_f64()
    );
    let costs = Costs::new(&world);
    for run in 1..=runs {
        let t = Instant::now();
        let (routes, est, unassigned) =
            solve_vrp(&world, &costs, seconds, generations).expect("vrp-core solved");
        let routing = t.elapsed().as_secs_f64();
        let flown = plan_fleet_with(&world, &cfg, Some(&routes), &|_, _| {}).expect("a plan");
        println!(
            "| vrp-core | {run} | {routing:.1} | {est:.1} | {unassigned} | {} | {} | {:.1} |",
            flown.total_moves(),
            flown.sorties.len(),
            t.elapsed().as_secs_f64()
        );
    }
}
