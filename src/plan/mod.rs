//! Planning: from a [`World`] and a start, the shortest legal flight we can
//! find that reads every reachable sensor and comes back.
//!
//! The pipeline is: obstacle-avoiding distances (`graph`), a tour order by
//! iterated local search on estimated move counts (`tour`), then beam search
//! over discrete moves along the best few orders, in both directions
//! (`beam`); the shortest flight wins. A proven lower bound on the moves of
//! any legal flight comes from `bound`. Everything here is pure computation:
//! no I/O, no clocks that change the result, randomness only from the seed.

pub mod beam;
pub mod bound;
pub mod graph;
pub mod tour;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::flight::{Flight, FlightBuilder, IllegalMove};
use crate::geometry::Point;
use crate::world::World;
use beam::{BeamConfig, Estimates};
use graph::{Geodesic, Kind};

/// How hard to try: more effort, fewer moves, more time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Effort {
    /// Fewer tours, a narrow beam.
    Fast,
    /// The everyday setting.
    #[default]
    Default,
    /// Many tours, a wide beam.
    Max,
}

impl Effort {
    fn params(self) -> (usize, usize, usize) {
        // (local-search iterations, tours tried, beam width)
        match self {
            Effort::Fast => (300, 2, 64),
            Effort::Default => (1500, 4, 160),
            Effort::Max => (6000, 12, 600),
        }
    }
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
    /// This sensor could not be reached; it is not read.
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
    /// No move at all is possible from the start.
    #[error("the drone cannot make a single legal move from the start")]
    Stuck,
}

/// Plans the flight for `world` from `start`.
pub fn plan(world: &World, start: Point, cfg: &PlanConfig) -> Result<Plan, PlanError> {
    // Refuse a bad start before anything else.
    FlightBuilder::new(world, start)?;
    let n = world.sensors().len();
    let mut targets: Vec<Point> = world.sensors().iter().map(|s| s.position).collect();
    targets.push(start);
    let graph = Geodesic::new(Kind::Planning, world.zones(), world.area(), &targets);
    let (iterations, tours, width) = cfg.effort.params();

    // Tour over the start (node 0) and sensors (node i + 1).
    let costs = tour::Costs::new(n + 1, |i, j| {
        let ti = if i == 0 { n } else { i - 1 };
        let tj = if j == 0 { n } else { j - 1 };
        let d = graph.between(ti, tj);
        if i == 0 || j == 0 {
            beam::ret_estimate(d)
        } else {
            beam::leg_estimate(d)
        }
    });
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let candidates = tour::best_tours(&costs, iterations, tours, &mut rng);
    let beam_cfg = BeamConfig { width, cell: 2.0e-5, max_moves: crate::world::MAX_MOVES };
    let mut best: Option<Vec<beam::Step>> = None;
    for (_, t) in &candidates {
        let fwd: Vec<usize> = t[1..].iter().map(|&x| x - 1).collect();
        let rev: Vec<usize> = fwd.iter().rev().copied().collect();
        for order in [fwd, rev] {
            let est = Estimates::new(world, &graph, &order, n);
            if let Some(steps) = beam::search(&est, start, &beam_cfg) {
                if best.as_ref().is_none_or(|b| steps.len() < b.len()) {
                    best = Some(steps);
                }
            }
        }
    }
    let steps = best.ok_or(PlanError::Stuck)?;
    let mut b = FlightBuilder::new(world, start)?;
    for (h, r) in steps {
        b.step(h, r).expect("beam search only produces legal steps");
    }
    let flight = b.finish();
    let lower_bound = Some(bound::lower_bound(world, start));
    Ok(Plan { flight, warnings: Vec::new(), lower_bound })
}
