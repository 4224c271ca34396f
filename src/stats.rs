//! Flight statistics in real units: length in metres, estimated duration,
//! reads and the battery-replacement list.
//!
//! # Method
//!
//! The planner works in degrees on a plane (see the spec), but a degree of
//! longitude at Edinburgh (φ ≈ 55.94° N) is only about 56 % of a degree of
//! latitude, so a move's length in metres depends on its heading: an
//! east-west move of 0.0003° is about 18.7 m, a north-south one about
//! 33.4 m. Lengths are therefore measured in a **local equirectangular
//! projection** centred on the area's latitude φ₀ (the middle of the
//! confinement area, 55.944425° N), with the standard series for the length
//! of a degree on the WGS 84 ellipsoid:
//!
//! ```text
//! metres per degree of latitude  ≈ 111 132.954 − 559.822 cos 2φ₀ + 1.175 cos 4φ₀
//! metres per degree of longitude ≈ 111 412.84 cos φ₀ − 93.5 cos 3φ₀
//! ```
//!
//! (≈ 111 340.8 m and ≈ 62 482.2 m at φ₀). A segment from (λ₁, φ₁) to
//! (λ₂, φ₂) has length `√((Δλ·m_lon)² + (Δφ·m_lat)²)`. Over the 0.4 km × 0.5 km
//! area the scale factors change by less than 0.02 %, far below GPS error,
//! so one pair of factors for the whole flight is enough.
//!
//! The duration is the horizontal path length divided by the cruise speed
//! (default 5 m/s). It leaves out the climb to and descent from the mission
//! altitude, acceleration at turns and any hover while a reading downloads,
//! so it is a lower estimate of the time in the air.
//!
//! Everything here is a pure function of its arguments.

use crate::flight::Flight;
use crate::geometry::Point;
use crate::world::World;

/// The cruise speed assumed when none is given, in metres per second.
pub const DEFAULT_SPEED_M_S: f64 = 5.0;

pub use crate::geometry::Projection;

/// Length in metres of the polyline through `points`.
pub fn path_length_m(points: &[Point], projection: Projection) -> f64 {
    points.windows(2).map(|w| projection.distance_m(w[0], w[1])).sum()
}

/// Seconds needed to fly `metres` at `speed_m_s` (infinite for a speed that
/// is not positive).
pub fn duration_s(metres: f64, speed_m_s: f64) -> f64 {
    if speed_m_s > 0.0 {
        metres / speed_m_s
    } else {
        f64::INFINITY
    }
}

/// `8 min 02 s`, `45 s` or `1 h 02 min 05 s` for a number of seconds
/// (rounded to the nearest second).
pub fn format_duration(seconds: f64) -> String {
    if !seconds.is_finite() {
        return "forever".into();
    }
    let s = seconds.round().max(0.0) as u64;
    let (h, m, s) = (s / 3600, s / 60 % 60, s % 60);
    match (h, m) {
        (0, 0) => format!("{s} s"),
        (0, _) => format!("{m} min {s:02} s"),
        _ => format!("{h} h {m:02} min {s:02} s"),
    }
}

/// The mean of `values`, or 0 when there are none.
pub fn mean(values: impl IntoIterator<Item = f64>) -> f64 {
    let (sum, n) = values.into_iter().fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}

/// What a flight means in the real world.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightStats {
    /// Moves flown.
    pub moves: usize,
    /// Horizontal flight length in metres (see the module doc).
    pub metres: f64,
    /// The cruise speed assumed, in m/s.
    pub speed_m_s: f64,
    /// Estimated time in the air at that speed, in seconds.
    pub seconds: f64,
    /// Sensors read.
    pub reads: usize,
    /// Sensors of the day.
    pub sensors: usize,
    /// Visited sensors needing a new battery: (What3Words address, battery %).
    pub battery_replacements: Vec<(String, f64)>,
}

