//! The validated domain: the sensors to read, the no-fly zones, the area,
//! the rules' numbers ([`Rules`]) and, for a fleet, the depots; plus the
//! spec's campus constants and marker table.
//!
//! One model serves both jobs: a campus day is a [`World`] with the campus
//! rules, the confinement rectangle and no depots; a city is a world read
//! from a world file. A world is built only from already-parsed values (see
//! `source` for the wire formats) and checks its invariants on
//! construction, so the planner and the checker can rely on them. This
//! module does no I/O and knows nothing about JSON, HTTP or files.

use crate::geometry::Heading;
use crate::geometry::{Area, Grid, Point, Polygon, Rect};

/// Length of every move on the campus, in degrees.
pub const MOVE_LENGTH: f64 = 0.0003;
/// A sensor can be read only strictly within this distance, in degrees.
pub const READ_RANGE: f64 = 0.0002;
/// The flight must end strictly within this distance of its start.
pub const RETURN_RANGE: f64 = 0.0003;
/// The most moves a flight may have.
pub const MAX_MOVES: usize = 150;
/// Sensors on a normal day.
pub const SENSORS_PER_DAY: usize = 33;
/// Batteries below this percentage give untrustworthy readings.
pub const LOW_BATTERY: f64 = 10.0;

/// The confinement area: the drone must stay strictly inside it.
pub const CONFINEMENT: Rect =
    Rect { min_x: -3.192473, min_y: 55.942617, max_x: -3.184319, max_y: 55.946233 };

/// What a sensor's `reading` string says.
#[derive(Clone, Debug, PartialEq)]
pub enum Reading {
    /// A number (finite, but not necessarily in 0..256).
    Value(f64),
    /// `"null"`, `"NaN"` or anything else that is not a finite number; the
    /// original text is kept.
    Missing(String),
}

impl Reading {
    /// Interprets a reading string as the spec describes: a plain decimal
    /// number is a value, anything else (`"null"`, `"NaN"`, `""`, `"abc"`,
    /// `"inf"`) is missing.
    pub fn parse(text: &str) -> Reading {
        let plain = !text.is_empty()
            && text.chars().all(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E'))
            && text.chars().any(|c| c.is_ascii_digit());
        match text.parse::<f64>() {
            Ok(v) if plain && v.is_finite() => Reading::Value(v),
            _ => Reading::Missing(text.to_string()),
        }
    }
}

/// One sensor of the day.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    /// The What3Words address, `first.second.third`.
    pub location: String,
    /// Where it is.
    pub position: Point,
    /// Battery charge in percent.
    pub battery: f64,
    /// What it measured.
    pub reading: Reading,
}

impl Sensor {
    /// Test sensors at `points`, named `s.n.0`, `s.n.1`, …, half charged,
    /// each with the same valid reading.
    #[cfg(test)]
    pub(crate) fn at(points: &[(f64, f64)]) -> Vec<Sensor> {
        points
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| Sensor {
                location: format!("s.n.{i}"),
                position: Point::new(x, y),
                battery: 50.0,
                reading: Reading::Value(10.0),
            })
            .collect()
    }

    /// True when the battery is below 10 % and the reading must be discarded.
    pub fn low_battery(&self) -> bool {
        self.battery < LOW_BATTERY
    }

    /// The marker this sensor gets on the map.
    pub fn marker(&self, visited: bool) -> Marker {
        if !visited {
            return Marker::NotVisited;
        }
        if self.low_battery() {
            return Marker::LowBattery;
        }
        match self.reading {
            Reading::Value(v) if (0.0..256.0).contains(&v) => Marker::Band((v / 32.0) as u8),
            _ => Marker::NoReading,
        }
    }
}

/// The map marker of a sensor, following the spec's table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    /// Visited with a trustworthy reading in band `n` (0..=7, 32 wide each).
    Band(u8),
    /// Visited, battery below 10 %: black cross.
    LowBattery,
    /// Visited, battery fine, but the reading is not a number in 0..256
    /// (`"null"`, `"NaN"`, out of range). The spec's table has no row for
    /// this; it is drawn like a low battery (black cross) because the
    /// sensor needs attention either way.
    NoReading,
    /// Not visited: grey, no symbol.
    NotVisited,
}

