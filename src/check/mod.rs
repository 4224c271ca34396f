//! The independent referee: parses the two output files (the move log and
//! the GeoJSON map) from text and checks them against a [`World`] and the
//! start position, by every rule of the spec, with the rule ids and the
//! decisions of `../shared/tools/validate.py`.
//!
//! It owns the file grammars (a flightpath line is checked character by
//! character against `int,double,double,int,double,double,string` with the
//! JSON number grammar; the map is parsed as strict JSON with duplicate keys
//! reported) and exact arithmetic on the written doubles: distances are
//! compared against 2/10000 and 3/10000 as exact dyadic rationals, and
//! no-fly-zone contact uses the exact predicates of [`crate::geometry`].
//!
//! **Independence:** this module shares no code with the planner or with
//! [`crate::flight`]'s legality checks beyond the geometry primitives and the
//! spec's marker table ([`crate::world::Marker`]); it re-derives every
//! position from the text. It does no I/O: callers pass the file contents.
//! [`check_flight`] renders a flight with the [`crate::report`] writers into
//! memory and checks the result, so what is checked is what gets written.
//!
//! Decisions where the spec is open follow `validate.py`:
//! - a malformed flightpath line is reported once and skipped: the next
//!   line's numbering and continuity are not checked against it, and a read
//!   on it does not count;
//! - a read counts ("visited") when its line is well-formed, is one of the
//!   first 150 move lines, names a sensor of the day and is strictly in
//!   range, even if the move breaks another rule;
//! - "returned" uses the exact distance between the written doubles, and any
//!   distance within 1e-12 of 0.0002 or 0.0003 earns a `borderline` warning;
//! - a visited sensor with a good battery and no usable reading is reported
//!   as `bad-data` (the spec's table has no row for it) and its marker is not
//!   judged.
//!
//! The number of markers expected is the number of sensors in the world
//! (33 on a normal day; `validate.py` refuses other days outright).
//!
//! Known differences, both in JSON that no writer produces: serde_json
//! refuses numbers that overflow a double (`1e400`) and `\u` escapes of
//! lone UTF-16 surrogates, which Python's `json` reads (as infinity, and as a
//! lone surrogate); here either makes the readings file `readings-json`.

use std::collections::HashMap;
use std::fmt;

use serde_json::Value;

use crate::flight::Flight;
use crate::geometry::Point;
use crate::world::{World, RETURN_RANGE};

mod exact;
mod flightpath;
mod json;
mod readings;

use exact::Dyadic;
use flightpath::{check_flightpath, fmt_point};
use readings::check_readings;

/// Tolerance, per coordinate, for the start of line 1, continuity between
/// lines, marker positions and LineString positions.
pub const POSITION_TOL: f64 = 1e-12;
/// Tolerance, per coordinate, between a written end point and
/// `start + 0.0003·(cos θ, sin θ)`.
pub const ENDPOINT_TOL: f64 = 1e-9;
/// Distances this close to 0.0002 or 0.0003 earn a `borderline` warning.
pub const BORDERLINE: f64 = 1e-12;

/// The read range 2/10000, squared, as the exact fraction (numerator,
/// denominator) 4/10^8.
const READ_RANGE2: (u64, u64) = (4, 100_000_000);
/// The return range 3/10000, squared: 9/10^8.
const RETURN_RANGE2: (u64, u64) = (9, 100_000_000);

/// Which output file an issue is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FileKind {
    /// `flightpath-DD-MM-YYYY.txt`, the move log.
    Flightpath,
    /// `readings-DD-MM-YYYY.geojson`, the map.
    Readings,
}

impl fmt::Display for FileKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FileKind::Flightpath => "flightpath",
            FileKind::Readings => "readings",
        })
    }
}

/// One problem found in an output file.
#[derive(Clone, Debug, PartialEq)]
pub struct Issue {
    /// The file it is in.
    pub file: FileKind,
    /// The 1-based line of the flightpath file, when it belongs to a line.
    pub line: Option<usize>,
    /// The rule id, as `validate.py` names it (`no-fly-zone`, `format`, ...).
    pub rule: &'static str,
    /// What is wrong, in one line.
    pub message: String,
}

impl Issue {
    fn new(file: FileKind, line: Option<usize>, rule: &'static str, message: String) -> Issue {
        Issue { file, line, rule, message }
    }

    fn to_json(&self) -> Value {
        serde_json::json!({
            "file": self.file.to_string(),
            "line": self.line,
            "rule": self.rule,
            "message": self.message,
        })
    }
}

impl fmt::Display for Issue {
    /// `flightpath:12 [no-fly-zone] message`, or `readings [rule] message`
    /// when the issue has no line.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line} [{}] {}", self.file, self.rule, self.message),
            None => write!(f, "{} [{}] {}", self.file, self.rule, self.message),
        }
    }
}

