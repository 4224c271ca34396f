//! Fleet planning: a whole day of sorties over a world with depots. Each
//! sortie takes off from a depot, reads some sensors and lands back at the
//! same depot within the move limit; every sensor is read at most once;
//! total moves are as few as we can make them.
//!
//! The pipeline, all pure computation (no I/O, no clocks that change
//! results, randomness only from the seed):
//! 1. `reach`: sensors that no legal sortie can read, provably (inside a
//!    zone, outside the area, beyond half a sortie from every depot, or
//!    needing more moves than the limit, straight or round the zones), are
//!    set aside as unreachable;
//! 2. `costs`: obstacle-aware move estimates on candidate pairs (a local
//!    visibility graph of the zones' `corners`, nearest neighbours on a
//!    grid, on-demand pairs cached);
//! 3. `routes`: which sensors each sortie reads and in which order — our
//!    own savings construction and granular local search with seeded
//!    ruin-and-recreate, under a cap on each route's estimate;
//! 4. every route is flown with the single-flight planner
//!    ([`crate::plan::plan_complete`], reads on the way, return as part of
//!    the search) in a world clipped to the route's neighbourhood, in
//!    parallel; the flown moves are the judge: a route that does not fit in
//!    the move limit gives up sensors to other routes (repair), one whose
//!    beams all hovered before one sensor gives up that sensor to a sortie
//!    of its own, and every
//!    route's cap is recalibrated from its flight; this repeats until all
//!    fit; then the routes are searched again under the calibrated caps,
//!    and the routes that search changed are flown (at the default effort
//!    only where it changed at most `PASS_FLIGHTS`) and kept if the day
//!    then flies shorter, every sensor kept;
//! 5. a sensor that was in no route, or that no route could keep, is read
//!    by a detour from a flown sortie where no sortie of its own could be
//!    as short (`splice`), or gets a sortie of its own with the full
//!    single-flight planner (its fallback finds ways the estimates miss)
//!    or is reported unreachable; then a sortie of a few reads (a single
//!    sensor's above all) is dissolved where detours from other sorties'
//!    flights read all its sensors in fewer moves (`splice`),
//!    and the sensor of every single-sensor sortie left is offered to the
//!    sorties nearest to it: one takes it where one flight of both is no
//!    longer than the two apart (flights judge, not estimates);
//! 6. `bound`: a proven lower bound on the total.
//!
//! Every sortie is rebuilt step by step in the full world with
//! [`FlightBuilder`], so a [`FleetPlan`] holds only legal sorties.

pub mod bound;
pub mod corners;
pub mod costs;
pub mod grid;
mod reach;
pub mod routes;
mod sortie;
mod splice;

use std::time::Instant;

use rayon::prelude::*;

use crate::flight::{Flight, FlightBuilder};
use crate::geometry::{Point, Rect};
use crate::plan::graph::CityGraphs;
use crate::plan::{self, Effort, PlanConfig};
use crate::world::World;

use costs::Costs;
pub use reach::provably_unreachable;
use routes::{Route, Solver};
use sortie::{clip_box, estimate_along, predict_with};
pub use sortie::{FleetStats, Sortie};

/// Fleet planner settings.
#[derive(Clone, Copy, Debug)]
pub struct FleetConfig {
    /// Seed for every random choice.
    pub seed: u64,
    /// How hard to try.
    pub effort: Effort,
}

/// The knobs behind an effort.
#[derive(Clone, Copy, Debug)]
struct Knobs {
    /// Ruin-and-recreate rounds per routed sensor.
    rounds_per_sensor: f64,
    /// Mean sensors removed per round.
    removed: usize,
    /// The route cap, as a share of the move limit, before calibration.
    cap_share: f64,
    /// Search-and-fly passes after the first flights calibrated the caps.
    passes: usize,
    /// The most routes a pass may change and still be flown
    /// ([`PASS_FLIGHTS`]); `None`: any number.
    pass_flights: Option<usize>,
    /// Effort of every sortie's flight.
    flight: Effort,
}

/// At the default effort, a pass whose search changed more routes than
/// this is not flown: its flights would cost about as much as the first
/// ones (each sortie's flight is the day's expensive step, seconds on real
/// blocks), for a gain the estimates cannot promise. Measured one pass
/// each, flown whatever it changed, on 15 worlds (README "Fleet figures"):
/// every pass that changed at most 4 routes flew no longer (Helsinki 200
/// 844 → 755 moves, where the first flights showed a route 20 % under its
/// estimate; Kotka 100 1,023 → 995; five others 1 to 3 shorter, or the
/// same), while those changing 7 to 12 cost 10 to 44 s and flew longer
/// (Helsinki 300, hd), lost a sensor (kd, Kotka 300) or gained a little
/// (a random Kotka 200, ks250).
const PASS_FLIGHTS: usize = 4;

