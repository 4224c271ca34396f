//! Move-cost estimates between the points of a fleet day (sensors and
//! depots), scaled to tens of thousands of sensors: no all-pairs matrix.
//!
//! A pair's distance is the straight one when the segment is clear (the
//! planning rule: it touches no zone and stays inside the area), else the
//! length of a shortest way over the zones' corners ([`Corners`]). Each sensor
//! gets its `k` nearest sensors (found on a uniform grid) as candidate
//! neighbours, measured up front in parallel; the depots within reach of a
//! sensor are measured by one bounded Dijkstra field per depot; any other
//! pair is measured on demand and cached. Distances become estimated moves
//! calibrated on flown sorties (see [`LEG_DISCOUNT`]): a leg between two
//! reads is `max(1, (D − 0.65r)/L)`, the first leg from a depot
//! `max(1, (D − 0.4r)/L)` and the way back `max(0, (D − 0.4r − ρ)/L)`.
//!
//! This module does no I/O; it decides nothing about legality.

use std::cell::RefCell;

use rayon::prelude::*;
use rustc_hash::{FxHashMap, FxHashSet};

use super::corners::{Access, Corners};
use super::grid::PointGrid;
use crate::geometry::Point;
use crate::plan::graph::CornerGraph;
use crate::world::World;

/// Candidate neighbours kept per sensor.
pub const NEIGHBOURS: usize = 16;

/// How much of the two read ranges a leg between reads saves, in read
/// ranges: the planner's own calibration for dense sensors (its doc gives
/// the figures), shared with the single-flight planner's long orders.
pub use crate::plan::beam::LEG_DISCOUNT;

/// The same for the first leg from a depot and the way back.
pub const END_DISCOUNT: f64 = 0.4;

/// How a distance becomes an estimated number of moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// What flown sorties take ([`LEG_DISCOUNT`], [`END_DISCOUNT`]): the
    /// planner's model.
    Calibrated,
    /// The pairwise relaxation of the single-flight bound, in whole moves:
    /// a leg `max(1, ⌈(d − 2r)/L⌉)`, from a depot `max(1, ⌈(d − r)/L⌉)`,
    /// back `max(0, ⌈(d − r − ρ)/L⌉)`. No flight beats it leg by leg, so a
    /// day routed on it (with the move limit as the cap) is the optimistic
    /// reference the fleet issue measures quality against; not used to plan.
    Relaxed,
}

/// Distances and estimated move costs for one world.
/// What measuring a pair needs (shared by worker threads).
struct Measure<'w> {
    world: &'w World,
    corners: Corners<'w>,
    /// Sensor positions.
    points: Vec<Point>,
    /// How each sensor joins the corner graph.
    access: Vec<Access>,
}

/// Distances and estimated move costs for one world.
pub struct Costs<'w> {
    world: &'w World,
    m: Measure<'w>,
    /// Per sensor: its candidate neighbours (sensor, distance), nearest first.
    near: Vec<Vec<(u32, f64)>>,
    /// Per sensor: the depots that can serve it (depot, distance), nearest first.
    depots: Vec<Vec<(u32, f64)>>,
    cache: RefCell<FxHashMap<(u32, u32), f64>>,
    /// Cached pairs whose distance is a guess (no way was searched far
    /// enough to find one): see [`Costs::settle`].
    guessed: RefCell<FxHashSet<(u32, u32)>>,
    model: Model,
}