/// The verdict on one flight.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// Move lines in the flightpath file (non-blank lines, well-formed or not).
    pub moves: usize,
    /// Sensors legally read (see the module doc for what counts).
    pub sensors_read: usize,
    /// Sensors of the day.
    pub sensors_total: usize,
    /// Did the flight end strictly within 0.0003 of the start (exactly, on
    /// the written doubles)?
    pub returned: bool,
    /// Distance from the last end point to the start, when the last line
    /// could be read.
    pub final_distance: Option<f64>,
    /// Broken rules.
    pub violations: Vec<Issue>,
    /// Visited sensors whose data the spec's table cannot colour; they count
    /// against legality like violations.
    pub bad_data: Vec<Issue>,
    /// Things worth knowing that do not affect legality.
    pub warnings: Vec<Issue>,
    /// Was a readings file given and checked?
    pub readings_checked: bool,
}

impl Report {
    /// No violations and no bad data.
    pub fn legal(&self) -> bool {
        self.violations.is_empty() && self.bad_data.is_empty()
    }

    /// Every sensor was read and the drone returned.
    pub fn complete(&self) -> bool {
        self.sensors_read == self.sensors_total && self.returned
    }

    /// The report with the keys of `validate.py --json` for one flight.
    pub fn to_json(&self) -> Value {
        let issues = |list: &[Issue]| list.iter().map(Issue::to_json).collect::<Vec<_>>();
        serde_json::json!({
            "moves": self.moves,
            "sensors_read": self.sensors_read,
            "returned": self.returned,
            "final_distance": self.final_distance,
            "valid": self.legal(),
            "complete": self.complete(),
            "violations": issues(&self.violations),
            "bad_data": issues(&self.bad_data),
            "warnings": issues(&self.warnings),
            "readings_checked": self.readings_checked,
        })
    }
}

/// Checks the text of a flightpath file and, if given, of a readings file
/// against `world`, for a flight that started at `start` (x = longitude,
/// y = latitude).
pub fn check_files(
    flightpath: &str,
    readings: Option<&str>,
    world: &World,
    start: Point,
) -> Report {
    let ctx = Context::new(world);
    let mut report = Report {
        moves: 0,
        sensors_read: 0,
        sensors_total: world.sensors().len(),
        returned: false,
        final_distance: None,
        violations: Vec::new(),
        bad_data: Vec::new(),
        warnings: Vec::new(),
        readings_checked: readings.is_some(),
    };
    let start_blocked = world.zones().iter().any(|z| z.polygon.touches_segment(start, start));
    if !world.area().contains_strictly(start) || start_blocked {
        report.warnings.push(Issue::new(
            FileKind::Flightpath,
            None,
            "start-position",
            format!(
                "the given start {} is outside the confinement area or in a no-fly zone",
                fmt_point(start)
            ),
        ));
    }

    let outcome = check_flightpath(flightpath, start, &ctx, &mut report);
    report.moves = outcome.moves;
    report.sensors_read = outcome.visited.iter().flatten().count();
    if let Some(end) = outcome.final_position {
        let d2 = Dyadic::dist2(end, start);
        let distance = d2.to_f64().sqrt();
        report.final_distance = Some(distance);
        report.returned = d2.lt_fraction(RETURN_RANGE2);
        if (distance - RETURN_RANGE).abs() <= BORDERLINE {
            report.warnings.push(Issue::new(
                FileKind::Flightpath,
                None,
                "borderline",
                format!("final distance {distance} is within {BORDERLINE} of 0.0003"),
            ));
        }
    }
    if let Some(text) = readings {
        check_readings(text, &ctx, &outcome, &mut report);
    }
    report
}

/// Renders `flight` with the report writers and checks the two texts: the
/// whole-flight check run before anything is written.
pub fn check_flight(flight: &Flight, world: &World) -> Report {
    let mut flightpath = Vec::new();
    crate::report::write_flightpath(&mut flightpath, flight, world)
        .expect("writing into memory cannot fail");
    let mut readings = Vec::new();
    crate::report::write_readings(&mut readings, flight, world)
        .expect("writing into memory cannot fail");
    let flightpath = String::from_utf8(flightpath).expect("the writers emit UTF-8");
    let readings = String::from_utf8(readings).expect("the writers emit UTF-8");
    check_files(&flightpath, Some(&readings), world, flight.start())
}

/// The world and a name index.
struct Context<'w> {
    world: &'w World,
    index: HashMap<&'w str, usize>,
}

impl<'w> Context<'w> {
    fn new(world: &'w World) -> Context<'w> {
        let index =
            world.sensors().iter().enumerate().map(|(i, s)| (s.location.as_str(), i)).collect();
        Context { world, index }
    }
}

/// What the flightpath file says, for the readings check.
struct Outcome {
    /// Non-blank lines.
    moves: usize,
    /// Line 1's start, then every end point; `None` where a line is unreadable.
    positions: Vec<Option<Point>>,
    /// Per sensor, the line of its first legal read.
    visited: Vec<Option<usize>>,
    /// The last end point, if the last line could be read.
    final_position: Option<Point>,
}

#[cfg(test)]
mod tests;
