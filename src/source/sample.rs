//! The built-in sample world: a deterministic, made-up world with the same
//! shape as the real one, so the tool runs on a fresh machine with no server
//! and no data.
//!
//! It has its own four building-sized no-fly polygons inside the real
//! confinement area and a pool of 99 sensors with invented three-word names,
//! of which 33 are chosen for every day of 2020 and 2021, with readings and
//! batteries (about one in ten below 10 %, reading `"null"` or `"NaN"`).
//! Files are generated on request with the server's layout and formatting,
//! so `aqmaps serve --sample` can serve exactly what `--sample` flies. No
//! real data is used.

use chrono::{Datelike, NaiveDate};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::layout::DataSource;
use crate::error::Error;
use crate::geometry::{Point, Polygon};
use crate::world::{CONFINEMENT, SENSORS_PER_DAY};

/// Sensors in the sample pool.
pub const POOL_SIZE: usize = 99;

const WORDS: [&str; 64] = [
    "amber", "basket", "candle", "dune", "ember", "fable", "garnet", "harbor", "island", "jigsaw",
    "kettle", "lantern", "meadow", "nutmeg", "orbit", "pebble", "quartz", "ribbon", "saddle",
    "timber", "umbra", "velvet", "walnut", "yonder", "zephyr", "anchor", "breeze", "cobalt",
    "dapple", "eskimo", "ferret", "glider", "hollow", "indigo", "juniper", "kernel", "lagoon",
    "marble", "nimbus", "otter", "parsley", "quiver", "rustle", "spindle", "tundra", "upland",
    "vortex", "willow", "yarrow", "zinnia", "acorn", "bramble", "cinder", "drizzle", "estuary",
    "fjord", "gravel", "heron", "ivy", "jasper", "kelp", "lichen", "mosaic", "nectar",
];

