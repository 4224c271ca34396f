//! Which sensors no sortie can read, said before any planning: the
//! referee's proofs (inside a zone, outside the area, beyond half a sortie
//! from every depot) and our own, finer ones (a whole read disk inside a
//! zone, a straight or round-the-zones floor over the move limit from
//! every depot, from `bound`). Pure computation; it plans no flight, and
//! a sensor it lets through may still prove unreadable once flown.

use rayon::prelude::*;

use super::bound;
use super::corners::ConvexCorners;
use crate::geometry::Point;
use crate::world::World;

/// The sensors (indices) set aside with the reason no sortie can read
/// each, and the others, the candidates, both in sensor order. In
/// parallel: a sensor near the limit has its ways round the zones searched.
pub(super) fn set_aside(world: &World) -> (Vec<(usize, String)>, Vec<usize>) {
    let corners = std::sync::OnceLock::new();
    let verdicts: Vec<Option<String>> =
        (0..world.sensors().len()).into_par_iter().map(|i| hopeless(world, i, &corners)).collect();
    let (mut unreachable, mut candidates) = (Vec::new(), Vec::new());
    for (i, verdict) in verdicts.into_iter().enumerate() {
        match verdict {
            Some(reason) => unreachable.push((i, reason)),
            None => candidates.push(i),
        }
    }
    (unreachable, candidates)
}

/// The referee's proof that a sensor cannot be read, if it has one: inside
/// or on a zone, not strictly inside the area, or at least half a full
/// sortie (with the referee's tolerances) plus the read range from every
/// depot.
pub fn provably_unreachable(world: &World, i: usize) -> Option<String> {
    let p = world.sensors()[i].position;
    if let Some(k) =
        world.zones_near(p, p).into_iter().find(|&k| world.zones()[k].polygon.contains_closed(p))
    {
        return Some(format!("it is inside the no-fly zone {}", world.zones()[k].name));
    }
    if !world.area().contains_strictly(p) {
        return Some("it is not strictly inside the area".into());
    }
    beyond_reach(world, p)
}

/// The referee's reach test: at least half a full sortie (with its
/// tolerances) plus the read range from every depot.
fn beyond_reach(world: &World, p: Point) -> Option<String> {
    let r = world.rules();
    // validate_fleet.py's bound: moves may be longer by the endpoint and
    // continuity tolerances (1e-9 scaled, and 1e-12).
    let tol = 1e-9 * r.move_length() / crate::world::MOVE_LENGTH;
    let step = r.move_length() + 2.0 * tol + 2.0 * 1e-12;
    let bound = (r.max_moves() as f64 * step + r.return_range()) / 2.0 + r.read_range();
    // A hair of margin keeps float rounding on the referee's side.
    let far = world.depots().iter().all(|d| d.position.dist(p) > bound * (1.0 + 1e-9));
    far.then(|| format!("it is farther than {bound:.9} from every depot"))
}

/// Why the planner does not even try sensor `i`: its whole read disk is
/// outside the area or inside one zone, it is beyond the referee's reach
/// bound from every depot, or a sortie reading it needs more moves than
/// the limit, straight ([`bound::sortie_floor`]) or round the zones
/// ([`bound::sortie_floor_around`], on `corners`, gathered the first time
/// a sensor needs them). A sensor just inside a building's wall or
/// just outside the area is tried (it may be readable from outside); if no
/// sortie reads it, the referee's proof ([`provably_unreachable`]) still
/// covers it.
fn hopeless(
    world: &World,
    i: usize,
    corners: &std::sync::OnceLock<ConvexCorners>,
) -> Option<String> {
    let p = world.sensors()[i].position;
    let r = world.rules().read_range();
    if world.area().distance_outside(p) > r {
        return Some("it is outside the area, beyond read range of it".into());
    }
    let zones = world.zones();
    if let Some(k) = world.zones_near(p, p).into_iter().find(|&k| {
        let z = &zones[k].polygon;
        z.contains_closed(p)
            && z.edges().all(|(a, b)| crate::geometry::point_segment_dist(p, a, b) > r)
    }) {
        return Some(format!("it is deep inside the no-fly zone {}", zones[k].name));
    }
    let limit = world.rules().max_moves();
    beyond_reach(world, p)
        .or_else(|| {
            let need = bound::sortie_floor(world, p);
            (need > limit).then(|| {
                format!(
                    "a sortie from the nearest depot needs at least {need} moves to read it and \
                     land again, more than the limit of {limit}"
                )
            })
        })
        .or_else(|| {
            let corners = corners.get_or_init(|| ConvexCorners::new(world));
            bound::sortie_floor_around(world, corners, p).map(|need| {
                format!(
                    "every way round the no-fly zones from a depot to it and back needs at least \
                     {need} moves, more than the limit of {limit}"
                )
            })
        })
}
