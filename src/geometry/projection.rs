//! A local equirectangular projection: metres per degree of latitude and
//! of longitude at one latitude (the formulas the README gives), for
//! distances in metres over a campus or a city.

use super::plane::{Point, Rect};

/// Scale factors of a local equirectangular projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Metres per degree of latitude at the reference latitude.
    pub metres_per_deg_lat: f64,
    /// Metres per degree of longitude at the reference latitude.
    pub metres_per_deg_lon: f64,
}

impl Projection {
    /// The projection at latitude `lat_deg` (degrees north).
    pub fn at_latitude(lat_deg: f64) -> Projection {
        let phi = lat_deg.to_radians();
        Projection {
            metres_per_deg_lat: 111_132.954 - 559.822 * (2.0 * phi).cos()
                + 1.175 * (4.0 * phi).cos(),
            metres_per_deg_lon: 111_412.84 * phi.cos() - 93.5 * (3.0 * phi).cos(),
        }
    }

    /// The projection at the middle latitude of `area`.
    pub fn for_area(area: Rect) -> Projection {
        Projection::at_latitude(0.5 * (area.min_y + area.max_y))
    }

    /// Distance in metres between two (longitude, latitude) points.
    pub fn distance_m(&self, a: Point, b: Point) -> f64 {
        ((b.x - a.x) * self.metres_per_deg_lon).hypot((b.y - a.y) * self.metres_per_deg_lat)
    }
}
