//! Planning: from a [`World`] and a start, the shortest legal flight we can
//! find that reads every reachable sensor and comes back.
//!
//! The pipeline:
//! 1. `graph`: obstacle-avoiding distances between the sensors and the
//!    start (a visibility graph of the zones' corners);
//! 2. `tour`: a pool of good orders by iterated 2-opt/Or-opt local search on
//!    estimated move counts, driven by the seed;
//! 3. `beam`: each order is flown by a narrow beam search over the 36
//!    headings, and the best orders are refined by local search with the
//!    beam in the loop (the objective is real moves, not distance);
//! 4. the refined orders are flown by a wide beam; the shortest flight wins;
//! 5. `fallback`: if no beam finishes (odd worlds), sensors that cannot be
//!    reached are set aside with a warning and a breadth-first flier does
//!    the rest.
//!
//! `bound` proves a lower bound on the moves of any legal flight; `chain`
//! one for flights in a given read order (a research measure). Everything
//! here is pure computation: no I/O, no clocks, randomness only from the
//! seed, so the same inputs give the same flight.

pub mod beam;
pub mod bound;
pub mod chain;
pub mod coupled;
pub mod diskpath;
pub mod disks;
pub mod fallback;
mod fields;
pub mod graph;
pub mod legs;
pub mod memo;
pub mod passage;
pub mod targeted;
pub mod tour;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::flight::{Flight, FlightBuilder, IllegalMove};
use crate::geometry::Point;
use crate::world::World;
use beam::{BeamConfig, Estimates, Step};
use graph::{Geodesic, Kind};

/// How hard to try: more effort, fewer moves, more time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Effort {
    /// A quick plan (about a tenth of a second).
    Fast,
    /// The everyday setting (a few tenths of a second).
    #[default]
    Default,
    /// A portfolio of two bigger searches (a few seconds); never worse
    /// than `Default`.
    Max,
}

/// The knobs behind an [`Effort`].
#[derive(Clone, Copy, Debug)]
struct Params {
    /// Iterated-local-search rounds for the order pool.
    ils_rounds: usize,
    /// Distinct orders kept in the pool.
    pool: usize,
    /// Orders in the pool differ in at least this many edges.
    diversity: usize,
    /// Beam width for evaluating an order.
    narrow: usize,
    /// How many of the best orders are refined with the beam in the loop.
    refine: usize,
    /// Beam evaluations allowed per refined order.
    budget: usize,
    /// Only neighbours at most this much worse by the estimate are tried.
    tau: f64,
    /// Beam width for the final flights.
    wide: usize,
    /// Random kicks of the best order, each followed by a short refinement.
    kicks: usize,
    /// Beam evaluations allowed per kick.
    kick_budget: usize,
    /// Independent runs of the whole order search (the first unperturbed).
    restarts: usize,
    /// Relative noise on the tour costs of the extra runs.
    noise: f64,
}

impl Effort {
    fn params(self) -> Params {
        match self {
            Effort::Fast => Params {
                ils_rounds: 300,
                pool: 2,
                diversity: 1,
                narrow: 6,
                refine: 1,
                budget: 60,
                tau: 1.0,
                wide: 48,
                kicks: 0,
                kick_budget: 0,
                restarts: 1,
                noise: 0.0,
            },
            Effort::Default => Params {
                ils_rounds: 600,
                pool: 4,
                diversity: 4,
                narrow: 6,
                refine: 2,
                budget: 200,
                tau: 2.0,
                wide: 160,
                kicks: 0,
                kick_budget: 0,
                restarts: 1,
                noise: 0.0,
            },
            // Max's first search is Default plus kicks and restarts, each
            // of which can only add candidates: never worse than Default.
            Effort::Max => Params {
                kicks: 10,
                kick_budget: 80,
                restarts: 4,
                noise: 0.15,
                ..Effort::Default.params()
            },
        }
    }

    /// The searches an effort runs, each a full order search with its own
    /// knobs; the shortest flight wins (the first on ties). Max adds a
    /// second, differently shaped search: a bigger pool, wider beams in
    /// the refinement and at the end, and a larger refinement budget. The
    /// two find different improvements (measured on 48 real days: kicks
    /// and restarts shortened 3 flights, the wide search 5 others).
    fn portfolio(self) -> Vec<Params> {
        match self {
            Effort::Fast | Effort::Default => vec![self.params()],
            Effort::Max => vec![
                self.params(),
                Params {
                    pool: 8,
                    refine: 4,
                    narrow: 16,
                    budget: 600,
                    wide: 800,
                    ..Effort::Default.params()
                },
            ],
        }
    }
}