impl Knobs {
    fn of(effort: Effort) -> Knobs {
        // Routes are first capped a little under the limit: flights come
        // out within a few percent of their estimates, either way (city-400
        // and a generated 1,000: 0.95 left no route to repair at the
        // default effort; 0.92 flew 36 more moves on the 1,000).
        let cap_share = 0.95;
        match effort {
            Effort::Fast => Knobs {
                rounds_per_sensor: 100.0,
                removed: 10,
                cap_share,
                passes: 0,
                pass_flights: None,
                flight: Effort::Fast,
            },
            Effort::Default => Knobs {
                rounds_per_sensor: 200.0,
                removed: 10,
                cap_share,
                passes: 1,
                pass_flights: Some(PASS_FLIGHTS),
                flight: Effort::Default,
            },
            Effort::Max => Knobs {
                rounds_per_sensor: 1000.0,
                removed: 10,
                cap_share,
                passes: 3,
                pass_flights: None,
                flight: Effort::Default,
            },
        }
    }
}

/// A planned day.
#[derive(Clone, Debug)]
pub struct FleetPlan {
    /// The sorties, in the order they are numbered (1, 2, ...).
    pub sorties: Vec<Sortie>,
    /// Sensors no sortie reads, with the reason.
    pub unreachable: Vec<(usize, String)>,
    /// No legal plan reading every reachable sensor has fewer moves in all.
    pub lower_bound: Option<usize>,
    /// How it was made.
    pub stats: FleetStats,
}

impl FleetPlan {
    /// Total moves of all sorties.
    pub fn total_moves(&self) -> usize {
        self.sorties.iter().map(|s| s.flight.moves().len()).sum()
    }

    /// Was sensor `i` read by some sortie?
    pub fn was_read(&self, i: usize) -> bool {
        self.sorties.iter().any(|s| s.flight.was_read(i))
    }
}

/// Why no plan could be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FleetError {
    /// The world has no depot.
    #[error("the world has no depot")]
    NoDepot,
    /// A planned step was refused by the flight model (a bug).
    #[error("internal error: a planned sortie step was refused: {0}")]
    Internal(String),
}

/// At most this many rounds of [`settle`].
const SETTLE_ROUNDS: usize = 6;

/// Measures exactly the legs the routes use whose costs were guesses
/// ([`Costs::settle`]) and, where that changed a cost, searches again
/// from the routes as they are (`rounds` of ruin and recreate), until the
/// routes use no guessed leg or [`SETTLE_ROUNDS`] are done. Returns the
/// sensors that no route could keep.
fn settle(
    costs: &Costs,
    solver: &mut Solver,
    routable: &[usize],
    rounds: usize,
    removed: usize,
) -> Vec<usize> {
    let mut lost = Vec::new();
    for _ in 0..SETTLE_ROUNDS {
        let routes = solver.routes();
        if costs.settle(routes.iter().map(|r| &r.seq[..])) == 0 {
            break;
        }
        lost.extend(solver.reprice());
        solver.local_search(routable);
        solver.iterate(rounds, removed);
        solver.local_search(routable);
    }
    lost
}

/// How sorties are flown: the single-flight planner's settings, and the
/// city's corner graphs its planning graphs look pairs up in (the bound
/// rule's measured on first use).
struct Flying<'a> {
    cfg: PlanConfig,
    city: CityGraphs<'a>,
}

/// A sensor moved out of routes that did not fit more often than this
/// gets a sortie of its own (see `fly_until_fit`).
const MAX_MOVES_OUT: usize = 3;

/// How a route's flight came out.
enum Flown {
    /// Read every sensor and returned within the move limit.
    Fits(Flight),
    /// Only with this many moves (over the limit).
    Over(usize),
    /// Not at all (a sensor the move-level search cannot reach in the
    /// box): `stuck` is the sensor (world index) the beams could not get
    /// to, when they said ([`plan::Unfinished`]).
    Fails { stuck: Option<usize> },
}

/// Do routes `a` and `b` fly the same ([`fly_route`] flies a route's
/// sensors in world order): the same depot and the same sensors?
fn flies_as(a: &Route, b: &Route) -> bool {
    let sorted = |r: &Route| {
        let mut v = r.seq.clone();
        v.sort_unstable();
        v
    };
    a.depot == b.depot && a.seq.len() == b.seq.len() && sorted(a) == sorted(b)
}

