//! The independent referee of output files, for one flight and for a fleet
//! plan:
//! - [`check_files`]: a flight's two files (the move log and the GeoJSON
//!   map) against a [`World`] and the start position, with the rule ids and
//!   the decisions of `../shared/tools/validate.py`;
//! - [`check_plan`]: a plan directory (`sortie-K.txt`, `readings.geojson`,
//!   `plan.json`, see `FLEET.md`) against a fleet world, with those of
//!   `../shared/tools/validate_fleet.py` (the `fleet` module).
//!
//! It owns the file grammars (a move line is checked character by character
//! against `int,double,double,int,double,double,string` with the JSON
//! number grammar; maps and summaries are parsed as strict JSON with
//! duplicate keys reported) and exact arithmetic on the written doubles:
//! squared distances are exact dyadic rationals, compared with the squares
//! of the read and return ranges *as the decimals written* in the world's
//! rules (`0.0002` is 1/5000, not the double nearest to it; the campus's
//! 4/10^8 and 9/10^8), and zone and area contact use the exact predicates
//! of [`crate::geometry`]. Every rule number comes from the world's
//! [`crate::world::Rules`]: move length, ranges, move limit; for a plan the
//! area may be any simple polygon, and zones are looked up through the
//! world's zone index and big polygons' edges through their edge index (no
//! scan of every zone or edge per move).
//!
//! **Independence:** this module shares no code with the planner or with
//! [`crate::flight`]'s legality checks beyond the geometry primitives, the
//! world model (its zone index and area) and the spec's marker table
//! ([`crate::world::Marker`]); it re-derives every position from the text.
//! It does no I/O: callers pass the file contents (a plan directory as
//! [`PlanFiles`]). [`check_flight`] renders a flight with the
//! [`crate::report`] writers into memory and checks the result, so what is
//! checked is what gets written.
//!
//! Decisions where the spec is open follow the referees:
//! - a malformed move line is reported once and skipped: the next line's
//!   numbering and continuity are not checked against it, and a read on it
//!   does not count;
//! - a read counts ("visited") when its line is well-formed, is one of the
//!   first `max_moves` move lines, names a sensor of the world and is
//!   strictly in range, even if the move breaks another rule (in a sortie:
//!   and the drone has left its depot, and the sensor was not read before in
//!   the plan, by a lower sortie or an earlier line);
//! - "returned" uses the exact distance between the written doubles, and any
//!   distance within 1e-12 of the read or return range earns a `borderline`
//!   warning;
//! - a visited sensor with a good battery and no usable reading is
//!   `bad-data` (the spec's table has no row for it) and its marker is not
//!   judged: it counts against a flight's legality, as in `validate.py`, but
//!   is only a warning in a plan, as in `validate_fleet.py`.
//!
//! Where the two referees differ, each regime follows its own: a flight's
//! line 1 starts within 1e-12 of the given start, a sortie's exactly at a
//! depot; a flight's end point is within 1e-9 of `start + L·(cos θ, sin θ)`,
//! a sortie's within `1e-9·L/0.0003` plus 16 ulps of the start's
//! coordinates; a flight's move is confined when its end is inside the
//! (convex) rectangle, a sortie's when the closed segment meets no boundary
//! of the area and its end is inside (for a rectangle: both ends inside);
//! a flight's location field may not hold quotes, a sortie's may; reading a
//! sensor twice is a warning in a flight and the `read-twice` rule in a plan.
//!
//! The number of markers expected is the number of sensors in the world
//! (33 on a normal day; `validate.py` refuses other days outright).
//!
//! Known differences, in JSON that no writer produces and in absurd
//! plans: serde_json refuses numbers that overflow a double (`1e400`) and
//! `\u` escapes of lone UTF-16 surrogates, which Python's `json` reads (as
//! infinity, and as a lone surrogate), so here either makes the file
//! unreadable JSON; integers beyond 64 bits in `plan.json` or a map are
//! floats here (not integers, as in Python); a plan of more than
//! [`MAX_SORTIES`] sorties is not followed file by file (see
//! there); a `depot` in `plan.json` that is not a string is no depot here
//! (the Python referee stops with a traceback on a list or an object).

use std::collections::HashMap;
use std::fmt;

use num_rational::BigRational;
use serde_json::Value;

use crate::flight::Flight;
use crate::geometry::Point;
use crate::world::{World, MOVE_LENGTH};

mod exact;
mod fleet;
mod flightpath;
mod json;
mod readings;

pub use fleet::{check_plan, PlanFiles, PlanReport, SortieSummary, MAX_SORTIES};

use exact::Dyadic;
use flightpath::{check_lines, fmt_point, Regime};
use readings::check_readings;

/// Tolerance, per coordinate, for the start of line 1, continuity between
/// lines, marker positions and LineString positions.
pub const POSITION_TOL: f64 = 1e-12;
/// Tolerance, per coordinate, between a written end point and
/// `start + 0.0003·(cos θ, sin θ)` on the campus (scaled with the move
/// length elsewhere).
pub const ENDPOINT_TOL: f64 = 1e-9;
/// Distances this close to the read or return range earn a `borderline`
/// warning.
pub const BORDERLINE: f64 = 1e-12;

