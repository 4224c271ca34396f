//! Exports a flight to the tools a real drone is flown and checked with:
//! QGroundControl mission plans (`.plan`), Mission Planner / ArduPilot
//! waypoint files (QGC WPL 110 `.waypoints`) and Google Earth (`.kml`).
//!
//! Everything is rendered into memory from a [`Route`] (the start and the
//! position after every move, with the sensor read there) and the day's
//! [`World`]; the caller writes the bytes (atomically). Coordinates are
//! copied from the flight unchanged and printed with shortest round-trip
//! precision, so a file parsed back gives exactly the flight's doubles.
//!
//! # Mission conventions (both autopilot formats)
//!
//! - Home / planned home position = the flight's start.
//! - A take-off to the mission altitude at the start, then one
//!   `MAV_CMD_NAV_WAYPOINT` (16) per move end point in order
//!   ([`WaypointSelection::Moves`], the default: the legality proof is per
//!   move, so only this mission follows a proven-legal path) or per read
//!   point only ([`WaypointSelection::Reads`]; straight lines between read
//!   points may cross a no-fly zone, see [`mission_conflicts`]), then
//!   `MAV_CMD_NAV_RETURN_TO_LAUNCH` (20).
//! - Waypoints use `MAV_FRAME_GLOBAL_RELATIVE_ALT` (3): the altitude
//!   (default [`DEFAULT_ALTITUDE_M`] = 20 m) is relative to home.
//! - Hold time 0 s; acceptance radius [`READ_ACCEPTANCE_M`] (1 m) at read
//!   points, so the drone is well inside the radio range (0.0002°, at
//!   least 12.5 m) when it reads, and [`PASS_ACCEPTANCE_M`] (2 m) at the
//!   other points.
//!
//! This module does no I/O and knows nothing about command lines.

mod earth;
pub mod plan;
mod wpl;

use chrono::{Datelike, NaiveDate};

use crate::flight::Flight;
use crate::geometry::Point;
use crate::world::World;

pub use plan::PlanFile;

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

/// One move's end point and what was read there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leg {
    /// Position after the move (x = longitude, y = latitude).
    pub to: Point,
    /// The sensor (index into the world's sensors) read after the move.
    pub read: Option<usize>,
}

/// A flight as the exporters see it: the start and every move's end point.
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    /// Where the drone starts (home).
    pub start: Point,
    /// One entry per move, in order.
    pub legs: Vec<Leg>,
}

impl Route {
    /// The route of a planned flight.
    pub fn from_flight(flight: &Flight) -> Route {
        Route {
            start: flight.start(),
            legs: flight.moves().iter().map(|m| Leg { to: m.to, read: m.read }).collect(),
        }
    }