impl<'w> Costs<'w> {
    /// Measures the candidate pairs of `world` in parallel: for each
    /// sensor its [`NEIGHBOURS`] nearest sensors, and the depots within
    /// reach of it (half a full sortie plus the read range).
    pub fn new(world: &'w World) -> Costs<'w> {
        Costs::with_model(world, Model::Calibrated)
    }

    /// [`Costs::new`] with another estimate of moves.
    pub fn with_model(world: &'w World, model: Model) -> Costs<'w> {
        let corners = Corners::new(world);
        let points: Vec<Point> = world.sensors().iter().map(|s| s.position).collect();
        let access: Vec<Access> = points.par_iter().map(|&p| corners.sensor_access(p)).collect();
        let m = Measure { world, corners, points, access };
        let grid = PointGrid::new(&m.points);
        let near: Vec<Vec<(u32, f64)>> = (0..m.points.len())
            .into_par_iter()
            .map(|i| {
                let mut row: Vec<(u32, f64)> = grid
                    .nearest(&m.points, m.points[i], NEIGHBOURS, Some(i))
                    .into_iter()
                    .map(|j| (j, m.measure(i, j as usize, true).0))
                    .filter(|(_, d)| d.is_finite())
                    .collect();
                row.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
                row
            })
            .collect();
        let mut cache = FxHashMap::default();
        for (i, row) in near.iter().enumerate() {
            for &(j, d) in row {
                cache.insert(key(i, j as usize), d);
            }
        }
        let depots = m.depot_distances(&grid);
        let guessed = RefCell::new(FxHashSet::default());
        Costs { world, m, near, depots, cache: RefCell::new(cache), guessed, model }
    }

    /// The world the costs are for.
    pub fn world(&self) -> &World {
        self.world
    }

    /// Number of sensors.
    pub fn len(&self) -> usize {
        self.m.points.len()
    }

    /// True without sensors.
    pub fn is_empty(&self) -> bool {
        self.m.points.is_empty()
    }

    /// The distance between sensors `i` and `j` (cached; infinite when no
    /// path was found).
    pub fn dist(&self, i: usize, j: usize) -> f64 {
        if i == j {
            return 0.0;
        }
        if let Some(&d) = self.cache.borrow().get(&key(i, j)) {
            return d;
        }
        let (d, measured) = self.m.measure(i, j, false);
        self.cache.borrow_mut().insert(key(i, j), d);
        if !measured {
            self.guessed.borrow_mut().insert(key(i, j));
        }
        d
    }

    /// Measures again, searching as far as a whole sortie flies, every
    /// pair next to each other in `routes` whose distance was only a guess
    /// (an on-demand pair is searched up to one and a half times its
    /// straight distance, then guessed at twice that: a block's walls can
    /// make the way much longer). Returns how many distances changed; the
    /// routes' costs must then be priced again.
    pub fn settle<'r>(&self, routes: impl IntoIterator<Item = &'r [u32]>) -> usize {
        let far = self.world.rules().max_moves() as f64 * self.world.rules().move_length();
        let mut changed = 0;
        for seq in routes {
            for w in seq.windows(2) {
                let k = key(w[0] as usize, w[1] as usize);
                if !self.guessed.borrow_mut().remove(&k) {
                    continue;
                }
                let (a, b) = (&self.m.access[w[0] as usize], &self.m.access[w[1] as usize]);
                let d = self.m.corners.distance(a, b, far).unwrap_or(f64::INFINITY);
                let old = self.cache.borrow_mut().insert(k, d);
                if old.is_none_or(|o| (o - d).abs() > 1e-12) {
                    changed += 1;
                }
            }
        }
        changed
    }

    /// Is sensor `i` measured along streets narrower than the planning
    /// rule flies ([`Corners::sensor_access`])?
    pub fn narrow(&self, i: usize) -> bool {
        self.m.access[i].narrow
    }

    /// Candidate neighbours of sensor `i` with their distances.
    pub fn near(&self, i: usize) -> &[(u32, f64)] {
        &self.near[i]
    }

    /// The corner graph, for the planning graphs of the sorties' flights.
    pub fn corner_graph(&self) -> CornerGraph<'_> {
        self.m.corners.graph()
    }

    /// Depots that can serve sensor `i`, nearest first, with distances.
    pub fn depots_of(&self, i: usize) -> &[(u32, f64)] {
        &self.depots[i]
    }

    /// The distance from depot `d` to sensor `i`, if `d` can serve it.
    pub fn depot_dist(&self, d: usize, i: usize) -> Option<f64> {
        self.depots[i].iter().find(|&&(k, _)| k as usize == d).map(|&(_, x)| x)
    }