/// Which output file an issue is about.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum FileKind {
    /// `flightpath-DD-MM-YYYY.txt`, the move log of one flight.
    Flightpath,
    /// `readings-DD-MM-YYYY.geojson`, the map of one flight.
    Readings,
    /// `sortie-K.txt` of a plan directory (K from 1).
    Sortie(usize),
    /// `readings.geojson` of a plan directory.
    PlanReadings,
    /// `plan.json` of a plan directory.
    PlanJson,
    /// Any other file of a plan directory, by name (a stray sortie file).
    Other(String),
}

impl fmt::Display for FileKind {
    /// `flightpath` and `readings` for one flight (as `validate.py` names
    /// them); a plan's files by their names (as `validate_fleet.py` does).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FileKind::Flightpath => f.write_str("flightpath"),
            FileKind::Readings => f.write_str("readings"),
            FileKind::Sortie(k) => write!(f, "sortie-{k}.txt"),
            FileKind::PlanReadings => f.write_str(fleet::READINGS_FILE),
            FileKind::PlanJson => f.write_str(fleet::PLAN_FILE),
            FileKind::Other(name) => f.write_str(name),
        }
    }
}

/// One problem found in an output file.
#[derive(Clone, Debug, PartialEq)]
pub struct Issue {
    /// The file it is in.
    pub file: FileKind,
    /// The 1-based line of the flightpath file, when it belongs to a line.
    pub line: Option<usize>,
    /// The rule id, as `validate.py` / `validate_fleet.py` name it
    /// (`no-fly-zone`, `format`, ...).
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
    /// when the issue has no line (`sortie-3.txt:12 [...]`, `plan.json
    /// [...]` in a plan).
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

    let outcome = check_lines(
        flightpath,
        Regime::Flight { start },
        &ctx,
        &FileKind::Flightpath,
        &mut report.violations,
        &mut report.warnings,
    );
    report.moves = outcome.moves;
    report.sensors_read = outcome.visited.iter().flatten().count();
    if let Some(end) = outcome.final_position {
        let d2 = Dyadic::dist2(end, start);
        let distance = d2.to_f64().sqrt();
        report.final_distance = Some(distance);
        report.returned = d2.lt(&ctx.return_range2);
        if (distance - world.rules().return_range()).abs() <= BORDERLINE {
            report.warnings.push(Issue::new(
                FileKind::Flightpath,
                None,
                "borderline",
                format!(
                    "final distance {distance} is within {BORDERLINE} of {}",
                    ctx.return_range_text()
                ),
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

/// The world, its name indices and the rules' numbers as the referees
/// use them.
struct Context<'w> {
    world: &'w World,
    /// Sensor index by location.
    index: HashMap<&'w str, usize>,
    /// Depot indices by position (exact doubles, `-0.0` as `0.0`), in the
    /// world's order.
    depots_at: HashMap<(u64, u64), Vec<usize>>,
    /// Depot index by name.
    depot_index: HashMap<&'w str, usize>,
    /// The read and return ranges as the decimals written, squared.
    read_range2: BigRational,
    return_range2: BigRational,
    /// `validate.py`'s end-point tolerance (1e-9 on the campus, scaled
    /// with the move length elsewhere).
    flight_tolerance: f64,
    /// `validate_fleet.py`'s: `1e-9 · move_length / 0.0003`, to which the
    /// sortie check adds 16 ulps of the start's coordinates.
    sortie_tolerance: f64,
}

impl<'w> Context<'w> {
    fn new(world: &'w World) -> Context<'w> {
        let index =
            world.sensors().iter().enumerate().map(|(i, s)| (s.location.as_str(), i)).collect();
        let mut depots_at: HashMap<(u64, u64), Vec<usize>> = HashMap::new();
        for (k, d) in world.depots().iter().enumerate() {
            depots_at.entry(position_key(d.position)).or_default().push(k);
        }
        let depot_index =
            world.depots().iter().enumerate().map(|(k, d)| (d.name.as_str(), k)).collect();
        let rules = world.rules();
        let squared = |text: &str, value: f64| {
            let r = exact::decimal(text).unwrap_or_else(|| Dyadic::from_f64(value).to_ratio());
            &r * &r
        };
        let length = rules.move_length();
        Context {
            world,
            index,
            depots_at,
            depot_index,
            read_range2: squared(&rules.exact()[1], rules.read_range()),
            return_range2: squared(&rules.exact()[2], rules.return_range()),
            flight_tolerance: if length == MOVE_LENGTH {
                ENDPOINT_TOL
            } else {
                ENDPOINT_TOL * length / MOVE_LENGTH
            },
            sortie_tolerance: ENDPOINT_TOL * length / MOVE_LENGTH,
        }
    }

    /// The depots at exactly `p`, in the world's order.
    fn depots_at(&self, p: Point) -> &[usize] {
        self.depots_at.get(&position_key(p)).map_or(&[], Vec::as_slice)
    }

    /// The move length as written (`0.0003` on the campus).
    fn move_length_text(&self) -> &str {
        &self.world.rules().exact()[0]
    }

    /// The read range as written.
    fn read_range_text(&self) -> &str {
        &self.world.rules().exact()[1]
    }

    /// The return range as written.
    fn return_range_text(&self) -> &str {
        &self.world.rules().exact()[2]
    }
}

/// A hash key equal for equal doubles (`0.0 == -0.0`).
fn position_key(p: Point) -> (u64, u64) {
    ((p.x + 0.0).to_bits(), (p.y + 0.0).to_bits())
}

#[cfg(test)]
mod tests;
