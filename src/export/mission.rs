//! The conventions every mission file follows (see the module docs of
//! `export`): the MAVLink numbers, the altitude and acceptance radii, the
//! formats and their file names, which points become waypoints, what of the
//! world a file shows ([`Scope`]) and the fence orientation QGroundControl
//! expects. The writers (`plan`, `wpl`, `earth`) build on these.

use chrono::{Datelike, NaiveDate};

use crate::dayplan::{Leg, Route};
use crate::geometry::Point;
use crate::world::World;

/// Default mission altitude above home, in metres.
pub const DEFAULT_ALTITUDE_M: f64 = 20.0;
/// Acceptance radius at a read point, in metres.
pub const READ_ACCEPTANCE_M: f64 = 1.0;
/// Acceptance radius at a point where nothing is read, in metres.
pub const PASS_ACCEPTANCE_M: f64 = 2.0;

/// MAVLink `MAV_CMD_NAV_WAYPOINT`.
pub const MAV_CMD_NAV_WAYPOINT: u16 = 16;
/// MAVLink `MAV_CMD_NAV_RETURN_TO_LAUNCH`.
pub const MAV_CMD_NAV_RETURN_TO_LAUNCH: u16 = 20;
/// MAVLink `MAV_CMD_NAV_TAKEOFF`.
pub const MAV_CMD_NAV_TAKEOFF: u16 = 22;
/// MAVLink `MAV_FRAME_GLOBAL` (absolute altitude), used for WPL's home row.
pub const MAV_FRAME_GLOBAL: u8 = 0;
/// MAVLink `MAV_FRAME_GLOBAL_RELATIVE_ALT` (altitude above home).
pub const MAV_FRAME_GLOBAL_RELATIVE_ALT: u8 = 3;

/// An export file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// QGroundControl `.plan` (JSON).
    Plan,
    /// QGC WPL 110 `.waypoints` (Mission Planner, ArduPilot).
    Waypoints,
    /// Google Earth KML.
    Kml,
}

impl Format {
    /// The file name for `date`: `mission-DD-MM-YYYY.plan`,
    /// `mission-DD-MM-YYYY.waypoints` or `flight-DD-MM-YYYY.kml`.
    pub fn file_name(self, date: NaiveDate) -> String {
        let (stem, ext) = match self {
            Format::Plan => ("mission", "plan"),
            Format::Waypoints => ("mission", "waypoints"),
            Format::Kml => ("flight", "kml"),
        };
        format!("{stem}-{:02}-{:02}-{:04}.{ext}", date.day(), date.month(), date.year())
    }
}

impl Format {
    /// The file extension: `plan`, `waypoints` or `kml`.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Plan => "plan",
            Format::Waypoints => "waypoints",
            Format::Kml => "kml",
        }
    }
}

/// Which flight positions become mission waypoints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum WaypointSelection {
    /// Every move's end point, in order (the proven-legal path).
    #[default]
    Moves,
    /// Only the points where a sensor is read.
    Reads,
}

impl WaypointSelection {
    /// The legs of `route` that become mission waypoints.
    pub fn legs(self, route: &Route) -> Vec<Leg> {
        match self {
            WaypointSelection::Moves => route.legs.clone(),
            WaypointSelection::Reads => {
                route.legs.iter().copied().filter(|l| l.read.is_some()).collect()
            }
        }
    }
}

/// How to build the mission.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExportOptions {
    /// Mission altitude above home, in metres (> 0).
    pub altitude_m: f64,
    /// Cruise/hover speed written into the mission, in m/s (> 0).
    pub speed_m_s: f64,
    /// Which points become waypoints.
    pub waypoints: WaypointSelection,
}

impl Default for ExportOptions {
    fn default() -> ExportOptions {
        ExportOptions {
            altitude_m: DEFAULT_ALTITUDE_M,
            speed_m_s: crate::stats::DEFAULT_SPEED_M_S,
            waypoints: WaypointSelection::Moves,
        }
    }
}

impl ExportOptions {
    /// Checks that altitude and speed are positive finite numbers.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.altitude_m.is_finite() && self.altitude_m > 0.0) {
            return Err(format!("altitude {} m is not a positive number", self.altitude_m));
        }
        if !(self.speed_m_s.is_finite() && self.speed_m_s > 0.0) {
            return Err(format!("speed {} m/s is not a positive number", self.speed_m_s));
        }
        Ok(())
    }
}