impl Marker {
    /// The `#rrggbb` colour.
    pub fn colour(self) -> &'static str {
        const BANDS: [&str; 8] = [
            "#00ff00", "#40ff00", "#80ff00", "#c0ff00", "#ffc000", "#ff8000", "#ff4000", "#ff0000",
        ];
        match self {
            Marker::Band(n) => BANDS[usize::from(n.min(7))],
            Marker::LowBattery | Marker::NoReading => "#000000",
            Marker::NotVisited => "#aaaaaa",
        }
    }

    /// The `marker-symbol`, or `None` when the property must be absent.
    pub fn symbol(self) -> Option<&'static str> {
        match self {
            Marker::Band(n) if n < 4 => Some("lighthouse"),
            Marker::Band(_) => Some("danger"),
            Marker::LowBattery | Marker::NoReading => Some("cross"),
            Marker::NotVisited => None,
        }
    }
}

/// A named no-fly polygon.
#[derive(Clone, Debug, PartialEq)]
pub struct NoFlyZone {
    /// The building's name (may be empty).
    pub name: String,
    /// Its outline (holes, if any, are not part of the zone).
    pub polygon: Polygon,
}

/// A launch and landing site of a fleet world.
#[derive(Clone, Debug, PartialEq)]
pub struct Depot {
    /// Its unique name.
    pub name: String,
    /// Where it is.
    pub position: Point,
}

/// The numbers of the rules: move length, read and return ranges and the
/// move limit of one flight (or sortie). The campus values are
/// [`Rules::campus`]; a world file may set others.
///
/// # Units
///
/// Lengths are degrees, as everywhere (see `geometry`).
#[derive(Clone, Debug, PartialEq)]
pub struct Rules {
    move_length: f64,
    read_range: f64,
    return_range: f64,
    max_moves: usize,
    /// The decimals as written (move length, read range, return range),
    /// for the checker's exact comparisons.
    exact: [String; 3],
    /// The 36 move vectors, computed once in the same way for every caller.
    steps: [(f64, f64); 36],
    /// Squared read and return limits with the planning safety margin.
    read_limit2: f64,
    return_limit2: f64,
}

/// Reads and returns are planned with this much room (at the campus scale;
/// other worlds scale it with their ranges) under the strict limits, so
/// rounding in the written decimals can never flip them.
pub const SAFETY: f64 = 1e-10;

/// Why a set of rule numbers is not usable.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RulesError {
    /// A length is not a finite number above zero.
    #[error("{name} {value} is not a number > 0")]
    NotPositive {
        /// Which number.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The move limit is zero.
    #[error("max_moves must be at least 1")]
    NoMoves,
}

impl Rules {
    /// The campus rules of the spec: moves of 0.0003, reads within 0.0002,
    /// return within 0.0003, at most 150 moves.
    pub fn campus() -> Rules {
        Rules::with_exact(
            MOVE_LENGTH,
            READ_RANGE,
            RETURN_RANGE,
            MAX_MOVES,
            ["0.0003".into(), "0.0002".into(), "0.0003".into()],
        )
        .expect("the campus rules are valid")
    }

    /// Rules from numbers; the exact decimals are the numbers' shortest
    /// round-trip forms.
    pub fn new(
        move_length: f64,
        read_range: f64,
        return_range: f64,
        max_moves: usize,
    ) -> Result<Rules, RulesError> {
        let exact = [move_length, read_range, return_range].map(|v| format!("{v:?}"));
        Rules::with_exact(move_length, read_range, return_range, max_moves, exact)
    }

