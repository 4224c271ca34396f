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
//! [`PlanFiles`]), and callers render a flight's files into memory first
//! (`run::job`), so what is checked is what gets written.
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

use crate::geometry::Point;
use crate::world::World;

mod context;
mod exact;
mod fleet;
mod flightpath;
mod json;
mod readings;

pub use fleet::{check_plan, PlanFiles, PlanReport, SortieSummary, MAX_SORTIES};

pub use context::{FileKind, Issue, Report, BORDERLINE, ENDPOINT_TOL, POSITION_TOL};

use context::Context;
use exact::Dyadic;
use flightpath::{check_lines, fmt_point, Regime};
use readings::check_readings;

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

#[cfg(test)]
mod tests;