/// Flies one route (its sensors in world order, so a one-route campus
/// day is exactly the single flight) in its box and rebuilds the flight in
/// the full world. A route that fails in its box is not flown again in a
/// wider one: on eight worlds (three random Kotka ones, the built Kotka and
/// Helsinki, helsinki-120, the railway square, city-400) not one of eight
/// such retries at 2.5 times the margin read every sensor, and they were a
/// third of the flying time on the random Kotka worlds. The repair moves the
/// failing route's costliest sensors to other routes instead, and a sensor
/// that ends alone is flown in a box half a sortie's reach around it.
fn fly_route(world: &World, route: &Route, fly: &Flying) -> Result<Flown, FleetError> {
    let depot = world.depots()[route.depot].position;
    let mut sensors: Vec<usize> = route.seq.iter().map(|&s| s as usize).collect();
    sensors.sort_unstable();
    let limit = world.rules().max_moves();
    let clip = clip_box(world, &sensors, depot);
    // One flight with room beyond the limit: where it fits, the beam's
    // layers are the same as with the real limit, and where it does not,
    // it says by how much.
    let sub = world.restricted(&sensors, clip).with_max_moves(limit + limit / 2);
    let planned = plan::plan_complete_in(&sub, depot, &fly.cfg, Some(&fly.city))
        .map_err(|e| FleetError::Internal(e.to_string()))?;
    match planned {
        Ok(f) if f.moves().len() <= limit => rebuild(world, depot, &f, &sensors).map(Flown::Fits),
        Ok(f) => Ok(Flown::Over(f.moves().len())),
        Err(plan::Unfinished { stuck }) => Ok(Flown::Fails { stuck: stuck.map(|k| sensors[k]) }),
    }
}

/// The flight `f` of a restricted world (sensor `k` there is `sensors[k]`
/// here) rebuilt step by step in `world`.
fn rebuild(
    world: &World,
    depot: Point,
    f: &Flight,
    sensors: &[usize],
) -> Result<Flight, FleetError> {
    let mut b =
        FlightBuilder::new(world, depot).map_err(|e| FleetError::Internal(e.to_string()))?;
    for m in f.moves() {
        b.step(m.heading, m.read.map(|k| sensors[k]))
            .map_err(|e| FleetError::Internal(e.to_string()))?;
    }
    Ok(b.finish())
}

