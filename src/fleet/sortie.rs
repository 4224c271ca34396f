//! A sortie of a fleet plan and the figures of how a plan was made: the
//! values the planner's steps (`mod.rs`, which flies and repairs routes,
//! and `splice`, which adds detours to flown sorties) pass between them,
//! the cost model's moves along a flown sortie, and the box a route's
//! flight is planned in. Nothing is planned or flown here.

use super::costs::Costs;
use crate::flight::Flight;
use crate::geometry::{Point, Rect};
use crate::world::World;

/// One sortie: a depot and a legal flight from it (sensor indices are the
/// world's).
#[derive(Clone, Debug)]
pub struct Sortie {
    /// Index of the depot in the world.
    pub depot: usize,
    /// The flight, legal in the world by construction.
    pub flight: Flight,
    /// What the router estimated this sortie's sensors would take, in
    /// moves (its cost model, `costs`), against which the flight's moves
    /// tell how good the estimates were; `None` when no depot reaches the
    /// sensor by the estimates.
    pub estimate: Option<f64>,
    /// Flown alone, with the full single-flight planner, because no route
    /// kept its sensor (or no depot reaches it by the estimates).
    pub alone: bool,
}

/// Figures about how a plan was made, for reports and benchmarks.
#[derive(Clone, Debug, Default)]
pub struct FleetStats {
    /// Seconds measuring costs.
    pub costs_seconds: f64,
    /// Seconds assigning sensors to routes.
    pub routing_seconds: f64,
    /// Seconds flying sorties (all rounds).
    pub flying_seconds: f64,
    /// Seconds proving the lower bound.
    pub bound_seconds: f64,
    /// The routes' estimated total after routing (estimated moves).
    pub estimated_total: f64,
    /// Sortie flights planned in all (repairs included).
    pub flights_planned: usize,
    /// Flown-then-repaired rounds.
    pub repair_rounds: usize,
    /// Search-and-fly passes whose changed routes were flown, and of them
    /// those kept (their routes flew shorter in all, every sensor kept).
    pub passes_flown: usize,
    /// See [`FleetStats::passes_flown`].
    pub passes_kept: usize,
    /// Sensors moved out of a route that did not fit.
    pub sensors_moved: usize,
    /// Sensors taken out of a route whose flight got stuck before them
    /// (they get a sortie of their own, then are offered to others).
    pub sensors_stuck: usize,
    /// Pairs whose distance was measured.
    pub pairs_measured: usize,
    /// Single-sensor sorties whose sensor another sortie took on.
    pub singles_absorbed: usize,
    /// Sensors another sortie's flight reads by a detour instead of the
    /// sortie they had or would have had (`splice`: a loner before it is
    /// flown alone, where no sortie of its own could be as short, or the
    /// sensors of a sortie of a few reads, a single-sensor one above all,
    /// before any single is offered).
    pub sensors_spliced: usize,
    /// Sensors no depot reaches by the estimates, left out of the routes
    /// and flown alone (before any is absorbed).
    pub unrouted: usize,
}

/// The cost model's moves for flight `f` from depot `d` in the order it
/// reads; `None` where the model has no way for one of its legs.
pub(super) fn estimate_along(costs: &Costs, d: usize, f: &Flight) -> Option<f64> {
    let order = f.read_order();
    let (first, last) = (*order.first()?, *order.last()?);
    let legs: f64 = order.windows(2).map(|w| costs.leg(w[0], w[1])).sum();
    let total = costs.out(d, first) + legs + costs.ret(last, d);
    total.is_finite().then_some(total)
}

/// What the cost model predicts for flight `f` of a sortie from depot `d`
/// with sensor `i` added at its cheapest place in the read order, scaled
/// by the flight's own moves over its estimate; `None` where the model has
/// no way for a leg. On the worlds where singles are offered (README)
/// it came within 2.1 moves of the flown result every time but one
/// (188.6 predicted, 200 flown).
pub(super) fn predict_with(costs: &Costs, d: usize, f: &Flight, i: usize) -> Option<f64> {
    let est = estimate_along(costs, d, f)?;
    let order = f.read_order();
    let (first, last) = (*order.first()?, *order.last()?);
    let first_in = costs.out(d, i) + costs.leg(i, first) - costs.out(d, first);
    let last_in = costs.leg(last, i) + costs.ret(i, d) - costs.ret(last, d);
    let between =
        order.windows(2).map(|w| costs.leg(w[0], i) + costs.leg(i, w[1]) - costs.leg(w[0], w[1]));
    let added = between.fold(first_in.min(last_in), f64::min);
    let predicted = f.moves().len() as f64 * (est + added) / est;
    predicted.is_finite().then_some(predicted)
}

/// The box a route's flight is planned in: the route's sensors and depot
/// with a margin of ten moves or a sixth of the route's extent; `None` when
/// that covers the whole area (then nothing is clipped, and a one-sortie
/// day is planned exactly like a single flight).
pub(super) fn clip_box(world: &World, sensors: &[usize], depot: Point) -> Option<Rect> {
    let pts = sensors.iter().map(|&i| world.sensors()[i].position).chain([depot]);
    let b = Rect::around(pts)?;
    let margin = (10.0 * world.rules().move_length()).max(b.width().max(b.height()) / 6.0);
    let clip = b.expanded(margin);
    if clip.covers(&world.area().bbox()) {
        None
    } else {
        Some(clip)
    }
}