    /// Rules from numbers and the decimals they were written as (a world
    /// file's text), which the checker compares against exactly.
    pub fn with_exact(
        move_length: f64,
        read_range: f64,
        return_range: f64,
        max_moves: usize,
        exact: [String; 3],
    ) -> Result<Rules, RulesError> {
        for (name, value) in [
            ("move_length", move_length),
            ("read_range", read_range),
            ("return_range", return_range),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(RulesError::NotPositive { name, value });
            }
        }
        if max_moves == 0 {
            return Err(RulesError::NoMoves);
        }
        let mut steps = [(0.0, 0.0); 36];
        for (i, s) in steps.iter_mut().enumerate() {
            let rad = (i as f64 * 10.0).to_radians();
            *s = (move_length * rad.cos(), move_length * rad.sin());
        }
        // The margin scales with the range (exactly 1e-10 on the campus).
        let read_safety = SAFETY * (read_range / READ_RANGE);
        let return_safety = SAFETY * (return_range / RETURN_RANGE);
        Ok(Rules {
            move_length,
            read_range,
            return_range,
            max_moves,
            exact,
            steps,
            read_limit2: (read_range - read_safety) * (read_range - read_safety),
            return_limit2: (return_range - return_safety) * (return_range - return_safety),
        })
    }

    /// Length of every move, in degrees.
    pub fn move_length(&self) -> f64 {
        self.move_length
    }

    /// A sensor can be read only strictly within this distance.
    pub fn read_range(&self) -> f64 {
        self.read_range
    }

    /// A flight must end strictly within this distance of its start.
    pub fn return_range(&self) -> f64 {
        self.return_range
    }

    /// The most moves a flight (sortie) may have.
    pub fn max_moves(&self) -> usize {
        self.max_moves
    }

    /// The decimals of move length, read range and return range as written.
    pub fn exact(&self) -> &[String; 3] {
        &self.exact
    }

    /// The move length relative to the campus's (1.0 exactly on the
    /// campus): planning constants such as cell sizes scale with it.
    pub fn scale(&self) -> f64 {
        self.move_length / MOVE_LENGTH
    }

    /// The displacement `(L·cos θ, L·sin θ)` of a move with `heading`.
    pub fn step(&self, heading: Heading) -> (f64, f64) {
        self.steps[heading.index()]
    }

    /// Where a move with `heading` from `from` ends:
    /// `(x + L·cos θ, y + L·sin θ)` with `L` the move length.
    pub fn apply(&self, heading: Heading, from: Point) -> Point {
        let (dx, dy) = self.steps[heading.index()];
        Point::new(from.x + dx, from.y + dy)
    }

    /// Is `p` strictly in reading range of `sensor`, with the safety margin?
    pub fn in_read_range(&self, p: Point, sensor: Point) -> bool {
        p.dist2(sensor) < self.read_limit2
    }

    /// Is `p` strictly within return range of `start`, with the safety margin?
    pub fn in_return_range(&self, p: Point, start: Point) -> bool {
        p.dist2(start) < self.return_limit2
    }

    /// No position of a sortie that returns is farther than this from its
    /// depot: half of a full sortie's length plus the return range.
    pub fn max_reach(&self) -> f64 {
        (self.max_moves as f64 * self.move_length + self.return_range) / 2.0
    }
}

/// Zones indexed by their bounding boxes on a uniform grid, so that a move
/// is tested only against the zones near it.
#[derive(Clone, Debug)]
struct ZoneIndex {
    grid: Grid,
    start: Vec<u32>,
    items: Vec<u32>,
}

/// Worlds with more zones than this index them.
const INDEX_ZONES: usize = 16;

impl ZoneIndex {
    fn new(zones: &[NoFlyZone], cell: f64) -> Option<ZoneIndex> {
        if zones.len() <= INDEX_ZONES {
            return None;
        }
        let bbox =
            Rect::around(zones.iter().flat_map(|z| [z.polygon.bbox_min(), z.polygon.bbox_max()]))?;
        let cell = cell.max(bbox.width() / 1024.0).max(bbox.height() / 1024.0);
        let nx = ((bbox.width() / cell).ceil() as usize).clamp(1, 1024);
        let ny = ((bbox.height() / cell).ceil() as usize).clamp(1, 1024);
        let grid = Grid { x0: bbox.min_x, y0: bbox.min_y, cw: cell, ch: cell, nx, ny };
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        for (k, z) in zones.iter().enumerate() {
            for (j, i0, i1) in grid.box_cells(z.polygon.bbox_min(), z.polygon.bbox_max()) {
                for i in i0..=i1 {
                    lists[j * nx + i].push(k as u32);
                }
            }
        }
        let mut index = ZoneIndex { grid, start: vec![0], items: Vec::new() };
        for l in lists {
            index.items.extend(l);
            index.start.push(index.items.len() as u32);
        }
        Some(index)
    }

