//! The files of `aqmaps world build`, read into [`city::Inputs`]: every
//! buildings, zones and sensors file, the depots and the area; and the
//! built world written back as a world file with its provenance (each
//! zone's OSM element count and ids or ED-269 identifiers, each moved
//! sensor's original position and distance, the collection's credit).
//!
//! Every refusal is one line naming the file (exit 2 for the caller: these
//! are files named on the command line). Building the zones is `city`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use chrono::NaiveDate;
use serde_json::{json, Map, Value};

use super::citylists::{self, SensorFormat};
use super::osm::{self, Buildings};
use crate::city::{self, CityWorld, Inputs, Options};
use crate::error::Error;
use crate::geometry::Rect;
use crate::world::{Depot, Rules};

/// The credit every world made from OpenStreetMap data carries.
pub const OSM_CREDIT: &str = "© OpenStreetMap contributors";

/// What the command line names.
#[derive(Clone, Debug, Default)]
pub struct Spec {
    /// `--buildings` files.
    pub buildings: Vec<PathBuf>,
    /// `--zones` files (ED-269).
    pub zones: Vec<PathBuf>,
    /// `--sensors` files.
    pub sensors: Vec<PathBuf>,
    /// `--depot NAME=LAT,LON` values.
    pub depots: Vec<String>,
    /// `--depots FILE`.
    pub depots_file: Option<PathBuf>,
    /// `--area W,S,E,N` or `--area FILE`.
    pub area: Option<String>,
    /// `--date`.
    pub date: Option<NaiveDate>,
    /// `--name`.
    pub name: Option<String>,
}

/// The inputs read, with what each file gave.
#[derive(Debug)]
pub struct Loaded {
    /// For `city::build`.
    pub inputs: Inputs,
    /// Per buildings file, its counts (footprints moved into `inputs`).
    pub buildings: Vec<(PathBuf, Buildings)>,
    /// Per sensors file, its kind and sensor count.
    pub sensor_files: Vec<(PathBuf, SensorFormat, usize)>,
    /// True when some buildings file was OpenStreetMap data.
    pub osm: bool,
}

fn bad(path: &Path, reason: impl std::fmt::Display) -> Error {
    Error::Usage(format!("{}: {reason}", path.display()))
}

fn read_text(path: &Path) -> Result<String, Error> {
    let bytes = super::dir::read_capped_to(path, osm::MAX_TEXT_BYTES).map_err(|e| match e {
        Error::Fetch { reason, .. } => bad(path, reason),
        other => other,
    })?;
    String::from_utf8(bytes).map_err(|_| bad(path, "not UTF-8 text"))
}

/// Reads every file of `spec`.
pub fn load(spec: &Spec, rules: Rules, options: Options) -> Result<Loaded, Error> {
    let mut footprints = Vec::new();
    let mut extent: Option<Rect> = None;
    let mut buildings = Vec::new();
    let mut osm_data = false;
    for path in &spec.buildings {
        let b = osm::read_buildings(path).map_err(|r| bad(path, r))?;
        osm_data |= b.osm;
        if let Some(e) = b.extent {
            extent = Some(match extent {
                None => e,
                Some(x) => Rect {
                    min_x: x.min_x.min(e.min_x),
                    min_y: x.min_y.min(e.min_y),
                    max_x: x.max_x.max(e.max_x),
                    max_y: x.max_y.max(e.max_y),
                },
            });
        }
        footprints.extend(b.footprints.iter().cloned());
        buildings.push((path.clone(), b));
    }
    let mut uas = Vec::new();
    for path in &spec.zones {
        let text = read_text(path)?;
        uas.extend(super::ed269::parse_ed269(&text).map_err(|r| bad(path, r))?);
    }
    let mut sensors = Vec::new();
    let mut sensor_files = Vec::new();
    let mut seen: HashMap<String, PathBuf> = HashMap::new();
    for path in &spec.sensors {
        let text = read_text(path)?;
        let (list, format) =
            citylists::parse_sensors(&text, spec.date).map_err(|r| bad(path, r))?;
        for s in &list {
            if let Some(first) = seen.insert(s.location.clone(), path.clone()) {
                return Err(bad(
                    path,
                    format!("sensor {} is listed twice (also in {})", s.location, first.display()),
                ));
            }
        }
        sensor_files.push((path.clone(), format, list.len()));
        sensors.extend(list);
    }
    let mut depots: Vec<Depot> = Vec::new();
    for d in &spec.depots {
        depots.push(citylists::parse_depot_arg(d).map_err(Error::Usage)?);
    }
    if let Some(path) = &spec.depots_file {
        let text = read_text(path)?;
        depots.extend(citylists::parse_depots(&text).map_err(|r| bad(path, r))?);
    }
    let mut names: HashMap<&str, ()> = HashMap::new();
    for d in &depots {
        if names.insert(d.name.as_str(), ()).is_some() {
            return Err(Error::Usage(format!("depot {} is named twice", d.name)));
        }
    }
    let area = match &spec.area {
        None => None,
        Some(a) => {
            match citylists::parse_area_box(a) {
                Some(ring) => Some(ring),
                None => {
                    let path = Path::new(a);
                    if !path.exists() && a.contains(',') {
                        return Err(Error::Usage(format!("--area {a:?}: expected W,S,E,N (degrees, W < E, S < N) or a GeoJSON file")));
                    }
                    let text = read_text(path)?;
                    Some(citylists::parse_area_geojson(&text).map_err(|r| bad(path, r))?)
                }
            }
        }
    };
    let inputs = Inputs {
        footprints,
        extent,
        area,
        uas,
        sensors,
        depots,
        rules,
        name: spec.name.clone(),
        date: spec.date,
        options,
    };
    Ok(Loaded { inputs, buildings, sensor_files, osm: osm_data })
}

/// Builds the world of `loaded` (a refusal is exit 2).
pub fn build(loaded: &Loaded) -> Result<CityWorld, Error> {
    city::build(loaded.inputs.clone()).map_err(Error::Usage)
}

/// The world file of a built world: FLEET.md's format, each zone with its
/// `source` (`osm`, `ed269` or both), `osm_count`, `osm` ids and `ed269`
/// identifiers, each moved sensor with `snapped_from` `[lng, lat]` and
/// `snapped_m`, and the collection with `"attribution"` when OpenStreetMap
/// data was used.
pub fn render(cw: &CityWorld, osm_credit: bool) -> String {
    let mut extras = super::worldfile::Extras::default();
    if osm_credit {
        extras.members.push(("attribution".into(), json!(OSM_CREDIT)));
    }
    for o in &cw.origins {
        let mut m = Map::new();
        let source = match (o.osm.is_empty(), o.ed269.is_empty()) {
            (false, true) => "osm",
            (true, false) => "ed269",
            (false, false) => "osm+ed269",
            (true, true) => "closing",
        };
        m.insert("source".into(), json!(source));
        if !o.osm.is_empty() {
            m.insert("osm_count".into(), json!(o.osm.len()));
            m.insert("osm".into(), Value::Array(o.osm.iter().map(|s| json!(s)).collect()));
        }
        if !o.ed269.is_empty() {
            m.insert("ed269".into(), Value::Array(o.ed269.iter().map(|s| json!(s)).collect()));
        }
        extras.zones.push(m);
    }
    for s in &cw.snapped {
        let mut m = Map::new();
        if let Some(s) = s {
            m.insert("snapped_from".into(), json!([s.from.x, s.from.y]));
            m.insert("snapped_m".into(), json!(s.metres));
        }
        extras.sensors.push(m);
    }
    super::worldfile::world_to_geojson_with(&cw.world, &extras)
}