/// The acceptance radius for a waypoint, in metres.
pub fn acceptance_radius(leg: &Leg) -> f64 {
    if leg.read.is_some() {
        READ_ACCEPTANCE_M
    } else {
        PASS_ACCEPTANCE_M
    }
}

/// What of the world a mission file shows besides the route: the no-fly
/// zones (its exclusion fences, or the KML's zones) and the sensors (the
/// KML's markers). A single flight shows the whole world; a fleet sortie
/// shows the zones near it and the sensors it reads ([`Scope::near`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Scope {
    /// Zone indices into the world's zones, in world order.
    pub zones: Vec<usize>,
    /// Sensor indices into the world's sensors, in world order.
    pub sensors: Vec<usize>,
}

/// How far around a sortie's bounding box a zone counts as near it, in
/// moves (see [`Scope::near`]).
pub const NEAR_MOVES: f64 = 5.0;

impl Scope {
    /// Every zone and every sensor of `world`.
    pub fn whole(world: &World) -> Scope {
        Scope {
            zones: (0..world.zones().len()).collect(),
            sensors: (0..world.sensors().len()).collect(),
        }
    }

    /// The zones whose bounding box meets the route's bounding box grown by
    /// [`NEAR_MOVES`] moves on every side, and the sensors the route reads.
    /// Every zone a move of the route could touch is among them (a move
    /// stays inside the route's box), and so is any zone within five moves
    /// of it, so a drone that drifts off its path still meets the fences
    /// that matter, while a 2,000-zone city does not load 2,000 fences
    /// into every sortie.
    pub fn near(route: &Route, world: &World) -> Scope {
        let margin = NEAR_MOVES * world.rules().move_length();
        let pts = route.positions();
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in &pts {
            x0 = x0.min(p.x);
            y0 = y0.min(p.y);
            x1 = x1.max(p.x);
            y1 = y1.max(p.y);
        }
        let (x0, y0, x1, y1) = (x0 - margin, y0 - margin, x1 + margin, y1 + margin);
        let zones = world
            .zones()
            .iter()
            .enumerate()
            .filter(|(_, z)| {
                let (a, b) = (z.polygon.bbox_min(), z.polygon.bbox_max());
                a.x <= x1 && b.x >= x0 && a.y <= y1 && b.y >= y0
            })
            .map(|(i, _)| i)
            .collect();
        let mut sensors: Vec<usize> = route.legs.iter().filter_map(|l| l.read).collect();
        sensors.sort_unstable();
        sensors.dedup();
        Scope { zones, sensors }
    }
}

/// Makes a ring clockwise as seen on a map (north up, east right), the
/// orientation QGroundControl expects for fence polygons: reverses it when
/// its signed area in (longitude, latitude) is positive.
pub fn clockwise(ring: &[Point]) -> Vec<Point> {
    let n = ring.len();
    let area2: f64 = (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum();
    let mut out = ring.to_vec();
    if area2 > 0.0 {
        out.reverse();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_use_the_report_date_form() {
        let d = NaiveDate::from_ymd_opt(2020, 1, 2).unwrap();
        assert_eq!(Format::Plan.file_name(d), "mission-02-01-2020.plan");
        assert_eq!(Format::Waypoints.file_name(d), "mission-02-01-2020.waypoints");
        assert_eq!(Format::Kml.file_name(d), "flight-02-01-2020.kml");
    }

    #[test]
    fn clockwise_reverses_only_counter_clockwise_rings() {
        let ccw = [Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(1.0, 1.0)];
        let cw = clockwise(&ccw);
        assert_eq!(cw, vec![ccw[2], ccw[1], ccw[0]]);
        assert_eq!(clockwise(&cw), cw);
    }

    #[test]
    fn options_are_validated() {
        assert!(ExportOptions::default().validate().is_ok());
        let bad = ExportOptions { altitude_m: 0.0, ..ExportOptions::default() };
        assert!(bad.validate().is_err());
        let bad = ExportOptions { speed_m_s: f64::NAN, ..ExportOptions::default() };
        assert!(bad.validate().is_err());
    }
}