    /// Zone indices whose box may hold a point within `pad` of the segment
    /// `a`–`b` (with repeats): those filed under the cells it passes, from
    /// `a`'s end (so a test that stops at the first zone touched mostly
    /// stops at the zone beside `a`).
    fn near(&self, a: Point, b: Point, pad: f64) -> impl Iterator<Item = usize> + '_ {
        let nx = self.grid.nx;
        let west_first = Grid::from_a(a, b);
        self.grid.segment_cells(a, b, pad).flat_map(move |(j, i0, i1)| {
            let (s, e) = (self.start[j * nx + i0] as usize, self.start[j * nx + i1 + 1] as usize);
            let cells = &self.items[s..e];
            let n = cells.len();
            (0..n).map(move |k| cells[if west_first { k } else { n - 1 - k }] as usize)
        })
    }
}

/// Everything known about one day: sensors, zones, the area, the rules and
/// (for a fleet) the depots.
#[derive(Clone, Debug)]
pub struct World {
    sensors: Vec<Sensor>,
    zones: Vec<NoFlyZone>,
    area: Area,
    rules: Rules,
    depots: Vec<Depot>,
    name: Option<String>,
    date: Option<String>,
    index: Option<ZoneIndex>,
    /// The longest zone edge (see [`World::longest_zone_edge`]).
    longest_edge: f64,
}

/// The longest edge of any of `zones` (0 without zones).
fn longest_edge(zones: &[NoFlyZone]) -> f64 {
    zones.iter().flat_map(|z| z.polygon.edges()).map(|(p, q)| p.dist(q)).fold(0.0, f64::max)
}

/// Why a set of sensors and zones is not a usable world.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// Two records name the same What3Words address.
    #[error("sensor {0} is listed twice")]
    DuplicateSensor(String),
    /// A sensor position is NaN or infinite.
    #[error("sensor {0} has a position that is not a finite number")]
    NotFinite(String),
    /// A sensor's battery is not a number in 0..=100.
    #[error("sensor {location} has battery {battery}, not a percentage in 0..=100")]
    BadBattery {
        /// The sensor.
        location: String,
        /// The value found.
        battery: f64,
    },
    /// There are no sensors at all.
    #[error("the day has no sensors")]
    NoSensors,
    /// Two depots have the same name.
    #[error("depot {0} is listed twice")]
    DuplicateDepot(String),
    /// A depot is not a free position.
    #[error("depot {0} is not strictly inside the area and outside every no-fly zone")]
    DepotNotFree(String),
}

/// The parts of a world, for [`World::build`].
#[derive(Clone, Debug)]
pub struct WorldParts {
    /// The sensors to read.
    pub sensors: Vec<Sensor>,
    /// The no-fly zones.
    pub zones: Vec<NoFlyZone>,
    /// Where the drone must stay.
    pub area: Area,
    /// The rules' numbers.
    pub rules: Rules,
    /// Launch sites (none for a single flight).
    pub depots: Vec<Depot>,
    /// The city's or study's name, for titles.
    pub name: Option<String>,
    /// The day the readings are from (`YYYY-MM-DD`), for titles.
    pub date: Option<String>,
}

impl World {
    /// Builds a campus world (the spec's rules, a rectangular area, no
    /// depots), checking that sensor names are unique and numbers are
    /// finite. Sensors outside the area or inside a zone are allowed here:
    /// the planner reports them as unreachable.
    pub fn new(
        sensors: Vec<Sensor>,
        zones: Vec<NoFlyZone>,
        area: Rect,
    ) -> Result<World, WorldError> {
        World::build(WorldParts {
            sensors,
            zones,
            area: Area::rect(area),
            rules: Rules::campus(),
            depots: Vec::new(),
            name: None,
            date: None,
        })
    }