/// The sample world's buildings: (name, fill colour, ring as (lng, lat)).
/// A building of the sample world: name, fill colour, ring as (lng, lat).
type Building = (&'static str, &'static str, &'static [(f64, f64)]);

const BUILDINGS: [Building; 4] = [
    (
        "North Hall",
        "#ff0000",
        &[
            (-3.19050, 55.94560),
            (-3.18990, 55.94568),
            (-3.18982, 55.94535),
            (-3.19020, 55.94530),
            (-3.19024, 55.94545),
            (-3.19046, 55.94548),
            (-3.19050, 55.94560),
        ],
    ),
    (
        "Glass Cube",
        "#00ff00",
        &[
            (-3.18735, 55.94440),
            (-3.18675, 55.94440),
            (-3.18675, 55.94405),
            (-3.18735, 55.94405),
            (-3.18735, 55.94440),
        ],
    ),
    (
        "Long Library",
        "#0000ff",
        &[
            (-3.19120, 55.94340),
            (-3.18980, 55.94350),
            (-3.18976, 55.94325),
            (-3.19116, 55.94315),
            (-3.19120, 55.94340),
        ],
    ),
    (
        "Old Observatory",
        "#ffff00",
        &[
            (-3.18620, 55.94555),
            (-3.18560, 55.94540),
            (-3.18575, 55.94495),
            (-3.18610, 55.94500),
            (-3.18600, 55.94525),
            (-3.18630, 55.94532),
            (-3.18620, 55.94555),
        ],
    ),
];

/// One sensor of the pool.
#[derive(Clone, Debug)]
pub struct PoolSensor {
    /// Its invented What3Words address.
    pub location: String,
    /// Where it is.
    pub position: Point,
}

/// The sample world as a [`DataSource`].
#[derive(Clone, Debug)]
pub struct SampleSource {
    pool: Vec<PoolSensor>,
}

impl Default for SampleSource {
    fn default() -> Self {
        SampleSource::new()
    }
}

fn polygons() -> Vec<Polygon> {
    BUILDINGS
        .iter()
        .map(|(_, _, ring)| {
            let pts: Vec<Point> = ring.iter().map(|&(x, y)| Point::new(x, y)).collect();
            Polygon::new(&pts).expect("sample buildings are valid polygons")
        })
        .collect()
}

impl SampleSource {
    /// Generates the pool (cheap: a few microseconds).
    pub fn new() -> SampleSource {
        let mut rng = ChaCha8Rng::seed_from_u64(0x5a_4d_50_4c_45);
        let buildings = polygons();
        let mut pool = Vec::with_capacity(POOL_SIZE);
        let mut names = std::collections::BTreeSet::new();
        while pool.len() < POOL_SIZE {
            let margin = 0.00015;
            let p = Point::new(
                rng.gen_range(CONFINEMENT.min_x + margin..CONFINEMENT.max_x - margin),
                rng.gen_range(CONFINEMENT.min_y + margin..CONFINEMENT.max_y - margin),
            );
            // Keep sensors out of buildings, a little way off the walls.
            let clear = buildings.iter().all(|b| {
                !b.contains_closed(p)
                    && b.edges().all(|(a, c)| crate::geometry::point_segment_dist(p, a, c) > 4e-5)
            });
            if !clear {
                continue;
            }
            let name = format!(
                "{}.{}.{}",
                WORDS.choose(&mut rng).unwrap(),
                WORDS.choose(&mut rng).unwrap(),
                WORDS.choose(&mut rng).unwrap()
            );
            if !names.insert(name.clone()) {
                continue;
            }
            // Round like What3Words coordinates (6 decimals).
            let round = |v: f64| (v * 1e6).round() / 1e6;
            pool.push(PoolSensor { location: name, position: Point::new(round(p.x), round(p.y)) });
        }
        SampleSource { pool }
    }

    /// The whole pool.
    pub fn pool(&self) -> &[PoolSensor] {
        &self.pool
    }

    /// Is `date` one of the days the sample world has (2020 and 2021)?
    pub fn has_day(date: NaiveDate) -> bool {
        (2020..=2021).contains(&date.year())
    }

    fn day_json(&self, date: NaiveDate) -> Vec<u8> {
        #[derive(Serialize)]
        struct Rec<'a> {
            location: &'a str,
            battery: f64,
            reading: String,
        }
        let seed = u64::from(date.num_days_from_ce() as u32) ^ 0xA1_0A_D5;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut chosen: Vec<&PoolSensor> =
            self.pool.choose_multiple(&mut rng, SENSORS_PER_DAY).collect();
        chosen.shuffle(&mut rng);
        let recs: Vec<Rec> = chosen
            .iter()
            .map(|s| {
                let low = rng.gen_bool(0.1);
                let battery =
                    if low { rng.gen_range(0.0..10.0) } else { rng.gen_range(10.0..100.0) };
                let battery = (battery * 1e5_f64).round() / 1e5;
                let reading = if low {
                    if rng.gen_bool(0.5) {
                        "null".to_string()
                    } else {
                        "NaN".to_string()
                    }
                } else {
                    format!("{:.2}", rng.gen_range(0.0..255.99))
                };
                Rec { location: &s.location, battery, reading }
            })
            .collect();
        to_pretty(&recs)
    }

    fn details_json(&self, sensor: &PoolSensor) -> Vec<u8> {
        #[derive(Serialize)]
        struct LngLat {
            lng: f64,
            lat: f64,
        }
        #[derive(Serialize)]
        struct Square {
            southwest: LngLat,
            northeast: LngLat,
        }
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct Details<'a> {
            country: &'a str,
            square: Square,
            nearest_place: &'a str,
            coordinates: LngLat,
            words: &'a str,
            language: &'a str,
            map: String,
        }
        let p = sensor.position;
        let d = Details {
            country: "GB",
            square: Square {
                southwest: LngLat { lng: p.x - 0.000024, lat: p.y - 0.0000135 },
                northeast: LngLat { lng: p.x + 0.000024, lat: p.y + 0.0000135 },
            },
            nearest_place: "Sampleton",
            coordinates: LngLat { lng: p.x, lat: p.y },
            words: &sensor.location,
            language: "en",
            map: format!("https://w3w.co/{}", sensor.location),
        };
        to_pretty(&d)
    }

    fn zones_json() -> Vec<u8> {
        let features: Vec<serde_json::Value> = BUILDINGS
            .iter()
            .map(|(name, fill, ring)| {
                let coords: Vec<[f64; 2]> = ring.iter().map(|&(x, y)| [x, y]).collect();
                serde_json::json!({
                    "type": "Feature",
                    "properties": { "name": name, "fill": fill },
                    "geometry": { "type": "Polygon", "coordinates": [coords] }
                })
            })
            .collect();
        to_pretty(&serde_json::json!({ "type": "FeatureCollection", "features": features }))
    }

    /// The content of the file at `path`, or `None` if the sample world has
    /// no such file.
    pub fn file(&self, path: &str) -> Option<Vec<u8>> {
        let parts: Vec<&str> = path.trim_start_matches('/').split('/').collect();
        match parts.as_slice() {
            ["buildings", "no-fly-zones.geojson"] => Some(Self::zones_json()),
            ["maps", y, m, d, "air-quality-data.json"]
                if y.len() == 4 && m.len() == 2 && d.len() == 2 =>
            {
                let date =
                    NaiveDate::from_ymd_opt(y.parse().ok()?, m.parse().ok()?, d.parse().ok()?)?;
                Self::has_day(date).then(|| self.day_json(date))
            }
            ["words", a, b, c, "details.json"] => {
                let name = format!("{a}.{b}.{c}");
                self.pool.iter().find(|s| s.location == name).map(|s| self.details_json(s))
            }
            _ => None,
        }
    }
}

fn to_pretty<T: Serialize>(value: &T) -> Vec<u8> {
    let mut out = serde_json::to_vec_pretty(value).expect("sample data serialises");
    out.push(b'\n');
    out
}

impl DataSource for SampleSource {
    fn locate(&self, path: &str) -> String {
        format!("sample:{path}")
    }

    fn fetch(&self, path: &str) -> Result<Vec<u8>, Error> {
        self.file(path).ok_or_else(|| Error::Fetch {
            location: self.locate(path),
            reason: "the sample world has no such file (it covers 2020-01-01 to 2021-12-31)".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_day_loads_into_a_valid_world() {
        let src = SampleSource::new();
        let mut low = 0;
        for date in [(2020, 1, 1), (2020, 2, 29), (2021, 12, 31)] {
            let date = NaiveDate::from_ymd_opt(date.0, date.1, date.2).unwrap();
            let day = super::super::load_day(&src, date).unwrap();
            assert_eq!(day.world.sensors().len(), SENSORS_PER_DAY);
            assert_eq!(day.world.zones().len(), 4);
            assert!(day.notes.is_empty(), "{:?}", day.notes);
            low += day.world.sensors().iter().filter(|s| s.low_battery()).count();
        }
        assert!(low > 0, "the sample world should have low batteries");
    }

    #[test]
    fn generation_is_deterministic() {
        let a = SampleSource::new();
        let b = SampleSource::new();
        assert_eq!(
            a.file("maps/2021/06/15/air-quality-data.json"),
            b.file("maps/2021/06/15/air-quality-data.json")
        );
        assert!(a.file("maps/2022/01/01/air-quality-data.json").is_none());
        assert!(a.file("words/no/such/name/details.json").is_none());
    }
}
