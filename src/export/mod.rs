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
mod mission;
pub mod plan;
mod wpl;

use chrono::{Datelike, NaiveDate};

use crate::dayplan::Route;
use crate::world::World;

pub use mission::{
    acceptance_radius, clockwise, ExportOptions, Format, Scope, WaypointSelection,
    DEFAULT_ALTITUDE_M, MAV_CMD_NAV_RETURN_TO_LAUNCH, MAV_CMD_NAV_TAKEOFF, MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL, MAV_FRAME_GLOBAL_RELATIVE_ALT, NEAR_MOVES, PASS_ACCEPTANCE_M,
    READ_ACCEPTANCE_M,
};
pub use plan::PlanFile;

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
    path.extend(selection.legs(route).iter().map(|l| l.to));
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