    /// Builds any world from its parts, checking its invariants (unique
    /// sensor and depot names, finite positions, batteries in 0..=100,
    /// depots free). A fleet world may have no sensors; a day may not.
    pub fn build(parts: WorldParts) -> Result<World, WorldError> {
        let WorldParts { sensors, zones, area, rules, depots, name, date } = parts;
        if sensors.is_empty() && depots.is_empty() {
            return Err(WorldError::NoSensors);
        }
        let mut seen = std::collections::HashSet::new();
        for s in &sensors {
            if !seen.insert(s.location.as_str()) {
                return Err(WorldError::DuplicateSensor(s.location.clone()));
            }
            if !s.position.is_finite() {
                return Err(WorldError::NotFinite(s.location.clone()));
            }
            if !(0.0..=100.0).contains(&s.battery) {
                return Err(WorldError::BadBattery {
                    location: s.location.clone(),
                    battery: s.battery,
                });
            }
        }
        let index = ZoneIndex::new(&zones, 2.0 * rules.move_length());
        let longest_edge = longest_edge(&zones);
        let world = World { sensors, zones, area, rules, depots, name, date, index, longest_edge };
        let mut names = std::collections::HashSet::new();
        for d in &world.depots {
            if !names.insert(d.name.as_str()) {
                return Err(WorldError::DuplicateDepot(d.name.clone()));
            }
            if !d.position.is_finite() || !world.position_is_free(d.position) {
                return Err(WorldError::DepotNotFree(d.name.clone()));
            }
        }
        Ok(world)
    }

    /// The same world restricted to some sensors (in the given order) and,
    /// if given, clipped to the open box `clip`: only zones whose bounding
    /// box meets the box are kept. Any move that is legal in the restricted
    /// world is legal here (it stays strictly inside the box, so it can only
    /// touch zones that meet the box). Depots are dropped.
    pub fn restricted(&self, sensors: &[usize], clip: Option<Rect>) -> World {
        let sensors: Vec<Sensor> = sensors.iter().map(|&i| self.sensors[i].clone()).collect();
        let (zones, area) = match clip {
            Some(c) => (
                self.zones
                    .iter()
                    .filter(|z| {
                        let b = Rect {
                            min_x: z.polygon.bbox_min().x,
                            min_y: z.polygon.bbox_min().y,
                            max_x: z.polygon.bbox_max().x,
                            max_y: z.polygon.bbox_max().y,
                        };
                        b.overlaps(&c)
                    })
                    .cloned()
                    .collect::<Vec<_>>(),
                self.area.clipped(c),
            ),
            None => (self.zones.clone(), self.area.clone()),
        };
        let index = ZoneIndex::new(&zones, 2.0 * self.rules.move_length());
        let longest_edge = longest_edge(&zones);
        World {
            sensors,
            zones,
            area,
            rules: self.rules.clone(),
            depots: Vec::new(),
            name: self.name.clone(),
            date: self.date.clone(),
            index,
            longest_edge,
        }
    }

    /// The same world with another move limit (to see by how much a set
    /// of sensors overruns the real one).
    pub fn with_max_moves(&self, max_moves: usize) -> World {
        let mut w = self.clone();
        let r = &self.rules;
        if let Ok(rules) = Rules::with_exact(
            r.move_length,
            r.read_range,
            r.return_range,
            max_moves.max(1),
            r.exact.clone(),
        ) {
            w.rules = rules;
        }
        w
    }

    /// The sensors, in the order of the day's file.
    pub fn sensors(&self) -> &[Sensor] {
        &self.sensors
    }

    /// The no-fly zones.
    pub fn zones(&self) -> &[NoFlyZone] {
        &self.zones
    }

    /// The area the drone must stay strictly inside.
    pub fn area(&self) -> &Area {
        &self.area
    }

    /// The rules' numbers.
    pub fn rules(&self) -> &Rules {
        &self.rules
    }

    /// The depots (empty for a campus day).
    pub fn depots(&self) -> &[Depot] {
        &self.depots
    }

    /// Whether `other` is the same ground for a planner: the same rules,
    /// area, zone outlines and depots, and sensors at the same positions in
    /// the same order (their names, batteries and readings may differ).
    /// Planning reads nothing else, so the same start, seed and effort
    /// give the same flight on both.
    pub fn same_ground(&self, other: &World) -> bool {
        self.rules == other.rules
            && self.area == other.area
            && self.zones.len() == other.zones.len()
            && self.zones.iter().zip(&other.zones).all(|(a, b)| a.polygon == b.polygon)
            && self.depots.iter().map(|d| d.position).eq(other.depots.iter().map(|d| d.position))
            && self.sensors.iter().map(|s| s.position).eq(other.sensors.iter().map(|s| s.position))
    }