    /// Estimated moves between reading `i` and reading `j`.
    pub fn leg(&self, i: usize, j: usize) -> f64 {
        let r = self.world.rules();
        let d = self.dist(i, j);
        match self.model {
            Model::Calibrated => ((d - LEG_DISCOUNT * r.read_range()) / r.move_length()).max(1.0),
            Model::Relaxed => whole((d - 2.0 * r.read_range()) / r.move_length()).max(1.0),
        }
    }

    /// Estimated moves from depot `d` to reading `i` (infinite if `d`
    /// cannot serve `i`).
    pub fn out(&self, d: usize, i: usize) -> f64 {
        let r = self.world.rules();
        self.depot_dist(d, i).map_or(f64::INFINITY, |x| match self.model {
            Model::Calibrated => ((x - END_DISCOUNT * r.read_range()) / r.move_length()).max(1.0),
            Model::Relaxed => whole((x - r.read_range()) / r.move_length()).max(1.0),
        })
    }

    /// Estimated moves from reading `i` back to depot `d`.
    pub fn ret(&self, i: usize, d: usize) -> f64 {
        let r = self.world.rules();
        self.depot_dist(d, i).map_or(f64::INFINITY, |x| match self.model {
            Model::Calibrated => ((x - r.return_range()) / r.move_length()).max(0.0),
            Model::Relaxed => {
                whole((x - r.read_range() - r.return_range()) / r.move_length()).max(0.0)
            }
        })
    }

    /// Pairs measured so far (for reports).
    pub fn cached_pairs(&self) -> usize {
        self.cache.borrow().len()
    }
}

/// The whole number of moves covering `x` move lengths, forgiving the
/// rounding error of the division (so a leg of exactly k moves is k).
fn whole(x: f64) -> f64 {
    (x - 1e-9).ceil()
}

impl Measure<'_> {
    /// For each depot, the distance to every sensor within reach; then
    /// transposed to per-sensor lists.
    fn depot_distances(&self, grid: &PointGrid) -> Vec<Vec<(u32, f64)>> {
        let world = self.world;
        let rules = world.rules();
        let reach = rules.max_reach() + rules.read_range();
        let per_depot: Vec<Vec<(u32, f64)>> = world
            .depots()
            .par_iter()
            .map(|d| {
                let p = d.position;
                let a = self.corners.access(p);
                // Candidates: sensors within the reach as the crow flies.
                let cand: Vec<u32> = grid.within(&self.points, p, reach);
                let mut field: Option<FxHashMap<u32, f64>> = None;
                let mut out = Vec::new();
                for s in cand {
                    let b = &self.access[s as usize];
                    let dist = if self.corners.clear(p, b.at) {
                        p.dist(b.at) + b.extra
                    } else {
                        let f = field.get_or_insert_with(|| self.corners.field(&a, reach));
                        b.sees
                            .iter()
                            .filter_map(|&(c, l)| f.get(&c).map(|g| g + l))
                            .fold(f64::INFINITY, f64::min)
                            + b.extra
                    };
                    if dist <= reach {
                        out.push((s, dist));
                    }
                }
                out
            })
            .collect();
        let mut per_sensor: Vec<Vec<(u32, f64)>> = vec![Vec::new(); self.points.len()];
        for (d, list) in per_depot.iter().enumerate() {
            for &(s, dist) in list {
                per_sensor[s as usize].push((d as u32, dist));
            }
        }
        for l in &mut per_sensor {
            l.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        }
        per_sensor
    }

    /// The distance between sensors `i` and `j`, computed (not cached).
    ///
    /// A candidate pair (`thorough`) is searched for paths up to three
    /// times the straight distance plus twenty moves; any other pair only
    /// up to one and a half times plus four moves, and a longer way counts
    /// as twice the straight distance: such pairs are priced by the search
    /// far more often than they end up next to each other.
    /// Also says whether the distance is measured (`false`: a guess, which
    /// [`Costs::settle`] measures again where a route uses it).
    fn measure(&self, i: usize, j: usize, thorough: bool) -> (f64, bool) {
        let (a, b) = (&self.access[i], &self.access[j]);
        let straight = self.points[i].dist(self.points[j]);
        let l = self.world.rules().move_length();
        let (limit, guess) = if thorough {
            (3.0 * straight + 20.0 * l, f64::INFINITY)
        } else {
            (1.5 * straight + 4.0 * l, 2.0 * straight)
        };
        match self.corners.distance(a, b, limit) {
            Some(d) => (d, true),
            None => (guess, thorough),
        }
    }
}

