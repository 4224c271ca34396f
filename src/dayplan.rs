//! A planned fleet day as the people who fly it see it: numbered sorties,
//! each a depot and a [`Route`] (the depot, then every move's end point
//! with the sensor read there), the unreachable sensors and the lower
//! bound. The day's map, viewer, mission files and crew sheet are all
//! drawn from a [`DayPlan`]; a single flight's mission files are drawn
//! from its [`Route`].
//!
//! A `DayPlan` comes from a [`FleetPlan`] in memory ([`DayPlan::from_fleet`])
//! or from a plan directory's files ([`DayPlan::from_files`]), which are
//! refereed by [`check::check_plan`] first: an illegal plan is refused, so
//! nothing downstream ever draws or exports a sortie that breaks a rule.
//! The written coordinates are shortest round-trip decimals, so both ways
//! give the same doubles and the same pictures and files.
//!
//! This module does no I/O (the caller reads the directory into
//! [`PlanFiles`]) and knows nothing of pictures or file formats.

use serde_json::Value;

use crate::check::{self, PlanFiles};
use crate::fleet::FleetPlan;
use crate::flight::Flight;
use crate::geometry::Point;
use crate::world::World;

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
}

/// One sortie of a day.
#[derive(Clone, Debug, PartialEq)]
pub struct DaySortie {
    /// Its number (1-based, as in `sortie-K.txt`).
    pub number: usize,
    /// Index of its depot in the world.
    pub depot: usize,
    /// The depot, then the position after every move.
    pub route: Route,
}

impl DaySortie {
    /// Moves flown.
    pub fn moves(&self) -> usize {
        self.route.legs.len()
    }

    /// The sensors read, in reading order.
    pub fn reads(&self) -> Vec<usize> {
        self.route.legs.iter().filter_map(|l| l.read).collect()
    }
}

/// A whole day of sorties over a world.
#[derive(Clone, Debug, PartialEq)]
pub struct DayPlan {
    /// The sorties, by number.
    pub sorties: Vec<DaySortie>,
    /// Sensors no sortie reads (listed as unreachable by the plan).
    pub unreachable: Vec<usize>,
    /// The plan's proven lower bound on the total moves, if it has one.
    pub lower_bound: Option<usize>,
    /// Did the referee find the plan complete (legal is required)?
    pub complete: bool,
}

impl DayPlan {
    /// The day of a plan made in memory (checked by its caller).
    pub fn from_fleet(plan: &FleetPlan) -> DayPlan {
        DayPlan {
            sorties: plan
                .sorties
                .iter()
                .enumerate()
                .map(|(k, s)| DaySortie {
                    number: k + 1,
                    depot: s.depot,
                    route: Route::from_flight(&s.flight),
                })
                .collect(),
            unreachable: plan.unreachable.iter().map(|(i, _)| *i).collect(),
            lower_bound: plan.lower_bound,
            complete: true,
        }
    }

    /// The day of a plan directory's files. The files are refereed by
    /// [`check::check_plan`] first; a plan that breaks a rule is refused
    /// with the first issue (an incomplete but legal plan is accepted, with
    /// [`DayPlan::complete`] false).
    pub fn from_files(files: &PlanFiles, world: &World) -> Result<DayPlan, String> {
        let report = check::check_plan(files, world);
        if let Some(first) = report.issues.iter().find(|i| i.rule != "incomplete") {
            let more = report.issues.len() - 1;
            return Err(format!(
                "not a legal plan for this world: {first}{}",
                if more > 0 { format!(" (and {more} more issues)") } else { String::new() }
            ));
        }
        fn text<'a>(files: &'a PlanFiles, name: &str) -> Result<&'a str, String> {
            match files.get(name) {
                Some(Ok(bytes)) => {
                    std::str::from_utf8(bytes).map_err(|_| format!("{name} is not UTF-8"))
                }
                Some(Err(reason)) => Err(format!("{name}: {reason}")),
                None => Err(format!("{name} is missing")),
            }
        }
        let summary: Value = serde_json::from_str(text(files, "plan.json")?)
            .map_err(|e| format!("plan.json is not JSON: {e}"))?;
        let entries = summary
            .get("sorties")
            .and_then(Value::as_array)
            .ok_or("plan.json has no sorties list")?;
        let mut sorties = Vec::with_capacity(entries.len());
        for (k, entry) in entries.iter().enumerate() {
            let number = k + 1;
            let name = crate::report::sortie_name(number);
            let depot_name = entry
                .get("depot")
                .and_then(Value::as_str)
                .ok_or_else(|| format!("plan.json: sortie {number} has no depot"))?;
            let depot =
                world.depots().iter().position(|d| d.name == depot_name).ok_or_else(|| {
                    format!("plan.json: sortie {number}: no depot {depot_name:?}")
                })?;
            let route =
                Route::parse_flightpath(text(files, &name)?, world, world.depots()[depot].position)
                    .map_err(|e| format!("{name}: {e}"))?;
            sorties.push(DaySortie { number, depot, route });
        }
        let unreachable = match summary.get("unreachable").and_then(Value::as_array) {
            Some(list) => list
                .iter()
                .map(|v| {
                    v.as_str().and_then(|l| world.sensor_index(l)).ok_or_else(|| {
                        format!("plan.json: unreachable entry {v} is not a sensor of the world")
                    })
                })
                .collect::<Result<Vec<_>, _>>()?,
            None => Vec::new(),
        };
        let lower_bound = summary.get("lower_bound").and_then(Value::as_u64).map(|b| b as usize);
        Ok(DayPlan { sorties, unreachable, lower_bound, complete: report.complete() })
    }

    /// Total moves of all sorties.
    pub fn total_moves(&self) -> usize {
        self.sorties.iter().map(DaySortie::moves).sum()
    }

    /// For every sensor of a world of `sensors` sensors: the sortie number
    /// and the move (1-based) after which it is read, if it is.
    pub fn read_by(&self, sensors: usize) -> Vec<Option<(usize, usize)>> {
        let mut out = vec![None; sensors];
        for s in &self.sorties {
            for (m, leg) in s.route.legs.iter().enumerate() {
                if let Some(i) = leg.read.filter(|&i| i < sensors) {
                    out[i] = Some((s.number, m + 1));
                }
            }
        }
        out
    }

    /// How many sensors are read in all.
    pub fn sensors_read(&self) -> usize {
        self.sorties.iter().map(|s| s.route.legs.iter().filter(|l| l.read.is_some()).count()).sum()
    }
}