    /// The city's or study's name, if the world file gave one.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The day of the readings (`YYYY-MM-DD`), if the world file gave one.
    pub fn date(&self) -> Option<&str> {
        self.date.as_deref()
    }

    /// Indices of the zones that the closed segment `a`–`b` may touch,
    /// sorted and without repeats (every zone on a small world).
    pub fn zones_near(&self, a: Point, b: Point) -> Vec<usize> {
        self.zones_along(a, b, 0.0)
    }

    /// Indices of the zones whose bounding box may hold a point within
    /// `pad` (in each axis) of the segment `a`–`b`, sorted and without
    /// repeats (every zone on a small world).
    pub fn zones_along(&self, a: Point, b: Point, pad: f64) -> Vec<usize> {
        match &self.index {
            Some(index) => {
                let mut v: Vec<usize> = index.near(a, b, pad).collect();
                v.sort_unstable();
                v.dedup();
                v
            }
            None => (0..self.zones.len()).collect(),
        }
    }

    /// The longest edge of any zone (0 without zones).
    pub fn longest_zone_edge(&self) -> f64 {
        self.longest_edge
    }

    /// Does the closed segment `a`–`b` touch some no-fly zone?
    pub fn segment_touches_zone(&self, a: Point, b: Point) -> bool {
        self.zone_touching(a, b).is_some()
    }

    /// A no-fly zone the closed segment `a`–`b` touches, if any (with the
    /// index, the first found walking from `a`).
    pub fn zone_touching(&self, a: Point, b: Point) -> Option<usize> {
        match &self.index {
            Some(index) => {
                index.near(a, b, 0.0).find(|&k| self.zones[k].polygon.touches_segment(a, b))
            }
            None => self.zones.iter().position(|z| z.polygon.touches_segment(a, b)),
        }
    }

    /// Is a move from `from` to `to` legal: the segment stays strictly
    /// inside the area and touches no zone?
    ///
    /// Callers keep `from` inside by construction (a rectangular area is
    /// convex, so there only `to` needs testing).
    pub fn move_is_legal(&self, from: Point, to: Point) -> bool {
        self.area.contains_move(from, to) && !self.segment_touches_zone(from, to)
    }

    /// Is `p` a position the drone may occupy (inside the area, in no zone)?
    pub fn position_is_free(&self, p: Point) -> bool {
        self.area.contains_strictly(p) && !self.segment_touches_zone(p, p)
    }