/// Every search of `effort`'s portfolio; the shortest flight wins, the
/// first on ties (so adding searches never makes a flight longer).
fn portfolio(ctx: &Ctx, sensors: &[usize], effort: Effort, seed: u64) -> Option<Vec<Step>> {
    let mut best: Option<Vec<Step>> = None;
    for p in effort.portfolio() {
        if let Some(steps) = restarts(ctx, sensors, &p, seed) {
            if best.as_ref().is_none_or(|b| steps.len() < b.len()) {
                best = Some(steps);
            }
        }
    }
    best
}

/// Planner settings.
#[derive(Clone, Copy, Debug)]
pub struct PlanConfig {
    /// Seed for every random choice.
    pub seed: u64,
    /// Effort level.
    pub effort: Effort,
}

/// Something the user should know about a plan.
#[derive(Clone, Debug, PartialEq)]
pub enum Warning {
    /// This sensor is not read.
    Unreachable {
        /// Sensor index.
        sensor: usize,
        /// Why.
        reason: String,
    },
}

/// A planned flight and what is known about it.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The flight (legal by construction).
    pub flight: Flight,
    /// Sensors that could not be read, and why.
    pub warnings: Vec<Warning>,
    /// No legal flight reading the same sensors can have fewer moves.
    pub lower_bound: Option<usize>,
}

/// Why no flight could be planned at all.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The start is not a free position.
    #[error(transparent)]
    Start(#[from] IllegalMove),
    /// The drone cannot make a single legal move and come back.
    #[error("no legal flight from this start can return to it")]
    Stuck,
    /// A search produced a step the flight model refused (a bug).
    #[error("internal error: planned step refused: {0}")]
    Internal(IllegalMove),
}

/// Everything the order search needs.
struct Ctx<'a> {
    world: &'a World,
    graph: &'a Geodesic,
    start: Point,
    /// Target index of the start in `graph`.
    start_target: usize,
    /// Per sensor, how many beams that did not finish got stuck before
    /// it ([`beam::Stuck`]): what a failed order search tells the fleet.
    stuck: std::cell::RefCell<Vec<u32>>,
}

impl<'a> Ctx<'a> {
    /// The search context for `world`, whose `graph` has the sensors as
    /// targets `0..n` and the start as target `n`.
    fn new(world: &'a World, graph: &'a Geodesic, start: Point) -> Ctx<'a> {
        let n = world.sensors().len();
        Ctx { world, graph, start, start_target: n, stuck: std::cell::RefCell::new(vec![0; n]) }
    }

    /// The relaxed (continuous) length of a flight along `order`, in moves.
    fn relaxed(&self, order: &[usize]) -> f64 {
        let centres: Vec<Point> = order.iter().map(|&i| self.world.sensors()[i].position).collect();
        let rules = self.world.rules();
        let r = rules.read_range() * 0.9;
        diskpath::length(self.start, &centres, r, rules.return_range(), rules.move_length(), 4)
            / rules.move_length()
    }

    fn fly(&self, order: &[usize], width: usize) -> Option<Vec<Step>> {
        let est = Estimates::new(self.world, self.graph, order, self.start_target);
        let rules = self.world.rules();
        let cfg = BeamConfig { width, cell: 2.0e-5 * rules.scale(), max_moves: rules.max_moves() };
        match beam::search_or_stuck(&est, self.start, &cfg) {
            Ok(steps) => Some(steps),
            Err(beam::Stuck { at }) => {
                if let Some(s) = at {
                    if let Some(c) = self.stuck.borrow_mut().get_mut(s) {
                        *c += 1;
                    }
                }
                None
            }
        }
    }

    /// The sensor most beams got stuck before (the lowest index on ties),
    /// if any beam got stuck before a sensor.
    fn most_stuck(&self) -> Option<usize> {
        let stuck = self.stuck.borrow();
        let (at, &count) =
            stuck.iter().enumerate().max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(&a.0)))?;
        (count > 0).then_some(at)
    }
}

/// Estimated cost of an order: start, the sensors, back to the start.
fn order_cost(costs: &tour::Costs, order: &[usize]) -> f64 {
    let Some((&first, _)) = order.split_first() else {
        return 0.0;
    };
    let last = order[order.len() - 1];
    let mut c = costs.get(0, first + 1) + costs.get(last + 1, 0);
    for w in order.windows(2) {
        c += costs.get(w[0] + 1, w[1] + 1);
    }
    c
}