/// Flies every route slot of `solver` that has no flight in `flown` yet,
/// in parallel, and repairs until every route fits: a route over the move
/// limit gets a cap from its own flight and gives up its most expensive
/// sensors to other routes (which must then be flown again). Every flight
/// also calibrates its route's cap: its estimate times limit over moves.
/// Sensors no route can take are returned; each route of a single sensor
/// that did not fit is added to `alone_failed` as (sensor, depot), so the
/// sensor's own sortie tries that depot last ([`fly_alone`]).
fn fly_until_fit(
    world: &World,
    solver: &mut Solver,
    flown: &mut Vec<Option<Flight>>,
    fly: &Flying,
    stats: &mut FleetStats,
    alone_failed: &mut Vec<(usize, usize)>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<usize>, FleetError> {
    let limit = world.rules().max_moves() as f64;
    let mut dropped = Vec::new();
    let counter = std::sync::atomic::AtomicUsize::new(0);
    // How often each sensor was moved out of a route that did not fit: a
    // sensor moved too often gets a sortie of its own, so repairs end.
    let mut moved: rustc_hash::FxHashMap<usize, usize> = Default::default();
    loop {
        flown.resize(solver.slots(), None);
        let jobs: Vec<(usize, Route)> = (0..solver.slots())
            .filter(|&k| flown[k].is_none())
            .map(|k| (k, solver.route_at(k)))
            .filter(|(_, r)| !r.seq.is_empty())
            .collect();
        if jobs.is_empty() {
            return Ok(dropped);
        }
        let done_before = flown.iter().filter(|f| f.is_some()).count();
        let total = done_before + jobs.len();
        let results: Vec<(usize, Result<Flown, FleetError>)> = jobs
            .par_iter()
            .map(|(k, route)| {
                let r = fly_route(world, route, fly);
                let c = counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress((done_before + c).min(total), total);
                (*k, r)
            })
            .collect();
        stats.flights_planned += results.len();
        stats.repair_rounds += 1;
        let mut pending: Vec<usize> = Vec::new();
        for (k, r) in results {
            let est = solver.cost_at(k);
            let as_flown = solver.route_at(k);
            let r = r?;
            if let ([s], false) = (as_flown.seq.as_slice(), matches!(r, Flown::Fits(_))) {
                alone_failed.push((*s as usize, as_flown.depot));
            }
            let over = match r {
                Flown::Fits(f) => {
                    let moves = f.moves().len().max(1) as f64;
                    solver.set_cap(k, est * limit / moves);
                    flown[k] = Some(f);
                    continue;
                }
                Flown::Over(m) => m as f64,
                Flown::Fails { stuck } => {
                    // The sensor the beams hovered before, unable to get
                    // within read range of it, gets a sortie of its own
                    // (the full planner's fallback finds ways the beam
                    // misses; unless only that fallback reached it, it is
                    // then offered to the sorties near it); the rest of
                    // the route flies again as it is.
                    // Where the beams did not say, sensors measured along
                    // streets the planning rule does not fly are the
                    // likely reason.
                    let route = solver.route_at(k);
                    let culprits: Vec<usize> = match stuck {
                        Some(s) => vec![s],
                        None => route
                            .seq
                            .iter()
                            .map(|&s| s as usize)
                            .filter(|&s| solver.costs().narrow(s))
                            .collect(),
                    };
                    if !culprits.is_empty() && culprits.len() < route.seq.len() {
                        if stuck.is_some() {
                            stats.sensors_stuck += 1;
                        }
                        for s in culprits {
                            solver.remove(s);
                            dropped.push(s);
                        }
                        continue;
                    }
                    1.3 * limit
                }
            };
            // Shrink the route until its estimate fits its own calibrated
            // cap, taking the sensors out whose removal saves most.
            let new_cap = est * limit / over * 0.99;
            solver.set_cap(k, new_cap);
            pending.extend(solver.shrink(k, new_cap));
            let route = solver.route_at(k);
            if route.seq.len() == 1 && solver.cost_at(k) > new_cap {
                // One sensor that cannot be flown: a loner.
                solver.remove(route.seq[0] as usize);
                dropped.push(route.seq[0] as usize);
            }
        }
        stats.sensors_moved += pending.len();
        pending.sort_unstable();
        for s in pending {
            let times = moved.entry(s).or_insert(0);
            *times += 1;
            if *times > MAX_MOVES_OUT {
                dropped.push(s);
                continue;
            }
            match solver.insert_cheapest(s) {
                Some(k) => {
                    if k < flown.len() {
                        flown[k] = None;
                    }
                }
                None => dropped.push(s),
            }
        }
    }
}

/// Joins routes of the same depot where one flight of both is no longer
/// than their two flights (fewer sorties at an equal total; a campus day
/// split in two by the estimates comes back as the single flight). For
/// each depot the two shortest routes are tried while their estimates fit
/// in the move limit, the depots in parallel; a join that flies longer,
/// or not at all, is not made, and then that depot is done.
fn merge_pass(
    world: &World,
    solver: &mut Solver,
    flown: &mut [Option<Flight>],
    fly: &Flying,
    stats: &mut FleetStats,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(), FleetError> {
    let limit = world.rules().max_moves() as f64;
    let mut done = vec![false; world.depots().len()];
    loop {
        // Per depot still open: its two cheapest flown routes, if they fit.
        let mut tries: Vec<(usize, usize, Route)> = Vec::new();
        for (d, finished) in done.iter_mut().enumerate() {
            if *finished {
                continue;
            }
            let mut own: Vec<(usize, usize)> = (0..solver.slots())
                .filter(|&k| solver.route_at(k).depot == d && !solver.route_at(k).seq.is_empty())
                .filter_map(|k| flown.get(k).cloned().flatten().map(|f| (f.moves().len(), k)))
                .collect();
            own.sort_unstable();
            match own.as_slice() {
                [(ma, a), (mb, b), ..] if (ma + mb) as f64 <= limit + 10.0 => {
                    let mut joined = solver.route_at(*a);
                    joined.seq.extend(solver.route_at(*b).seq);
                    tries.push((*a, *b, joined));
                }
                _ => *finished = true,
            }
        }
        if tries.is_empty() {
            return Ok(());
        }
        let results: Vec<Result<Flown, FleetError>> =
            tries.par_iter().map(|(_, _, r)| fly_route(world, r, fly)).collect();
        stats.flights_planned += results.len();
        progress(stats.flights_planned, stats.flights_planned);
        for ((a, b, _), r) in tries.into_iter().zip(results) {
            let d = solver.route_at(a).depot;
            let apart = flown[a].as_ref().map_or(0, |f| f.moves().len())
                + flown[b].as_ref().map_or(0, |f| f.moves().len());
            match r? {
                Flown::Fits(f) if f.moves().len() <= apart => {
                    solver.merge(a, b);
                    let est = solver.cost_at(a);
                    solver.set_cap(a, est * limit / f.moves().len().max(1) as f64);
                    flown[a] = Some(f);
                    flown[b] = None;
                }
                _ => done[d] = true,
            }
        }
    }
}

/// Plans the day for `world`. `progress(done, total)` is called as sortie
/// flights finish (from worker threads).
pub fn plan_fleet(
    world: &World,
    cfg: &FleetConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<FleetPlan, FleetError> {
    plan_fleet_with(world, cfg, None, progress)
}

/// [`plan_fleet`], or, with `given` routes (another solver's assignment,
/// for comparisons), those routes flown and repaired exactly as ours are,
/// without our own search. Sensors the given routes leave out get a
/// sortie of their own or are reported unreachable.
pub fn plan_fleet_with(
    world: &World,
    cfg: &FleetConfig,
    given: Option<&[Route]>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<FleetPlan, FleetError> {
    plan_with_knobs(world, cfg, Knobs::of(cfg.effort), given, progress)
}

/// [`plan_fleet_with`] by the knobs themselves (the tests turn some off).
fn plan_with_knobs(
    world: &World,
    cfg: &FleetConfig,
    knobs: Knobs,
    given: Option<&[Route]>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<FleetPlan, FleetError> {
    if world.depots().is_empty() {
        return Err(FleetError::NoDepot);
    }
    let flight_cfg = PlanConfig { seed: cfg.seed, effort: knobs.flight };
    let limit = world.rules().max_moves();
    let n = world.sensors().len();
    let mut stats = FleetStats::default();
    let (mut unreachable, candidates) = reach::set_aside(world);

    let t = Instant::now();
    let costs = Costs::new(world);
    // The city's corner graph, measured once for every sortie's flight.
    let shared = costs.corner_graph();
    let bound_cell = std::sync::OnceLock::new();
    let bound = || bound_cell.get_or_init(|| corners::bound_graph(world));
    let fly = Flying { cfg: flight_cfg, city: CityGraphs { planning: &shared, bound: &bound } };
    stats.costs_seconds = t.elapsed().as_secs_f64();
    // Sensors no depot reaches by the estimates get a sortie of their own
    // later, with the full single-flight planner.
    let (routable, loners): (Vec<usize>, Vec<usize>) =
        candidates.iter().partition(|&&i| !costs.depots_of(i).is_empty());
    stats.unrouted = loners.len();

    let t = Instant::now();
    let cap = knobs.cap_share * limit as f64;
    let mut solver = Solver::new(&costs, &routable, cap, cfg.seed);
    let rounds = (knobs.rounds_per_sensor * routable.len() as f64) as usize;
    let mut loners = loners;
    let passes = match given {
        None => {
            solver.construct(&routable);
            solver.local_search(&routable);
            solver.iterate(rounds, knobs.removed);
            solver.local_search(&routable);
            loners.extend(settle(&costs, &mut solver, &routable, rounds / 4, knobs.removed));
            knobs.passes
        }
        Some(routes) => {
            // Keep what the routes may hold: routable sensors, once each,
            // from a depot that serves them.
            let mut taken = vec![false; n];
            let mut kept: Vec<Route> = Vec::new();
            for r in routes {
                let seq: Vec<u32> = r
                    .seq
                    .iter()
                    .copied()
                    .filter(|&s| {
                        let s = s as usize;
                        let ok = s < n
                            && !taken[s]
                            && costs.depot_dist(r.depot, s).is_some()
                            && routable.contains(&s);
                        if ok {
                            taken[s] = true;
                        }
                        ok
                    })
                    .collect();
                if !seq.is_empty() && r.depot < world.depots().len() {
                    kept.push(Route { depot: r.depot, seq });
                }
            }
            solver.set_routes(&kept);
            loners.extend(routable.iter().copied().filter(|&s| !taken[s]));
            0
        }
    };
    stats.routing_seconds = t.elapsed().as_secs_f64();
    stats.estimated_total = solver.total();

    // Fly, judge, repair, until every route fits; then, with every route's
    // cap calibrated by its flight, search again and keep what flies
    // shorter.
    let t = Instant::now();
    let mut flown: Vec<Option<Flight>> = Vec::new();
    // (sensor, depot): a route of that sensor alone from that depot did
    // not fit.
    let mut alone_failed: Vec<(usize, usize)> = Vec::new();
    let dropped = fly_until_fit(
        world,
        &mut solver,
        &mut flown,
        &fly,
        &mut stats,
        &mut alone_failed,
        progress,
    )?;
    let flown_total = |flown: &[Option<Flight>]| -> usize {
        flown.iter().flatten().map(|f| f.moves().len()).sum()
    };
    for pass in 0..passes {
        // The trial's flights go to their own vector: `flown` is only
        // replaced when the pass is kept.
        let before = solver.snapshot();
        let total_before = flown_total(&flown);
        let estimated_before = solver.total();
        let t2 = Instant::now();
        solver.reseed(cfg.seed ^ (pass as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        solver.iterate(rounds / 2, knobs.removed);
        solver.local_search(&routable);
        let lost = settle(&costs, &mut solver, &routable, rounds / 4, knobs.removed);
        stats.routing_seconds += t2.elapsed().as_secs_f64();
        // A route flies the same whatever the order of its sensors
        // (`fly_route`): only a route whose sensors changed is flown again.
        let same = |k: usize| before.route(k).is_some_and(|b| flies_as(&b, &solver.route_at(k)));
        let changed =
            (0..solver.slots()).filter(|&k| !solver.route_at(k).seq.is_empty() && !same(k)).count();
        let bounded = knobs.pass_flights.is_some_and(|most| {
            changed > most || solver.total() >= estimated_before || !lost.is_empty()
        });
        if changed == 0 || bounded {
            solver.restore(&before);
            continue;
        }
        stats.passes_flown += 1;
        // Routes that changed must be flown again.
        let mut trial: Vec<Option<Flight>> = (0..solver.slots())
            .map(|k| if same(k) { flown.get(k).cloned().flatten() } else { None })
            .collect();
        let more = fly_until_fit(
            world,
            &mut solver,
            &mut trial,
            &fly,
            &mut stats,
            &mut alone_failed,
            progress,
        )?;
        if lost.is_empty() && more.is_empty() && flown_total(&trial) < total_before {
            flown = trial;
            stats.passes_kept += 1;
        } else {
            solver.restore(&before);
        }
    }
    merge_pass(world, &mut solver, &mut flown, &fly, &mut stats, progress)?;

    let mut sorties: Vec<Sortie> = (0..solver.slots())
        .filter_map(|k| {
            let f = flown.get(k).cloned().flatten()?;
            let estimate = Some(solver.cost_at(k));
            Some(Sortie { depot: solver.route_at(k).depot, flight: f, estimate, alone: false })
        })
        .collect();

    // Loners: a sortie of their own with the full planner, from the
    // nearest depots, or unreachable.
    loners.extend(dropped);
    loners.sort_unstable();
    loners.dedup();
    let loners = splice::splice_loners(world, &costs, &mut sorties, &loners, &mut stats);
    let loner_sorties: Vec<(usize, Option<(Sortie, bool)>)> =
        loners.par_iter().map(|&i| (i, fly_alone(world, i, &fly, &alone_failed))).collect();
    // Sensors that only the full planner reached, even alone.
    let mut full_only = Vec::new();
    for (i, s) in loner_sorties {
        match s {
            Some((mut s, full)) => {
                let (o, b) = (costs.out(s.depot, i), costs.ret(i, s.depot));
                s.estimate = (o + b).is_finite().then_some(o + b);
                sorties.push(s);
                if full {
                    full_only.push(i);
                }
            }
            None => unreachable.push((
                i,
                provably_unreachable(world, i).unwrap_or_else(|| {
                    "no sortie from any depot reaches a position within read range of it".into()
                }),
            )),
        }
    }
    splice::dissolve_small(world, &costs, &mut sorties, &mut stats);
    absorb_singles(world, &costs, &mut sorties, &full_only, &fly, &mut stats, progress)?;
    stats.flying_seconds = t.elapsed().as_secs_f64();
    unreachable.sort_by_key(|u| u.0);
    // Number sorties by depot, then by their first read.
    sorties.sort_by_key(|s| {
        let first = s.flight.moves().iter().find_map(|m| m.read).unwrap_or(usize::MAX);
        (s.depot, first)
    });

    let t = Instant::now();
    let read: Vec<usize> =
        (0..n).filter(|&i| sorties.iter().any(|s| s.flight.was_read(i))).collect();
    let lower_bound = Some(bound::lower_bound(world, &costs, &read));
    stats.bound_seconds = t.elapsed().as_secs_f64();
    stats.pairs_measured = costs.cached_pairs();
    Ok(FleetPlan { sorties, unreachable, lower_bound, stats })
}

/// How many other sorties a single sensor's sortie is tried in, those
/// whose reads pass nearest first, and how many of them are flown at once
/// (in parallel; the next ones only when none of these took it).
const ABSORB_TRIES: usize = 4;
const ABSORB_BATCH: usize = 2;

/// A host is not offered a single where the cost model, scaled by the
/// host's own flight ([`sortie::predict_with`]), puts the flight of both
/// more than this share over the move limit. Such predictions are close:
/// on the eleven worlds of the README's sweep the offers that flew at all
/// flew from 2.8 moves under to 1 move over their predictions (Kotka 300
/// from two depots: 156 for 155.0, 155 for 156.1, 154 for 156.8; Helsinki
/// 300: 127 for 127.4; an earlier day: 148 for 149.2), and none predicted
/// over 150 fitted. 1.025 leaves 3.75 moves for a miss at 150; at 1.05
/// that Kotka day flew five offers predicted at 155 to 157, none of which
/// could fit, about 20 s of its day.
const OFFER_SLACK: f64 = 1.025;

/// Gives the sensor of every single-sensor sortie to another sortie where
/// one flight of both fits and is no longer than the two flights apart.
/// Judged by flights, not estimates: on real streets the estimates miss
/// ways a flight finds (a sensor in a narrow gap that no depot reaches by
/// the estimates is flown alone), and the routes never see such a sensor.
/// Singles are taken in sensor order; each is tried in the sorties nearest
/// to it, [`ABSORB_BATCH`] at a time, up to [`ABSORB_TRIES`], and of the
/// first batch where some take it, the one that adds fewest moves does.
/// A host the cost model says cannot fit the single ([`OFFER_SLACK`]) is
/// not tried: a flight costs seconds, a prediction nothing. Where the
/// model has no way to the single (a narrow gap), hosts are tried still.
/// Deterministic: batches are fixed, whatever the number of threads. An
/// offer whose sensors did not fit from its depot is not flown again
/// (two singles offered to each other's sorties: on a Kotka world with
/// two depots, README, 21 s of the day).
///
/// A single in `full_only` (its sortie alone needed the full planner's
/// breadth-first fallback) is not offered: a host's flight is planned by
/// the order search, which found no way to it even alone. On the random
/// Kotka world of seed 2 (README) all four offers of such a single failed,
/// each after three to five times a fitting flight's time.
fn absorb_singles(
    world: &World,
    costs: &Costs,
    sorties: &mut Vec<Sortie>,
    full_only: &[usize],
    fly: &Flying,
    stats: &mut FleetStats,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(), FleetError> {
    let limit = world.rules().max_moves();
    let reads = |s: &Sortie| s.flight.read_order();
    let mut singles: Vec<usize> = sorties
        .iter()
        .filter(|s| s.flight.reads() == 1)
        .flat_map(reads)
        .filter(|i| !full_only.contains(i))
        .collect();
    singles.sort_unstable();
    // (depot, sensors sorted) of the offers whose flight did not fit: two
    // singles offered to each other's sorties make the same route twice.
    let key = |r: &Route| -> (usize, Vec<u32>) {
        let mut seq = r.seq.clone();
        seq.sort_unstable();
        (r.depot, seq)
    };
    let mut did_not_fit: Vec<(usize, Vec<u32>)> = Vec::new();
    for i in singles {
        // Still flown alone (an earlier single may have joined it).
        let Some(own) = sorties.iter().position(|s| s.flight.reads() == 1 && s.flight.was_read(i))
        else {
            continue;
        };
        let p = world.sensors()[i].position;
        let alone_moves = sorties[own].flight.moves().len();
        let mut hosts: Vec<(f64, usize)> = sorties
            .iter()
            .enumerate()
            .filter(|&(k, s)| k != own && s.flight.moves().len() < limit)
            .filter(|&(_, s)| {
                predict_with(costs, s.depot, &s.flight, i)
                    .is_none_or(|m| m <= OFFER_SLACK * limit as f64)
            })
            // No flight from the host's depot reads both the single and
            // one of the host's sensors within the limit: no use flying.
            .filter(|&(_, s)| {
                let d = world.depots()[s.depot].position;
                reads(s)
                    .into_iter()
                    .all(|j| bound::pair_floor(world, d, p, world.sensors()[j].position) <= limit)
            })
            .map(|(k, s)| {
                let near = reads(s)
                    .into_iter()
                    .map(|j| world.sensors()[j].position.dist(p))
                    .fold(f64::INFINITY, f64::min);
                (near, k)
            })
            .collect();
        hosts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        hosts.truncate(ABSORB_TRIES);
        let mut best: Option<(usize, usize, Flight)> = None; // (added, host, flight)
        for batch in hosts.chunks(ABSORB_BATCH) {
            let tries: Vec<Route> = batch
                .iter()
                .map(|&(_, k)| {
                    let mut seq: Vec<u32> =
                        reads(&sorties[k]).into_iter().map(|j| j as u32).collect();
                    seq.push(i as u32);
                    Route { depot: sorties[k].depot, seq }
                })
                .collect();
            // A set of sensors that did not fit from this depot is not
            // flown again: it would fly the same (`fly_route`).
            let flown: Vec<Option<Result<Flown, FleetError>>> = tries
                .par_iter()
                .map(|r| (!did_not_fit.contains(&key(r))).then(|| fly_route(world, r, fly)))
                .collect();
            stats.flights_planned += flown.iter().flatten().count();
            progress(stats.flights_planned, stats.flights_planned);
            for ((&(_, k), r), route) in batch.iter().zip(flown).zip(&tries) {
                let Some(r) = r else { continue };
                let r = r?;
                if !matches!(r, Flown::Fits(_)) {
                    did_not_fit.push(key(route));
                }
                if let Flown::Fits(f) = r {
                    let before = sorties[k].flight.moves().len();
                    let after = f.moves().len();
                    let added = after.saturating_sub(before);
                    if after <= before + alone_moves && best.as_ref().is_none_or(|b| added < b.0) {
                        best = Some((added, k, f));
                    }
                }
            }
            if best.is_some() {
                break;
            }
        }
        if let Some((_, k, f)) = best {
            let d = sorties[k].depot;
            sorties[k].estimate = estimate_along(costs, d, &f);
            sorties[k].flight = f;
            sorties[k].alone = false;
            sorties.remove(own);
            stats.singles_absorbed += 1;
        }
    }
    Ok(())
}

/// A sortie for sensor `i` alone, from the nearest depots (up to three),
/// with the full single-flight planner (breadth-first fallback included);
/// and whether the order search alone could not fly it. The order search
/// is tried from every one of those depots before the full planner is
/// tried from any: where the nearest depot is just out of reach, the full
/// planner there is the dearest way to learn it (a Kotka world with two
/// depots, README: 22 s for a flight that did not read the sensor, where
/// the order search from the next depot flew it in 3.6 s). A depot in
/// `alone_failed` with this sensor (its route of this sensor alone did not
/// fit) goes after the others: on a Kotka world with two depots (README)
/// the order search from there failed again, in 20 s, where the other
/// depot flew the sensor in 4–6 s.
fn fly_alone(
    world: &World,
    i: usize,
    fly: &Flying,
    alone_failed: &[(usize, usize)],
) -> Option<(Sortie, bool)> {
    let p = world.sensors()[i].position;
    let mut depots: Vec<(f64, usize)> =
        world.depots().iter().enumerate().map(|(k, d)| (d.position.dist(p), k)).collect();
    depots.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let reach = world.rules().max_reach() + world.rules().read_range();
    let mut near: Vec<usize> =
        depots.iter().take(3).take_while(|&&(d, _)| d <= reach).map(|&(_, k)| k).collect();
    // A depot whose route of this sensor alone did not fit is tried last
    // (stable: nearest first otherwise).
    near.sort_by_key(|&k| alone_failed.contains(&(i, k)));
    let boxed = |k: usize| -> Option<(Point, World)> {
        let depot = world.depots()[k].position;
        let clip = Rect::around([depot, p])?.expanded(world.rules().max_reach() / 2.0);
        let clip = (!clip.covers(&world.area().bbox())).then_some(clip);
        Some((depot, world.restricted(&[i], clip)))
    };
    let sortie = |k: usize, depot: Point, flight: &Flight| -> Option<Sortie> {
        if !(flight.was_read(0) && flight.returned()) {
            return None;
        }
        let f = rebuild(world, depot, flight, &[i]).ok()?;
        Some(Sortie { depot: k, flight: f, estimate: None, alone: true })
    };
    // Each depot's box, cut once for both searches.
    let boxes: Vec<(usize, Point, World)> =
        near.iter().filter_map(|&k| boxed(k).map(|(depot, sub)| (k, depot, sub))).collect();
    // The order search (as a route is flown), from each depot in turn.
    let mut searched: Vec<usize> = Vec::new();
    for &(k, depot, ref sub) in &boxes {
        match plan::plan_complete_in(sub, depot, &fly.cfg, Some(&fly.city)) {
            Ok(Ok(f)) => {
                if let Some(s) = sortie(k, depot, &f) {
                    return Some((s, false));
                }
            }
            Ok(Err(_)) => searched.push(k),
            Err(_) => {}
        }
    }
    // The full planner, breadth-first fallback included (without its
    // order search where that just failed from the same depot).
    for &(k, depot, ref sub) in &boxes {
        let planned = if searched.contains(&k) {
            plan::plan_fallback(sub, depot, &fly.cfg)
        } else {
            plan::plan_unbounded(sub, depot, &fly.cfg)
        };
        if let Ok(planned) = planned {
            if let Some(s) = sortie(k, depot, &planned.flight) {
                return Some((s, true));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests;