    /// Index of the sensor called `location`.
    pub fn sensor_index(&self, location: &str) -> Option<usize> {
        self.sensors.iter().position(|s| s.location == location)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::unit_stream;

    fn sensor(battery: f64, reading: &str) -> Sensor {
        Sensor {
            location: "a.b.c".into(),
            position: Point::new(-3.188, 55.944),
            battery,
            reading: Reading::parse(reading),
        }
    }

    #[track_caller]
    fn check(battery: f64, reading: &str, colour: &str, symbol: Option<&str>) {
        let m = sensor(battery, reading).marker(true);
        assert_eq!((m.colour(), m.symbol()), (colour, symbol), "{battery} {reading:?}");
    }

    #[test]
    fn marker_bands_at_every_boundary() {
        check(50.0, "0", "#00ff00", Some("lighthouse"));
        check(50.0, "31.999", "#00ff00", Some("lighthouse"));
        check(50.0, "32", "#40ff00", Some("lighthouse"));
        check(50.0, "64", "#80ff00", Some("lighthouse"));
        check(50.0, "96", "#c0ff00", Some("lighthouse"));
        check(50.0, "127.99", "#c0ff00", Some("lighthouse"));
        check(50.0, "128", "#ffc000", Some("danger"));
        check(50.0, "160", "#ff8000", Some("danger"));
        check(50.0, "192", "#ff4000", Some("danger"));
        check(50.0, "224", "#ff0000", Some("danger"));
        check(50.0, "255.99", "#ff0000", Some("danger"));
    }

    #[test]
    fn battery_threshold_is_ten_percent() {
        check(10.0, "100", "#c0ff00", Some("lighthouse"));
        check(9.99, "100", "#000000", Some("cross"));
        check(9.99, "null", "#000000", Some("cross"));
        check(0.0, "NaN", "#000000", Some("cross"));
    }

    #[test]
    fn missing_and_odd_readings() {
        for text in ["null", "NaN", "", "abc", "inf", "-inf", "0x10"] {
            assert!(matches!(Reading::parse(text), Reading::Missing(_)), "{text:?}");
            check(50.0, text, "#000000", Some("cross"));
        }
        assert_eq!(Reading::parse("1e3"), Reading::Value(1000.0));
        check(50.0, "256", "#000000", Some("cross"));
        check(50.0, "-1", "#000000", Some("cross"));
    }

    #[test]
    fn unvisited_is_grey_without_symbol() {
        let m = sensor(5.0, "10").marker(false);
        assert_eq!((m.colour(), m.symbol()), ("#aaaaaa", None));
    }

    /// With more zones than [`INDEX_ZONES`], the index's answers are those
    /// of testing every zone: which zones a segment touches (long and short,
    /// slanted, flat, steep, single points) and which zones' boxes come
    /// within a pad of it.
    #[test]
    fn the_zone_index_answers_as_every_zone_would() {
        let mut next = unit_stream(11);
        let (w, h) = (CONFINEMENT.width(), CONFINEMENT.height());
        let at = |u: f64, v: f64| Point::new(CONFINEMENT.min_x + w * u, CONFINEMENT.min_y + h * v);
        let mut zones = Vec::new();
        for k in 0..80 {
            let (c, r) = (at(next(), next()), 0.002 * w + 0.03 * w * next());
            let n = 3 + k % 6;
            let ring: Vec<Point> = (0..n)
                .map(|i| {
                    let t = std::f64::consts::TAU * i as f64 / n as f64;
                    let s = r * (0.5 + next());
                    Point::new(c.x + s * t.cos(), c.y + s * t.sin())
                })
                .collect();
            if let Ok(polygon) = Polygon::new(&ring) {
                zones.push(NoFlyZone { name: format!("z{k}"), polygon });
            }
        }
        let world = World::new(Sensor::at(&[(-3.19, 55.945)]), zones.clone(), CONFINEMENT).unwrap();
        assert!(world.index.is_some(), "{} zones are not indexed", zones.len());
        let (mut touching, mut fewer) = (0, 0);
        for round in 0..3000 {
            let a = at(next(), next());
            let b = match round % 5 {
                0 => a,
                1 => Point::new(a.x + 0.3 * w * (next() - 0.5), a.y),
                2 => Point::new(a.x, a.y + 0.3 * h * (next() - 0.5)),
                3 => Point::new(a.x + 0.01 * w * (next() - 0.5), a.y + 0.01 * h * (next() - 0.5)),
                _ => at(next(), next()),
            };
            let every = zones.iter().any(|z| z.polygon.touches_segment(a, b));
            assert_eq!(world.segment_touches_zone(a, b), every, "{a:?}–{b:?}");
            touching += usize::from(every);
            let pad = 0.02 * w * next();
            let near = world.zones_along(a, b, pad);
            for (k, z) in zones.iter().enumerate() {
                // The box of zone k within `pad` (each axis) of the segment:
                // sampled along it, so only a clear meeting is asserted.
                let (lo, hi) = (z.polygon.bbox_min(), z.polygon.bbox_max());
                let meets = (0..=64).any(|i| {
                    let t = i as f64 / 64.0;
                    let p = Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
                    p.x >= lo.x - pad && p.x <= hi.x + pad && p.y >= lo.y - pad && p.y <= hi.y + pad
                });
                assert!(!meets || near.contains(&k), "{a:?}–{b:?} pad {pad}: zone {k} missed");
            }
            fewer += usize::from(near.len() < zones.len());
        }
        assert!(touching > 300 && fewer > 1000, "{touching} touching, {fewer} narrowed");
    }

    #[test]
    fn duplicate_sensors_are_refused() {
        let s = sensor(50.0, "1");
        let err = World::new(vec![s.clone(), s], vec![], CONFINEMENT).unwrap_err();
        assert_eq!(err, WorldError::DuplicateSensor("a.b.c".into()));
    }
}