/// Orders longer than this rank at most [`RANKED`] neighbours.
const LONG_ORDER: usize = 64;
/// See [`LONG_ORDER`].
const RANKED: usize = 300;
/// Orders longer than this (a campus day has 33 sensors) divide the
/// refinement budgets by [`LONG_BUDGET_DIVISOR`] and halve the final beam.
const LONG_BUDGET_ORDER: usize = 40;
/// A one-sensor order's second beam is this share of the wide one.
const ONE_SENSOR_WIDE_SHARE: usize = 8;
/// See [`LONG_BUDGET_ORDER`].
const LONG_BUDGET_DIVISOR: usize = 2;

/// Or-opt and 2-opt neighbours of `order` that the estimate says are at
/// most `tau` worse, most promising first.
fn neighbours(ctx: &Ctx, costs: &tour::Costs, order: &[usize], tau: f64) -> Vec<Vec<usize>> {
    let base = order_cost(costs, order);
    let m = order.len();
    let mut out: Vec<(f64, Vec<usize>)> = Vec::new();
    for len in 1..=3usize.min(m.saturating_sub(1)) {
        for i in 0..=m - len {
            let mut rest = order.to_vec();
            let seg: Vec<usize> = rest.drain(i..i + len).collect();
            for j in 0..=rest.len() {
                if j == i {
                    continue;
                }
                for reversed in [false, true] {
                    if reversed && len == 1 {
                        continue;
                    }
                    let mut o = rest.clone();
                    if reversed {
                        o.splice(j..j, seg.iter().rev().copied());
                    } else {
                        o.splice(j..j, seg.iter().copied());
                    }
                    let d = order_cost(costs, &o) - base;
                    if d < tau {
                        out.push((d, o));
                    }
                }
            }
        }
    }
    for i in 0..m {
        for j in i + 1..m {
            let mut o = order.to_vec();
            o[i..=j].reverse();
            let d = order_cost(costs, &o) - base;
            if d < tau {
                out.push((d, o));
            }
        }
    }
    // Long orders (fleet sorties, far beyond a campus day's 33 sensors)
    // have thousands of survivors, and the relaxed length costs O(m) each:
    // only the most promising by the estimate are ranked.
    if m > LONG_ORDER && out.len() > RANKED {
        out.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
        out.truncate(RANKED);
    }
    // Rank the survivors by the relaxed path length, which knows that a
    // read point serves two legs.
    for (key, o) in &mut out {
        *key = ctx.relaxed(o);
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
    out.dedup_by(|a, b| a.1 == b.1);
    out.into_iter().map(|(_, o)| o).collect()
}

/// Local search on an order with the narrow beam as the objective: take the
/// first neighbour that flies in fewer moves (or in as many, with a lower
/// estimated cost), until none does or the budget of beam runs is spent.
fn refine(
    ctx: &Ctx,
    costs: &tour::Costs,
    order: Vec<usize>,
    moves: usize,
    p: &Params,
    budget: usize,
) -> (Vec<usize>, usize) {
    let (mut cur, mut cur_moves, mut evals) = (order, moves, 0);
    'improve: loop {
        let base = ctx.relaxed(&cur);
        for o in neighbours(ctx, costs, &cur, p.tau) {
            if evals >= budget {
                break 'improve;
            }
            evals += 1;
            if let Some(steps) = ctx.fly(&o, p.narrow) {
                // Fewer moves, or as many with a better estimate (a walk
                // on the plateau that cannot cycle: the estimate falls).
                let better = steps.len() < cur_moves
                    || (steps.len() == cur_moves && ctx.relaxed(&o) < base - 1e-9);
                if better {
                    cur_moves = steps.len();
                    cur = o;
                    continue 'improve;
                }
            }
        }
        break;
    }
    (cur, cur_moves)
}

/// A random kick for an order: reverse a random stretch, or swap two
/// stretches (a double bridge), so the refinement can leave a local optimum.
fn kick(order: &[usize], rng: &mut ChaCha8Rng) -> Vec<usize> {
    use rand::Rng;
    let m = order.len();
    let mut o = order.to_vec();
    if m < 4 {
        return o;
    }
    if rng.gen_bool(0.5) {
        let len = rng.gen_range(3..=8.min(m));
        let i = rng.gen_range(0..=m - len);
        o[i..i + len].reverse();
    } else {
        let mut cuts = [rng.gen_range(0..m), rng.gen_range(0..m), rng.gen_range(0..m)];
        cuts.sort_unstable();
        let [a, b, c] = cuts;
        o = [&order[..a], &order[b..c], &order[a..b], &order[c..]].concat();
    }
    o
}

