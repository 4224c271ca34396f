//! QGroundControl `.plan` files (JSON), written and read with serde.
//!
//! The layout follows what QGroundControl's loader requires: top level
//! `fileType: "Plan"`, `version: 1`, `groundStation`, `mission` (version 2),
//! `geoFence` (version 2) and `rallyPoints` (version 2). Every mission item
//! is a `SimpleItem` with `command`, `frame`, exactly seven `params`
//! `[p1, p2, p3, p4, latitude, longitude, altitude]`, `autoContinue`,
//! `doJumpId`, `Altitude`, `AltitudeMode` and `AMSLAltAboveTerrain`.
//! Coordinates are `[latitude, longitude(, altitude)]` here, the opposite of
//! the flightpath file and GeoJSON.
//!
//! The firmware type is PX4 ([`FIRMWARE_PX4`] = 12): QGroundControl's own
//! stack, which takes polygon inclusion/exclusion geofences from a plan. The
//! same file also loads for ArduPilot vehicles (QGroundControl converts on
//! upload); Mission Planner users take the `.waypoints` export instead.
//! A `null` parameter is QGroundControl's way of writing NaN ("no change"),
//! used for the yaw of take-off and waypoints.

use serde::{Deserialize, Serialize};

use super::mission::{
    acceptance_radius, clockwise, ExportOptions, Scope, MAV_CMD_NAV_RETURN_TO_LAUNCH,
    MAV_CMD_NAV_TAKEOFF, MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL_RELATIVE_ALT,
};
use crate::dayplan::Route;
use crate::geometry::Point;
use crate::world::World;

/// `MAV_AUTOPILOT_PX4`.
pub const FIRMWARE_PX4: u32 = 12;
/// `MAV_TYPE_QUADROTOR` (QGroundControl's "multi-rotor").
pub const VEHICLE_MULTIROTOR: u32 = 2;
/// QGroundControl's "altitude relative to launch" altitude mode.
pub const ALTITUDE_MODE_RELATIVE: u32 = 1;

/// A whole `.plan` file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct PlanFile {
    /// Always `"Plan"`.
    pub file_type: String,
    /// The geofence: confinement area and no-fly zones.
    pub geo_fence: GeoFence,
    /// Always `"QGroundControl"`.
    pub ground_station: String,
    /// The mission.
    pub mission: Mission,
    /// Rally points (none).
    pub rally_points: RallyPoints,
    /// Always 1.
    pub version: u32,
}

/// The `mission` object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Mission {
    /// Cruise speed in m/s (fixed-wing; set to the same speed).
    pub cruise_speed: f64,
    /// `MAV_AUTOPILOT` of the vehicle; [`FIRMWARE_PX4`].
    pub firmware_type: u32,
    /// Default altitude mode of new items: relative to launch.
    pub global_plan_altitude_mode: u32,
    /// Multi-rotor speed in m/s, used by QGroundControl's time estimate.
    pub hover_speed: f64,
    /// The items, in order: take-off, waypoints, return to launch.
    pub items: Vec<SimpleItem>,
    /// `[latitude, longitude, altitude]` of home: the flight's start, at
    /// altitude 0 (the mission altitudes are relative to it).
    pub planned_home_position: [f64; 3],
    /// `MAV_TYPE`; [`VEHICLE_MULTIROTOR`].
    pub vehicle_type: u32,
    /// Always 2.
    pub version: u32,
}

/// One mission item of type `SimpleItem`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimpleItem {
    /// Terrain-frame altitude (unused: `null`).
    #[serde(rename = "AMSLAltAboveTerrain")]
    pub amsl_alt_above_terrain: Option<f64>,
    /// The item's altitude in metres above home.
    #[serde(rename = "Altitude")]
    pub altitude: f64,
    /// [`ALTITUDE_MODE_RELATIVE`].
    #[serde(rename = "AltitudeMode")]
    pub altitude_mode: u32,
    /// Go on to the next item without waiting: always true.
    #[serde(rename = "autoContinue")]
    pub auto_continue: bool,
    /// The `MAV_CMD`.
    pub command: u16,
    /// The 1-based item number.
    #[serde(rename = "doJumpId")]
    pub do_jump_id: u32,
    /// The `MAV_FRAME`: [`MAV_FRAME_GLOBAL_RELATIVE_ALT`].
    pub frame: u8,
    /// `[p1, p2, p3, p4, latitude, longitude, altitude]`; `null` is NaN.
    pub params: [Option<f64>; 7],
    /// Always `"SimpleItem"`.
    #[serde(rename = "type")]
    pub kind: String,
}

