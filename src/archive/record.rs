//! One archived day in memory: every sensor's row (where, what it read,
//! why there is no reading, its marker, which sortie read it and when) and
//! every flight's path, built from a world and the flights the referee
//! accepted, or read back from an archive.
//!
//! Nothing here reads files or touches the database: [`DayRecord::flown`]
//! takes a world and its sorties' routes (already checked by the caller),
//! and [`DayRecord::content_sha256`] is the fingerprint that decides
//! whether re-adding a day changes anything.

use chrono::NaiveDate;
use sha2::{Digest, Sha256};

use crate::dayplan::Route;
use crate::geometry::Point;
use crate::stats::{path_length_m, Projection};
use crate::world::{Reading, World};

/// Why a sensor of the day has (or has no) reading in the archive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Status {
    /// Visited, battery at least 10 %, a number 0 ≤ x < 256.
    Valid,
    /// Visited, battery fine, the sensor said `"null"`.
    Null,
    /// Visited, battery fine, the sensor said `"NaN"`.
    NaN,
    /// Visited, battery fine, a reading outside 0..256 or another text.
    Invalid,
    /// Visited with a battery below 10 %: the reading is discarded.
    LowBattery,
    /// Listed for the day but not read by any flight.
    NotVisited,
}

impl Status {
    /// Every status, in the order of the pictures' legends.
    pub const ALL: [Status; 6] = [
        Status::Valid,
        Status::Null,
        Status::NaN,
        Status::Invalid,
        Status::LowBattery,
        Status::NotVisited,
    ];

    /// The word stored in the `status` column.
    pub fn name(self) -> &'static str {
        match self {
            Status::Valid => "valid",
            Status::Null => "null",
            Status::NaN => "nan",
            Status::Invalid => "invalid",
            Status::LowBattery => "low-battery",
            Status::NotVisited => "not-visited",
        }
    }

    /// The status called `name` in the `status` column.
    pub fn from_name(name: &str) -> Option<Status> {
        Status::ALL.into_iter().find(|s| s.name() == name)
    }

    /// What a sensor's reading string says when it was visited with
    /// `battery`.
    pub fn of(reading: &Reading, battery: f64) -> Status {
        if battery < crate::world::LOW_BATTERY {
            return Status::LowBattery;
        }
        match reading {
            Reading::Value(v) if (0.0..256.0).contains(v) => Status::Valid,
            Reading::Missing(t) if t == "null" => Status::Null,
            Reading::Missing(t) if t == "NaN" => Status::NaN,
            _ => Status::Invalid,
        }
    }
}

/// One sensor on one day.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadingRow {
    /// The sensor's name (a What3Words address on the campus).
    pub location: String,
    /// Where it is (x = longitude, y = latitude).
    pub position: Point,
    /// Why there is or is not a reading.
    pub status: Status,
    /// The reading, only when the status is [`Status::Valid`].
    pub reading: Option<f64>,
    /// What the sensor sent, as text, when it was visited (kept for a
    /// discarded low-battery reading too).
    pub reported: Option<String>,
    /// Battery in percent, when visited.
    pub battery: Option<f64>,
    /// The map marker's colour, `#rrggbb`.
    pub marker_color: String,
    /// The map marker's symbol; `None` when not visited.
    pub marker_symbol: Option<String>,
    /// The sortie (1-based; 1 for a single flight) that read it.
    pub sortie: Option<u32>,
    /// That sortie's depot, for a fleet day.
    pub depot: Option<String>,
    /// Its place (1-based) in that sortie's reading order.
    pub visit_order: Option<u32>,
    /// The move (1-based) of that sortie after which it was read.
    pub move_number: Option<u32>,
}

/// One flight (a single flight, or a sortie of a fleet day).
#[derive(Clone, Debug, PartialEq)]
pub struct FlightRow {
    /// Its number (1 for a single flight).
    pub sortie: u32,
    /// Its depot, for a fleet day.
    pub depot: Option<String>,
    /// The start, then the position after every move.
    pub path: Vec<Point>,
    /// Its length in metres (`stats`' local projection).
    pub metres: f64,
    /// Sensors it read.
    pub sensors_read: u32,
}

impl FlightRow {
    /// Moves flown.
    pub fn moves(&self) -> usize {
        self.path.len().saturating_sub(1)
    }
}

/// Whether a day was one campus flight or a fleet day of sorties.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DayKind {
    /// One flight (`fly`, `batch`).
    Flight,
    /// A fleet day (`fleet`).
    Fleet,
}

