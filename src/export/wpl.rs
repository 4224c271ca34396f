//! QGC WPL 110 `.waypoints` files, as Mission Planner and ArduPilot read
//! them: the header line `QGC WPL 110`, then one tab-separated row of 12
//! fields per item:
//!
//! ```text
//! INDEX CURRENT_WP COORD_FRAME COMMAND P1 P2 P3 P4 LATITUDE LONGITUDE ALTITUDE AUTOCONTINUE
//! ```
//!
//! Row 0 is home (the start) in `MAV_FRAME_GLOBAL` (0) at altitude 0
//! (ArduPilot replaces it with the real home when it arms). Then come the
//! take-off, one `MAV_CMD_NAV_WAYPOINT` per waypoint and the return to
//! launch, all in `MAV_FRAME_GLOBAL_RELATIVE_ALT` (3). Latitude comes
//! before longitude; numbers are printed with shortest round-trip precision.

use std::fmt::Write;

use super::mission::{
    acceptance_radius, ExportOptions, MAV_CMD_NAV_RETURN_TO_LAUNCH, MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL, MAV_FRAME_GLOBAL_RELATIVE_ALT,
};
use crate::dayplan::Route;

/// The file's first line.
pub const HEADER: &str = "QGC WPL 110";

/// One item row (the index and auto-continue flag are added on output).
struct Row {
    current: bool,
    frame: u8,
    command: u16,
    params: [f64; 4],
    /// Latitude, longitude, altitude.
    position: [f64; 3],
}

impl Row {
    fn relative(command: u16, params: [f64; 4], position: [f64; 3]) -> Row {
        Row { current: false, frame: MAV_FRAME_GLOBAL_RELATIVE_ALT, command, params, position }
    }
}

/// Renders the waypoint file.
pub fn render(route: &Route, options: &ExportOptions) -> String {
    let alt = options.altitude_m;
    let home = route.start;
    let mut rows = vec![
        Row {
            current: true,
            frame: MAV_FRAME_GLOBAL,
            command: MAV_CMD_NAV_WAYPOINT,
            params: [0.0; 4],
            position: [home.y, home.x, 0.0],
        },
        Row::relative(MAV_CMD_NAV_TAKEOFF, [0.0; 4], [home.y, home.x, alt]),
    ];
    for leg in options.waypoints.legs(route) {
        rows.push(Row::relative(
            MAV_CMD_NAV_WAYPOINT,
            [0.0, acceptance_radius(&leg), 0.0, 0.0],
            [leg.to.y, leg.to.x, alt],
        ));
    }
    rows.push(Row::relative(MAV_CMD_NAV_RETURN_TO_LAUNCH, [0.0; 4], [0.0; 3]));
    let mut out = String::new();
    let _ = writeln!(out, "{HEADER}");
    for (i, r) in rows.iter().enumerate() {
        let [p1, p2, p3, p4] = r.params;
        let [lat, lon, a] = r.position;
        let _ = writeln!(
            out,
            "{i}\t{}\t{}\t{}\t{p1}\t{p2}\t{p3}\t{p4}\t{lat}\t{lon}\t{a}\t1",
            u8::from(r.current),
            r.frame,
            r.command,
        );
    }
    out
}
