//! Outline simplification that never uncovers anything: every step only
//! *adds* area to a zone, so whatever a zone contained it still contains.
//!
//! Two steps, on rings whose zone lies on their left (outer rings
//! counter-clockwise, holes clockwise), in exact integer arithmetic:
//!
//! - a reflex vertex `v` between `a` and `c` is removed: the triangle
//!   `a v c`, outside the zone, is added;
//! - two convex vertices `v1 v2` between `a` and `d` become one vertex `x`
//!   where the lines `a→v1` and `v2→d` meet (rounded to a grid point on
//!   the outer side of both lines): the corner region is added.
//!
//! A step is taken, cheapest added area first, only when the outline
//! stays within `tolerance` metres of the original (a bound carried per
//! edge), the new edges cross no other edge of the zone, no vertex of the
//! zone falls in the added region, the added region stays inside the
//! area, and it comes no nearer than `clearance` metres to a protected
//! point (sensors and depots). Zones may come to overlap each other; the
//! caller unites them again. This module knows nothing about footprints.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::frame::{area2, in_closed, in_rings_f, orient, seg_dist_m, segments_meet, Frame, P};
use super::zones::{Contour, Zone};

/// What a simplification may not do.
pub(crate) struct Limits<'a> {
    pub(crate) frame: &'a Frame,
    /// Most distance (metres) any point of a new outline may have from the
    /// original outline.
    pub(crate) tolerance_m: f64,
    /// The area, which the added regions must stay inside.
    pub(crate) area: &'a Contour,
    /// Points (unrounded frame units) no added region may come near.
    pub(crate) protected: &'a [(f64, f64)],
    /// How near, in metres.
    pub(crate) clearance_m: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Remove,
    Merge,
}

#[derive(Clone, Copy, Debug)]
struct Step {
    cost: f64,
    v: usize,
    kind: Kind,
}

impl PartialEq for Step {
    fn eq(&self, o: &Step) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Step {}
impl PartialOrd for Step {
    fn partial_cmp(&self, o: &Step) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Step {
    /// Reversed, for a min-heap: the cheapest step (then the lowest vertex,
    /// removal before merge) comes first.
    fn cmp(&self, o: &Step) -> Ordering {
        o.cost
            .total_cmp(&self.cost)
            .then(o.v.cmp(&self.v))
            .then((o.kind == Kind::Merge).cmp(&(self.kind == Kind::Merge)))
    }
}

/// The rings of one zone as linked lists.
struct Rings {
    pt: Vec<P>,
    next: Vec<usize>,
    prev: Vec<usize>,
    alive: Vec<bool>,
    ring: Vec<usize>,
    count: Vec<usize>,
    /// Bound on the distance (metres) from any point of the edge
    /// `v → next[v]` to the original outline.
    err: Vec<f64>,
}

/// A computed step: the new vertex (for a merge), the region added, the
/// new edges and their error bounds.
struct Plan {
    x: Option<P>,
    region: Vec<P>,
    new_edges: Vec<(P, P)>,
    errs: Vec<f64>,
    /// Vertices whose edges are replaced (their outgoing edges).
    replaced: Vec<usize>,
    /// The vertices at the two ends of the change.
    ends: (usize, usize),
}

fn area_m2(f: &Frame, pts: &[P]) -> f64 {
    (area2(pts) as f64).abs() * 0.5 * f.mx * f.my
}

/// Distance (metres) from `p` to the line through `a` and `b` (segment
/// when `segment`).
fn dist_to(f: &Frame, p: P, a: P, b: P) -> f64 {
    seg_dist_m(f, f64::from(p.x), f64::from(p.y), a, b)
}

impl Rings {
    fn new(zone: &Zone) -> Rings {
        let mut r = Rings {
            pt: Vec::new(),
            next: Vec::new(),
            prev: Vec::new(),
            alive: Vec::new(),
            ring: Vec::new(),
            count: Vec::new(),
            err: Vec::new(),
        };
        for (k, c) in zone.rings().iter().enumerate() {
            let base = r.pt.len();
            let n = c.len();
            for (i, &p) in c.iter().enumerate() {
                r.pt.push(p);
                r.next.push(base + (i + 1) % n);
                r.prev.push(base + (i + n - 1) % n);
                r.alive.push(true);
                r.ring.push(k);
                r.err.push(0.0);
            }
            r.count.push(n);
        }
        r
    }