impl DayKind {
    /// The word stored in the `kind` column.
    pub fn name(self) -> &'static str {
        match self {
            DayKind::Flight => "flight",
            DayKind::Fleet => "fleet",
        }
    }

    /// The kind called `name`.
    pub fn from_name(name: &str) -> Option<DayKind> {
        match name {
            "flight" => Some(DayKind::Flight),
            "fleet" => Some(DayKind::Fleet),
            _ => None,
        }
    }
}

/// A whole day as the archive stores it.
#[derive(Clone, Debug, PartialEq)]
pub struct DayRecord {
    /// The day.
    pub date: NaiveDate,
    /// One flight or a fleet day.
    pub kind: DayKind,
    /// The world's name, for a fleet day whose world has one.
    pub world: Option<String>,
    /// Every sensor listed for the day, sorted by location.
    pub readings: Vec<ReadingRow>,
    /// Every flight, by sortie number.
    pub flights: Vec<FlightRow>,
    /// SHA-256 (hex) of the files the day was added from.
    pub source_sha256: String,
    /// The aqmaps version that first added the day.
    pub tool_version: String,
}

/// The most sensors one archived day may have (row ids are
/// `day × 2^20 + rank`).
pub const MAX_DAY_SENSORS: usize = 1 << 20;

/// One sortie as [`DayRecord::flown`] takes it.
pub struct Sortie<'a> {
    /// Its number, 1-based.
    pub number: u32,
    /// Its depot's name (`None` for a single flight).
    pub depot: Option<&'a str>,
    /// Its moves, as the exporters parse them.
    pub route: &'a Route,
}