/// The best flight the order search finds for `sensors`, if any beam
/// finishes.
fn search_orders(
    ctx: &Ctx,
    sensors: &[usize],
    p: &Params,
    seed: u64,
    noise: f64,
) -> Option<Vec<Step>> {
    if sensors.is_empty() {
        return None;
    }
    if let [sensor] = *sensors {
        return one_sensor(ctx, sensor, p);
    }
    // Node 0 is the start, node k + 1 is sensors[k]; costs are symmetric
    // estimates of moves (see `beam::leg_estimate`).
    let target = |node: usize| if node == 0 { ctx.start_target } else { sensors[node - 1] };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // With `noise` > 0 the pool is built on randomly perturbed costs, so
    // different seeds explore different orders (used by restarts).
    let rules = ctx.world.rules();
    // Long orders (fleet sorties, where sensors are dense) price a leg as
    // flown sorties do, `(d − 0.65 r)/L`, not `(d − 2r)/L`: a constant per
    // leg changes no tour, but the floor of one move does, and dense
    // sensors sit right at it (see `beam::LEG_DISCOUNT`; city-400
    // and a generated 300 over three seeds: 4,400 moves against 4,428).
    let long = sensors.len() > LONG_BUDGET_ORDER;
    let leg = |d: f64| {
        if long {
            ((d - beam::LEG_DISCOUNT * rules.read_range()) / rules.move_length()).max(1.0)
        } else {
            beam::leg_estimate(rules, d)
        }
    };
    let node_costs = tour::Costs::new(sensors.len() + 1, |i, j| {
        use rand::Rng;
        let d = ctx.graph.between(target(i), target(j));
        let c = if i == 0 || j == 0 { beam::ret_estimate(rules, d) } else { leg(d) };
        if noise > 0.0 {
            c * (1.0 + noise * rng.gen_range(-1.0..1.0))
        } else {
            c
        }
    });
    let pool = tour::best_tours(&node_costs, p.ils_rounds, p.pool, p.diversity, &mut rng);
    // Orders as sensor indices; costs indexed by sensor index + 1.
    let n = ctx.world.sensors().len();
    let costs = tour::Costs::new(n + 1, |i, j| {
        let (ti, tj) = (if i == 0 { n } else { i - 1 }, if j == 0 { n } else { j - 1 });
        let d = ctx.graph.between(ti, tj);
        if i == 0 || j == 0 {
            beam::ret_estimate(rules, d)
        } else {
            leg(d)
        }
    });
    let mut flown: Vec<(usize, Vec<usize>)> = Vec::new();
    for (_, t) in &pool {
        let fwd: Vec<usize> = t[1..].iter().map(|&k| sensors[k - 1]).collect();
        let rev: Vec<usize> = fwd.iter().rev().copied().collect();
        for order in [fwd, rev] {
            if let Some(steps) = ctx.fly(&order, p.narrow) {
                flown.push((steps.len(), order));
            }
        }
    }
    flown.sort_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
    let mut refined: Vec<(Vec<usize>, usize)> = flown
        .iter()
        .take(p.refine)
        .map(|(moves, order)| refine(ctx, &costs, order.clone(), *moves, p, p.budget))
        .collect();
    // Kicks: perturb the best refined order and refine again; keep what is
    // no worse (iterated local search with the beam in the loop).
    if let Some(best_idx) = (0..refined.len()).min_by_key(|&i| refined[i].1) {
        let (mut best, mut best_moves) = refined[best_idx].clone();
        for _ in 0..p.kicks {
            let o = kick(&best, &mut rng);
            let Some(steps) = ctx.fly(&o, p.narrow) else { continue };
            let (o, moves) = refine(ctx, &costs, o, steps.len(), p, p.kick_budget);
            if moves <= best_moves {
                best = o;
                best_moves = moves;
            }
        }
        refined.push((best, best_moves));
    }
    let mut finals: Vec<Vec<usize>> = refined.into_iter().map(|(o, _)| o).collect();
    finals.extend(flown.iter().skip(p.refine).take(2).map(|(_, o)| o.clone()));
    if finals.is_empty() {
        // No narrow beam finished: give the pool's orders a wide beam.
        finals = flown.into_iter().map(|(_, o)| o).collect();
        if finals.is_empty() {
            finals = pool
                .iter()
                .map(|(_, t)| t[1..].iter().map(|&k| sensors[k - 1]).collect())
                .collect();
        }
    }
    // The same order twice (the best refined one is kept again when there
    // are no kicks) would only fly the same wide beam again.
    let mut distinct: Vec<Vec<usize>> = Vec::with_capacity(finals.len());
    for order in finals {
        if !distinct.contains(&order) {
            distinct.push(order);
        }
    }
    let mut best: Option<Vec<Step>> = None;
    for order in &distinct {
        if let Some(steps) = ctx.fly(order, p.wide) {
            if best.as_ref().is_none_or(|b| steps.len() < b.len()) {
                best = Some(steps);
            }
        }
    }
    best
}