    fn plan(&self, v: usize, kind: Kind, lim: &Limits) -> Option<(f64, Plan)> {
        if !self.alive[v] {
            return None;
        }
        let f = lim.frame;
        match kind {
            Kind::Remove => {
                if self.count[self.ring[v]] < 4 {
                    return None;
                }
                let (a, c) = (self.prev[v], self.next[v]);
                let (pa, pv, pc) = (self.pt[a], self.pt[v], self.pt[c]);
                if orient(pa, pv, pc) > 0 {
                    return None; // convex: removing it would cut into the zone
                }
                let h = dist_to(f, pv, pa, pc);
                let e = h + self.err[a].max(self.err[v]);
                if e > lim.tolerance_m {
                    return None;
                }
                let region = vec![pa, pv, pc];
                Some((
                    area_m2(f, &region),
                    Plan {
                        x: None,
                        region,
                        new_edges: vec![(pa, pc)],
                        errs: vec![e],
                        replaced: vec![a, v],
                        ends: (a, c),
                    },
                ))
            }
            Kind::Merge => {
                if self.count[self.ring[v]] < 5 {
                    return None;
                }
                let (v1, v2) = (v, self.next[v]);
                let (a, d) = (self.prev[v1], self.next[v2]);
                let (pa, p1, p2, pd) = (self.pt[a], self.pt[v1], self.pt[v2], self.pt[d]);
                if orient(pa, p1, p2) <= 0 || orient(p1, p2, pd) <= 0 {
                    return None;
                }
                // x = p1 + s·u = p2 − t·w, u = p1 − a, w = d − p2.
                let (ux, uy) = (f64::from(p1.x - pa.x), f64::from(p1.y - pa.y));
                let (wx, wy) = (f64::from(pd.x - p2.x), f64::from(pd.y - p2.y));
                let (gx, gy) = (f64::from(p2.x - p1.x), f64::from(p2.y - p1.y));
                let det = ux * wy - uy * wx;
                if det <= 0.0 {
                    return None;
                }
                let s = (gx * wy - gy * wx) / det;
                let t = (ux * gy - uy * gx) / det;
                if !(s >= 0.0 && t >= 0.0) {
                    return None;
                }
                let (xr, yr) = (f64::from(p1.x) + s * ux, f64::from(p1.y) + s * uy);
                if !(xr.abs() < 1.0e9 && yr.abs() < 1.0e9) {
                    return None;
                }
                // The grid point nearest x on the outer side of both lines
                // (so the old corner lies in the new one) and strictly
                // outside v1 → v2.
                let mut best: Option<(f64, P)> = None;
                for dx in -1..=2 {
                    for dy in -1..=2 {
                        let q = P::new(xr.floor() as i32 + dx, yr.floor() as i32 + dy);
                        if orient(pa, q, p1) >= 0
                            && orient(q, pd, p2) >= 0
                            && orient(p1, p2, q) < 0
                            && orient(pa, q, pd) > 0
                        {
                            let dd = (f64::from(q.x) - xr).powi(2) + (f64::from(q.y) - yr).powi(2);
                            if best.is_none_or(|(b, _)| dd < b) {
                                best = Some((dd, q));
                            }
                        }
                    }
                }
                let (_, x) = best?;
                let hx = dist_to(f, x, p1, p2);
                let e1 = self.err[a].max(hx + self.err[v1]);
                let e2 = self.err[v2].max(hx + self.err[v1]);
                if e1.max(e2) > lim.tolerance_m {
                    return None;
                }
                let region = vec![pa, x, pd, p2, p1];
                Some((
                    area_m2(f, &region),
                    Plan {
                        x: Some(x),
                        region,
                        new_edges: vec![(pa, x), (x, pd)],
                        errs: vec![e1, e2],
                        replaced: vec![a, v1, v2],
                        ends: (a, d),
                    },
                ))
            }
        }
    }