impl DayRecord {
    /// The day of `world` on `date`, flown by `sorties` (whose legality the
    /// caller has checked). `files` are the bytes it was added from, in a
    /// fixed order, for [`DayRecord::source_sha256`].
    pub fn flown(
        date: NaiveDate,
        kind: DayKind,
        world: &World,
        sorties: &[Sortie],
        files: &[&[u8]],
    ) -> Result<DayRecord, String> {
        let sensors = world.sensors();
        if sensors.len() > MAX_DAY_SENSORS {
            return Err(format!(
                "{} sensors in one day; the archive takes at most {MAX_DAY_SENSORS}",
                sensors.len()
            ));
        }
        // (sortie, depot, visit order, move) of every sensor read.
        type ReadBy<'a> = Option<(u32, Option<&'a str>, u32, u32)>;
        let mut read: Vec<ReadBy> = vec![None; sensors.len()];
        let projection = Projection::for_area(world.area().bbox());
        let mut flights = Vec::with_capacity(sorties.len());
        for s in sorties {
            let mut order = 0;
            for (m, leg) in s.route.legs.iter().enumerate() {
                if let Some(i) = leg.read {
                    let slot = read
                        .get_mut(i)
                        .ok_or_else(|| format!("sortie {} reads sensor {i} of none", s.number))?;
                    if slot.is_some() {
                        return Err(format!(
                            "sensor {} is read twice (sortie {})",
                            sensors[i].location, s.number
                        ));
                    }
                    order += 1;
                    *slot = Some((s.number, s.depot, order, m as u32 + 1));
                }
            }
            let mut path = Vec::with_capacity(s.route.legs.len() + 1);
            path.push(s.route.start);
            path.extend(s.route.legs.iter().map(|l| l.to));
            flights.push(FlightRow {
                sortie: s.number,
                depot: s.depot.map(str::to_string),
                metres: path_length_m(&path, projection),
                path,
                sensors_read: order,
            });
        }
        let mut readings: Vec<ReadingRow> = sensors
            .iter()
            .zip(&read)
            .map(|(sensor, read)| {
                let marker = sensor.marker(read.is_some());
                let (status, reading, reported, battery) = match read {
                    None => (Status::NotVisited, None, None, None),
                    Some(_) => {
                        let status = Status::of(&sensor.reading, sensor.battery);
                        let value = match (&sensor.reading, status) {
                            (Reading::Value(v), Status::Valid) => Some(*v),
                            _ => None,
                        };
                        let text = match &sensor.reading {
                            Reading::Value(v) => format!("{v}"),
                            Reading::Missing(t) => t.clone(),
                        };
                        (status, value, Some(text), Some(sensor.battery))
                    }
                };
                ReadingRow {
                    location: sensor.location.clone(),
                    position: sensor.position,
                    status,
                    reading,
                    reported,
                    battery,
                    marker_color: marker.colour().to_string(),
                    marker_symbol: marker.symbol().map(str::to_string),
                    sortie: read.map(|r| r.0),
                    depot: read.and_then(|r| r.1).map(str::to_string),
                    visit_order: read.map(|r| r.2),
                    move_number: read.map(|r| r.3),
                }
            })
            .collect();
        readings.sort_by(|a, b| a.location.cmp(&b.location));
        let mut hash = Sha256::new();
        for f in files {
            hash.update((f.len() as u64).to_le_bytes());
            hash.update(f);
        }
        Ok(DayRecord {
            date,
            kind,
            world: world.name().map(str::to_string),
            readings,
            flights,
            source_sha256: hex(&hash.finalize()),
            tool_version: env!("CARGO_PKG_VERSION").to_string(),
        })
    }

    /// Sensors listed for the day.
    pub fn sensors_expected(&self) -> usize {
        self.readings.len()
    }

    /// Sensors some flight read.
    pub fn sensors_read(&self) -> usize {
        self.readings.iter().filter(|r| r.status != Status::NotVisited).count()
    }

    /// Sensors with a valid reading.
    pub fn sensors_valid(&self) -> usize {
        self.count(Status::Valid)
    }

    /// Sensors with the given status.
    pub fn count(&self, status: Status) -> usize {
        self.readings.iter().filter(|r| r.status == status).count()
    }

    /// The valid readings, in location order.
    pub fn values(&self) -> Vec<f64> {
        self.readings.iter().filter_map(|r| r.reading).collect()
    }

    /// Mean of the valid readings.
    pub fn mean_reading(&self) -> Option<f64> {
        let v = self.values();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    }

    /// Largest valid reading.
    pub fn max_reading(&self) -> Option<f64> {
        self.values().into_iter().reduce(f64::max)
    }

    /// Moves of all flights.
    pub fn moves(&self) -> usize {
        self.flights.iter().map(FlightRow::moves).sum()
    }

    /// Metres of all flights.
    pub fn metres(&self) -> f64 {
        self.flights.iter().map(|f| f.metres).sum()
    }

    /// The fingerprint of everything stored for the day except where it
    /// came from and which version added it: equal fingerprints, equal
    /// rows. Doubles enter by their bits.
    pub fn content_sha256(&self) -> String {
        let mut h = Sha256::new();
        let mut put = |s: &str| {
            h.update((s.len() as u64).to_le_bytes());
            h.update(s.as_bytes());
        };
        let f = |v: f64| format!("{:016x}", v.to_bits());
        let of = |v: Option<f64>| v.map_or("-".to_string(), f);
        let ou = |v: Option<u32>| v.map_or("-".to_string(), |v| v.to_string());
        let os = |v: &Option<String>| v.as_ref().map_or("-".to_string(), |s| format!("+{s}"));
        put("aqmaps-archive-day-1");
        put(&self.date.to_string());
        put(self.kind.name());
        put(&os(&self.world));
        put(&self.readings.len().to_string());
        for r in &self.readings {
            put(&r.location);
            put(&f(r.position.x));
            put(&f(r.position.y));
            put(r.status.name());
            put(&of(r.reading));
            put(&os(&r.reported));
            put(&of(r.battery));
            put(&r.marker_color);
            put(&os(&r.marker_symbol));
            put(&ou(r.sortie));
            put(&os(&r.depot));
            put(&ou(r.visit_order));
            put(&ou(r.move_number));
        }
        put(&self.flights.len().to_string());
        for fl in &self.flights {
            put(&fl.sortie.to_string());
            put(&os(&fl.depot));
            put(&f(fl.metres));
            put(&fl.sensors_read.to_string());
            put(&fl.path.len().to_string());
            for p in &fl.path {
                put(&f(p.x));
                put(&f(p.y));
            }
        }
        hex(&h.finalize())
    }
}

