//! The region a drone must stay strictly inside: an axis-parallel
//! rectangle (the campus), a polygon of any shape (a city), or both at
//! once (a city clipped to a box, for planning one sortie).

use std::sync::Arc;

use super::plane::{point_segment_dist, Point, Rect};
use super::polygon::Polygon;

/// An open region: the points strictly inside every shape it is made of.
///
/// # Semantics
///
/// A point on the boundary is outside. A move from a point inside to `to`
/// stays inside when the closed segment meets no boundary and `to` is
/// inside ([`Area::contains_move`]); for a rectangle alone, which is
/// convex, that is just `to` being inside.
#[derive(Clone, Debug, PartialEq)]
pub struct Area {
    rect: Option<Rect>,
    polygon: Option<Arc<Polygon>>,
}

impl Area {
    /// The open interior of a rectangle.
    pub fn rect(rect: Rect) -> Area {
        Area { rect: Some(rect), polygon: None }
    }

    /// The open interior of a polygon. An axis-parallel rectangle is stored
    /// as a [`Rect`], which decides every point and move the same way,
    /// faster.
    pub fn polygon(polygon: Polygon) -> Area {
        match polygon.as_axis_rect() {
            Some(rect) => Area::rect(rect),
            None => Area { rect: None, polygon: Some(Arc::new(polygon)) },
        }
    }

    /// This area intersected with the open interior of `clip`.
    pub fn clipped(&self, clip: Rect) -> Area {
        let rect = match self.rect {
            Some(r) => Rect {
                min_x: r.min_x.max(clip.min_x),
                min_y: r.min_y.max(clip.min_y),
                max_x: r.max_x.min(clip.max_x),
                max_y: r.max_y.min(clip.max_y),
            },
            None => clip,
        };
        Area { rect: Some(rect), polygon: self.polygon.clone() }
    }

    /// The rectangle, when the area is nothing but one (the campus).
    pub fn as_rect(&self) -> Option<Rect> {
        if self.polygon.is_none() {
            self.rect
        } else {
            None
        }
    }

    /// The polygon part, if any.
    pub fn polygon_part(&self) -> Option<&Polygon> {
        self.polygon.as_deref()
    }

    /// The polygon part, shared (cheap to keep beside the area).
    pub fn shared_polygon(&self) -> Option<Arc<Polygon>> {
        self.polygon.clone()
    }

    /// The rectangle part, if any.
    pub fn rect_part(&self) -> Option<Rect> {
        self.rect
    }

    /// The smallest rectangle containing the area.
    pub fn bbox(&self) -> Rect {
        match (&self.rect, &self.polygon) {
            (Some(r), None) => *r,
            (None, Some(p)) => p.bbox(),
            (Some(r), Some(p)) => {
                let b = p.bbox();
                Rect {
                    min_x: r.min_x.max(b.min_x),
                    min_y: r.min_y.max(b.min_y),
                    max_x: r.max_x.min(b.max_x),
                    max_y: r.max_y.min(b.max_y),
                }
            }
            (None, None) => unreachable!("an area has at least one shape"),
        }
    }

    /// The outline to draw or export: the polygon's outer ring, else the
    /// rectangle's corners (counter-clockwise from the south-west).
    pub fn outline(&self) -> Vec<Point> {
        match (&self.polygon, &self.rect) {
            (Some(p), _) => p.vertices().to_vec(),
            (None, Some(r)) => vec![
                Point::new(r.min_x, r.min_y),
                Point::new(r.max_x, r.min_y),
                Point::new(r.max_x, r.max_y),
                Point::new(r.min_x, r.max_y),
            ],
            (None, None) => Vec::new(),
        }
    }

    /// Is `p` strictly inside?
    pub fn contains_strictly(&self, p: Point) -> bool {
        self.rect.is_none_or(|r| r.contains_strictly(p))
            && self.polygon.as_ref().is_none_or(|poly| poly.contains_strictly(p))
    }

    /// Does a move from `from` (inside) to `to` stay strictly inside: the
    /// closed segment touches no boundary and `to` is inside?
    pub fn contains_move(&self, from: Point, to: Point) -> bool {
        self.rect.is_none_or(|r| r.contains_strictly(to))
            && self.polygon.as_ref().is_none_or(|poly| poly.contains_segment_strictly(from, to))
    }

    /// Like [`Area::contains_move`] for any segment (neither end need be
    /// known to be inside).
    pub fn contains_segment(&self, a: Point, b: Point) -> bool {
        self.rect.is_none_or(|r| r.contains_strictly(a) && r.contains_strictly(b))
            && self.polygon.as_ref().is_none_or(|poly| {
                poly.contains_segment_strictly(a, b) && poly.contains_interior(a)
            })
    }