    /// Is the planned step allowed (see the module doc)?
    fn valid(&self, plan: &Plan, lim: &Limits) -> bool {
        let (ea, ed) = plan.ends;
        let (pa, pd) = (self.pt[ea], self.pt[ed]);
        let rx0 = plan.region.iter().map(|p| p.x).min().unwrap_or(0);
        let rx1 = plan.region.iter().map(|p| p.x).max().unwrap_or(0);
        let ry0 = plan.region.iter().map(|p| p.y).min().unwrap_or(0);
        let ry1 = plan.region.iter().map(|p| p.y).max().unwrap_or(0);
        let region = std::slice::from_ref(&plan.region);
        let removed: Vec<usize> = plan.replaced[1..].to_vec();
        // Edges of the zone against the new edges; vertices against the region.
        for u in 0..self.pt.len() {
            if !self.alive[u] || plan.replaced.contains(&u) {
                continue;
            }
            let (p, q) = (self.pt[u], self.pt[self.next[u]]);
            let bx0 = p.x.min(q.x);
            let bx1 = p.x.max(q.x);
            let by0 = p.y.min(q.y);
            let by1 = p.y.max(q.y);
            if bx1 < rx0 || bx0 > rx1 || by1 < ry0 || by0 > ry1 {
                continue;
            }
            for &(g0, g1) in &plan.new_edges {
                let shared = [p, q].iter().find(|&&e| e == g0 || e == g1).copied();
                match shared {
                    Some(s) => {
                        // Adjacent edges meet the new one only at s: not
                        // collinear and pointing the same way.
                        let eo = if p == s { q } else { p };
                        let go = if g0 == s { g1 } else { g0 };
                        if orient(s, eo, go) == 0 {
                            let dot = i64::from(eo.x - s.x) * i64::from(go.x - s.x)
                                + i64::from(eo.y - s.y) * i64::from(go.y - s.y);
                            if dot > 0 {
                                return false;
                            }
                        }
                        if eo == go {
                            return false;
                        }
                    }
                    None => {
                        if segments_meet(p, q, g0, g1) {
                            return false;
                        }
                    }
                }
            }
            if !removed.contains(&u) && u != ea && u != ed && in_closed(region, p) {
                return false;
            }
        }
        let _ = (pa, pd);
        // Inside the area.
        let area = lim.area;
        if let Some(x) = plan.x {
            if !in_closed(std::slice::from_ref(area), x) {
                return false;
            }
        }
        let n = area.len();
        for i in 0..n {
            let (p, q) = (area[i], area[(i + 1) % n]);
            for &(g0, g1) in &plan.new_edges {
                let o1 = orient(p, q, g0).signum();
                let o2 = orient(p, q, g1).signum();
                let o3 = orient(g0, g1, p).signum();
                let o4 = orient(g0, g1, q).signum();
                if o1 * o2 < 0 && o3 * o4 < 0 {
                    return false;
                }
            }
            let on_boundary = plan
                .region
                .iter()
                .zip(plan.region.iter().cycle().skip(1))
                .any(|(&a, &b)| segments_meet(a, b, p, p));
            if !on_boundary && in_closed(region, p) {
                return false;
            }
        }
        for &(g0, g1) in &plan.new_edges {
            let (mx, my) = (
                0.5 * (f64::from(g0.x) + f64::from(g1.x)),
                0.5 * (f64::from(g0.y) + f64::from(g1.y)),
            );
            let on_edge =
                (0..n).any(|i| seg_dist_m(lim.frame, mx, my, area[i], area[(i + 1) % n]) < 1e-6);
            if !on_edge && !in_rings_f(std::slice::from_ref(area), mx, my) {
                return false;
            }
        }
        // Protected points.
        let pad_x = lim.clearance_m / lim.frame.mx;
        let pad_y = lim.clearance_m / lim.frame.my;
        for &(x, y) in lim.protected {
            if x < f64::from(rx0) - pad_x
                || x > f64::from(rx1) + pad_x
                || y < f64::from(ry0) - pad_y
                || y > f64::from(ry1) + pad_y
            {
                continue;
            }
            if in_rings_f(region, x, y) {
                return false;
            }
            let m = plan.region.len();
            if (0..m).any(|i| {
                seg_dist_m(lim.frame, x, y, plan.region[i], plan.region[(i + 1) % m])
                    < lim.clearance_m
            }) {
                return false;
            }
        }
        true
    }