/// A flight reading one sensor: no order to choose, only a way there and
/// back. The narrow beam, a beam of an eighth of the wide one's width and
/// the breadth-first way out and back ([`fallback::out_and_back`]); the
/// shortest wins, the beams on ties; the wide beam flies only where
/// neither beam finds a flight. The way out is searched at most half the best
/// beam's flight and a move long (no shorter flight has a longer shortest
/// way out), deepening from a few moves beyond the straight line, so a
/// sensor the beams cannot get to costs a short search where the way is
/// short. A fleet sortie to a sensor at the edge of reach flew the wide
/// beam for 3 to 9 s (Kotka, depots on one side, five such sorties of 145
/// to 149 moves): the three together take about 1 to 4 s and fly as few
/// moves, and on Helsinki 200 a sensor at the end of a narrow street
/// that the beams reach in 81 moves is flown in 77.
fn one_sensor(ctx: &Ctx, sensor: usize, p: &Params) -> Option<Vec<Step>> {
    let rules = ctx.world.rules();
    let limit = rules.max_moves();
    let narrow = ctx.fly(&[sensor], p.narrow);
    let mid = ctx.fly(&[sensor], (p.wide / ONE_SENSOR_WIDE_SHARE).max(p.narrow));
    // Where both fail (a narrow slit), the wide one may not: on Helsinki
    // 300 it flew 6 moves where the way out and back took 7.
    let beam = [narrow, mid]
        .into_iter()
        .flatten()
        .min_by_key(|s| s.len())
        .or_else(|| ctx.fly(&[sensor], p.wide));
    let straight = ctx.world.sensors()[sensor].position.dist(ctx.start) - rules.read_range();
    let straight = (straight / rules.move_length()).ceil().max(0.0) as usize;
    // Where no beam finished, a way out of more than twice the straight
    // line is not looked for: the full planner's fallback is still there.
    let max_out = match &beam {
        Some(b) => b.len() / 2 + 1,
        None => (limit / 2 + 1).min(2 * straight + 8),
    };
    let mut out = (straight + 4).min(max_out);
    let way = loop {
        let last = out >= max_out;
        // The finer cell (16 times the positions) only where no beam flew
        // the sensor: after a beam it could only shorten a flight there
        // is. On a Kotka world with two depots (README) it took 4 s of
        // the day's 63, and memory 134 → 69 MB, for the same bytes.
        let fine = last && beam.is_none();
        if let Some(w) = fallback::out_and_back(ctx.world, ctx.start, sensor, out, fine) {
            break Some(w).filter(|w| w.len() <= limit);
        }
        if last {
            break None;
        }
        out = (out + out / 4 + 4).min(max_out);
    };
    match (beam, way) {
        (Some(b), Some(w)) => Some(if w.len() < b.len() { w } else { b }),
        (b, w) => b.or(w),
    }
}

/// The order search, plus `p.restarts - 1` more runs on randomly perturbed
/// costs with seeds derived from `seed`; the shortest flight wins (the
/// first on ties, so more restarts never make a flight longer).
fn restarts(ctx: &Ctx, sensors: &[usize], p: &Params, seed: u64) -> Option<Vec<Step>> {
    // Long orders (fleet sorties) make every beam run and every ranked
    // neighbour dearer: a smaller refinement budget and final beam.
    let long = sensors.len() > LONG_BUDGET_ORDER;
    let scaled = Params {
        budget: p.budget / LONG_BUDGET_DIVISOR,
        kick_budget: p.kick_budget / LONG_BUDGET_DIVISOR,
        wide: p.wide / 2,
        ..*p
    };
    let p = if long { &scaled } else { p };
    let mut best = search_orders(ctx, sensors, p, seed, 0.0);
    // One sensor has no order to perturb: a restart would fly the same.
    let restarts = if sensors.len() == 1 { 1 } else { p.restarts as u64 };
    for r in 1..restarts {
        let sub = seed ^ r.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        if let Some(steps) = search_orders(ctx, sensors, p, sub, p.noise) {
            if best.as_ref().is_none_or(|b| steps.len() < b.len()) {
                best = Some(steps);
            }
        }
    }
    best
}