    /// Parses the text of a `flightpath-DD-MM-YYYY.txt` file (one line per
    /// move, `n,lng_before,lat_before,heading,lng_after,lat_after,location`)
    /// into a route starting at `start`, keeping each written end point's
    /// doubles exactly. Only the grammar is checked here (seven fields,
    /// numbers, a known sensor or `null`); run [`crate::check::check_files`]
    /// first to know the flight is legal.
    pub fn parse_flightpath(text: &str, world: &World, start: Point) -> Result<Route, String> {
        let mut legs = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let n = i + 1;
            let line = line.strip_suffix('\r').unwrap_or(line);
            if line.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != 7 {
                return Err(format!("line {n}: {} fields, expected 7", fields.len()));
            }
            let num = |k: usize, what: &str| -> Result<f64, String> {
                fields[k]
                    .trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| format!("line {n}: {what} {:?} is not a number", fields[k]))
            };
            let to = Point::new(num(4, "longitude")?, num(5, "latitude")?);
            let location = fields[6].trim();
            let read = if location == "null" {
                None
            } else {
                Some(
                    world
                        .sensor_index(location)
                        .ok_or_else(|| format!("line {n}: no sensor {location:?} on this day"))?,
                )
            };
            legs.push(Leg { to, read });
        }
        if legs.is_empty() {
            return Err("the flightpath has no moves".into());
        }
        Ok(Route { start, legs })
    }

    /// The start followed by every move's end point.
    pub fn positions(&self) -> Vec<Point> {
        std::iter::once(self.start).chain(self.legs.iter().map(|l| l.to)).collect()
    }

    /// Was sensor `i` read on this route?
    pub fn was_read(&self, i: usize) -> bool {
        self.legs.iter().any(|l| l.read == Some(i))
    }

    /// The legs that become mission waypoints under `selection`.
    pub fn waypoints(&self, selection: WaypointSelection) -> Vec<Leg> {
        match selection {
            WaypointSelection::Moves => self.legs.clone(),
            WaypointSelection::Reads => {
                self.legs.iter().copied().filter(|l| l.read.is_some()).collect()
            }
        }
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

/// Straight mission segments (home → first waypoint → … → last waypoint →
/// home, the return-to-launch leg) that touch a no-fly zone, as messages.
/// Always empty for [`WaypointSelection::Moves`] on a legal flight, except
/// possibly the final return leg, which is shorter than one move.
pub fn mission_conflicts(
    route: &Route,
    world: &World,
    selection: WaypointSelection,
) -> Vec<String> {
    let mut path = vec![route.start];
    path.extend(route.waypoints(selection).iter().map(|l| l.to));
    path.push(route.start);
    let mut out = Vec::new();
    for (i, w) in path.windows(2).enumerate() {
        for z in world.zones() {
            if z.polygon.touches_segment(w[0], w[1]) {
                let what = if i + 2 == path.len() {
                    "the return to launch".to_string()
                } else {
                    format!("the leg to waypoint {}", i + 1)
                };
                out.push(format!("{what} passes through the no-fly zone {}", z.name));
            }
        }
    }
    out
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

/// Renders `route` over `world` in `format` for the flight of `date`.
pub fn render(
    format: Format,
    route: &Route,
    world: &World,
    date: NaiveDate,
    options: &ExportOptions,
) -> Result<Vec<u8>, String> {
    let title = format!("aqmaps flight {:02}-{:02}-{:04}", date.day(), date.month(), date.year());
    render_scoped(format, route, world, &Scope::whole(world), &title, options)
}

/// Renders `route` in `format` with what `scope` keeps of `world`; `title`
/// names the KML document.
pub fn render_scoped(
    format: Format,
    route: &Route,
    world: &World,
    scope: &Scope,
    title: &str,
    options: &ExportOptions,
) -> Result<Vec<u8>, String> {
    options.validate()?;
    match format {
        Format::Plan => {
            let plan = PlanFile::build_scoped(route, world, scope, options);
            let mut bytes = serde_json::to_vec_pretty(&plan).map_err(|e| e.to_string())?;
            bytes.push(b'\n');
            Ok(bytes)
        }
        Format::Waypoints => Ok(wpl::render(route, options).into_bytes()),
        Format::Kml => earth::render(route, world, scope, title, options),
    }
}

/// A fleet day's mission files: for every sortie `sortie-K.plan`,
/// `sortie-K.waypoints` or `sortie-K.kml` (each format of `formats`, with
/// [`Scope::near`] of the sortie), then `day.kml`, the whole day with a
/// folder per sortie. Names and bytes, in that order.
pub fn day_files(
    day: &crate::dayplan::DayPlan,
    world: &World,
    formats: &[Format],
    options: &ExportOptions,
) -> Result<Vec<(String, Vec<u8>)>, String> {
    options.validate()?;
    let mut out = Vec::new();
    for s in &day.sorties {
        let scope = Scope::near(&s.route, world);
        let title = format!(
            "aqmaps sortie {} from {} ({} moves)",
            s.number,
            world.depots()[s.depot].name,
            s.moves()
        );
        for &f in formats {
            let bytes = render_scoped(f, &s.route, world, &scope, &title, options)?;
            out.push((format!("sortie-{}.{}", s.number, f.extension()), bytes));
        }
    }
    out.push(("day.kml".to_string(), earth::render_day(day, world, options)?));
    Ok(out)
}

/// Renders a job's flight in `format` with the default altitude and
/// waypoints and the given speed, and writes it atomically into `dir` under
/// [`Format::file_name`]; returns the file name. Used by `fly --export` and
/// `batch --export`, after the reports are written.
pub fn write_beside(
    dir: &std::path::Path,
    outcome: &crate::job::Outcome,
    format: Format,
    speed_m_s: f64,
) -> Result<String, crate::Error> {
    let options = ExportOptions { speed_m_s, ..ExportOptions::default() };
    let route = Route::from_flight(&outcome.plan.flight);
    let bytes = render(format, &route, &outcome.world, outcome.job.date, &options)
        .map_err(|e| crate::Error::IllegalFlight(format!("export failed: {e}")))?;
    let name = format.file_name(outcome.job.date);
    crate::job::write_atomically(dir, &name, &bytes)?;
    Ok(name)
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
