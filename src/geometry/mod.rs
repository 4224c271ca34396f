//! Plane geometry on (longitude, latitude) pairs: points, exact segment
//! predicates, polygons (with holes, indexed when large) and areas (a
//! rectangle, a polygon, or both).
//!
//! Everything here is pure arithmetic on `f64`. Orientation signs come from
//! Shewchuk's adaptive predicates (the `robust` crate), so "touching is a
//! hit" is decided exactly on the doubles that end up in the output files,
//! with no epsilon. This module knows nothing about sensors, drones or files.
//!
//! # Units
//!
//! Coordinates are degrees; `x` is longitude and `y` is latitude, and
//! distance is plain Euclidean distance in degrees (see the spec).

mod area;
mod grid;
mod heading;
mod plane;
mod polygon;
mod projection;
#[cfg(test)]
mod stream;

pub use area::Area;
pub use grid::Grid;
pub use heading::Heading;
pub use plane::{
    orient, point_segment_dist, segments_cross_properly, segments_intersect, Orientation, Point,
    Rect,
};
pub use polygon::{ring_area2, Polygon, PolygonError};
pub use projection::Projection;
#[cfg(test)]
pub(crate) use stream::unit_stream;

#[cfg(test)]
mod tests;