/// Plans a flight that reads every sensor of `world` from `start` with the
/// order search alone (the first step of [`plan`], so where it succeeds the
/// flight is the one [`plan`] returns): `None` when no beam finishes within
/// the move limit (the sensors do not fit, or one cannot be reached). No
/// fallback, no lower bound: this is how a fleet sortie is flown.
pub fn plan_complete(
    world: &World,
    start: Point,
    cfg: &PlanConfig,
) -> Result<Option<Flight>, PlanError> {
    Ok(plan_complete_in(world, start, cfg, None)?.ok())
}

/// Why [`plan_complete_in`] found no complete flight.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Unfinished {
    /// The sensor that most of the beams which did not finish could not
    /// get to (they hovered before it until the move limit); `None` when
    /// none stopped before a sensor, or there are more sensors than moves.
    pub stuck: Option<usize>,
}

/// [`plan_complete`] for a world clipped from a city whose corner graphs
/// (`city`, [`graph::CityGraphs`]) are measured once for all its flights,
/// saying what stopped it when no beam finished.
pub fn plan_complete_in(
    world: &World,
    start: Point,
    cfg: &PlanConfig,
    city: Option<&graph::CityGraphs>,
) -> Result<Result<Flight, Unfinished>, PlanError> {
    FlightBuilder::new(world, start)?;
    let n = world.sensors().len();
    if n == 0 || n > world.rules().max_moves() {
        return Ok(Err(Unfinished { stuck: None }));
    }
    let mut targets: Vec<Point> = world.sensors().iter().map(|s| s.position).collect();
    targets.push(start);
    let graph = match city {
        Some(c) => Geodesic::planning_in(world, &targets, c),
        None => Geodesic::new(Kind::Planning, world, &targets),
    };
    let ctx = Ctx::new(world, &graph, start);
    let all: Vec<usize> = (0..n).collect();
    let Some(steps) = portfolio(&ctx, &all, cfg.effort, cfg.seed) else {
        return Ok(Err(Unfinished { stuck: ctx.most_stuck() }));
    };
    let flight = build(world, start, &steps)?;
    if flight.returned() && flight.reads() == n {
        Ok(Ok(flight))
    } else {
        Ok(Err(Unfinished { stuck: None }))
    }
}

/// Plans the flight for `world` from `start`.
pub fn plan(world: &World, start: Point, cfg: &PlanConfig) -> Result<Plan, PlanError> {
    let mut planned = plan_unbounded(world, start, cfg)?;
    let read: Vec<usize> =
        (0..world.sensors().len()).filter(|&i| planned.flight.was_read(i)).collect();
    planned.lower_bound = Some(bound::lower_bound(world, start, &read));
    Ok(planned)
}

/// [`plan`] without the lower bound (`lower_bound` is `None`): for a fleet
/// sortie, whose day has a bound of its own, in a city whose tens of
/// thousands of corners the single-flight bound's exact graph cannot take.
pub fn plan_unbounded(world: &World, start: Point, cfg: &PlanConfig) -> Result<Plan, PlanError> {
    unbounded(world, start, cfg, true)
}

/// [`plan_unbounded`] for a caller whose [`plan_complete_in`] on the same
/// world and start found no flight: its order search over every sensor is
/// not run again (on the same corners it fails the same way: on a Kotka
/// world with two depots, README, 5–6 s for each sensor no flight
/// reached), so this goes straight to the flood and the fallback.
pub fn plan_fallback(world: &World, start: Point, cfg: &PlanConfig) -> Result<Plan, PlanError> {
    unbounded(world, start, cfg, false)
}