    /// Does the closed disk of radius `r` around `c` lie strictly inside
    /// (every boundary farther than `r`)? Floating point, with a relative
    /// margin in the safe direction.
    pub fn contains_disk(&self, c: Point, r: f64) -> bool {
        let margin = r * (1.0 + 1e-9) + 1e-12;
        let rect_ok = self.rect.is_none_or(|b| {
            c.x - b.min_x > margin
                && b.max_x - c.x > margin
                && c.y - b.min_y > margin
                && b.max_y - c.y > margin
        });
        rect_ok
            && self.polygon.as_ref().is_none_or(|poly| {
                poly.contains_strictly(c)
                    && poly.edges().all(|(a, b)| point_segment_dist(c, a, b) > margin)
            })
    }

    /// How far `p` is from the area when it is outside (0 inside; floating
    /// point, a lower bound where the area is a rectangle and a polygon).
    pub fn distance_outside(&self, p: Point) -> f64 {
        let from_rect = self.rect.map_or(0.0, |r| {
            let dx = (r.min_x - p.x).max(p.x - r.max_x).max(0.0);
            let dy = (r.min_y - p.y).max(p.y - r.max_y).max(0.0);
            dx.hypot(dy)
        });
        let from_poly = self.polygon.as_ref().map_or(0.0, |poly| {
            if poly.contains_interior(p) {
                0.0
            } else {
                poly.edges().map(|(a, b)| point_segment_dist(p, a, b)).fold(f64::INFINITY, f64::min)
            }
        });
        from_rect.max(from_poly)
    }

    /// The distance from `p` to the area's boundary (floating point).
    pub fn boundary_distance(&self, p: Point) -> f64 {
        let mut d = f64::INFINITY;
        if let Some(r) = self.rect {
            d = d
                .min((p.x - r.min_x).abs())
                .min((r.max_x - p.x).abs())
                .min((p.y - r.min_y).abs())
                .min((r.max_y - p.y).abs());
        }
        if let Some(poly) = &self.polygon {
            for (a, b) in poly.edges() {
                d = d.min(point_segment_dist(p, a, b));
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> Point {
        Point::new(x, y)
    }

    /// An "L": the square (0,0)-(2,2) without its top-right quarter.
    fn ell() -> Area {
        Area::polygon(
            Polygon::new(&[
                p(0.0, 0.0),
                p(2.0, 0.0),
                p(2.0, 1.0),
                p(1.0, 1.0),
                p(1.0, 2.0),
                p(0.0, 2.0),
            ])
            .unwrap(),
        )
    }

    #[test]
    fn a_rectangle_polygon_becomes_a_rect() {
        let a = Area::polygon(
            Polygon::new(&[p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0), p(0.0, 0.0)])
                .unwrap(),
        );
        assert_eq!(a.as_rect(), Some(Rect { min_x: 0.0, min_y: 0.0, max_x: 1.0, max_y: 1.0 }));
        assert!(ell().as_rect().is_none());
    }

    #[test]
    fn a_concave_area_refuses_moves_that_cut_its_corner() {
        let a = ell();
        assert!(a.contains_strictly(p(0.5, 1.5)));
        assert!(a.contains_strictly(p(1.5, 0.5)));
        assert!(!a.contains_strictly(p(1.5, 1.5)));
        // Both ends inside, but the segment crosses the notch.
        assert!(!a.contains_move(p(0.5, 1.5), p(1.5, 0.5)));
        // Through the reflex corner (1, 1) exactly: touching is leaving.
        assert!(!a.contains_move(p(0.5, 1.5), p(1.5, 0.5 + 1e-300)));
        assert!(!a.contains_move(p(0.5, 0.5), p(1.5, 1.5)));
        assert!(a.contains_move(p(0.5, 0.5), p(1.5, 0.5)));
        // On the boundary is outside.
        assert!(!a.contains_strictly(p(1.0, 1.5)));
        assert!(!a.contains_move(p(0.5, 1.5), p(1.0, 1.5)));
    }

    #[test]
    fn clipping_intersects_with_the_box() {
        let a = ell().clipped(Rect { min_x: 0.2, min_y: 0.2, max_x: 5.0, max_y: 0.8 });
        assert!(a.contains_strictly(p(1.5, 0.5)));
        assert!(!a.contains_strictly(p(0.5, 1.5)));
        assert!(!a.contains_strictly(p(0.1, 0.5)));
        let b = a.bbox();
        assert_eq!((b.min_x, b.min_y, b.max_x, b.max_y), (0.2, 0.2, 2.0, 0.8));
    }

    #[test]
    fn disks_inside_and_boundary_distance() {
        let a = ell();
        assert!(a.contains_disk(p(0.5, 0.5), 0.4));
        assert!(!a.contains_disk(p(0.5, 0.5), 0.6));
        assert!(!a.contains_disk(p(1.2, 1.2), 0.1));
        assert!((a.boundary_distance(p(0.5, 1.5)) - 0.5).abs() < 1e-12);
    }
}