/// The `geoFence` object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoFence {
    /// Circular fences (none).
    pub circles: Vec<serde_json::Value>,
    /// Polygon fences: the inclusion polygon first, then the exclusions.
    pub polygons: Vec<FencePolygon>,
    /// Always 2.
    pub version: u32,
}

/// One polygon fence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FencePolygon {
    /// True for the area to stay in, false for an area to stay out of.
    pub inclusion: bool,
    /// Vertices `[latitude, longitude]`, clockwise, not closed.
    pub polygon: Vec<[f64; 2]>,
    /// Always 1.
    pub version: u32,
}

/// The `rallyPoints` object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RallyPoints {
    /// Rally points `[latitude, longitude, altitude]` (none).
    pub points: Vec<[f64; 3]>,
    /// Always 2.
    pub version: u32,
}

fn item(command: u16, params: [Option<f64>; 7], altitude: f64) -> SimpleItem {
    SimpleItem {
        amsl_alt_above_terrain: None,
        altitude,
        altitude_mode: ALTITUDE_MODE_RELATIVE,
        auto_continue: true,
        command,
        do_jump_id: 0,
        frame: MAV_FRAME_GLOBAL_RELATIVE_ALT,
        params,
        kind: "SimpleItem".into(),
    }
}

fn fence(inclusion: bool, ring: &[Point]) -> FencePolygon {
    FencePolygon {
        inclusion,
        polygon: clockwise(ring).iter().map(|p| [p.y, p.x]).collect(),
        version: 1,
    }
}

impl PlanFile {
    /// The plan for `route` over `world`, fenced by the area and every zone.
    pub fn build(route: &Route, world: &World, options: &ExportOptions) -> PlanFile {
        PlanFile::build_scoped(route, world, &Scope::whole(world), options)
    }

    /// The plan for `route` over `world`, fenced by the area (inclusion)
    /// and the zones of `scope` (exclusions, in scope order).
    pub fn build_scoped(
        route: &Route,
        world: &World,
        scope: &Scope,
        options: &ExportOptions,
    ) -> PlanFile {
        let alt = options.altitude_m;
        let home = route.start;
        let mut items = vec![item(
            MAV_CMD_NAV_TAKEOFF,
            [Some(0.0), Some(0.0), Some(0.0), None, Some(home.y), Some(home.x), Some(alt)],
            alt,
        )];
        for leg in options.waypoints.legs(route) {
            items.push(item(
                MAV_CMD_NAV_WAYPOINT,
                [
                    Some(0.0),
                    Some(acceptance_radius(&leg)),
                    Some(0.0),
                    None,
                    Some(leg.to.y),
                    Some(leg.to.x),
                    Some(alt),
                ],
                alt,
            ));
        }
        items.push(item(MAV_CMD_NAV_RETURN_TO_LAUNCH, [Some(0.0); 7], 0.0));
        for (i, it) in items.iter_mut().enumerate() {
            it.do_jump_id = i as u32 + 1;
        }
        let area = match world.area().as_rect() {
            Some(a) => vec![
                Point::new(a.min_x, a.max_y),
                Point::new(a.max_x, a.max_y),
                Point::new(a.max_x, a.min_y),
                Point::new(a.min_x, a.min_y),
            ],
            None => world.area().outline(),
        };
        let mut polygons = vec![fence(true, &area)];
        polygons
            .extend(scope.zones.iter().map(|&i| fence(false, world.zones()[i].polygon.vertices())));
        PlanFile {
            file_type: "Plan".into(),
            geo_fence: GeoFence { circles: Vec::new(), polygons, version: 2 },
            ground_station: "QGroundControl".into(),
            mission: Mission {
                cruise_speed: options.speed_m_s,
                firmware_type: FIRMWARE_PX4,
                global_plan_altitude_mode: ALTITUDE_MODE_RELATIVE,
                hover_speed: options.speed_m_s,
                items,
                planned_home_position: [home.y, home.x, 0.0],
                vehicle_type: VEHICLE_MULTIROTOR,
                version: 2,
            },
            rally_points: RallyPoints { points: Vec::new(), version: 2 },
            version: 1,
        }
    }
}