fn unbounded(
    world: &World,
    start: Point,
    cfg: &PlanConfig,
    search_first: bool,
) -> Result<Plan, PlanError> {
    // Refuse a bad start before anything else.
    FlightBuilder::new(world, start)?;
    let n = world.sensors().len();
    let mut targets: Vec<Point> = world.sensors().iter().map(|s| s.position).collect();
    targets.push(start);
    // The planning graph and context, built when an order search first
    // needs them.
    let graph = std::cell::OnceCell::new();
    let ctx = std::cell::OnceCell::new();
    let search = |sensors: &[usize]| {
        let g = graph.get_or_init(|| Geodesic::new(Kind::Planning, world, &targets));
        let c = ctx.get_or_init(|| Ctx::new(world, g, start));
        portfolio(c, sensors, cfg.effort, cfg.seed)
    };
    let all: Vec<usize> = (0..n).collect();
    let mut warnings = Vec::new();
    let mut wanted = all.clone();
    // A move reads at most one sensor, so more sensors than the move limit
    // can never all be read: the order search could only fail, slowly
    // (minutes for 1000 sensors). Such days go straight to the fallback,
    // which reads as many as fit and warns about the rest.
    let max_moves = world.rules().max_moves();
    let searchable = |sensors: &[usize]| sensors.len() <= max_moves;
    let first = if search_first && searchable(&all) { search(&all) } else { None };
    let steps = match first {
        Some(steps) => steps,
        None => {
            let reach = fallback::reachable(world, start);
            wanted.retain(|&i| reach[i]);
            for i in (0..n).filter(|&i| !reach[i]) {
                warnings.push(Warning::Unreachable {
                    sensor: i,
                    reason: format!(
                        "no position within {} of it can be reached by legal moves",
                        world.rules().read_range()
                    ),
                });
            }
            let retry =
                if wanted.len() < n && searchable(&wanted) { search(&wanted) } else { None };
            match retry {
                Some(steps) => steps,
                None => fallback::greedy(world, start, &wanted).ok_or(PlanError::Stuck)?,
            }
        }
    };
    let flight = build(world, start, &steps)?;
    if !flight.returned() {
        return Err(PlanError::Stuck);
    }
    for &i in &wanted {
        if !flight.was_read(i) {
            warnings.push(Warning::Unreachable {
                sensor: i,
                reason: format!("it does not fit in a flight of at most {max_moves} moves"),
            });
        }
    }
    Ok(Plan { flight, warnings, lower_bound: None })
}

