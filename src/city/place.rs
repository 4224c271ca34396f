//! Sensors against the built zones: which stand inside a zone or outside
//! the area, and, when asked, where the nearest free position is that is
//! at most a given distance away (a drone can read a sensor standing
//! there). Decisions use the world's own exact predicates.

use super::frame::{Frame, P};
use super::zones::Zone;
use crate::geometry::Point;
use crate::world::World;

/// How far past the boundary a snapped sensor is put (metres), so that it
/// stands clear of the zone and is not on a boundary.
pub(crate) const CLEARANCE_M: f64 = 1.0;

/// Where a sensor is, relative to the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Spot {
    Free,
    InsideZone,
    OutsideArea,
}

pub(crate) fn spot(world: &World, p: Point) -> Spot {
    if !world.area().contains_strictly(p) {
        Spot::OutsideArea
    } else if world.segment_touches_zone(p, p) {
        Spot::InsideZone
    } else {
        Spot::Free
    }
}

/// The nearest free position to `p` (degrees) within `max_m` metres, and
/// its distance: candidates are the nearest points of every zone edge and
/// area edge, pushed [`CLEARANCE_M`] further across (out of the zone, into
/// the area), tried nearest first.
pub(crate) fn snap(
    world: &World,
    frame: &Frame,
    zones: &[Zone],
    area: &[P],
    p: Point,
    max_m: f64,
) -> Option<(Point, f64)> {
    let (ux, uy) = frame.units_f(p);
    let reach_x = (max_m + CLEARANCE_M) / frame.mx;
    let reach_y = (max_m + CLEARANCE_M) / frame.my;
    let mut cands: Vec<(f64, f64, f64)> = Vec::new();
    let mut edge = |a: P, b: P, outward_right: bool| {
        // In metres about the sensor.
        let (ax, ay) = frame.metres(f64::from(a.x) - ux, f64::from(a.y) - uy);
        let (bx, by) = frame.metres(f64::from(b.x) - ux, f64::from(b.y) - uy);
        let (dx, dy) = (bx - ax, by - ay);
        let len = dx.hypot(dy);
        if len == 0.0 {
            return;
        }
        let t = (-(ax * dx + ay * dy) / (len * len)).clamp(0.0, 1.0);
        let (qx, qy) = (ax + t * dx, ay + t * dy);
        // The normal to the right of a → b (out of a zone whose inside is
        // on the left), or to the left (into the area).
        let (nx, ny) = if outward_right { (dy / len, -dx / len) } else { (-dy / len, dx / len) };
        let (cx, cy) = (qx + CLEARANCE_M * nx, qy + CLEARANCE_M * ny);
        let d = cx.hypot(cy);
        if d <= max_m {
            cands.push((d, ux + cx / frame.mx, uy + cy / frame.my));
        }
    };
    for z in zones {
        let (x0, y0, x1, y1) = z.bbox();
        if f64::from(x1) < ux - reach_x
            || f64::from(x0) > ux + reach_x
            || f64::from(y1) < uy - reach_y
            || f64::from(y0) > uy + reach_y
        {
            continue;
        }
        for ring in z.rings() {
            let n = ring.len();
            for i in 0..n {
                edge(ring[i], ring[(i + 1) % n], true);
            }
        }
    }
    let n = area.len();
    for i in 0..n {
        edge(area[i], area[(i + 1) % n], false);
    }
    cands.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.total_cmp(&b.2)));
    for (d, x, y) in cands {
        let q = frame.f_to_degrees(x, y);
        if spot(world, q) == Spot::Free {
            let metres = frame.dist_m((ux, uy), frame.units_f(q));
            if metres <= max_m {
                return Some((q, (metres * 100.0).round() / 100.0));
            }
            let _ = d;
        }
    }
    None
}