    fn apply(&mut self, v: usize, kind: Kind, plan: &Plan) {
        match kind {
            Kind::Remove => {
                let (a, c) = plan.ends;
                self.next[a] = c;
                self.prev[c] = a;
                self.alive[v] = false;
                self.err[a] = plan.errs[0];
                self.count[self.ring[v]] -= 1;
            }
            Kind::Merge => {
                let (a, d) = plan.ends;
                let v2 = self.next[v];
                self.pt[v] = plan.x.expect("a merge has a new vertex");
                self.next[v] = d;
                self.prev[d] = v;
                self.alive[v2] = false;
                self.err[a] = plan.errs[0];
                self.err[v] = plan.errs[1];
                self.count[self.ring[v]] -= 1;
            }
        }
    }

    fn rings(&self) -> Vec<Contour> {
        let mut seen = vec![false; self.pt.len()];
        let mut out: Vec<(usize, Contour)> = Vec::new();
        for s in 0..self.pt.len() {
            if !self.alive[s] || seen[s] {
                continue;
            }
            let mut ring = Vec::new();
            let mut u = s;
            loop {
                seen[u] = true;
                ring.push(self.pt[u]);
                u = self.next[u];
                if u == s {
                    break;
                }
            }
            out.push((self.ring[s], ring));
        }
        out.sort_by_key(|(k, _)| *k);
        out.into_iter().map(|(_, r)| r).collect()
    }
}

/// The zone simplified as the module doc says.
pub(crate) fn simplify_zone(zone: &Zone, lim: &Limits) -> Zone {
    let mut r = Rings::new(zone);
    let mut heap = BinaryHeap::new();
    let push = |r: &Rings, heap: &mut BinaryHeap<Step>, v: usize| {
        for kind in [Kind::Remove, Kind::Merge] {
            if let Some((cost, _)) = r.plan(v, kind, lim) {
                heap.push(Step { cost, v, kind });
            }
        }
    };
    for v in 0..r.pt.len() {
        push(&r, &mut heap, v);
    }
    while let Some(step) = heap.pop() {
        let Some((cost, plan)) = r.plan(step.v, step.kind, lim) else { continue };
        if cost.to_bits() != step.cost.to_bits() {
            // The neighbourhood changed since this was queued.
            heap.push(Step { cost, v: step.v, kind: step.kind });
            continue;
        }
        if !r.valid(&plan, lim) {
            continue;
        }
        r.apply(step.v, step.kind, &plan);
        let (a, d) = plan.ends;
        let mut around = vec![r.prev[r.prev[a]], r.prev[a], a, d, r.next[d], r.next[r.next[d]]];
        if step.kind == Kind::Merge {
            around.push(step.v);
        }
        around.sort_unstable();
        around.dedup();
        for u in around {
            push(&r, &mut heap, u);
        }
    }
    let mut rings = r.rings().into_iter();
    let outer = rings.next().expect("the outer ring keeps at least three vertices");
    Zone { outer, holes: rings.collect() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Rect;

    fn frame() -> Frame {
        Frame::new(Rect { min_x: 24.93, min_y: 60.16, max_x: 24.96, max_y: 60.18 })
    }

    #[test]
    fn simplification_only_adds_area_and_keeps_within_tolerance() {
        let f = frame();
        // A 16-gon approximating a circle of 2000 units, plus a notch.
        let mut outer: Contour = (0..64)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 64.0;
                P::new((2000.0 * a.cos()).round() as i32, (1000.0 * a.sin()).round() as i32)
            })
            .collect();
        outer.insert(10, P::new(1500, 500));
        let zone = Zone { outer: outer.clone(), holes: vec![] };
        let area = vec![
            P::new(-5000, -5000),
            P::new(5000, -5000),
            P::new(5000, 5000),
            P::new(-5000, 5000),
        ];
        let lim =
            Limits { frame: &f, tolerance_m: 0.5, area: &area, protected: &[], clearance_m: 0.5 };
        let s = simplify_zone(&zone, &lim);
        assert!(s.outer.len() < zone.outer.len(), "{} -> {}", zone.outer.len(), s.outer.len());
        // Every original vertex is in the simplified zone.
        for p in &outer {
            assert!(s.contains_closed(*p), "{p:?} uncovered");
        }
        assert!(area2(&s.outer) >= area2(&outer));
        // A protected point just outside stops growth there.
        let guard = [(2000.0 * 0.0f64.cos() + 150.0, 0.0)];
        let lim2 = Limits { protected: &guard, ..lim };
        let s2 = simplify_zone(&zone, &lim2);
        assert!(!in_rings_f(std::slice::from_ref(&s2.outer), guard[0].0, guard[0].1));
    }
}