/// The flight of `steps` from `start`, every move checked as it is made.
fn build(world: &World, start: Point, steps: &[Step]) -> Result<Flight, PlanError> {
    let mut b = FlightBuilder::new(world, start)?;
    for &(h, r) in steps {
        b.step(h, r).map_err(PlanError::Internal)?;
    }
    Ok(b.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Polygon, Rect};
    use crate::world::{NoFlyZone, Sensor};

    /// A no-fly zone with these corners.
    fn zone(name: &str, corners: &[(f64, f64)]) -> NoFlyZone {
        let pts: Vec<Point> = corners.iter().map(|&(x, y)| Point::new(x, y)).collect();
        NoFlyZone { name: name.into(), polygon: Polygon::new(&pts).unwrap() }
    }

    /// A sensor 5 moves from the start and one 26 moves beyond it, with a
    /// limit of 20 moves: in either order the beams read the near one
    /// (first, or on the way) and run out of moves before the far one, and
    /// the failed order search says so (what the fleet's repair moves out
    /// of a route instead of guessing). Without the far one it flies.
    #[test]
    fn an_order_search_that_cannot_finish_says_which_sensor_stopped_it() {
        let area = Rect { min_x: 0.0, min_y: 0.0, max_x: 0.01, max_y: 0.01 };
        let spots = [(0.005, 0.0025), (0.005, 0.0093)];
        let world = World::new(Sensor::at(&spots), vec![], area).unwrap().with_max_moves(20);
        let cfg = PlanConfig { seed: 1, effort: Effort::Fast };
        let start = Point::new(0.005, 0.001);
        let got = plan_complete_in(&world, start, &cfg, None).unwrap();
        assert_eq!(got.err(), Some(Unfinished { stuck: Some(1) }));
        let near = world.restricted(&[0], None);
        assert!(plan_complete_in(&near, start, &cfg, None).unwrap().is_ok());
    }

    /// A sensor 10.5 moves due north on open ground: no flight can read it
    /// in fewer than 10 moves (it is 9.83 moves beyond read range) or come
    /// back in fewer than 9 (the read position is at least 8.83 moves
    /// beyond return range); the way out and back reads on the tenth and
    /// is home within a move of that, and the order search flies the 19.
    #[test]
    fn a_one_sensor_flight_goes_the_shortest_way_there_and_back() {
        let area = Rect { min_x: 0.0, min_y: 0.0, max_x: 0.01, max_y: 0.01 };
        let start = Point::new(0.005, 0.002);
        let world =
            World::new(Sensor::at(&[(0.005, 0.002 + 10.5 * 0.0003)]), vec![], area).unwrap();
        let steps = fallback::out_and_back(&world, start, 0, 20, true).unwrap();
        // Positions are merged per cell, so the way back may miss the
        // one position 9 moves from home by a move.
        assert!((19..=20).contains(&steps.len()), "{}", steps.len());
        assert_eq!(steps.iter().position(|s| s.1.is_some()), Some(9));
        let f = build(&world, start, &steps).unwrap();
        assert!(f.was_read(0) && f.returned());
        // Nine moves out cannot reach it.
        assert!(fallback::out_and_back(&world, start, 0, 9, true).is_none());
        let cfg = PlanConfig { seed: 1, effort: Effort::Default };
        let planned = plan_complete_in(&world, start, &cfg, None).unwrap().unwrap();
        assert_eq!(planned.moves().len(), 19);
    }

    /// A wall between the start and the sensor: the way out and back goes
    /// round it, legally, and the order search's flight (beams against
    /// that way) is no longer.
    #[test]
    fn a_one_sensor_flight_round_a_wall_is_no_longer_than_the_way_round() {
        let area = Rect { min_x: 0.0, min_y: 0.0, max_x: 0.01, max_y: 0.01 };
        let zone =
            zone("wall", &[(0.003, 0.0055), (0.0062, 0.0055), (0.0062, 0.0058), (0.003, 0.0058)]);
        let start = Point::new(0.005, 0.005);
        let world = World::new(Sensor::at(&[(0.005, 0.0066)]), vec![zone], area).unwrap();
        let steps = fallback::out_and_back(&world, start, 0, 75, true).unwrap();
        let f = build(&world, start, &steps).unwrap();
        assert!(f.was_read(0) && f.returned());
        // Round the wall's east end: at least 7.1 moves out beyond read
        // range, and no more than a few moves over that there and back.
        let round = start.dist(Point::new(0.0062, 0.0055))
            + Point::new(0.0062, 0.0058).dist(Point::new(0.005, 0.0066))
            + 0.0003;
        let floor = ((round - 0.0002) / 0.0003).ceil() as usize;
        assert!(steps.len() >= 2 * floor - 2 && steps.len() <= 2 * floor + 4, "{}", steps.len());
        let cfg = PlanConfig { seed: 1, effort: Effort::Default };
        let planned = plan_complete_in(&world, start, &cfg, None).unwrap().unwrap();
        assert!(planned.moves().len() <= steps.len());
    }

    /// The full planner without its first order search ([`plan_fallback`],
    /// for a fleet loner whose order search just failed) ends where
    /// [`plan_unbounded`] ends: a sensor in the open is read and the drone
    /// comes back; one deep inside a zone is reported unreachable, by
    /// both, with a flight that comes back without it.
    #[test]
    fn the_fallback_without_the_first_search_reads_what_the_full_planner_reads() {
        let area = Rect { min_x: 0.0, min_y: 0.0, max_x: 0.01, max_y: 0.01 };
        let zone = zone("block", &[(0.004, 0.004), (0.008, 0.004), (0.008, 0.008), (0.004, 0.008)]);
        let start = Point::new(0.001, 0.001);
        let cfg = PlanConfig { seed: 1, effort: Effort::Default };
        for (spot, readable) in [((0.003, 0.0065), true), ((0.006, 0.006), false)] {
            let world = World::new(Sensor::at(&[spot]), vec![zone.clone()], area).unwrap();
            for planned in [plan_fallback(&world, start, &cfg), plan_unbounded(&world, start, &cfg)]
            {
                let planned = planned.unwrap();
                assert!(planned.flight.returned(), "{spot:?}");
                assert!(planned.flight.moves().len() <= world.rules().max_moves());
                assert_eq!(planned.flight.was_read(0), readable, "{spot:?}");
                let warned = planned
                    .warnings
                    .iter()
                    .any(|w| matches!(w, Warning::Unreachable { sensor: 0, .. }));
                assert_eq!(warned, !readable, "{spot:?}");
            }
        }
    }
}