impl FlightStats {
    /// Stats of `flight` over `world` at `speed_m_s`, with the given
    /// battery-replacement list.
    pub fn compute(
        flight: &Flight,
        world: &World,
        battery_replacements: Vec<(String, f64)>,
        speed_m_s: f64,
    ) -> FlightStats {
        let metres = path_length_m(&flight.positions(), Projection::for_area(world.area().bbox()));
        FlightStats {
            moves: flight.moves().len(),
            metres,
            speed_m_s,
            seconds: duration_s(metres, speed_m_s),
            reads: flight.reads(),
            sensors: world.sensors().len(),
            battery_replacements,
        }
    }

    /// One line for a person, e.g. `flight: 2315 m, about 7 min 43 s at
    /// 5 m/s; 33/33 sensors read; 3 batteries to replace`.
    pub fn summary_line(&self) -> String {
        let n = self.battery_replacements.len();
        format!(
            "flight: {:.0} m, about {} at {} m/s; {}/{} sensors read; {} {} to replace",
            self.metres,
            format_duration(self.seconds),
            self.speed_m_s,
            self.reads,
            self.sensors,
            n,
            if n == 1 { "battery" } else { "batteries" }
        )
    }

    /// The stats as JSON keys: `metres`, `duration_seconds`, `speed_m_s`,
    /// `reads`, `battery_replacements` (addresses).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "metres": self.metres,
            "duration_seconds": self.seconds,
            "speed_m_s": self.speed_m_s,
            "reads": self.reads,
            "battery_replacements": self
                .battery_replacements
                .iter()
                .map(|(l, _)| l.as_str())
                .collect::<Vec<_>>(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::CONFINEMENT;

    #[test]
    fn degree_lengths_match_published_values() {
        // At the equator and at 45° the series gives the textbook values.
        let eq = Projection::at_latitude(0.0);
        assert!((eq.metres_per_deg_lat - 110_574.307).abs() < 1e-6);
        assert!((eq.metres_per_deg_lon - 111_319.34).abs() < 1e-6);
        let p45 = Projection::at_latitude(45.0);
        assert!((p45.metres_per_deg_lat - 111_131.779).abs() < 1e-3);
        assert!((p45.metres_per_deg_lon - 78_846.889).abs() < 1e-3);
        // George Square: a degree of longitude is ~56 % of one of latitude.
        let gs = Projection::for_area(CONFINEMENT);
        assert!((gs.metres_per_deg_lat - 111_340.811).abs() < 1e-3, "{gs:?}");
        assert!((gs.metres_per_deg_lon - 62_482.231).abs() < 1e-3, "{gs:?}");
    }

    #[test]
    fn a_move_is_longer_going_north_than_going_east() {
        let p = Projection::for_area(CONFINEMENT);
        let o = Point::new(-3.188, 55.944);
        let east = p.distance_m(o, Point::new(-3.188 + 0.0003, 55.944));
        let north = p.distance_m(o, Point::new(-3.188, 55.944 + 0.0003));
        assert!((east - 18.745).abs() < 1e-3, "{east}");
        assert!((north - 33.402).abs() < 1e-3, "{north}");
        let square = [o, o.offset(0.0003, 0.0), o.offset(0.0003, 0.0003), o.offset(0.0, 0.0003), o];
        assert!((path_length_m(&square, p) - 2.0 * (east + north)).abs() < 1e-9);
        assert_eq!(path_length_m(&[o], p), 0.0);
    }

    #[test]
    fn durations_and_their_text() {
        assert_eq!(duration_s(100.0, 5.0), 20.0);
        assert!(duration_s(1.0, 0.0).is_infinite());
        assert_eq!(format_duration(44.6), "45 s");
        assert_eq!(format_duration(463.0), "7 min 43 s");
        assert_eq!(format_duration(3725.0), "1 h 02 min 05 s");
        assert_eq!(mean([]), 0.0);
        assert_eq!(mean([1.0, 2.0, 6.0]), 3.0);
    }
}