fn key(i: usize, j: usize) -> (u32, u32) {
    if i < j {
        (i as u32, j as u32)
    } else {
        (j as u32, i as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two groups of 18 sensors, one each side of a wall 0.004 long: the
    /// two sensors facing each other across it, 0.001 apart, are not each
    /// other's candidates, so their distance is first a guess (twice the
    /// straight one), and settling it measures the way round the wall.
    #[test]
    fn a_guessed_leg_that_a_route_uses_is_measured_round_the_wall() {
        use crate::geometry::{Polygon, Rect};
        use crate::world::{NoFlyZone, Reading, Sensor};
        let sensor = |k: usize, x: f64, y: f64| Sensor {
            location: format!("s.{k}.x"),
            position: Point::new(x, y),
            battery: 50.0,
            reading: Reading::Value(1.0),
        };
        let mut sensors = vec![sensor(0, 0.0045, 0.005), sensor(1, 0.0055, 0.005)];
        for k in 0..17 {
            let y = 0.0042 + 0.0001 * k as f64;
            sensors.push(sensor(2 + 2 * k, 0.0041, y));
            sensors.push(sensor(3 + 2 * k, 0.0059, y));
        }
        let wall = Polygon::new(&[
            Point::new(0.0049, 0.003),
            Point::new(0.0051, 0.003),
            Point::new(0.0051, 0.007),
            Point::new(0.0049, 0.007),
        ])
        .unwrap();
        let zones = vec![NoFlyZone { name: "wall".into(), polygon: wall }];
        let area = Rect { min_x: 0.0, min_y: 0.0, max_x: 0.01, max_y: 0.01 };
        let world = World::new(sensors, zones, area).unwrap();
        let costs = Costs::new(&world);
        assert!(costs.near(0).iter().all(|&(j, _)| j != 1), "not candidates");
        let guess = costs.dist(0, 1);
        assert!((guess - 0.002).abs() < 1e-12, "{guess}: twice the straight distance");
        assert_eq!(costs.settle([&[0u32, 1][..]]), 1);
        let round = costs.dist(0, 1);
        // Up past the wall's end and down again.
        let expected = 2.0 * 0.0004f64.hypot(0.002) + 0.0002;
        assert!(round >= expected - 1e-9 && round < expected + 1e-4, "{round} vs {expected}");
        assert_eq!(costs.settle([&[0u32, 1][..]]), 0, "measured once");
        // A pair measured for real is left alone.
        assert_eq!(costs.settle([&[0u32, 2][..]]), 0);
    }

    #[test]
    fn relaxed_estimates_are_whole_moves_and_never_above_the_calibrated_ones() {
        use crate::generate::{generate_city, CityParams};
        let world = generate_city(&CityParams { depots: Some(2), ..CityParams::new(60, 3) });
        let cal = Costs::new(&world);
        let rel = Costs::with_model(&world, Model::Relaxed);
        let whole = |x: f64| x.fract() == 0.0;
        let mut compared = 0;
        for i in 0..cal.len() {
            for &(j, _) in cal.near(i) {
                let (c, r) = (cal.leg(i, j as usize), rel.leg(i, j as usize));
                assert!(whole(r) && r >= 1.0 && r <= c.ceil(), "leg {i}-{j}: {r} vs {c}");
                compared += 1;
            }
            for &(d, _) in cal.depots_of(i) {
                let d = d as usize;
                let (co, ro) = (cal.out(d, i), rel.out(d, i));
                let (cr, rr) = (cal.ret(i, d), rel.ret(i, d));
                assert!(whole(ro) && ro >= 1.0 && ro <= co.ceil(), "out {d}-{i}");
                assert!(whole(rr) && rr <= cr.ceil(), "return {i}-{d}");
            }
        }
        assert!(compared > 500);
    }
}