/// Lower-case hex of bytes.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dayplan::Leg;
    use crate::world::Sensor;

    fn world() -> World {
        let sensors = vec![
            Sensor {
                location: "b.b.b".into(),
                position: Point::new(-3.1880, 55.9440),
                battery: 50.0,
                reading: Reading::Value(40.5),
            },
            Sensor {
                location: "a.a.a".into(),
                position: Point::new(-3.1870, 55.9445),
                battery: 5.0,
                reading: Reading::Value(200.0),
            },
            Sensor {
                location: "c.c.c".into(),
                position: Point::new(-3.1890, 55.9450),
                battery: 80.0,
                reading: Reading::Missing("NaN".into()),
            },
            Sensor {
                location: "d.d.d".into(),
                position: Point::new(-3.1900, 55.9430),
                battery: 80.0,
                reading: Reading::Value(10.0),
            },
        ];
        World::new(sensors, vec![], crate::world::CONFINEMENT).unwrap()
    }

    #[test]
    fn rows_say_why_there_is_no_reading() {
        let w = world();
        let start = Point::new(-3.1885, 55.9444);
        let route = Route {
            start,
            legs: vec![
                Leg { to: Point::new(-3.1882, 55.9444), read: Some(2) },
                Leg { to: Point::new(-3.1879, 55.9444), read: None },
                Leg { to: Point::new(-3.1876, 55.9444), read: Some(0) },
                Leg { to: Point::new(-3.1873, 55.9444), read: Some(1) },
            ],
        };
        let day = DayRecord::flown(
            NaiveDate::from_ymd_opt(2020, 3, 4).unwrap(),
            DayKind::Flight,
            &w,
            &[Sortie { number: 1, depot: None, route: &route }],
            &[b"x"],
        )
        .unwrap();
        let names: Vec<&str> = day.readings.iter().map(|r| r.location.as_str()).collect();
        assert_eq!(names, ["a.a.a", "b.b.b", "c.c.c", "d.d.d"]);
        let a = &day.readings[0];
        assert_eq!(a.status, Status::LowBattery);
        assert_eq!((a.reading, a.reported.as_deref(), a.battery), (None, Some("200"), Some(5.0)));
        assert_eq!(
            (a.marker_color.as_str(), a.marker_symbol.as_deref()),
            ("#000000", Some("cross"))
        );
        assert_eq!((a.sortie, a.visit_order, a.move_number), (Some(1), Some(3), Some(4)));
        let b = &day.readings[1];
        assert_eq!((b.status, b.reading), (Status::Valid, Some(40.5)));
        assert_eq!(
            (b.marker_color.as_str(), b.marker_symbol.as_deref()),
            ("#40ff00", Some("lighthouse"))
        );
        assert_eq!((b.visit_order, b.move_number), (Some(2), Some(3)));
        assert_eq!(day.readings[2].status, Status::NaN);
        let d = &day.readings[3];
        assert_eq!((d.status, d.battery, d.sortie), (Status::NotVisited, None, None));
        assert_eq!((d.marker_color.as_str(), d.marker_symbol.as_deref()), ("#aaaaaa", None));
        assert_eq!((day.sensors_expected(), day.sensors_read(), day.sensors_valid()), (4, 3, 1));
        assert_eq!(day.moves(), 4);
        assert_eq!(day.mean_reading(), Some(40.5));
        // Four moves of 0.0003 degrees of longitude east at 55.94°N.
        assert!((day.metres() - 4.0 * 0.0003 * 62_482.2).abs() < 0.05, "{}", day.metres());
        // The fingerprint follows the content, not the files.
        let mut other = day.clone();
        other.source_sha256 = "0".into();
        assert_eq!(other.content_sha256(), day.content_sha256());
        other.readings[1].reading = Some(f64::from_bits(40.5f64.to_bits() + 1));
        other.readings[1].battery = Some(f64::from_bits(50.0f64.to_bits() + 1));
        assert_ne!(other.content_sha256(), day.content_sha256());
    }

    #[test]
    fn a_sensor_read_twice_is_refused() {
        let w = world();
        let route = Route {
            start: Point::new(-3.1885, 55.9444),
            legs: vec![Leg { to: Point::new(-3.1882, 55.9444), read: Some(0) }],
        };
        let s = |n| Sortie { number: n, depot: Some("d"), route: &route };
        let e = DayRecord::flown(
            NaiveDate::from_ymd_opt(2020, 3, 4).unwrap(),
            DayKind::Fleet,
            &w,
            &[s(1), s(2)],
            &[],
        )
        .unwrap_err();
        assert!(e.contains("read twice"), "{e}");
    }

    #[test]
    fn statuses_round_trip_their_names() {
        for s in Status::ALL {
            assert_eq!(Status::from_name(s.name()), Some(s));
        }
        assert_eq!(Status::of(&Reading::Missing("null".into()), 9.99), Status::LowBattery);
        assert_eq!(Status::of(&Reading::Missing("null".into()), 10.0), Status::Null);
        assert_eq!(Status::of(&Reading::Value(256.0), 50.0), Status::Invalid);
    }
}
