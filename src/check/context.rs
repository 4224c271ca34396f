//! What every part of the referee shares: the world as the referees see it
//! ([`Context`]: name indices, the rules' numbers as written, the
//! tolerances), and what they report ([`Issue`], [`FileKind`],
//! [`Report`]).

use std::collections::HashMap;
use std::fmt;

use num_rational::BigRational;
use serde_json::Value;

use super::exact::{self, Dyadic};
use crate::geometry::Point;
use crate::world::{World, MOVE_LENGTH};

/// The map of a plan directory.
pub(super) const READINGS_FILE: &str = "readings.geojson";
/// The summary of a plan directory.
pub(super) const PLAN_FILE: &str = "plan.json";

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
            FileKind::PlanReadings => f.write_str(READINGS_FILE),
            FileKind::PlanJson => f.write_str(PLAN_FILE),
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
    pub(super) fn new(
        file: FileKind,
        line: Option<usize>,
        rule: &'static str,
        message: String,
    ) -> Issue {
        Issue { file, line, rule, message }
    }

    pub(super) fn to_json(&self) -> Value {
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

/// The world, its name indices and the rules' numbers as the referees
/// use them.
pub(super) struct Context<'w> {
    pub(super) world: &'w World,
    /// Sensor index by location.
    pub(super) index: HashMap<&'w str, usize>,
    /// Depot indices by position (exact doubles, `-0.0` as `0.0`), in the
    /// world's order.
    pub(super) depots_at: HashMap<(u64, u64), Vec<usize>>,
    /// Depot index by name.
    pub(super) depot_index: HashMap<&'w str, usize>,
    /// The read and return ranges as the decimals written, squared.
    pub(super) read_range2: BigRational,
    pub(super) return_range2: BigRational,
    /// `validate.py`'s end-point tolerance (1e-9 on the campus, scaled
    /// with the move length elsewhere).
    pub(super) flight_tolerance: f64,
    /// `validate_fleet.py`'s: `1e-9 · move_length / 0.0003`, to which the
    /// sortie check adds 16 ulps of the start's coordinates.
    pub(super) sortie_tolerance: f64,
}

impl<'w> Context<'w> {
    pub(super) fn new(world: &'w World) -> Context<'w> {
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
    pub(super) fn depots_at(&self, p: Point) -> &[usize] {
        self.depots_at.get(&position_key(p)).map_or(&[], Vec::as_slice)
    }

    /// The move length as written (`0.0003` on the campus).
    pub(super) fn move_length_text(&self) -> &str {
        &self.world.rules().exact()[0]
    }

    /// The read range as written.
    pub(super) fn read_range_text(&self) -> &str {
        &self.world.rules().exact()[1]
    }

    /// The return range as written.
    pub(super) fn return_range_text(&self) -> &str {
        &self.world.rules().exact()[2]
    }
}

/// A hash key equal for equal doubles (`0.0 == -0.0`).
fn position_key(p: Point) -> (u64, u64) {
    ((p.x + 0.0).to_bits(), (p.y + 0.0).to_bits())
}
