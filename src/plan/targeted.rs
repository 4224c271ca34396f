//! The gap-targeted search: `Effort::Max`'s extra search spent only on
//! the days where the strong lower bound says it may pay.
//!
//! The default search runs first. Its flight's gap, moves minus the strong
//! bound (`bound::strongest`, remembered per process by `plan::memo`), is
//! how many moves the flight can at most be too long; where that is at least
//! the threshold, the `Effort::Max` search runs too and the shorter flight
//! wins (the default one on ties, so the result is never longer than the
//! default and, where Max runs, exactly as long as Max's). The decision is
//! made on counts (moves, the bound), never on time: the same inputs give
//! the same flight.
//!
//! This module does not choose the threshold: the README's "Effort" section
//! has the measured moves against time for several. It does no I/O, and it
//! does not change the plan's reported lower bound (the planner's pairwise
//! one; the strong one is returned beside it).

use super::{bound, plan, Effort, Plan, PlanConfig, PlanError};
use crate::geometry::Point;
use crate::world::World;

/// A plan of the gap-targeted search, and what decided it.
#[derive(Clone, Debug)]
pub struct Targeted {
    /// The shorter of the default flight and, if it ran, Max's.
    pub plan: Plan,
    /// The strong lower bound on the default flight's sensors.
    pub strong_bound: usize,
    /// The default flight's moves.
    pub default_moves: usize,
    /// Whether Max's search ran (the default flight's gap was at least the
    /// threshold).
    pub searched: bool,
}

/// Plans `world` from `start` with the default effort, and again with
/// `Effort::Max` when the default flight is at least `min_gap` moves above
/// the strong lower bound (see the module docs). `min_gap = 0` is Max on
/// every day; a threshold above any gap is the default on every day.
pub fn plan_targeted(
    world: &World,
    start: Point,
    seed: u64,
    min_gap: usize,
) -> Result<Targeted, PlanError> {
    let first = plan(world, start, &PlanConfig { seed, effort: Effort::Default })?;
    let read: Vec<usize> =
        (0..world.sensors().len()).filter(|&i| first.flight.was_read(i)).collect();
    let strong_bound = bound::strongest(world, start, &read);
    let default_moves = first.flight.moves().len();
    if default_moves.saturating_sub(strong_bound) < min_gap {
        return Ok(Targeted { plan: first, strong_bound, default_moves, searched: false });
    }
    let max = plan(world, start, &PlanConfig { seed, effort: Effort::Max })?;
    let plan = if max.flight.moves().len() < default_moves { max } else { first };
    Ok(Targeted { plan, strong_bound, default_moves, searched: true })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Sensor, CONFINEMENT};

    #[test]
    fn the_threshold_decides_by_the_gap_alone() {
        // A small open world: the default flight is a few moves long.
        let sensors = Sensor::at(&[(-3.1880, 55.9440), (-3.1870, 55.9450), (-3.1860, 55.9435)]);
        let w = World::new(sensors, vec![], CONFINEMENT).unwrap();
        let start = Point::new(-3.1900, 55.9444);
        let never = plan_targeted(&w, start, 1, usize::MAX).unwrap();
        let always = plan_targeted(&w, start, 1, 0).unwrap();
        assert!(!never.searched && always.searched);
        let default = plan(&w, start, &PlanConfig { seed: 1, effort: Effort::Default }).unwrap();
        let max = plan(&w, start, &PlanConfig { seed: 1, effort: Effort::Max }).unwrap();
        // Never searching is the default flight; always is Max's length.
        assert_eq!(never.plan.flight.moves(), default.flight.moves());
        assert_eq!(always.plan.flight.moves().len(), max.flight.moves().len());
        assert_eq!(never.default_moves, default.flight.moves().len());
        // The gap is what the threshold is compared with.
        let gap = never.default_moves - never.strong_bound;
        assert!(plan_targeted(&w, start, 1, gap).unwrap().searched);
        assert!(!plan_targeted(&w, start, 1, gap + 1).unwrap().searched);
        assert!(never.strong_bound <= max.flight.moves().len());
    }
}
