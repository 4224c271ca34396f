//! The validated domain of one day: the sensors to read, the no-fly zones
//! and the confinement area, plus the spec's constants and marker table.
//!
//! A [`World`] is built only from already-parsed values (see `source` for
//! the wire formats) and checks its invariants on construction, so the
//! planner and the checker can rely on them. This module does no I/O and
//! knows nothing about JSON, HTTP or files.

use crate::geometry::{Point, Polygon, Rect};

/// Length of every move, in degrees.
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
    /// Its outline.
    pub polygon: Polygon,
}

/// Everything known about one day: sensors, zones and the confinement area.
#[derive(Clone, Debug)]
pub struct World {
    sensors: Vec<Sensor>,
    zones: Vec<NoFlyZone>,
    area: Rect,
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
}

impl World {
    /// Builds a world, checking that sensor names are unique and numbers are
    /// finite. Sensors outside the confinement area or inside a zone are
    /// allowed here: the planner reports them as unreachable.
    pub fn new(
        sensors: Vec<Sensor>,
        zones: Vec<NoFlyZone>,
        area: Rect,
    ) -> Result<World, WorldError> {
        if sensors.is_empty() {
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
        Ok(World { sensors, zones, area })
    }

    /// The sensors, in the order of the day's file.
    pub fn sensors(&self) -> &[Sensor] {
        &self.sensors
    }

    /// The no-fly zones.
    pub fn zones(&self) -> &[NoFlyZone] {
        &self.zones
    }

    /// The confinement area.
    pub fn area(&self) -> Rect {
        self.area
    }

    /// Is a move from `from` to `to` legal: end strictly inside the area,
    /// and the closed segment touching no zone?
    ///
    /// The area is convex, so a segment whose end points are both inside
    /// lies wholly inside; callers keep `from` inside by construction.
    pub fn move_is_legal(&self, from: Point, to: Point) -> bool {
        self.area.contains_strictly(to)
            && !self.zones.iter().any(|z| z.polygon.touches_segment(from, to))
    }

    /// Is `p` a position the drone may occupy (inside the area, in no zone)?
    pub fn position_is_free(&self, p: Point) -> bool {
        self.area.contains_strictly(p) && !self.zones.iter().any(|z| z.polygon.contains_closed(p))
    }

    /// Index of the sensor called `location`.
    pub fn sensor_index(&self, location: &str) -> Option<usize> {
        self.sensors.iter().position(|s| s.location == location)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn duplicate_sensors_are_refused() {
        let s = sensor(50.0, "1");
        let err = World::new(vec![s.clone(), s], vec![], CONFINEMENT).unwrap_err();
        assert_eq!(err, WorldError::DuplicateSensor("a.b.c".into()));
    }
}
